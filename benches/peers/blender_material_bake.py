#!/usr/bin/env python3
"""Peer benchmark: lodbake's material bake against Blender doing the same job (issue 13).

On WaterBottle (../shared/gltf-samples), Duck and CesiumMilkTruck (assets/gltf-samples); a missing model is
said clearly and skipped. Both make a 2,000-triangle LOD with a new atlas and 1024^2 maps of the look:
  - Blender 5.0.1 (`bpy` from PyPI, CPython 3.11): the parts joined, merge by distance, Decimate
    (collapse) to 2,000 triangles, Smart UV Project, Cycles selected-to-active bakes at 8 samples of base
    colour, emission, tangent-space normal, roughness and metallic (base colour and metallic through an
    emission pass: Blender has no metallic bake, and its diffuse-colour bake is black on metal), the
    maps wired into one Principled BSDF, glTF export (GLB);
  - lodbake: `simplify --target 2000 --auto-proxy`, `uv --force`, `tangents`, `bake --maps
    normal,base-color,metallic-roughness[,occlusion][,emissive]` (what the input's materials have).
Then prints, per model, the triangles each reached, the mean FLIP of each LOD's textured render
(`lodbake render --shading pbr`, 256 px, 3 views framed on the original) against the original's, the
seconds each took (wall-clock, the whole job, Blender's start-up and import included) and each one's
peak resident memory. Goal (issue 13): FLIP at most Blender's on each, in under a fifth of its time.

Setup: python3.11 -m venv /tmp/bpyenv && /tmp/bpyenv/bin/pip install bpy==5.0.1
Run from the repository root after `cargo build --release`:
  python3 benches/peers/blender_material_bake.py [--python /tmp/bpyenv/bin/python]
This file is also the Blender job: `PYTHON_WITH_BPY blender_material_bake.py --blender-job IN OUT.glb`.
"""

import argparse
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from lodbake_bench import ROOT, material_maps, mean_flip, model_file, renders, run, triangles  # noqa: E402
from blender_steps import import_asset, joined_decimated, require_bpy  # noqa: E402
MODELS = [
    ("WaterBottle", os.path.join(ROOT, "..", "shared", "gltf-samples")),
    ("Duck", os.path.join(ROOT, "assets", "gltf-samples")),
    ("CesiumMilkTruck", os.path.join(ROOT, "assets", "gltf-samples")),
]
TARGET = 2000
SIZE = 1024


def blender_job(source, output):
    """The Blender side, run inside a Python that has `bpy`."""
    import bpy

    highs = import_asset(source)
    scene = bpy.context.scene
    # The LOD: a joined copy of every part, merged by distance, decimated; its own material follows.
    low = joined_decimated(highs, TARGET, copy=True)
    low.data.materials.clear()
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.quads_convert_to_tris()
    bpy.ops.uv.smart_project(island_margin=0.005)
    bpy.ops.object.mode_set(mode="OBJECT")

    # One material whose image nodes receive the bakes.
    material = bpy.data.materials.new("baked")
    nodes, links = material.node_tree.nodes, material.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    images = {}
    for name, colour in [("base", "sRGB"), ("emission", "sRGB"), ("normal", "Non-Color"),
                         ("roughness", "Non-Color"), ("metallic", "Non-Color")]:
        image = bpy.data.images.new(f"{name}", SIZE, SIZE)
        image.colorspace_settings.name = colour
        node = nodes.new("ShaderNodeTexImage")
        node.image = image
        images[name] = (image, node)
    low.data.materials.append(material)

    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 8
    bake = scene.render.bake
    bake.use_selected_to_active = True
    diagonal = max(low.dimensions) * 3 ** 0.5
    bake.cage_extrusion = 0.02 * diagonal
    bake.max_ray_distance = 0.05 * diagonal
    bake.margin = 16

    def bake_into(name, kind, **settings):
        bpy.ops.object.select_all(action="DESELECT")
        for o in highs:
            o.select_set(True)
        low.select_set(True)
        bpy.context.view_layer.objects.active = low
        nodes.active = images[name][1]
        bpy.ops.object.bake(type=kind, **settings)

    def bake_input_as_emission(name, socket):
        """Bakes each high material's Principled input `socket` shown as emission (Blender has no metallic
        bake, and its diffuse-colour bake is black where a material is metallic), then puts it back."""
        restore = []
        for o in highs:
            for slot in o.material_slots:
                tree = slot.material.node_tree if slot.material else None
                principled = tree and next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
                out = tree and next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"), None)
                if not (principled and out):
                    continue
                emission = tree.nodes.new("ShaderNodeEmission")
                source = principled.inputs[socket]
                if source.is_linked:
                    tree.links.new(source.links[0].from_socket, emission.inputs["Color"])
                elif socket == "Base Color":
                    emission.inputs["Color"].default_value = source.default_value
                else:
                    emission.inputs["Color"].default_value = (source.default_value,) * 3 + (1.0,)
                surface = out.inputs["Surface"]
                previous = surface.links[0].from_socket if surface.is_linked else None
                tree.links.new(emission.outputs["Emission"], surface)
                restore.append((tree, emission, previous, surface))
        bake_into(name, "EMIT")
        for tree, emission, previous, surface in restore:
            if previous is not None:
                tree.links.new(previous, surface)
            tree.nodes.remove(emission)

    bake_input_as_emission("base", "Base Color")
    bake_into("emission", "EMIT")
    bake_into("normal", "NORMAL", normal_space="TANGENT")
    bake_into("roughness", "ROUGHNESS")
    bake_input_as_emission("metallic", "Metallic")

    # The maps into the LOD's material, as the glTF exporter reads a Principled BSDF.
    links.new(images["base"][1].outputs["Color"], bsdf.inputs["Base Color"])
    links.new(images["roughness"][1].outputs["Color"], bsdf.inputs["Roughness"])
    links.new(images["metallic"][1].outputs["Color"], bsdf.inputs["Metallic"])
    normal_map = nodes.new("ShaderNodeNormalMap")
    links.new(images["normal"][1].outputs["Color"], normal_map.inputs["Color"])
    links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])
    links.new(images["emission"][1].outputs["Color"], bsdf.inputs["Emission Color"])
    bsdf.inputs["Emission Strength"].default_value = 1.0
    for image, _ in images.values():
        image.pack()
    bpy.ops.object.select_all(action="DESELECT")
    low.select_set(True)
    bpy.ops.export_scene.gltf(filepath=output, export_format="GLB", use_selection=True)


def timed(commands):
    """Runs `commands` one after the other in a child Python that measures their peak RSS: (seconds,
    peak bytes of the largest)."""
    script = (
        "import resource, subprocess, sys, json\n"
        "for c in json.loads(sys.argv[1]):\n"
        "    done = subprocess.run(c, capture_output=True, text=True)\n"
        "    if done.returncode: sys.exit(' '.join(c) + '\\n' + done.stderr[-3000:])\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024)\n"
    )
    stdout, seconds = run([sys.executable, "-c", script, json.dumps(commands)])
    return seconds, int(stdout.strip())


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--blender-job":
        blender_job(sys.argv[2], sys.argv[3])
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lodbake", default=os.path.join(ROOT, "target", "release", "lodbake"))
    parser.add_argument("--python", default="/tmp/bpyenv/bin/python", help="a Python with bpy 5.0.1")
    args = parser.parse_args()
    lodbake = args.lodbake
    if not os.path.isfile(lodbake):
        sys.exit(f"{lodbake} is missing: run `cargo build --release` first")
    require_bpy(args.python)
    print(f"{'model':16} {'tool':8} {'triangles':>9} {'FLIP':>7} {'seconds':>8} {'peak MB':>8}")
    with tempfile.TemporaryDirectory(prefix="lodbake-blender-bench-") as tmp:
        for name, folder in MODELS:
            high = model_file(folder, name)
            if high is None:
                print(f"{name:16} missing: no {name}/glTF/{name}.gltf in {os.path.abspath(folder)}")
                continue
            stem = os.path.join(tmp, name)
            reference = renders(lodbake, high, f"{stem}-original", high)
            blender_glb = f"{stem}-blender.glb"
            blender = timed([[args.python, os.path.abspath(__file__), "--blender-job", high, blender_glb]])
            ours_glb = f"{stem}-lodbake.glb"
            ours = timed([
                [lodbake, "--quiet", "simplify", high, "-o", f"{stem}.ply", "--target", str(TARGET), "--auto-proxy"],
                [lodbake, "--quiet", "uv", f"{stem}.ply", "-o", f"{stem}-uv.glb", "--force", "--resolution", str(SIZE)],
                [lodbake, "--quiet", "tangents", f"{stem}-uv.glb", "-o", f"{stem}-low.glb"],
                [lodbake, "--quiet", "bake", "--high", high, "--low", f"{stem}-low.glb", "-o", ours_glb,
                 "--size", str(SIZE), "--maps", ",".join(["normal"] + material_maps(lodbake, high))],
            ])
            for tool, glb, (seconds, peak) in [("blender", blender_glb, blender), ("lodbake", ours_glb, ours)]:
                flip = mean_flip(lodbake, reference, renders(lodbake, glb, f"{stem}-{tool}", high))
                print(f"{name:16} {tool:8} {triangles(lodbake, glb):9} {flip:7.4f} {seconds:8.2f} {peak / 1e6:8.0f}",
                      flush=True)


if __name__ == "__main__":
    main()
