#!/usr/bin/env python3
"""Peer benchmark: `lodbake simplify` on whole glTF assets against gltfpack, the tool a build system
would otherwise use (issue 12).

On each model (WaterBottle, CesiumMilkTruck, 2CylinderEngine, Monster, BrainStem from
../shared/gltf-samples; a missing folder or model is said clearly and skipped):
  - gltfpack: `gltfpack -i IN -o OUT.glb -si R -noq` (`-noq`: plain floats, no quantization);
  - lodbake: `lodbake simplify IN -o OUT.glb --ratio R2` (materials, textures, nodes, skins kept), R2
    the share of the input's triangles that gltfpack reached (it often stops above R, at UV seams), so
    that both are compared at equal triangle counts;
then prints, per model, the triangles each reached (`lodbake info`, instances counted), the mean FLIP
of each output's textured render (`lodbake render --shading pbr`, 3 views, framed on the input)
against the input's, and
the seconds each took (wall-clock, the whole command; on a shared machine repeat and take the best).
Goal: FLIP no worse than gltfpack's at equal triangle counts (within 5%), and faster.

Setup: mkdir -p /tmp/gltfpack && cd /tmp/gltfpack && echo '{}' > package.json && npm install gltfpack
(gltfpack 1.3, the npm package: a WebAssembly build of meshoptimizer's tool)
Run from the repository root after `cargo build --release`:
  python3 benches/peers/gltfpack_scenes.py [--gltfpack /tmp/gltfpack/node_modules/.bin/gltfpack]
"""

import argparse
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from lodbake_bench import ROOT, VIEWS, mean_flip, renders, run, triangles  # noqa: E402

MODELS = ["WaterBottle", "CesiumMilkTruck", "2CylinderEngine", "Monster", "BrainStem"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ratio", type=float, default=0.25, help="triangles kept (default 0.25)")
    parser.add_argument("--lodbake-args", default="", help="extra arguments of `lodbake simplify` (--carry-normals)")
    parser.add_argument("--lodbake", default=os.path.join(ROOT, "target", "release", "lodbake"))
    parser.add_argument("--gltfpack", default=shutil.which("gltfpack") or "/tmp/gltfpack/node_modules/.bin/gltfpack")
    parser.add_argument("--samples", default=os.path.join(ROOT, "..", "shared", "gltf-samples"))
    args = parser.parse_args()
    for tool, what in [(args.lodbake, "cargo build --release"), (args.gltfpack, "see Setup above")]:
        if not os.path.exists(tool):
            sys.exit(f"missing {tool} ({what})")
    if not os.path.isdir(args.samples):
        sys.exit(f"missing {args.samples}: the Khronos samples are not beside the repository")
    print(f"gltfpack ratio {args.ratio}, lodbake at gltfpack's count, {args.lodbake_args or 'defaults'}; FLIP of 256 px PBR renders from {VIEWS} views against the input's; seconds wall-clock")
    print(f"{'model':<16} {'input':>8} {'lodbake':>8} {'gltfpack':>8}  {'FLIP ours':>9} {'FLIP peer':>9} "
          f"{'ratio':>6}  {'s ours':>7} {'s peer':>7} {'ratio':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for model in MODELS:
            folder = os.path.join(args.samples, model, "glTF")
            source = os.path.join(folder, f"{model}.gltf")
            if not os.path.exists(source):
                print(f"{model:<16} missing: {source}")
                continue
            ours, peer = os.path.join(tmp, f"{model}-lodbake.glb"), os.path.join(tmp, f"{model}-gltfpack.glb")
            _, peer_seconds = run([args.gltfpack, "-i", source, "-o", peer, "-si", str(args.ratio), "-noq"])
            # Compared at equal counts: lodbake asked for the share of the input that gltfpack reached
            # (gltfpack often stops above its ratio, at UV seams).
            reached = triangles(args.lodbake, peer) / triangles(args.lodbake, source)
            simplify = [args.lodbake, "--quiet", "simplify", source, "-o", ours, "--ratio", f"{reached:.6f}"]
            _, our_seconds = run(simplify + args.lodbake_args.split())
            # Every render framed on the input, so that a result whose box changed is not seen larger.
            reference = renders(args.lodbake, source, os.path.join(tmp, f"{model}-input"), source)
            ours_seen = renders(args.lodbake, ours, os.path.join(tmp, f"{model}-ours"), source)
            peer_seen = renders(args.lodbake, peer, os.path.join(tmp, f"{model}-peer"), source)
            our_flip, peer_flip = mean_flip(args.lodbake, reference, ours_seen), mean_flip(args.lodbake, reference, peer_seen)
            print(f"{model:<16} {triangles(args.lodbake, source):>8} {triangles(args.lodbake, ours):>8} "
                  f"{triangles(args.lodbake, peer):>8}  {our_flip:>9.4f} {peer_flip:>9.4f} "
                  f"{our_flip / max(peer_flip, 1e-9):>6.2f}  {our_seconds:>7.2f} {peer_seconds:>7.2f} "
                  f"{our_seconds / max(peer_seconds, 1e-9):>6.2f}", flush=True)


if __name__ == "__main__":
    main()
