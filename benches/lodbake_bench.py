"""What the benchmark scripts share: running the lodbake binary, finding the Khronos samples, the maps
an asset's look needs, and the FLIP of textured renders from a few views. Imported by the scripts in
this folder and in peers/ (which put this folder on `sys.path`)."""

import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VIEWS = 3


def run(args):
    """Runs a command, failing the benchmark with its stderr if it fails; returns (stdout, seconds)."""
    start = time.perf_counter()
    done = subprocess.run(args, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"failed ({done.returncode}): {' '.join(args)}\n{done.stderr[-3000:]}")
    return done.stdout, seconds


def lodbake_json(lodbake, *args):
    """`lodbake --json ARGS`'s report."""
    return json.loads(run([lodbake, "--json", *args])[0])


def triangles(lodbake, path):
    """Triangles of the default scene, instances counted (`lodbake info`)."""
    return lodbake_json(lodbake, "info", path)["triangles"]


def model_file(folder, name):
    """The Khronos sample `name` under `folder` (its glTF, else its GLB), or None."""
    for kind, ext in [("glTF", "gltf"), ("glTF-Binary", "glb")]:
        path = os.path.join(folder, name, kind, f"{name}.{ext}")
        if os.path.isfile(path):
            return path
    return None


def material_maps(lodbake, path):
    """The material maps the asset's look needs, as `lodbake demo` bakes them: base colour and
    metallic-roughness, and occlusion and emissive where its materials have those textures."""
    materials = lodbake_json(lodbake, "info", path)["scene"].get("materials", [])
    slots = {slot for m in materials for slot, _ in m.get("textures", [])}
    maps = ["base-color", "metallic-roughness"]
    maps += [m for m, slot in [("occlusion", "occlusionTexture"), ("emissive", "emissiveTexture")] if slot in slots]
    return maps


def renders(lodbake, path, stem, frame=None):
    """The textured renders of `path` (256 px, VIEWS views; framed on `frame` when given): their files."""
    framing = ["--frame-from", frame] if frame else []
    run([lodbake, "--quiet", "render", path, "--shading", "pbr", "--size", "256", "--views", str(VIEWS),
         *framing, "-o", f"{stem}.png"])
    return [f"{stem}_view{k}.png" for k in range(VIEWS)]


def mean_flip(lodbake, references, tests):
    """Mean FLIP of `tests` against `references`, view by view."""
    flips = [lodbake_json(lodbake, "compare", r, t)["flip_mean"] for r, t in zip(references, tests)]
    return sum(flips) / len(flips)
