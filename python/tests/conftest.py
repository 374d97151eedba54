"""Shared fixtures: the repo's small sample mesh, a small LOD chain built once, and the lodbake CLI the
equality tests compare with ($LODBAKE_BIN, else the workspace's target/debug/lodbake)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

import lodbake

REPO = pathlib.Path(__file__).resolve().parents[2]
ASSET = REPO / "assets" / "bumpy-sphere-20k.ply"


@pytest.fixture(scope="session")
def asset() -> pathlib.Path:
    assert ASSET.is_file(), f"{ASSET} is part of the repository and must exist"
    return ASSET


@pytest.fixture(scope="session")
def cli():
    """Runs `lodbake --json ARGS...` and returns the parsed report (fails the test on a non-zero exit)."""
    binary = os.environ.get("LODBAKE_BIN") or str(REPO / "target" / "debug" / "lodbake")
    if not os.path.isfile(binary):
        pytest.fail(f"the CLI equality tests need the lodbake binary: `cargo build -p lodbake` or set LODBAKE_BIN (looked for {binary})")

    def run(*args: object) -> dict:
        done = subprocess.run([binary, "--json", "--quiet", *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    run.binary = binary  # type: ignore[attr-defined]
    return run


@pytest.fixture(scope="session")
def high(asset) -> lodbake.Mesh:
    return lodbake.load(asset)


@pytest.fixture(scope="session")
def lod(high):
    """The 20k-triangle sample simplified to 500 triangles, with a 256-texel atlas and MikkTSpace
    tangents: (low, low_uv, low_t)."""
    low, _ = lodbake.simplify(high, target=500)
    low_uv, _ = lodbake.atlas(low, resolution=256, padding=4)
    low_t, _ = lodbake.tangents(low_uv)
    return low, low_uv, low_t


def without_clock(report):
    """A report without its wall-clock readings (`seconds`, `*_seconds`, `mrays_per_second`), which no
    two runs share."""
    if isinstance(report, dict):
        return {
            k: without_clock(v)
            for k, v in report.items()
            if not (k == "seconds" or k.endswith("_seconds") or k == "mrays_per_second")
        }
    if isinstance(report, list):
        return [without_clock(v) for v in report]
    return report
