#!/usr/bin/env python3
"""The Python module beside the C++ it wraps, on one graph, in one run: occupancy over point
arrays (points/s, one core) and the call overhead of Scene.query over og::ask.

    OMP_NUM_THREADS=1 PYTHONPATH=build/test/python /usr/bin/python3 bench/python_report.py GRAPH.ogx \\
        [--bench build/test/bench/bench_graph_calls] [--data DIR]
"""

import argparse
import json
import os
import subprocess
import time

import numpy as np

import octree_graph as og


def best_of(runs, f):
    best = float("inf")
    for _ in range(runs):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("graph")
    ap.add_argument("--bench", default=os.path.join(root, "build/test/bench/bench_graph_calls"))
    ap.add_argument("--data", default=os.environ.get("OG_DATA_DIR", os.path.join(root, "../shared/data")))
    ap.add_argument("--points", type=int, default=10_000_000)
    a = ap.parse_args()

    env = dict(os.environ, OG_BENCH_GRAPH=a.graph, OG_DATA_DIR=a.data, OMP_NUM_THREADS="1")
    cpp = json.loads(subprocess.run([a.bench, "--benchmark_format=json", "--benchmark_repetitions=3",
                                     "--benchmark_report_aggregates_only=true"],
                                    env=env, capture_output=True, text=True, check=True).stdout)
    cpp = {b["run_name"]: b for b in cpp["benchmarks"] if b.get("aggregate_name") == "median"}

    g = og.OctreeGraph.load(a.graph)
    lo, hi = g.boxes[:, 0].min(axis=0), g.boxes[:, 1].max(axis=0)
    points = np.random.default_rng(0).uniform(lo, hi, (a.points, 3)).astype(np.float32)
    g.occupied(points[:1000])  # builds the occupancy index
    py_rate = a.points / best_of(3, lambda: g.occupied(points))
    cpp_rate = cpp["BM_OccupiedPoints/1000000"]["items_per_second"]
    print(f"graph {a.graph}: {len(g)} nodes, {len(g.edges)} edges")
    print(f"occupied, one core: Python {py_rate / 1e6:.1f} M points/s over {a.points:,} points, "
          f"C++ {cpp_rate / 1e6:.1f} M points/s ({py_rate / cpp_rate:.2f}x)")

    scene = og.Scene(g, data_dir=a.data)
    for name, text in (("BM_AskTarget", "the chair"), ("BM_AskRelation", "the chair closest to the door")):
        scene.query(text)
        n = 2000
        py_us = best_of(3, lambda: [scene.query(text) for _ in range(n)]) / n * 1e6
        cpp_us = cpp[name]["real_time"]  # microseconds
        print(f'query "{text}": Python {py_us:.1f} us, C++ og::ask {cpp_us:.1f} us, overhead {py_us - cpp_us:.1f} us')


if __name__ == "__main__":
    main()
