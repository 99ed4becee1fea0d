"""octree_graph from Python: the build equals the program's, arrays, occupancy, queries, plans,
errors."""

import dataclasses
import gc
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import octree_graph as og
from conftest import files_under, run


def test_build_scene_writes_what_the_program_writes(scan, built, data_dir, tmp_path):
    b = og.build_scene(scan, stride=1, data_dir=data_dir)
    assert b.scene_name == "room"
    assert len(b.instances) == len(b.graph) > 3
    assert b.report["counts"]["instances"] == len(b.instances)
    assert [s["stage"] for s in b.report["stages"]][-1] == "graph"
    report = b.write(tmp_path / "py")
    assert report["stages"][-1]["stage"] == "write"
    assert json.loads((tmp_path / "py" / "report.json").read_text()) == report
    assert files_under(tmp_path / "py") == files_under(built)
    # The graph in memory is the one written.
    written = og.OctreeGraph.load(built / "scene.ogx")
    np.testing.assert_array_equal(b.graph.ids, written.ids)
    np.testing.assert_array_equal(b.graph.centres, written.centres)
    np.testing.assert_array_equal(b.graph.edges, written.edges)
    assert b.graph.labels == written.labels


def test_build_options_and_config_as_a_dict(scan, data_dir):
    b = og.build_scene(scan, stride=2, config={"graph": {"complete_max_nodes": 2}}, data_dir=data_dir)
    assert b.report["dataset"]["stride"] == 2
    assert b.report["config"]["graph"]["complete_max_nodes"] == 2
    with pytest.raises(og.InputError, match="unknown key 'no_such_key'"):
        og.build_scene(scan, config={"no_such_key": 1})
    auto = og.build_scene(scan, stride="auto", preset="scannet", data_dir=data_dir).report["dataset"]
    assert auto["stride"] == 1 and auto["stride_auto"]["per_frame"]["translation_m"] > 0.05  # synth: sparse
    with pytest.raises(og.InputError, match=r'stride must be a positive integer or "auto" \(got \'0\'\)'):
        og.build_scene(scan, stride=0)

    @dataclasses.dataclass
    class Graph:
        complete_max_nodes: int = 3

    @dataclasses.dataclass
    class Config:
        stride: int = 3
        graph: Graph = dataclasses.field(default_factory=Graph)

    b = og.build_scene(scan, config=Config(), data_dir=data_dir)
    assert b.report["dataset"]["stride"] == 3 and b.report["config"]["graph"]["complete_max_nodes"] == 3
    with pytest.raises(og.InputError, match=r"dataclasses \(got set\)"):
        og.build_scene(scan, config={"graph": {1, 2}})


def test_graph_arrays(built):
    g = og.OctreeGraph.load(built / "scene.ogx")
    n = len(g)
    assert g.ids.shape == (n,) and g.ids.dtype == np.uint32
    assert g.centres.shape == (n, 3) and g.centres.dtype == np.float32
    assert g.boxes.shape == (n, 2, 3)
    np.testing.assert_allclose(g.centres, g.boxes.mean(axis=1), atol=1e-5)
    assert g.features.shape[0] == n
    np.testing.assert_allclose(np.linalg.norm(g.features, axis=1), 1.0, atol=1e-2)  # float16 in the file
    assert g.edges.shape[1] == 2 and (g.edges[:, 0] < g.edges[:, 1]).all()
    assert len(g.edge_relations) == len(g.edges)
    assert g.find_node(int(g.ids[-1])) == n - 1
    assert g.find_node(10**6) is None
    assert g.metadata["scene"] == "room"


def leaf_reference(cli, ogx):
    """Every occupied leaf box of every node, from `octree-graph inspect --json --leaves`."""
    code, out, err = run(cli, "inspect", ogx, "--json", "--leaves")
    assert code == 0, err
    boxes, nodes = [], []
    for node in json.loads(out)["nodes"]:
        for leaf in node["leaves"]:
            boxes.append(leaf)
            nodes.append(node["index"])
    return np.asarray(boxes, dtype=np.float64), np.asarray(nodes)


def test_occupancy_equals_the_programs_leaves(cli, built):
    g = og.OctreeGraph.load(built / "scene.ogx")
    boxes, nodes = leaf_reference(cli, built / "scene.ogx")
    rng = np.random.default_rng(7)
    lo, hi = g.boxes[:, 0].min(axis=0), g.boxes[:, 1].max(axis=0)
    points = rng.uniform(lo - 0.2, hi + 0.2, size=(3000, 3)).astype(np.float32)
    # Points near leaf boxes too, so that both answers are common.
    centres = (boxes[:, :3] + boxes[:, 3:]) / 2
    near = centres[rng.integers(0, len(centres), 3000)] + rng.normal(0, 0.03, (3000, 3))
    points = np.vstack([points, near.astype(np.float32)])
    p = points.astype(np.float64)[:, None, :]
    inside = ((p >= boxes[None, :, :3]) & (p <= boxes[None, :, 3:])).all(axis=2)
    expected = inside.any(axis=1)
    # The program prints 7 significant digits: leave out points that close to a face.
    margin = np.minimum(np.abs(p - boxes[None, :, :3]), np.abs(p - boxes[None, :, 3:])).min(axis=2)
    clear = (margin > 1e-5).all(axis=1)
    got = g.occupied(points)
    assert got.dtype == np.bool_ and got.shape == (len(points),)
    assert clear.sum() > 0.99 * len(points)
    np.testing.assert_array_equal(got[clear], expected[clear])
    assert 0.05 < expected.mean() < 0.95
    at = g.node_at(points)
    np.testing.assert_array_equal(at >= 0, got)
    first = np.where(inside, nodes[None, :], np.iinfo(np.int64).max).min(axis=1)
    np.testing.assert_array_equal(at[clear & got], first[clear & got])
    # One point (3,) as a batch of one; float64 and lists are converted.
    assert g.occupied(points[0].tolist()).shape == (1,)
    np.testing.assert_array_equal(g.occupied(points[:100].astype(np.float64)), got[:100])


def test_nearest_node_and_raycast(built):
    g = og.OctreeGraph.load(built / "scene.ogx")
    # The node whose box is nearest (0 inside; ties: the lowest index), as NumPy computes it.
    rng = np.random.default_rng(5)
    points = rng.uniform(g.boxes[:, 0].min(axis=0) - 1, g.boxes[:, 1].max(axis=0) + 1, (500, 3))
    gap = np.maximum(np.maximum(g.boxes[None, :, 0] - points[:, None], points[:, None] - g.boxes[None, :, 1]), 0)
    d2 = (gap.astype(np.float32) ** 2).sum(axis=2)
    np.testing.assert_array_equal(g.nearest_node(points), d2.argmin(axis=1))
    inside = g.nearest_node(g.centres)
    assert ((g.boxes[inside, 0] <= g.centres) & (g.centres <= g.boxes[inside, 1])).all()
    # Rays straight down from 5 m above occupied points hit something at most 5 m away; from
    # inside, at once; straight up from above everything, nothing.
    lo, hi = g.boxes[:, 0].min(axis=0), g.boxes[:, 1].max(axis=0)
    points = rng.uniform(lo, hi, (5000, 3)).astype(np.float32)
    points = points[g.occupied(points)][:50]
    assert len(points) == 50
    down = np.tile(np.array([0, 0, -1], np.float32), (len(points), 1))
    t, hit = g.raycast(points + np.array([0, 0, 5], np.float32), down)
    assert (hit >= 0).all() and (t <= 5 + 1e-4).all()
    t, hit = g.raycast(points, down)
    assert (t == 0).all()
    np.testing.assert_array_equal(g.occupied(points), True)
    t, hit = g.raycast(np.tile(hi + 1, (3, 1)), -down[:3])
    assert np.isinf(t).all() and (hit == -1).all()
    t, hit = g.raycast(points[:3] + np.array([0, 0, 5], np.float32), down[:3], max_distance=1e-3)
    assert (hit == -1).all()


def test_arrays_keep_their_owner_alive(built, scan, data_dir):
    v = og.InstanceMap.load(built / "instances.npz").vertices(0)
    gc.collect()
    assert v.dtype == np.uint32 and len(v) > 0 and (np.diff(v.astype(np.int64)) > 0).all()
    assert not v.flags.writeable
    with pytest.raises(ValueError):
        v[0] = 1
    points = og.build_scene(scan, stride=4, data_dir=data_dir).points
    gc.collect()
    assert points.shape[1] == 3 and np.isfinite(points).all() and not points.flags.writeable
    instances = og.build_scene(scan, stride=4, data_dir=data_dir).instances  # the build goes with it
    gc.collect()
    assert len(instances) > 0 and len(instances.vertices(len(instances) - 1)) > 0
    graph = og.build_scene(scan, stride=4, data_dir=data_dir).graph  # the build's own graph, no copy
    gc.collect()
    scene = og.Scene(graph, data_dir=data_dir)
    del graph
    gc.collect()
    assert len(scene.graph) == len(instances) and scene.query("the " + scene.graph.labels[0])


def test_query_and_plan(cli, built, data_dir):
    g = og.OctreeGraph.load(built / "scene.ogx")
    s = og.Scene(g, data_dir=data_dir)
    label = g.labels[0]
    answers = s.query("the " + label, top_k=3)
    assert 1 <= len(answers) <= 3
    assert [a.score for a in answers] == sorted((a.score for a in answers), reverse=True)
    assert answers[0].label == label or label in ("wall", "floor", "ceiling")
    code, out, _ = run(cli, "query", built / "scene.ogx", "the " + label, "--json", "--data", data_dir)
    assert code == 0
    assert json.loads(out)["answers"][0]["id"] == answers[0].id
    d = s.query_dict("the " + label)
    assert d["answers"][0]["id"] == answers[0].id == d["best"]
    assert d["text"] == "the " + label and d["source"] == "parser" and d["encoder"]["name"] == s.encoder
    assert {k: v for k, v in d.items() if k != "steps"} == json.loads(out)  # one answer schema

    # A plan between two free floor points: the same JSON as `plan --json` (timings aside).
    start, goal = None, None
    box = g.boxes
    lo, hi = box[:, 0].min(axis=0), box[:, 1].max(axis=0)
    rng = np.random.default_rng(3)
    for _ in range(200):
        a, b = rng.uniform(lo, hi, (2, 3))
        p = s.plan(a, b)
        if p.found and p.length > 1:
            start, goal = a, b
            break
    assert start is not None, "no two connected free points in 200 tries"
    d = p.to_dict()
    code, out, err = run(cli, "plan", built / "scene.ogx", "--from", ",".join(map(str, start)),
                         "--to", ",".join(map(str, goal)), "--json")
    assert code == 0, err
    expected = json.loads(out)
    for key in ("time_ms",):
        d.pop(key), expected.pop(key)
    d["grid"].pop("build_seconds"), expected["grid"].pop("build_seconds")
    assert d.pop("grid") == expected.pop("grid")
    np.testing.assert_allclose(np.asarray(d.pop("path")), np.asarray(expected.pop("path")), rtol=1e-6)
    for key in ("start", "goal"):
        assert d.pop(key) == pytest.approx(expected.pop(key))
    assert d == pytest.approx(expected)
    np.testing.assert_allclose(p.points, np.asarray(d_path := p.to_dict()["path"]))
    assert len(d_path) >= 2
    # The multi-resolution search by name: a path of about A*'s length.
    m = s.plan(start, goal, algorithm="multires")
    assert m.found and m.to_dict()["algorithm"] == "multires"
    assert p.length * 0.9 <= m.length <= p.length * 1.1
    # To a node by text and by id.
    by_text = s.plan(start, text="the " + label)
    assert by_text.goal_node is not None
    assert s.plan(start, node=by_text.goal_node).to_dict()["goal_label"] == g.labels[g.find_node(by_text.goal_node)]


def test_bad_input_raises_with_the_programs_message(cli, built, tmp_path, data_dir):
    missing = tmp_path / "missing.ogx"
    with pytest.raises(og.InputError) as e:
        og.OctreeGraph.load(missing)
    code, _, err = run(cli, "inspect", missing)
    assert code == 2 and err.strip() == "error: " + str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(og.InputError, match="no-such-scan"):
        og.build_scene(tmp_path / "no-such-scan")
    g = og.OctreeGraph.load(built / "scene.ogx")
    with pytest.raises(og.InputError, match=r"shape \(n, 3\), got \(4, 2\)"):
        g.occupied(np.zeros((4, 2)))
    s = og.Scene(g, data_dir=data_dir)
    with pytest.raises(og.InputError, match="exactly one goal"):
        s.plan([0, 0, 0], [1, 1, 0], node=1)
    with pytest.raises(og.InputError, match="no node with id 999999"):
        s.plan([0, 0, 0], node=999999)
    with pytest.raises(og.InputError, match='"astar", "jps" or "multires"'):
        s.plan([0, 0, 0], [1, 1, 0], algorithm="dijkstra")
    with pytest.raises(og.InputError, match="not understood"):
        s.query("hello there, how are you")
    with pytest.raises(og.InputError, match="unknown key"):
        og.Scene(g, data_dir=data_dir, planner={"radius": 1})


def test_synth_scan_writes_what_the_program_writes(cli, data_dir, tmp_path):
    summary = og.synth_scan(tmp_path / "py" / "room", seed=4, frames=6, data_dir=data_dir,
                            config={"camera": {"width": 160, "height": 120}})
    assert summary["frames"] == 6 and summary["perception"]["frames"] == 6
    (tmp_path / "cfg.json").write_text(json.dumps({"camera": {"width": 160, "height": 120}}))
    code, _, err = run(cli, "synth", "--preset", "small", "--seed", "4", "--frames", "6", "--config",
                       tmp_path / "cfg.json", "--data", data_dir, "--out", tmp_path / "cli" / "room", "-q")
    assert code == 0, err
    assert files_under(tmp_path / "py" / "room") == files_under(tmp_path / "cli" / "room")
    with pytest.raises(og.InputError, match="synth config"):
        og.synth_scan(tmp_path / "bad", config={"max_frames": -3})


def test_the_worked_example_runs(data_dir, tmp_path):
    example = pathlib.Path(__file__).parents[2] / "python" / "examples" / "scan_to_path.py"
    r = subprocess.run([sys.executable, str(example), str(tmp_path), data_dir], capture_output=True,
                       text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert "found True" in r.stdout, r.stdout
    png = (tmp_path / "map.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 20000
    assert (tmp_path / "map" / "scene.ogx").is_file()


def test_progress_reaches_a_callback_and_tqdm_like_bars(scan, data_dir):
    calls = []
    og.build_scene(scan, stride=1, data_dir=data_dir, progress=lambda *a: calls.append(a))
    stages = [c[0] for c in calls if c[3]]
    assert "lift+merge" in stages, calls
    for stage, done, total, final in calls:
        assert isinstance(stage, str) and (total == 0 or done <= total)
    lift = [c for c in calls if c[0] == "lift+merge"]
    assert lift[-1][3] and lift[-1][1] == lift[-1][2] > 0  # the last line: all frames done

    class Bar:  # what tqdm_progress needs of tqdm
        made = []

        def __init__(self, total, desc):
            self.total, self.desc, self.n, self.closed = total, desc, 0, False
            Bar.made.append(self)

        def update(self, k):
            self.n += k

        def close(self):
            self.closed = True

    og.build_scene(scan, stride=1, data_dir=data_dir, progress=og.tqdm_progress(Bar))
    assert [b.desc for b in Bar.made] == stages
    assert all(b.closed for b in Bar.made)

    def fail(*_):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        og.build_scene(scan, stride=1, data_dir=data_dir, progress=fail)


def test_build_from_arrays_as_from_the_folder(scan, data_dir):
    d = og.open_dataset(scan)
    assert d.format == "scannet" and len(d) == 40
    ids = [d.frame_id(i) for i in range(len(d))]
    depth = np.stack([d.depth(i) for i in range(len(d))])
    color = np.stack([d.color(i) for i in range(len(d))])
    assert depth.dtype == np.float32 and color.shape == depth.shape + (3,)
    detections = [og.read_perception(scan / "perception", i) for i in ids]
    masks = [m for m, _, _ in detections]
    features = [f for _, f, _ in detections]
    scores = [s for _, _, s in detections]
    assert masks[0].dtype == np.bool_ and masks[0].shape[1:] == depth.shape[1:]

    folder = og.build_scene(scan, stride=1, data_dir=data_dir)
    arrays = og.build_scene_from_arrays(depth, d.poses, d.intrinsics, masks, features, scores=scores,
                                        color=color, points=d.points, frame_ids=ids, name="room",
                                        encoder=folder.text_encoder.split(":")[0], data_dir=data_dir)
    assert arrays.scene_name == "room" and arrays.report["dataset"]["format"] == "arrays"
    assert len(arrays.instances) == len(folder.instances)
    for i in range(len(folder.instances)):
        np.testing.assert_array_equal(arrays.instances.vertices(i), folder.instances.vertices(i))
    assert arrays.graph.labels == folder.graph.labels
    np.testing.assert_array_equal(arrays.graph.edges, folder.graph.edges)

    # Raw depth in millimetres, (fx, fy, cx, cy), no colour and a fused cloud also build.
    k = d.intrinsics
    fused = og.build_scene_from_arrays((depth * 1000).astype(np.uint16), d.poses,
                                       (k[0, 0], k[1, 1], k[0, 2], k[1, 2]), masks, features,
                                       frame_ids=ids, stride=2, data_dir=data_dir)
    assert fused.report["dataset"]["scene_cloud"] == "fused from depth"
    assert fused.report["dataset"]["frames"] == 20 and len(fused.instances) > 3

    with pytest.raises(og.InputError, match=r"poses must have shape \(F, 4, 4\)"):
        og.build_scene_from_arrays(depth, d.poses[:3], k, masks, features)
    with pytest.raises(og.InputError, match="one entry per frame"):
        og.build_scene_from_arrays(depth, d.poses, k, masks[:2], features[:2])
    with pytest.raises(og.InputError, match=r"features must have shape \(M, D\)"):
        og.build_scene_from_arrays(depth, d.poses, k, masks, [f[:0] if len(f) else np.zeros((1, 3), np.float32)
                                                              for f in features])


def test_evaluation_protocols_as_the_program_computes_them(cli, scan, built, data_dir, tmp_path):
    b = og.build_scene(scan, stride=1, data_dir=data_dir)
    scores = b.evaluate(scan)
    for key, args in (("instance", ["--pred", built / "pred"]),
                      ("agnostic", ["--class-agnostic", "--pred", built / "pred_agnostic"]),
                      ("semantic", ["--pred", built / "vertex_labels.npy"])):
        out = tmp_path / f"{key}.json"
        kind = "semantic" if key == "semantic" else "instance"
        code, _, err = run(cli, "eval", kind, *args, "--gt", scan, "--json", out)
        assert code == 0, err
        expected = json.loads(out.read_text())
        for metric in (("miou", "fmiou", "macc") if key == "semantic" else ("ap", "ap50", "ap25")):
            assert scores[key][metric] == pytest.approx(expected[metric], abs=1e-9), (key, metric)
        from_files = (og.evaluate_semantic_files(args[1], scan) if key == "semantic" else
                      og.evaluate_instance_files(args[-1], scan, config={"class_agnostic": key == "agnostic"}))
        assert from_files == expected
    assert b.evaluate(scan, protocol="benchmark")["semantic"]["class_table"] != ""
    with pytest.raises(og.InputError, match="protocol"):
        b.evaluate(scan, protocol="nope")

    g = og.OctreeGraph.load(built / "scene.ogx")
    r = og.evaluate_retrieval(g, scan, data_dir=data_dir, generator={"seed": 3})
    out = tmp_path / "retrieval.json"
    code, _, err = run(cli, "eval", "retrieval", built / "scene.ogx", "--gt", scan, "--seed", "3",
                       "--data", data_dir, "--json", out)
    assert code == 0, err
    assert r["overall"] == json.loads(out.read_text())["overall"]
    assert r["overall"]["queries"] > 0

    p = og.evaluate_planning(g, scan, config={"pairs": 10, "seed": 2})
    out = tmp_path / "planning.json"
    code, _, err = run(cli, "eval", "planning", built / "scene.ogx", "--gt", scan, "--pairs", "10",
                       "--seed", "2", "--no-cloud", "--json", out)
    assert code == 0, err
    expected = json.loads(out.read_text())
    assert [s["success_rate"] for s in p["scores"]] == [s["success_rate"] for s in expected["scores"]]
    with pytest.raises(og.InputError, match="unknown key"):
        og.evaluate_planning(g, scan, config={"pairz": 3})


def test_evaluation_on_arrays(scan, data_dir):
    b = og.build_scene(scan, stride=1, data_dir=data_dir)
    expected = b.evaluate(scan)
    gt = og.load_ground_truth(scan)
    n = len(b.points)
    assert gt["instance"].shape == (n,) and gt["positions"].shape == (n, 3) and gt["classes"]
    masks = [b.instances.vertices(i) for i in range(len(b.instances))]
    tsv = "\n".join(["id\tname"] + [f"{k}\t{v}" for k, v in sorted(gt["classes"].items())])
    (scan.parent / "classes.tsv").write_text(tsv + "\n")
    aware = og.evaluate_instances(masks, b.instance_classes, b.instance_scores, gt["instance"],
                                  gt_semantic=gt["semantic"], table=str(scan.parent / "classes.tsv"))
    assert aware["ap"] == pytest.approx(expected["instance"]["ap"], abs=1e-9)
    assert aware["ap50"] == pytest.approx(expected["instance"]["ap50"], abs=1e-9)
    agnostic = og.evaluate_instances(masks, np.zeros(len(masks)), np.ones(len(masks)), gt["instance"],
                                     config={"class_agnostic": True})
    assert 0 < agnostic["ap50"] <= 1
    semantic = og.evaluate_semantic(b.vertex_labels, gt["nyu40"], positions=gt["positions"], table="scannet20")
    assert semantic["miou"] == pytest.approx(expected["semantic"]["miou"], abs=1e-12)
    with pytest.raises(og.InputError, match="one entry per mask"):
        og.evaluate_instances(masks, b.instance_classes[:1], b.instance_scores, gt["instance"], gt_semantic=gt["semantic"])
    with pytest.raises(og.InputError, match="has vertex"):
        og.evaluate_instances([np.array([n + 5])], [1], [1.0], gt["instance"], gt_semantic=gt["semantic"])


def test_data_dir_defaults_to_the_programs_lookup(built, data_dir, monkeypatch):
    if not data_dir:
        pytest.skip("no shared data")
    monkeypatch.setenv("OG_DATA_DIR", data_dir)
    g = og.OctreeGraph.load(built / "scene.ogx")
    assert og.Scene(g).encoder == og.Scene(g, data_dir=data_dir).encoder
    assert og.Scene(g).encoder.startswith("table:")  # the CLIP table, not the hash encoder
