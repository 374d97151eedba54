"""Writes square-torus.ply: a torus of square cross-section (genus 1, four 90-degree creases), closed and
welded, positions only, binary little-endian PLY. The test stand-in for CAD parts with creases and holes.

    python3 make_square_torus.py   # from tests/data/
"""
import math
import struct

RING = 96  # segments around the Y axis
SIDE = 10  # subdivisions of each side of the square cross-section
R, HALF = 1.0, 0.3  # ring radius and half the square's side

# The cross-section, counter-clockwise in (radial, y): 4 sides of SIDE points each.
corners = [(R - HALF, -HALF), (R + HALF, -HALF), (R + HALF, HALF), (R - HALF, HALF)]
section = []
for k in range(4):
    (a0, b0), (a1, b1) = corners[k], corners[(k + 1) % 4]
    section += [(a0 + (a1 - a0) * t / SIDE, b0 + (b1 - b0) * t / SIDE) for t in range(SIDE)]
n = len(section)
vertices = []
for i in range(RING):
    phi = 2 * math.pi * i / RING
    for radial, y in section:
        vertices.append((radial * math.cos(phi), y, -radial * math.sin(phi)))
faces = []
for i in range(RING):
    for j in range(n):
        a, b = i * n + j, i * n + (j + 1) % n
        c, d = ((i + 1) % RING) * n + (j + 1) % n, ((i + 1) % RING) * n + j
        # Outward-facing, counter-clockwise.
        faces += [(a, d, c), (a, c, b)]
header = (
    "ply\nformat binary_little_endian 1.0\ncomment square torus, lodbake tests/data/make_square_torus.py\n"
    f"element vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
    f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
)
with open("square-torus.ply", "wb") as f:
    f.write(header.encode())
    for v in vertices:
        f.write(struct.pack("<3f", *v))
    for face in faces:
        f.write(struct.pack("<B3i", 3, *face))
print(len(vertices), "vertices,", len(faces), "triangles")
