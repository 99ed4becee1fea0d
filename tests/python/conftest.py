"""Fixtures of the Python module's tests: the program (OG_CLI), the shared data (OG_DATA_DIR) and
one small synthetic scan built by the program, shared by the session."""

import json
import os
import pathlib
import subprocess

import pytest


def _cli() -> str:
    cli = os.environ.get("OG_CLI")
    if not cli:
        pytest.fail("OG_CLI must name the octree-graph program (CTest sets it)")
    return cli


@pytest.fixture(scope="session")
def cli():
    return _cli()


@pytest.fixture(scope="session")
def data_dir():
    return os.environ.get("OG_DATA_DIR", "")


def run(cli, *args):
    """Runs the program; returns (exit code, stdout, stderr)."""
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


@pytest.fixture(scope="session")
def scan(tmp_path_factory, cli, data_dir):
    """synth small, seed 2, 40 frames at 160x120, a 4 cm cloud, oracle perception."""
    root = tmp_path_factory.mktemp("scan")
    config = root / "synth.json"
    config.write_text(json.dumps({"cloud_spacing": 0.04, "write_mesh": False,
                                  "camera": {"width": 160, "height": 120}}))
    code, _, err = run(cli, "synth", "--preset", "small", "--seed", "2", "--frames", "40",
                       "--config", config, "--data", data_dir, "--out", root / "room", "-q")
    assert code == 0, err
    return root / "room"


@pytest.fixture(scope="session")
def built(scan, data_dir, tmp_path_factory, cli):
    """The scan built by the program: its output folder."""
    out = tmp_path_factory.mktemp("cli") / "build"
    code, _, err = run(cli, "build", scan, "--stride", "1", "--data", data_dir, "--out", out, "-q")
    assert code == 0, err
    return out


def files_under(root: pathlib.Path, skip=("report.json",)):
    return {str(p.relative_to(root)): p.read_bytes()
            for p in sorted(root.rglob("*")) if p.is_file() and p.name not in skip}
