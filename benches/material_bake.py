#!/usr/bin/env python3
"""Benchmark of the material bake (issue 13): textured assets to a few hundred triangles with a new
atlas, their look baked into base colour, ORM, emissive and normal maps.

On each model (Duck, CesiumMilkTruck, 2CylinderEngine from the repository's assets/gltf-samples,
WaterBottle from ../shared/gltf-samples; a missing model is said clearly and skipped) and each target
(500 and 2,000 triangles):
  1. `lodbake simplify IN -o low.ply --target T --auto-proxy` (what `demo` does: welded by position, so
     seams do not lock the LOD, or the remeshing proxy where the topology stops it), `lodbake uv --force`
     (a new atlas), `lodbake tangents` (MikkTSpace);
  2. `lodbake bake --maps normal,<the maps the input's materials have>` at 1024^2, 4 samples, and the
     same bake with the normal map only (the time the colour maps add: the rays are shared);
  3. the same LOD with its baked normal map and, as its only colour, the mean of its baked base colour
     over covered texels (the original's mean colour, area-weighted): what a normal-only bake gives;
  4. textured renders (`lodbake render --shading pbr`, 256 px, 3 views framed on the original) of the
     original, of the baked LOD and of the flat-coloured LOD; mean FLIP of each LOD against the original.
Prints per model and target: triangles reached, both FLIPs and their ratio (goal: <= 0.6), and the
seconds of the full bake and of the normal-only bake (goal: colour maps add < 30%).

Needs Pillow (`pip install pillow`) for the flat-colour variant. Run from the repository root after
`cargo build --release`:
  python3 benches/material_bake.py [--lodbake target/release/lodbake] [--size 1024]
"""

import argparse
import json
import os
import struct
import sys
import tempfile

from lodbake_bench import ROOT, material_maps, mean_flip, model_file, renders, run
MODELS = [
    ("Duck", os.path.join(ROOT, "assets", "gltf-samples")),
    ("CesiumMilkTruck", os.path.join(ROOT, "assets", "gltf-samples")),
    ("2CylinderEngine", os.path.join(ROOT, "assets", "gltf-samples")),
    ("WaterBottle", os.path.join(ROOT, "..", "shared", "gltf-samples")),
]
TARGETS = [500, 2000]


def glb_chunks(path):
    data = open(path, "rb").read()
    json_length = struct.unpack_from("<I", data, 12)[0]
    root = json.loads(data[20:20 + json_length])
    return root, data[20 + json_length:]


def write_glb(path, root, rest):
    text = json.dumps(root, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    open(path, "wb").write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def flat_variant(baked, base_color_png, out):
    """`baked` with its base colour, ORM and emissive textures removed and the mean colour of its covered
    base-colour texels as its base colour factor (linear)."""
    from PIL import Image

    data = Image.open(base_color_png).convert("RGBA").tobytes()
    pixels = [data[i:i + 4] for i in range(0, len(data), 4) if data[i + 3] == 255]
    def linear(code):
        c = code / 255
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    mean = [sum(linear(p[c]) for p in pixels) / len(pixels) for c in range(3)]
    root, rest = glb_chunks(baked)
    for material in root["materials"]:
        pbr = material["pbrMetallicRoughness"]
        for key in ["baseColorTexture", "metallicRoughnessTexture"]:
            pbr.pop(key, None)
        pbr.update({"baseColorFactor": mean + [1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5})
        for key in ["occlusionTexture", "emissiveTexture", "emissiveFactor"]:
            material.pop(key, None)
    write_glb(out, root, rest)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lodbake", default=os.path.join(ROOT, "target", "release", "lodbake"))
    parser.add_argument("--size", type=int, default=1024, help="map size, texels")
    args = parser.parse_args()
    lodbake = args.lodbake
    if not os.path.isfile(lodbake):
        sys.exit(f"{lodbake} is missing: run `cargo build --release` first")
    print(f"{'model':16} {'target':>6} {'reached':>7} {'FLIP baked':>10} {'FLIP flat':>9} {'ratio':>6} "
          f"{'bake s':>7} {'normal s':>8} {'added':>6}  maps")
    with tempfile.TemporaryDirectory(prefix="lodbake-material-bench-") as tmp:
        for name, folder in MODELS:
            high = model_file(folder, name)
            if high is None:
                print(f"{name:16} missing: no {name}/glTF/{name}.gltf or glTF-Binary in {os.path.abspath(folder)}")
                continue
            maps = material_maps(lodbake, high)
            reference = renders(lodbake, high, os.path.join(tmp, f"{name}-original"), high)
            for target in TARGETS:
                stem = os.path.join(tmp, f"{name}-{target}")
                run([lodbake, "--quiet", "simplify", high, "-o", f"{stem}.ply", "--target", str(target), "--auto-proxy"])
                run([lodbake, "--quiet", "uv", f"{stem}.ply", "-o", f"{stem}-uv.glb", "--force",
                     "--resolution", str(args.size)])
                run([lodbake, "--quiet", "tangents", f"{stem}-uv.glb", "-o", f"{stem}-low.glb"])
                bake = [lodbake, "--json", "bake", "--high", high, "--low", f"{stem}-low.glb",
                        "--size", str(args.size)]
                full = json.loads(run(bake + ["-o", f"{stem}-baked.glb", "--maps", ",".join(["normal"] + maps)])[0])
                normal_only = json.loads(run(bake + ["-o", f"{stem}-normal.glb", "--maps", "normal"])[0])
                flat_variant(f"{stem}-baked.glb", f"{stem}-baked_base_color.png", f"{stem}-flat.glb")
                baked_flip = mean_flip(lodbake, reference, renders(lodbake, f"{stem}-baked.glb", f"{stem}-b", high))
                flat_flip = mean_flip(lodbake, reference, renders(lodbake, f"{stem}-flat.glb", f"{stem}-f", high))
                seconds = full["bake"]["total_seconds"]
                normal_seconds = normal_only["bake"]["total_seconds"]
                print(f"{name:16} {target:6} {full['bake']['low_triangles']:7} {baked_flip:10.4f} {flat_flip:9.4f} "
                      f"{baked_flip / flat_flip:6.3f} {seconds:7.2f} {normal_seconds:8.2f} "
                      f"{100 * (seconds / normal_seconds - 1):5.0f}%  {','.join(maps)}", flush=True)


if __name__ == "__main__":
    main()
