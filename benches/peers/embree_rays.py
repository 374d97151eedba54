#!/usr/bin/env python3
"""Peer benchmark: the bake's own rays in Embree and in lodbake's tracer (issue 16).

`cargo bench -p lodbake-bake --bench rays -- --write DIR` writes the 4M-triangle bumpy sphere, the first
ray of every sample of its 2048^2 x 4 bake onto its 500-triangle simplification (10.7M rays), the hit
distances lodbake's tracer found and its timings. This script builds an Embree scene over the same
triangles (embreex, Embree 4 through Python) and casts the same rays, each with its own reach, then
prints, for both: BVH build seconds, rays per second on one thread (embreex casts from one thread, one
ray at a time, `rtcIntersect1`), lodbake's on all threads, walking four consecutive rays together (a
texel's four samples, as the bake walks them) and one by one, the ratios, and how many hit distances
agree. Both sides find each ray's distance and triangle; neither interpolates the mesh's normals at the
hit (the bake does that next).

Goals: lodbake's rays at least 0.75x Embree's throughput, its BVH build at most 1.5x Embree's time.

Setup: python3 -m venv /tmp/embree && /tmp/embree/bin/pip install embreex numpy
Run from the repository root:
  cargo bench -p lodbake-bake --bench rays -- --write /tmp/lodbake-rays
  /tmp/embree/bin/python benches/peers/embree_rays.py /tmp/lodbake-rays
"""

import argparse
import json
import os
import sys
import time

try:
    import numpy as np
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
except ImportError as missing:
    sys.exit(f"missing {missing.name}: see Setup in {__file__}")


def best_of_3(work):
    """The best wall time of three runs of `work`, and its last result."""
    best, result = float("inf"), None
    for _ in range(3):
        start = time.perf_counter()
        result = work()
        best = min(best, time.perf_counter() - start)
    return best, result


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", help="what `cargo bench -p lodbake-bake --bench rays -- --write DIR` wrote")
    args = parser.parse_args()
    path = lambda name: os.path.join(args.folder, name)  # noqa: E731
    if not os.path.exists(path("lodbake.json")):
        sys.exit(f"missing {path('lodbake.json')}: run the Rust half first (see {__file__})")
    ours = json.load(open(path("lodbake.json")))
    read = lambda name, dtype, width: np.fromfile(path(name), dtype=dtype).reshape(-1, width)  # noqa: E731
    positions = read("high_positions.f32", np.float32, 3)
    indices = read("high_indices.u32", np.uint32, 3)
    origins, directions = read("ray_origins.f32", np.float32, 3), read("ray_directions.f32", np.float32, 3)
    t_max = np.fromfile(path("ray_t_max.f32"), dtype=np.float32)
    our_distances = np.fromfile(path("ray_hit_distances.f32"), dtype=np.float32)

    def build():
        scene = rtcore_scene.EmbreeScene()
        start = time.perf_counter()
        TriangleMesh(scene, positions, indices)
        copied = time.perf_counter() - start
        # The first query commits the scene (Embree builds its BVH then): one ray, timed as the build.
        start = time.perf_counter()
        scene.run(origins[:1], directions[:1], dists=t_max[:1].copy(), output=1)
        return scene, copied, time.perf_counter() - start

    builds = [build() for _ in range(3)]
    scene, copy_seconds, build_seconds = builds[-1][0], min(b[1] for b in builds), min(b[2] for b in builds)
    ray_seconds, result = best_of_3(lambda: scene.run(origins, directions, dists=t_max.copy(), output=1))
    hit = result["geomID"] >= 0
    distances = np.where(hit, result["tfar"], np.inf)
    both = hit & np.isfinite(our_distances)
    agree = np.abs(distances[both] - our_distances[both]) <= 1e-4 * np.maximum(1.0, np.abs(distances[both]))
    rays = len(t_max)
    embree_mrays = rays / ray_seconds / 1e6
    our_one = rays / ours["rays_seconds_1_thread"] / 1e6
    our_all = rays / ours["rays_seconds_all_threads"] / 1e6
    our_alone = rays / ours["rays_seconds_1_thread_one_by_one"] / 1e6
    print(f"{ours['high_triangles']} triangles, {rays} rays (the first ray of each sample of a 2048^2 x 4 bake)")
    print(f"{'':<22} {'BVH build s':>12} {'Mrays/s, 1 thread':>18} {'Mrays/s, all':>13}")
    print(f"{'Embree 4 (embreex)':<22} {build_seconds:>12.3f} {embree_mrays:>18.2f} {'':>13}")
    print(f"{'lodbake, four together':<22} {ours['bvh_build_seconds']:>12.3f} {our_one:>18.2f} "
          f"{our_all:>10.2f} ({ours['threads']})")
    print(f"{'lodbake, one by one':<22} {'':>12} {our_alone:>18.2f}")
    print(f"rays, 1 thread: lodbake / Embree = {our_one / embree_mrays:.2f} four together (as the bake "
          f"walks a texel's samples), {our_alone / embree_mrays:.2f} one by one (goal >= 0.75)")
    print(f"BVH build: lodbake / Embree = {ours['bvh_build_seconds'] / build_seconds:.2f} (goal <= 1.5; "
          f"both builds on every core; embreex's copy of the mesh into Embree, {copy_seconds:.3f} s, "
          "not counted)")
    print(f"hits: Embree {hit.sum()}, lodbake {np.isfinite(our_distances).sum()}; "
          f"distances agreeing within 1e-4: {agree.mean() * 100:.4f}% of {both.sum()}")


if __name__ == "__main__":
    main()
