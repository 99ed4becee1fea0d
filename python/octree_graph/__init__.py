"""Open-vocabulary Octree-Graph from Python: build 3D scene graphs from posed RGB-D scans, query
them with text, test occupancy and plan paths, with NumPy arrays in and out (docs/python.md)."""

from ._octree_graph import (  # noqa: F401
    Answer,
    InputError,
    InstanceMap,
    OctreeGraph,
    Path,
    Scene,
    SceneBuild,
    __version__,
    build_scene,
    scene_name_of,
    synth_scan,
)

__all__ = [
    "Answer",
    "InputError",
    "InstanceMap",
    "OctreeGraph",
    "Path",
    "Scene",
    "SceneBuild",
    "build_scene",
    "scene_name_of",
    "synth_scan",
]
