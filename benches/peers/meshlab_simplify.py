#!/usr/bin/env python3
"""Peer benchmark: lodbake's simplify stage against MeshLab's quadric edge collapse, one metric.

Runs, on the 4M-triangle bumpy sphere and on each scan in ../shared/meshes (said clearly when that
folder or a file is missing), at the same target triangle count:
  - lodbake: the `lodbake` command (`generate bumpy-sphere`, then `simplify --target N --json`), with
    `--lodbake-args` appended to `simplify` (e.g. `--lodbake-args="--fit-passes 3"`, the passes that
    move the result towards the input's surface);
  - MeshLab: pymeshlab's `meshing_decimation_quadric_edge_collapse` (default parameters);
and measures every result with MeshLab's own Hausdorff filter (`get_hausdorff_distance`), sampling
the original's vertices and measuring to the result: RMS and max, in % of the original's bounding-box
diagonal. Seconds are the simplification alone (lodbake: the stage's own report; MeshLab: the filter
call), wall-clock, the best of `--repeat` runs of each (a shared machine's speed moves). Each model
ends with the two goals of issue 14: lodbake's RMS over MeshLab's (at most 1) and how many times
faster it is (at least 10).

Setup: python3 -m venv /tmp/meshlab-venv && /tmp/meshlab-venv/bin/pip install pymeshlab numpy
Run from the repository root: /tmp/meshlab-venv/bin/python benches/peers/meshlab_simplify.py
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCANS = ["nefertiti.obj", "armadillo.obj", "spot.obj", "fandisk.obj", "rocker-arm.obj"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--target", type=int, default=500, help="triangles (default 500)")
    parser.add_argument("--sphere-triangles", type=int, default=4_000_000, help="0 skips the sphere")
    parser.add_argument("--lodbake-args", default="", help="extra arguments of `lodbake simplify`")
    parser.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "meshes"))
    parser.add_argument("--only", nargs="*", help="scan file names to run (default: all five)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each tool, the best time kept (default 3)")
    args = parser.parse_args()
    try:
        import pymeshlab
    except ImportError:
        sys.exit("pymeshlab is not installed: python3 -m venv /tmp/meshlab-venv && "
                 "/tmp/meshlab-venv/bin/pip install pymeshlab numpy")

    subprocess.run(["cargo", "build", "--release", "-q", "-p", "lodbake"], cwd=ROOT, check=True)
    tool = os.path.join(ROOT, "target", "release", "lodbake")
    work = tempfile.mkdtemp(prefix="lodbake-meshlab-")

    inputs = []
    if args.sphere_triangles > 0:
        inputs.append((f"bumpy sphere {args.sphere_triangles}", f"bumpy-sphere:{args.sphere_triangles}"))
    if not os.path.isdir(args.meshes):
        print(f"MISSING: {args.meshes} does not exist: the shared scans are not measured")
    else:
        for name in args.only or SCANS:
            path = os.path.join(args.meshes, name)
            if os.path.exists(path):
                inputs.append((name, path))
            else:
                print(f"MISSING: {path}: not measured")

    print(f"target {args.target} triangles; distances: MeshLab Hausdorff, original's vertices -> result, "
          f"% of the original's diagonal; seconds: the simplification alone")
    print(f"{'model':<26} {'method':<22} {'triangles':>9} {'RMS %':>8} {'max %':>8} {'seconds':>8}")
    for name, source in inputs:
        original = os.path.join(work, "original.ply")
        if source.startswith("bumpy-sphere:"):
            triangles = source.split(":")[1]
            subprocess.run([tool, "generate", "bumpy-sphere", "--triangles", triangles, "-o", original],
                           check=True, capture_output=True)
        else:
            # MeshLab reads the same file lodbake does: the original as lodbake loaded it.
            subprocess.run([tool, "simplify", source, "-o", original, "--ratio", "1.0"], check=True,
                           capture_output=True)
        low = os.path.join(work, "lodbake.ply")
        command = [tool, "simplify", original, "-o", low, "--target", str(args.target), "--json",
                   *args.lodbake_args.split()]
        best = float("inf")
        for _ in range(max(1, args.repeat)):
            start = time.perf_counter()
            out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
            seconds = time.perf_counter() - start
            report = json.loads(out)
            levels = report.get("levels") or [report]
            simplify = levels[0].get("simplify", levels[0])
            triangles = simplify.get("output_triangles", "?")
            best = min(best, simplify.get("seconds", seconds))
        ours = measure_and_print(pymeshlab, name, ("lodbake " + args.lodbake_args, low, triangles, best), original)
        best = float("inf")
        for _ in range(max(1, args.repeat)):
            ms = pymeshlab.MeshSet()
            ms.load_new_mesh(original)
            start = time.perf_counter()
            ms.meshing_decimation_quadric_edge_collapse(targetfacenum=args.target)
            best = min(best, time.perf_counter() - start)
        low = os.path.join(work, "meshlab.ply")
        ms.save_current_mesh(low)
        theirs = measure_and_print(pymeshlab, name, ("MeshLab quadric", low, ms.current_mesh().face_number(), best),
                                   original)
        print(f"{name:<26} {'goals':<22} RMS ratio {ours[0] / theirs[0]:.2f} (<= 1), "
              f"{theirs[1] / ours[1]:.1f}x as fast (>= 10)", flush=True)


def measure_and_print(pymeshlab, name, row, original):
    """Prints one row; returns its RMS distance and seconds."""
    method, low, triangles, seconds = row
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(original)
    ms.load_new_mesh(low)
    # Every vertex of the original is a sample.
    distance = ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=True, sampleface=False,
                                         sampleedge=False, samplenum=ms.mesh(0).vertex_number())
    diagonal = ms.mesh(0).bounding_box().diagonal()
    print(f"{name:<26} {method:<22} {triangles:>9} {100 * distance['RMS'] / diagonal:>8.3f} "
          f"{100 * distance['max'] / diagonal:>8.3f} {seconds:>8.3f}", flush=True)
    return distance["RMS"] / diagonal, seconds


if __name__ == "__main__":
    main()
