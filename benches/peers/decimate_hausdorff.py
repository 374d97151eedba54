#!/usr/bin/env python3
"""Peer benchmark: hard-surface and multi-part models to 500 triangles (issue 14), lodbake against
Blender's Decimate and gltfpack's aggressive simplification, one metric.

On 2CylinderEngine (assets/gltf-samples), ReciprocatingSaw and BrainStem (../shared/gltf-samples) and the
five scans of ../shared/meshes (a missing model is said clearly and skipped), each tool makes a
500-triangle mesh:
  - lodbake: `simplify --target 500 --auto-proxy` (the pipeline's rule: welded by position and fitted,
    or the remeshing proxy where the topology stops the simplifier);
  - Blender 5.0.1 (`bpy` from PyPI): the parts joined in world space, merge by distance (1e-4), Decimate
    (collapse) at ratio 500 / triangles, exported as OBJ;
  - gltfpack 1.3 (npm): `-si 500/triangles -sa -noq` (aggressive: may merge parts and open holes).
Then prints, per model and tool, the triangles reached (`lodbake info`) and the Hausdorff and RMS
distances to the original (`lodbake compare --meshes`: both directions sampled, % of the original's
bounding-box diagonal), and the seconds each took (wall-clock, the whole command). Goal: lodbake's
Hausdorff below both peers' on every model.

Setup: python3.11 -m venv /tmp/bpyenv && /tmp/bpyenv/bin/pip install bpy==5.0.1;
mkdir -p /tmp/gltfpack && cd /tmp/gltfpack && echo '{}' > package.json && npm install gltfpack
Run from the repository root after `cargo build --release`:
  python3 benches/peers/decimate_hausdorff.py [--python /tmp/bpyenv/bin/python] [--gltfpack PATH]
This file is also the Blender job: `PYTHON_WITH_BPY decimate_hausdorff.py --blender-job IN OUT.obj N`.
"""

import argparse
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from lodbake_bench import ROOT, lodbake_json, model_file, run, triangles  # noqa: E402
from blender_steps import import_asset, joined_decimated, require_bpy  # noqa: E402

SAMPLES = [
    ("2CylinderEngine", os.path.join(ROOT, "assets", "gltf-samples")),
    ("ReciprocatingSaw", os.path.join(ROOT, "..", "shared", "gltf-samples")),
    ("BrainStem", os.path.join(ROOT, "..", "shared", "gltf-samples")),
]
SCANS = ["nefertiti.obj", "armadillo.obj", "spot.obj", "fandisk.obj", "rocker-arm.obj"]
TARGET = 500


def blender_job(source, output, target):
    """The Blender side, run inside a Python that has `bpy`."""
    import bpy

    low = joined_decimated(import_asset(source), target, copy=False)
    bpy.ops.object.select_all(action="DESELECT")
    low.select_set(True)
    bpy.ops.wm.obj_export(filepath=output, export_selected_objects=True, export_materials=False,
                          export_uv=False, export_triangulated_mesh=True)


def distances(lodbake, original, low):
    report = lodbake_json(lodbake, "compare", "--meshes", original, low)
    return 100 * report["hausdorff_rel"], 100 * report["rms_rel"]


def main():
    if len(sys.argv) == 5 and sys.argv[1] == "--blender-job":
        blender_job(sys.argv[2], sys.argv[3], int(sys.argv[4]))
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lodbake", default=os.path.join(ROOT, "target", "release", "lodbake"))
    parser.add_argument("--python", default="/tmp/bpyenv/bin/python", help="a Python with bpy 5.0.1")
    parser.add_argument("--gltfpack", default=shutil.which("gltfpack") or "/tmp/gltfpack/node_modules/.bin/gltfpack")
    args = parser.parse_args()
    lodbake = args.lodbake
    for tool, what in [(lodbake, "cargo build --release"), (args.gltfpack, "see Setup above")]:
        if not os.path.exists(tool):
            sys.exit(f"missing {tool} ({what})")
    require_bpy(args.python)
    models = [(name, model_file(folder, name)) for name, folder in SAMPLES]
    meshes = os.path.join(ROOT, "..", "shared", "meshes")
    models += [(scan, os.path.join(meshes, scan)) for scan in SCANS]
    print(f"target {TARGET} triangles; distances to the original, % of its diagonal; seconds wall-clock")
    print(f"{'model':18} {'tool':9} {'triangles':>9} {'Hausdorff %':>11} {'RMS %':>7} {'seconds':>8}")
    with tempfile.TemporaryDirectory(prefix="lodbake-decimate-bench-") as tmp:
        for name, path in models:
            if path is None or not os.path.isfile(path):
                print(f"{name:18} missing: {path or name} is not beside the repository")
                continue
            stem = os.path.join(tmp, os.path.splitext(name)[0])
            ratio = min(1.0, TARGET / triangles(lodbake, path))
            jobs = [
                ("lodbake", f"{stem}-lodbake.ply",
                 [lodbake, "--quiet", "simplify", path, "-o", f"{stem}-lodbake.ply", "--target", str(TARGET),
                  "--auto-proxy"]),
                ("blender", f"{stem}-blender.obj",
                 [args.python, os.path.abspath(__file__), "--blender-job", path, f"{stem}-blender.obj", str(TARGET)]),
                ("gltfpack", f"{stem}-gltfpack.glb",
                 [args.gltfpack, "-i", path, "-o", f"{stem}-gltfpack.glb", "-si", f"{ratio:.6f}", "-sa", "-noq"]),
            ]
            for tool, output, command in jobs:
                _, seconds = run(command)
                hausdorff, rms = distances(lodbake, path, output)
                print(f"{name:18} {tool:9} {triangles(lodbake, output):9} {hausdorff:11.3f} {rms:7.3f} {seconds:8.2f}",
                      flush=True)


if __name__ == "__main__":
    main()
