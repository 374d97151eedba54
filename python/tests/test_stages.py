"""simplify, atlas, tangents and bake, each checked against the CLI on the same input: same triangles,
same bits, same map bytes."""

from __future__ import annotations

import numpy as np
import pytest

import lodbake
from conftest import without_clock


def same_bits(a, b):
    return a is not None and b is not None and a.shape == b.shape and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def assert_same_mesh(a: lodbake.Mesh, b: lodbake.Mesh):
    assert np.array_equal(a.indices, b.indices)
    assert same_bits(a.positions, b.positions)
    for name in ["normals", "uvs", "tangents"]:
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert same_bits(x, y), name


def test_simplify_equals_the_cli(tmp_path, asset, high, cli):
    report = cli("simplify", asset, "-o", tmp_path / "low.ply", "--target", 500)
    low, mine = lodbake.simplify(high, target=500)
    from_arrays, arrays_report = lodbake.simplify(high.positions, high.indices, target=500)
    assert_same_mesh(low, lodbake.load(tmp_path / "low.ply"))
    # The CLI's input (the .ply) has normals; the same report only differs by the warning about them.
    assert without_clock(mine) == without_clock(report["levels"][0]["simplify"])
    assert mine["warnings"] == ["input normals replaced by normals of the simplified surface"]
    assert without_clock({**arrays_report, "warnings": mine["warnings"]}) == without_clock(mine)
    # Normals are recomputed on the simplified surface either way: the same mesh.
    assert_same_mesh(from_arrays, low)
    assert 450 <= mine["output_triangles"] <= 500 == mine["target_triangles"]


def test_simplify_ratio_and_error_targets(high):
    low, report = lodbake.simplify(high, ratio=0.1)
    assert report["target_triangles"] == 2017 and low.triangle_count <= 2017  # 10% of 20172
    low, report = lodbake.simplify(high, max_error=0.01)
    assert report["error_rel_meshopt"] <= 0.01 and low.triangle_count < high.triangle_count


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({}, "give exactly one of target, ratio and max_error"),
        ({"target": 5, "ratio": 0.5}, "give exactly one of target, ratio and max_error"),
        ({"target": 0}, "target triangle count must be at least 1 (got 0)"),
        ({"ratio": -0.5}, "target ratio must be a finite number above 0 (got -0.5)"),
        ({"max_error": float("nan")}, "maximum error must be a finite number above 0 (got NaN)"),
        ({"target": 10, "uv_weight": -1.0}, "UV weight must be a finite number of at least 0 (got -1)"),
        ({"target": 10, "regularize": "heavy"}, 'regularize: expected off, light, full or adaptive, got "heavy"'),
    ],
)
def test_simplify_bad_options_are_value_errors(high, kwargs, message):
    with pytest.raises(ValueError) as raised:
        lodbake.simplify(high, **kwargs)
    assert str(raised.value) == message


def test_simplify_needs_indices_with_positions(high):
    with pytest.raises(ValueError, match="indices: missing"):
        lodbake.simplify(high.positions, target=10)
    with pytest.raises(ValueError, match="not both"):
        lodbake.simplify(high, high.indices, target=10)


def test_atlas_and_tangents_equal_the_cli(tmp_path, lod, cli):
    low, low_uv, low_t = lod
    lodbake.save(tmp_path / "low.ply", low)
    uv_report = cli("uv", tmp_path / "low.ply", "-o", tmp_path / "low_uv.ply", "--resolution", 256, "--padding", 4)
    assert_same_mesh(low_uv, lodbake.load(tmp_path / "low_uv.ply"))
    t_report = cli("tangents", tmp_path / "low_uv.ply", "-o", tmp_path / "low_t.ply")
    assert_same_mesh(low_t, lodbake.load(tmp_path / "low_t.ply"))
    _, atlas_report = lodbake.atlas(low, resolution=256, padding=4)
    _, tangent_report = lodbake.tangents(low_uv)
    assert without_clock(atlas_report) == without_clock(uv_report["atlas"])
    assert without_clock(tangent_report) == without_clock(t_report["tangents"])
    assert low_uv.uvs.min() >= 0.0 and low_uv.uvs.max() <= 1.0
    assert np.allclose(np.abs(low_t.tangents[:, 3]), 1.0)


def test_atlas_and_tangents_bad_input(lod):
    low, low_uv, _ = lod
    with pytest.raises(ValueError, match=r"padding of 64 texels is too large for a 256-texel atlas"):
        lodbake.atlas(low, resolution=256, padding=64)
    with pytest.raises(ValueError, match=r"^mesh: the mesh has no UVs .* with `lodbake.atlas`$"):
        lodbake.tangents(low)
    with pytest.raises(ValueError, match='mode: expected mikktspace or per-vertex, got "x"'):
        lodbake.tangents(low_uv, mode="x")


def test_bake_equals_the_cli_byte_for_byte(tmp_path, asset, high, lod, cli):
    _, _, low_t = lod
    lodbake.save(tmp_path / "low_t.glb", low_t)
    report = cli("bake", "--high", asset, "--low", tmp_path / "low_t.glb", "-o", tmp_path / "baked.glb",
                 "--size", 128, "--samples", 2)
    maps, mine = lodbake.bake(high, low_t, size=128, samples=2, progress=False)
    assert maps["normal"].shape == (128, 128, 3) and maps["normal"].dtype == np.uint8
    assert maps["height"].shape == (128, 128) and maps["height"].dtype == np.uint16
    assert lodbake.encode_png(maps["normal"]) == (tmp_path / "baked_normal.png").read_bytes()
    assert lodbake.encode_png(maps["height"]) == (tmp_path / "baked_height.png").read_bytes()
    assert np.array_equal(lodbake.load_image(tmp_path / "baked_normal.png"), maps["normal"])
    # The report's JSON holds the f32 range as its shortest decimal: equal as float32.
    assert np.array_equal(np.float32(maps["height_range"]), np.float32([mine["height_min"], mine["height_max"]]))
    assert without_clock(mine) == without_clock(report["bake"])
    assert mine["coverage_fraction"] > 0.3 and mine["unresolved"] == 0


def test_bake_options(high, lod):
    _, _, low_t = lod
    maps, report = lodbake.bake(high, low_t, size=32, samples=1, maps=["normal"], bits=16, space="object")
    assert set(maps) == {"normal"} and maps["normal"].dtype == np.uint16 and report["space"] == "object"
    for kwargs, message in [
        ({"size": 0}, "size must be 1..=16384 texels, got 0"),
        ({"samples": 0}, "samples must be 1..=256 per texel, got 0"),
        ({"maps": []}, "no map to bake (ask for at least one)"),
        ({"maps": ["albedo"]}, 'maps: unknown map "albedo" (expected normal or height)'),
        ({"bits": 12}, "bits: expected 8 or 16, got 12"),
        ({"cage": -1.0}, "cage must be a finite distance >= 0, got -1"),
    ]:
        with pytest.raises(ValueError) as raised:
            lodbake.bake(high, low_t, **{"size": 32, "samples": 1, **kwargs})
        assert str(raised.value) == message
    with pytest.raises(ValueError, match="^low: low mesh has no"):
        lodbake.bake(high, high, size=32, samples=1)


def test_bake_reports_progress(high, lod):
    _, _, low_t = lod
    calls = []
    lodbake._lodbake.bake(high, low_t, size=64, samples=1, progress=lambda *a: calls.append(a))
    done, total, _ = calls[-1]
    assert calls and total == (64 // 16) ** 2 and done == total

    def broken(*_):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        lodbake._lodbake.bake(high, low_t, size=64, samples=1, progress=broken)
