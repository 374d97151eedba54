"""Mesh construction, bad arrays, files in and out, procedural meshes."""

from __future__ import annotations

import numpy as np
import pytest

import lodbake


def tetrahedron():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
    indices = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.uint32)
    return positions, indices


def test_mesh_keeps_the_arrays_it_was_given():
    p, i = tetrahedron()
    uvs = np.zeros((4, 2), np.float32)
    colors = np.ones((4, 4), np.float32)
    m = lodbake.Mesh(p, i, uvs=uvs, colors=colors)
    assert m.positions is p and m.indices is i and m.uvs is uvs and m.colors is colors
    assert m.normals is None and m.tangents is None
    assert (m.vertex_count, m.triangle_count) == (4, 4)
    assert m.bounds() == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert repr(m) == "Mesh(4 vertices, 4 triangles, uvs, colors)"


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda p, i: (p.astype(np.float64), i), "positions: expected dtype float32, got float64"),
        (lambda p, i: (p, i.astype(np.int64)), "indices: expected dtype uint32, got int64"),
        (lambda p, i: (p[:, :2].copy(), i), "positions: expected shape (n, 3), got [4, 2]"),
        (lambda p, i: (p.reshape(-1), i), "positions: expected 2 dimensions, got shape [12]"),
        (lambda p, i: (p, np.ascontiguousarray(i[:, :2])), "indices: expected shape (n, 3)"),
        (lambda p, i: (np.vstack([p, p])[::2], i), "positions: the array is not C-contiguous"),
        (lambda p, i: (np.asfortranarray(p), i), "positions: the array is not C-contiguous"),
        (lambda p, i: (p.tolist(), i), "positions: expected a NumPy array of float32, got list"),
        (lambda p, i: (np.where(np.arange(12).reshape(4, 3) == 4, np.nan, p).astype(np.float32), i),
         "mesh: POSITION of vertex 1 is not finite (Vec3(1.0, NaN, 0.0))"),
        (lambda p, i: (p, np.where(i == 3, 7, i).astype(np.uint32)),
         "mesh: triangle 1 uses vertex 7, but there are only 4 vertices"),
        (lambda p, i: (p, i[:0]), "mesh: the mesh has no triangles"),
    ],
)
def test_bad_arrays_are_value_errors(change, message):
    p, i = change(*tetrahedron())
    with pytest.raises(ValueError) as raised:
        lodbake.Mesh(p, i)
    assert message in str(raised.value)
    assert "\n" not in str(raised.value)


def test_bad_attributes_are_value_errors():
    p, i = tetrahedron()
    with pytest.raises(ValueError, match="mesh: NORMAL has 3 values for 4 vertices"):
        lodbake.Mesh(p, i, normals=np.zeros((3, 3), np.float32))
    with pytest.raises(ValueError, match=r"uvs: expected shape \(n, 2\)"):
        lodbake.Mesh(p, i, uvs=np.zeros((4, 3), np.float32))
    with pytest.raises(ValueError, match=r"colors: expected shape \(n, 3\) or \(n, 4\)"):
        lodbake.Mesh(p, i, colors=np.zeros((4, 2), np.float32))
    bad = np.ones((4, 3), np.float32)
    bad[2, 1] = np.inf
    with pytest.raises(ValueError, match="mesh: colors of vertex 2 is not finite"):
        lodbake.Mesh(p, i, colors=bad)
    with pytest.raises(ValueError, match="mesh: TANGENT of vertex 0 is not finite"):
        lodbake.Mesh(p, i, tangents=np.full((4, 4), np.nan, np.float32))


def test_arrays_changed_after_construction_are_checked_again():
    p, i = tetrahedron()
    m = lodbake.Mesh(p, i)
    i[0, 0] = 99
    with pytest.raises(ValueError, match="triangle 0 uses vertex 99"):
        lodbake.simplify(m, target=2)


@pytest.mark.parametrize("name", ["t.glb", "t.ply", "t.obj"])
def test_save_and_load_round_trip_bit_exact(tmp_path, name):
    p, i = tetrahedron()
    n = (p - 0.25) / np.linalg.norm(p - 0.25, axis=1, keepdims=True)
    uvs = np.array([[0.1, 0.3], [0.7, 1e-3], [1 / 3, 0.9], [0.5, 0.6]], np.float32)
    m = lodbake.Mesh(p, i, normals=n.astype(np.float32), uvs=uvs)
    report = lodbake.save(tmp_path / name, m)
    assert report["bytes_written"] == (tmp_path / name).stat().st_size
    back = lodbake.load(tmp_path / name)
    for a, b in [(back.positions, p), (back.indices, i), (back.normals, m.normals), (back.uvs, uvs)]:
        assert a.dtype == b.dtype and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def test_file_errors_are_the_cli_messages(tmp_path):
    missing = tmp_path / "none.ply"
    with pytest.raises(ValueError) as raised:
        lodbake.load(missing)
    assert str(raised.value).startswith(f"{missing}: cannot read")
    with pytest.raises(ValueError, match=r"mesh\.stl: unsupported extension \.stl"):
        lodbake.save(tmp_path / "mesh.stl", lodbake.Mesh(*tetrahedron()))
    (tmp_path / "empty.obj").write_bytes(b"")
    with pytest.raises(ValueError, match="empty.obj: empty file"):
        lodbake.load(tmp_path / "empty.obj")


def test_the_sample_asset_loads(high):
    assert (high.vertex_count, high.triangle_count) == (10088, 20172) and high.positions.dtype == np.float32
    assert high.indices.max() < high.vertex_count


def test_procedural_meshes():
    sphere = lodbake.generate_bumpy_sphere(2000)
    assert 1500 <= sphere.triangle_count <= 2500 and sphere.normals is not None
    radii = np.linalg.norm(sphere.positions, axis=1)
    assert 0.5 < radii.min() <= radii.max() < 1.5
    assert np.allclose(np.linalg.norm(sphere.normals, axis=1), 1.0, atol=1e-5)
    plane = lodbake.generate_relief_plane(2000)
    assert plane.uvs is not None and -1.0 - 1e-6 <= plane.positions[:, [0, 2]].min() < -0.99
    with pytest.raises(ValueError, match="triangles must be in 2..=100000000, got 1"):
        lodbake.generate_bumpy_sphere(1)
