"""Shared set-up of the Python package's tests: a short study (the paper's default study cut to
one 175 m section — settling tangent, transition, curve R = 1000 m, transition, tangent — and
to its NCA design variable, Table 7: 0 … 1 m/s², as crate/tests/optimize_study_cli.rs), the
`railopt` command line built from the same crate (the reference every result is compared
with, bit for bit), and a Ray head node on this machine for the cluster tests."""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

import railopt

REPO = Path(__file__).resolve().parents[2]
CANT_5_DEG = 5.0 * math.pi / 180.0


def short_study() -> dict:
    study = railopt.default_study()
    study["track"]["repeats"] = 1
    study["track"]["sections"] = [
        {"kind": "tangent", "length": 40.0},
        {"kind": "transition", "length": 20.0, "end_curvature": 1e-3, "end_cant": CANT_5_DEG},
        {"kind": "curve", "radius": 1000.0, "length": 50.0, "cant": CANT_5_DEG, "direction": "left"},
        {"kind": "transition", "length": 20.0, "end_curvature": 0.0, "end_cant": 0.0},
        {"kind": "tangent", "length": 45.0},
    ]
    study["design_variables"] = [v for v in study["design_variables"] if v["kind"] == "nca"]
    return study


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `railopt` binary of this checkout (built if missing)."""
    binary = Path(os.environ.get("RAILOPT_CLI", REPO / "target" / "debug" / "railopt"))
    if not binary.exists():
        subprocess.run(["cargo", "build", "-p", "railopt", "--bin", "railopt"], cwd=REPO, check=True)
    return binary


@pytest.fixture()
def study_file(tmp_path: Path) -> Path:
    path = tmp_path / "short.json"
    path.write_text(json.dumps(short_study()))
    return path


def run_cli(cli: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, check=False)


def read_lines(path: Path) -> list:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def sequence(lines: list) -> list:
    """(id, x, f) of every evaluation, in id order; f as its bit pattern (NaN-safe)."""
    def bits(f):
        value = f if isinstance(f, (int, float)) else {"inf": math.inf, "-inf": -math.inf}.get(f, math.nan)
        return float(value).hex()
    return sorted((line["id"], tuple(line["x"]), bits(line["f"])) for line in lines)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def ray_cluster(tmp_path_factory):
    """A Ray head node with 2 CPUs on this machine (`ray start --head`), its address, and
    `ray stop` at the end. Tests connect to it as to any existing cluster."""
    ray_bin = Path(sys.executable).with_name("ray")
    port = _free_port()
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    subprocess.run(
        [str(ray_bin), "start", "--head", f"--port={port}", "--num-cpus=2", "--include-dashboard=false",
         "--object-store-memory=200000000", "--disable-usage-stats"],
        check=True, env=env, capture_output=True,
    )
    address = f"127.0.0.1:{port}"
    try:
        yield address
    finally:
        subprocess.run([str(ray_bin), "stop", "--force"], env=env, capture_output=True)
