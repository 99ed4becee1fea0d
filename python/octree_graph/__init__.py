"""Open-vocabulary Octree-Graph from Python: build 3D scene graphs from posed RGB-D scans, query
them with text, test occupancy and plan paths, with NumPy arrays in and out (docs/python.md)."""

from ._octree_graph import (  # noqa: F401
    Answer,
    Dataset,
    InputError,
    InstanceMap,
    OctreeGraph,
    Path,
    Scene,
    SceneBuild,
    __version__,
    build_scene,
    build_scene_from_arrays,
    evaluate_instance_files,
    evaluate_instances,
    evaluate_planning,
    evaluate_retrieval,
    evaluate_semantic,
    evaluate_semantic_files,
    load_ground_truth,
    open_dataset,
    read_perception,
    scene_name_of,
    synth_scan,
)



def tqdm_progress(tqdm=None):
    """A build_scene progress callback drawing one bar per stage with tqdm (tqdm.auto when none
    is given; any class with tqdm's total/desc/n/update/close works)."""
    if tqdm is None:
        from tqdm.auto import tqdm  # noqa: PLC0415 (only when asked for)
    state = {"bar": None, "stage": None}

    def update(stage, done, total, final):
        bar = state["bar"]
        if bar is None or state["stage"] != stage:
            if bar is not None:
                bar.close()
            bar = state["bar"] = tqdm(total=total or None, desc=stage)
            state["stage"] = stage
        bar.update(done - bar.n)
        if final:
            bar.close()
            state["bar"] = None

    return update


__all__ = [
    "Answer",
    "Dataset",
    "InputError",
    "InstanceMap",
    "OctreeGraph",
    "Path",
    "Scene",
    "SceneBuild",
    "build_scene",
    "build_scene_from_arrays",
    "evaluate_instance_files",
    "evaluate_instances",
    "evaluate_planning",
    "evaluate_retrieval",
    "evaluate_semantic",
    "evaluate_semantic_files",
    "load_ground_truth",
    "open_dataset",
    "read_perception",
    "scene_name_of",
    "synth_scan",
    "tqdm_progress",
]
