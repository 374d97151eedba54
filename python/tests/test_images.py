"""render, the image metrics, geometric error and PNG bytes, checked against the CLI."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import lodbake


def test_render_equals_the_cli(tmp_path, asset, high, lod, cli):
    _, _, low_t = lod
    maps, _ = lodbake.bake(high, low_t, size=64, samples=1, progress=False)
    image = lodbake.render(low_t, maps, size=96, view=(45.0, 10.0))
    assert image.shape == (96, 96, 4) and image.dtype == np.uint8
    assert 0 < (image[..., 3] > 0).mean() < 1
    # The CLI renders the baked .glb (mesh, normal map and height map as the bake wrote them).
    lodbake.save(tmp_path / "low_t.glb", low_t)
    cli("bake", "--high", asset, "--low", tmp_path / "low_t.glb", "-o", tmp_path / "baked.glb", "--size", 64, "--samples", 1)
    cli("render", tmp_path / "baked.glb", "-o", tmp_path / "r.png", "--size", 96, "--azimuth", 45, "--elevation", 10)
    assert np.array_equal(lodbake.load_image(tmp_path / "r.png"), image)
    for shading in ["flat", "gouraud", "phong", "bump"]:
        other = lodbake.render(low_t, maps, shading=shading, size=32, msaa=1)
        assert other.shape == (32, 32, 4) and other[..., 3].max() == 255


def test_render_without_a_desktop_session_prints_nothing(tmp_path):
    # A fresh interpreter without XDG_RUNTIME_DIR, as on a server: Mesa's device-select layer would make
    # libwayland print an error line on the first render unless the package turns the layer off.
    script = (
        "import os, lodbake\n"
        "assert os.environ['NODEVICE_SELECT'] == '1'\n"
        "image = lodbake.render(lodbake.generate_bumpy_sphere(500), size=16)\n"
        "assert image[..., 3].max() == 255\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR", "NODEVICE_SELECT")}
    run = subprocess.run([sys.executable, "-c", script], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stderr == "", run.stderr


def test_render_bad_input(lod):
    low, _, low_t = lod
    with pytest.raises(ValueError, match="shading: expected flat, gouraud, phong, normal-map or bump"):
        lodbake.render(low, shading="toon", size=16)
    with pytest.raises(ValueError, match="light: expected three numbers"):
        lodbake.render(low, light=(0.0, 0.0, 0.0), size=16)
    with pytest.raises(ValueError, match=r"^mesh: "):
        lodbake.render(low, shading="normal-map", size=16)
    with pytest.raises(ValueError, match=r"maps\[\"normal\"\]: expected dtype uint8"):
        lodbake.render(low_t, {"normal": np.zeros((4, 4, 3), np.float64)}, size=16)
    with pytest.raises(ValueError, match="height map has no height_range"):
        lodbake.render(low_t, {"height": np.zeros((4, 4), np.uint16)}, shading="bump", size=16)


def ramp(h=64, w=80, shift=0):
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([(x * 3 + shift) % 256, (y * 4) % 256, ((x + y) * 2) % 256], axis=-1).astype(np.uint8)


def test_metrics_equal_the_cli(tmp_path, cli):
    a, b = ramp(), ramp(shift=9)
    (tmp_path / "a.png").write_bytes(lodbake.encode_png(a))
    (tmp_path / "b.png").write_bytes(lodbake.encode_png(b))
    report = cli("compare", tmp_path / "a.png", tmp_path / "b.png")
    mine = lodbake.compare_images(a, b, heatmap=True)
    heatmap = mine.pop("heatmap")
    assert heatmap.shape == (64, 80, 3) and heatmap.dtype == np.uint8
    for key in ["psnr_db", "ssim", "flip_mean", "flip_p95", "flip_max", "foreground_pixels"]:
        assert mine[key] == report[key], key
    assert lodbake.flip(a, b) == report["flip_mean"] > 0
    assert lodbake.ssim(a, b) == report["ssim"] < 1


def test_metrics_of_identical_images_and_float_input():
    a = ramp()
    assert lodbake.flip(a, a) == 0.0 and lodbake.ssim(a, a) == 1.0
    assert lodbake.compare_images(a, a)["psnr_db"] == float("inf")
    as_float = (a / 255.0).astype(np.float32)
    b = ramp(shift=30)
    assert lodbake.flip(as_float, (b / 255.0).astype(np.float32)) == lodbake.flip(a, b)
    rgba = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=-1)
    assert lodbake.flip(rgba, b) == lodbake.flip(a, b)


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.full((64, 80, 3), np.nan, np.float32), "test: float32 values must be in [0, 1], got NaN at pixel 0"),
        (np.full((64, 80, 3), 1.5, np.float32), "test: float32 values must be in [0, 1], got 1.5"),
        (np.zeros((64, 80, 3), np.float64), "test: expected an (h, w, 3) or (h, w, 4) array of float32"),
        (np.zeros((64, 80, 2), np.uint8), "test: expected (h, w, 3) or (h, w, 4), got 2 channels"),
        (np.zeros((32, 80, 3), np.uint8), "reference vs test: image sizes differ: 80x64 vs 80x32"),
        (np.zeros((80, 64, 3), np.uint8).transpose(1, 0, 2), "test: the array is not C-contiguous"),
    ],
)
def test_bad_images_are_value_errors(bad, message):
    with pytest.raises(ValueError) as raised:
        lodbake.flip(ramp(), bad)
    assert message in str(raised.value)


def test_geometric_error_equals_the_cli(tmp_path, asset, high, lod, cli):
    low, _, _ = lod
    lodbake.save(tmp_path / "low.ply", low)
    report = cli("compare", "--meshes", asset, tmp_path / "low.ply", "--samples", 5000)
    mine = lodbake.geometric_error(high, low, samples=5000)
    for key in ["reference_diagonal", "hausdorff", "mean", "rms", "reference_to_test", "test_to_reference"]:
        assert mine[key] == report[key], key
    assert 0 < mine["hausdorff_rel"] < 0.05
    assert lodbake.geometric_error(high, high, samples=2000)["hausdorff_rel"] < 1e-6
    with pytest.raises(ValueError, match="samples per side must be at least 1"):
        lodbake.geometric_error(high, low, samples=0)


def test_images_round_trip_through_png(tmp_path):
    for image in [ramp(), np.arange(48, dtype=np.uint16).reshape(6, 8) * 1000, np.zeros((3, 5, 4), np.uint8)]:
        (tmp_path / "x.png").write_bytes(lodbake.encode_png(image))
        back = lodbake.load_image(tmp_path / "x.png")
        assert back.dtype == image.dtype and np.array_equal(back, image)
    with pytest.raises(ValueError, match="cannot read image"):
        lodbake.load_image(tmp_path / "missing.png")
