#!/usr/bin/env python3
"""Writes the hostile-input corpus of tests/hostile_inputs.rs into this folder, and MANIFEST.tsv.

Run from anywhere: `python3 tests/corpus/make_corpus.py`. Deterministic: the same files every run.
Each entry is (file name, expectation, description); expectation `error` means lodbake must refuse
the file with a one-line error naming it (exit 2), `ok` means the file is valid and must load.
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ENTRIES = []


def put(name, data, expect, description):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)
    ENTRIES.append((name, expect, description))


# ---------------------------------------------------------------- glTF helpers
TRI_POS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
TRI_IDX = struct.pack("<3I", 0, 1, 2)


def gltf_doc(bin_len, accessors, views, mode=4, nodes=None, scenes=None, uri=None, indices=True):
    prim = {"attributes": {"POSITION": 0}, "mode": mode}
    if indices:
        prim["indices"] = 1
    buf = {"byteLength": bin_len}
    if uri is not None:
        buf["uri"] = uri
    return {
        "asset": {"version": "2.0"},
        "buffers": [buf],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": [prim]}],
        "nodes": nodes if nodes is not None else [{"mesh": 0}],
        "scenes": scenes if scenes is not None else [{"nodes": [0]}],
        "scene": 0,
    }


def tri_doc(bin_bytes, pos_count=3, idx_count=3, pos_offset=0, mode=4, **kw):
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": 36},
        {"buffer": 0, "byteOffset": 36, "byteLength": 12},
    ]
    accessors = [
        {"bufferView": 0, "byteOffset": pos_offset, "componentType": 5126, "count": pos_count,
         "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5125, "count": idx_count, "type": "SCALAR"},
    ]
    return gltf_doc(len(bin_bytes), accessors, views, mode=mode, **kw)


def glb(doc, bin_bytes):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    binp = bin_bytes + b"\0" * (-len(bin_bytes) % 4)
    out = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + (8 + len(binp) if bin_bytes else 0))
    out += struct.pack("<I4s", len(js), b"JSON") + js
    if bin_bytes:
        out += struct.pack("<I4s", len(binp), b"BIN\0") + binp
    return out


def gltf_text(doc, bin_bytes):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bin_bytes).decode()
    return json.dumps(doc)


TRI_BIN = TRI_POS + TRI_IDX
GOOD = glb(tri_doc(TRI_BIN), TRI_BIN)
json_len = struct.unpack_from("<I", GOOD, 12)[0]
bin_header_at = 20 + json_len

put("glb_one_triangle.glb", GOOD, "ok", "a valid one-triangle GLB (the base the truncations cut)")
put("glb_truncated_in_header.glb", GOOD[:7], "error", "cut inside the 12-byte GLB header")
put("glb_truncated_after_header.glb", GOOD[:12], "error", "header only, no JSON chunk")
put("glb_truncated_in_json_chunk_header.glb", GOOD[:16], "error", "cut inside the JSON chunk header")
put("glb_truncated_in_json.glb", GOOD[:20 + json_len // 2], "error", "cut in the middle of the JSON")
put("glb_truncated_in_bin_chunk_header.glb", GOOD[:bin_header_at + 4], "error",
    "cut inside the BIN chunk header")
put("glb_truncated_in_bin.glb", GOOD[:bin_header_at + 8 + 20], "error", "cut in the middle of the BIN chunk")
put("glb_length_field_lies.glb", GOOD[:8] + struct.pack("<I", 0xFFFFFFF0) + GOOD[12:], "error",
    "header claims a 4 GiB file")
put("glb_json_chunk_length_huge.glb", GOOD[:12] + struct.pack("<I", 0xFFFFFFF0) + GOOD[16:], "error",
    "JSON chunk header claims 4 GiB")
put("glb_bad_magic.glb", b"gLTF" + GOOD[4:], "error", "wrong magic")
put("glb_version_1.glb", GOOD[:4] + struct.pack("<I", 1) + GOOD[8:], "error", "GLB version 1")
put("glb_json_not_json.glb", glb({"asset": 1}, b"")[:20] + b"{{{{", "error", "JSON chunk is not JSON")

huge = tri_doc(TRI_BIN, pos_count=4_000_000_000, idx_count=4_000_000_000)
put("gltf_accessor_count_4e9.glb", glb(huge, TRI_BIN), "error",
    "accessors claim 4 billion vertices and indices in a 48-byte buffer")
put("gltf_accessor_offset_out_of_view.glb", glb(tri_doc(TRI_BIN, pos_offset=32), TRI_BIN), "error",
    "position accessor starts 32 bytes into a 36-byte view")
bad_view = tri_doc(TRI_BIN)
bad_view["bufferViews"][0]["byteOffset"] = 1 << 40
put("gltf_buffer_view_out_of_buffer.glb", glb(bad_view, TRI_BIN), "error", "buffer view starts at 1 TiB")
bad_buf = tri_doc(TRI_BIN)
bad_buf["buffers"][0]["byteLength"] = 1 << 40
put("gltf_buffer_length_lies.glb", glb(bad_buf, TRI_BIN), "error", "buffer claims 1 TiB, BIN has 48 bytes")
put("gltf_index_out_of_range.glb", glb(tri_doc(TRI_POS + struct.pack("<3I", 0, 1, 7)),
                                        TRI_POS + struct.pack("<3I", 0, 1, 7)), "error",
    "an index points past the 3 vertices")
put("gltf_index_u32_max.glb", glb(tri_doc(TRI_POS + struct.pack("<3I", 0, 1, 0xFFFFFFFF)),
                                  TRI_POS + struct.pack("<3I", 0, 1, 0xFFFFFFFF)), "error",
    "an index of 2^32-1")
# Found by the glb fuzz target (crash-e7e06298, "accessors" mutated to "accessorS"): gltf-json 1.4.1's
# validation indexed the missing POSITION accessor and panicked.
no_accessors = tri_doc(TRI_BIN)
no_accessors["accessorS"] = no_accessors.pop("accessors")
put("gltf_position_accessor_missing.glb", glb(no_accessors, TRI_BIN), "error",
    "POSITION names accessor 0 and there is no accessor (fuzz crash reproducer)")
put("gltf_points_only.glb", glb(tri_doc(TRI_BIN, mode=0), TRI_BIN), "error", "a POINTS primitive, no triangles")
put("gltf_lines_only.glb", glb(tri_doc(TRI_BIN, mode=1), TRI_BIN), "error", "a LINES primitive, no triangles")
nan_bin = struct.pack("<9f", 0, 0, 0, float("nan"), 0, 0, 0, 1, 0) + TRI_IDX
put("gltf_nan_position.glb", glb(tri_doc(nan_bin), nan_bin), "error", "a NaN coordinate")
inf_bin = struct.pack("<9f", 0, 0, 0, float("inf"), 0, 0, 0, 1, 0) + TRI_IDX
put("gltf_infinite_position.glb", glb(tri_doc(inf_bin), inf_bin), "error", "an infinite coordinate")
deg_bin = TRI_POS + struct.pack("<3I", 0, 0, 0)
put("gltf_all_degenerate.glb", glb(tri_doc(deg_bin), deg_bin), "error", "the only triangle is (0, 0, 0)")
put("gltf_zero_triangles.glb", glb(tri_doc(TRI_BIN, idx_count=0), TRI_BIN), "error", "an empty index accessor")
put("gltf_index_count_not_multiple_of_3.glb", glb(tri_doc(TRI_BIN, idx_count=2), TRI_BIN), "error",
    "two indices for a TRIANGLES primitive")
put("gltf_cyclic_nodes.gltf", gltf_text(tri_doc(TRI_BIN, nodes=[{"mesh": 0, "children": [1]},
                                                                 {"children": [0]}]), TRI_BIN), "error",
    "node 0 -> node 1 -> node 0")
put("gltf_self_parent.gltf", gltf_text(tri_doc(TRI_BIN, nodes=[{"mesh": 0, "children": [0]}]), TRI_BIN),
    "error", "a node that is its own child")
chain = [{"children": [i + 1]} for i in range(5000)] + [{"mesh": 0}]
put("gltf_deep_chain_5000.gltf", gltf_text(tri_doc(TRI_BIN, nodes=chain), TRI_BIN), "ok",
    "a chain of 5,001 nested nodes ending in the triangle (valid; must not overflow the stack)")
put("gltf_deeply_nested_json.gltf", "[" * 20000 + "]" * 20000, "error",
    "JSON nested 20,000 arrays deep")
put("gltf_bad_base64.gltf", json.dumps(dict(tri_doc(TRI_BIN), buffers=[
    {"byteLength": 48, "uri": "data:application/octet-stream;base64,@@@@"}])), "error",
    "a data: URI that is not base64")
put("gltf_missing_external_buffer.gltf", json.dumps(tri_doc(TRI_BIN, uri="does-not-exist.bin")), "error",
    "an external buffer file that does not exist")
put("gltf_no_meshes.gltf", json.dumps({"asset": {"version": "2.0"}}), "error", "a valid glTF with nothing in it")

# ---------------------------------------------------------------- PLY
def ply_ascii(header_lines, body):
    return "ply\nformat ascii 1.0\n" + "".join(l + "\n" for l in header_lines) + "end_header\n" + body


VERT = ["element vertex {}", "property float x", "property float y", "property float z"]
FACE = ["element face {}", "property list uchar int vertex_indices"]


def ply_tri(nv=3, nf=1, verts="0 0 0\n1 0 0\n0 1 0\n", faces="3 0 1 2\n"):
    return ply_ascii([VERT[0].format(nv)] + VERT[1:] + [FACE[0].format(nf)] + FACE[1:], verts + faces)


put("ply_one_triangle.ply", ply_tri(), "ok", "a valid one-triangle ASCII PLY")
put("ply_vertex_count_4e9.ply", ply_tri(nv=4_000_000_000), "error", "element vertex 4000000000, 3 given")
put("ply_face_count_4e9.ply", ply_tri(nf=4_000_000_000), "error", "element face 4000000000, 1 given")
put("ply_vertex_count_overflow.ply", ply_tri(nv=99999999999999999999999), "error",
    "a vertex count that overflows 64 bits")
put("ply_vertex_count_negative.ply", ply_tri(nv=-1), "error", "element vertex -1")
put("ply_truncated_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "error",
    "no end_header")
put("ply_truncated_body.ply", ply_tri(verts="0 0 0\n1 0", faces=""), "error", "body cut mid-vertex")
put("ply_nan.ply", ply_tri(verts="0 0 0\nnan 0 0\n0 1 0\n"), "error", "a NaN coordinate")
put("ply_infinite.ply", ply_tri(verts="0 0 0\ninf 0 0\n0 1 0\n"), "error", "an infinite coordinate")
put("ply_all_degenerate.ply", ply_tri(nf=2, faces="3 0 0 0\n3 1 1 2\n"), "error",
    "every face repeats a vertex")
put("ply_zero_faces.ply", ply_tri(nf=0, faces=""), "error", "vertices, no faces")
put("ply_point_cloud.ply", ply_ascii([VERT[0].format(3)] + VERT[1:], "0 0 0\n1 0 0\n0 1 0\n"), "error",
    "no face element at all")
put("ply_negative_index.ply", ply_tri(faces="3 0 1 -1\n"), "error", "a face index of -1")
put("ply_index_out_of_range.ply", ply_tri(faces="3 0 1 3\n"), "error", "a face index past the vertices")
put("ply_unknown_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n", "error",
    "an unknown encoding")
put("ply_not_ply.ply", "PK\x03\x04 this is a zip file", "error", "no ply magic")
fan = "0 0 0\n1 0 0\n" + "".join(f"0.5 {y} {z}\n" for y, z in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1)])
put("ply_nonmanifold_fan.ply", ply_tri(nv=7, nf=5, verts=fan,
                                       faces="".join(f"3 0 1 {i}\n" for i in range(2, 7))), "ok",
    "five triangles sharing one edge (non-manifold but valid: loads, info reports it)")
# Binary: a little-endian body declared big-endian. The vertex count matches the bytes, so the reader
# gets the right sizes but wrong values: indices byte-swapped are out of range.
bin_header = ("ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n")
bin_body = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)
put("ply_wrong_endianness.ply", bin_header.encode() + bin_body, "error",
    "a little-endian body declared binary_big_endian (indices swap to out of range)")
huge_list = bin_header.replace("big", "little").encode() + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + \
    struct.pack("<B", 255) + b"\0" * 8
put("ply_list_longer_than_file.ply", huge_list, "error", "a face list of 255 indices with 8 bytes left")
bin_huge = bin_header.replace("big", "little").replace("vertex 3", "vertex 4000000000").encode() + bin_body
put("ply_binary_vertex_count_4e9.ply", bin_huge, "error", "binary, element vertex 4000000000")

# ---------------------------------------------------------------- OBJ
put("obj_one_triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "ok", "a valid one-triangle OBJ")
put("obj_binary_garbage.obj", bytes((i * 7919 + 13) % 256 for i in range(4096)), "error",
    "4 KiB of pseudo-random bytes")
put("obj_text_garbage.obj", "hello world\nthis is not\n\tan obj file at all { } ;\n", "error",
    "text with no vertex or face")
put("obj_index_zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "error", "OBJ index 0 (indices start at 1)")
put("obj_index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "error", "an index past the vertices")
put("obj_index_huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4000000000\n", "error", "an index of 4e9")
put("obj_negative_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n", "error",
    "a relative index before the first vertex")
put("obj_nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "error", "a NaN coordinate")
put("obj_infinite.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "error",
    "a coordinate beyond float32 (infinite)")
put("obj_bad_number.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n", "error", "a word where a number is")
put("obj_lines_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n", "error", "only a polyline, no face")
put("obj_points_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n", "error", "only points, no face")
put("obj_face_of_two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "error", "a face with two corners")
put("obj_all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 1\nf 2 2 3\n", "error",
    "every face repeats a vertex")
put("obj_invalid_utf8.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng \xff\xfe\xfd\n", "ok",
    "a group name that is not UTF-8 after a valid triangle (names are not needed)")
big_polygon = "".join(f"v {i} {i % 7} 0\n" for i in range(2000)) + "f " + " ".join(
    str(i + 1) for i in range(2000)) + "\n"
put("obj_polygon_2000_corners.obj", big_polygon, "ok", "one 2,000-corner polygon (fan-triangulated)")
put("obj_no_uvs_quad.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n", "ok",
    "a valid quad without UVs: `lodbake tangents` and `lodbake bake` with it as the low mesh must refuse it")

with open(os.path.join(HERE, "MANIFEST.tsv"), "w") as f:
    f.write("# file\texpect\tdescription (written by make_corpus.py)\n")
    for name, expect, description in ENTRIES:
        f.write(f"{name}\t{expect}\t{description}\n")
print(f"{len(ENTRIES)} files")
