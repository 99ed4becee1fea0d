#!/usr/bin/env python3
"""From a synthetic scan to a planned path, all in Python (docs/python.md):

    PYTHONPATH=build/test/python /usr/bin/python3 python/examples/scan_to_path.py OUT_DIR [DATA_DIR]

writes OUT_DIR/room (the scan), OUT_DIR/map (what `octree-graph build` writes) and
OUT_DIR/map.png: a top-down picture of the instances, the answer to a query and the path to it.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import octree_graph as og


def main(out: Path, data_dir: str) -> None:
    # 1. A labelled synthetic scan with simulated 2D perception (masks + CLIP features).
    summary = og.synth_scan(out / "room", preset="small", seed=1, data_dir=data_dir)
    print(f"scan: {summary['objects']} objects, {summary['frames']} frames")

    # 2. The build, in-process: instances, labels and the Octree-Graph.
    built = og.build_scene(out / "room", stride=1, data_dir=data_dir)
    built.write(out / "map")
    graph = built.graph
    print(f"build: {len(built.instances)} instances, {len(graph.edges)} edges, "
          f"{built.report['storage_bytes']['ogx']} bytes")

    # 3. A text query and a path to its answer, from where the scan started.
    scene = og.Scene(graph, data_dir=data_dir)
    text = "the chair closest to the tv"
    answer = scene.query(text)[0]
    start = np.loadtxt(next(iter(sorted((out / "room" / "pose").glob("*.txt")))))[:3, 3]
    path = scene.plan(start, text=text)
    print(f'"{text}": node {answer.id} ({answer.label}); path {path.length:.2f} m, found {path.found}')

    # 4. The picture: instance points from above, the answer's box, the path.
    points = built.points
    fig, ax = plt.subplots(figsize=(7, 7))
    colours = plt.cm.tab20(np.arange(len(built.instances)) % 20)
    for i, label in enumerate(built.instances.labels):
        if label in ("floor", "ceiling"):
            continue
        p = points[built.instances.vertices(i)]
        ax.scatter(p[:, 0], p[:, 1], s=0.2, color=colours[i])
        ax.annotate(label, graph.centres[i, :2], fontsize=7, ha="center")
    lo, hi = answer.box
    ax.add_patch(plt.Rectangle(lo[:2], *(hi - lo)[:2], fill=False, lw=2, ec="red", label=f"{text}"))
    if path.found:
        ax.plot(path.points[:, 0], path.points[:, 1], "k-", lw=2, label=f"path, {path.length:.2f} m")
    ax.plot(*start[:2], "ko")
    ax.set_aspect("equal")
    ax.legend(loc="upper right")
    ax.set_title(f"{summary['scene']}: {len(graph)} nodes")
    fig.savefig(out / "map.png", dpi=120, bbox_inches="tight")
    print(f"wrote {out / 'map.png'}")


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(Path(sys.argv[1]), sys.argv[2] if len(sys.argv) == 3 else "")
