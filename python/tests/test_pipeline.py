"""demo and run: through the lodbake binary until the pipeline crate is a library."""

from __future__ import annotations

import pytest

import lodbake

RECIPE = """
[input]
generator = "bumpy-sphere"
triangles = 20000

[bake]
samples = 1
height_map = false

[render]
size = 64
azimuths_deg = [0]
elevation_deg = 20

[[level]]
triangles = 300
map_size = 64

[output]
dir = "out"
glb = "low.glb"
html = false
"""


def test_run_returns_the_report(tmp_path, cli, monkeypatch):
    monkeypatch.setenv("LODBAKE_BIN", cli.binary)
    (tmp_path / "r.toml").write_text(RECIPE)
    report = lodbake.run(tmp_path / "r.toml")
    assert (tmp_path / "out" / "low.glb").is_file()
    assert isinstance(report, dict) and "levels" in report
    (tmp_path / "bad.toml").write_text("[input]\nfrobnicate = 1\n")
    with pytest.raises(ValueError, match="bad.toml"):
        lodbake.run(tmp_path / "bad.toml")


def test_demo_returns_the_report(tmp_path, asset, cli, monkeypatch):
    monkeypatch.setenv("LODBAKE_BIN", cli.binary)
    report = lodbake.demo(tmp_path / "demo", input=asset, target=300, size=64, samples=1, render_size=64)
    for name in ["figure.png", "report.json", "report.html"]:
        assert (tmp_path / "demo" / name).is_file(), name
    assert (report["input"]["triangles"], report["input"]["vertices"]) == (20172, 10088)
    (level,) = report["levels"]
    assert level["target_triangles"] == 300 and 250 <= level["triangles"] <= 300
    assert level["map_size_px"] == 64
    with pytest.raises(ValueError, match="--target"):
        lodbake.demo(tmp_path / "demo2", input=asset, target=0)


def test_without_the_binary_demo_and_run_say_what_is_missing(monkeypatch, tmp_path):
    monkeypatch.delenv("LODBAKE_BIN", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(NotImplementedError, match="install it .* or set LODBAKE_BIN"):
        lodbake.demo(tmp_path / "demo")
    with pytest.raises(NotImplementedError, match="LODBAKE_BIN"):
        lodbake.run(tmp_path / "r.toml")
