"""The Blender steps the peer benchmarks share, run inside a Python that has `bpy` (5.0.1 from PyPI):
the asset's mesh parts joined into one object in world space, merged by distance and decimated, as a
Blender user makes an LOD. Also the check that such a Python is there."""

import subprocess
import sys


def require_bpy(python):
    """Exits the benchmark with a clear line when `python` cannot import bpy."""
    if subprocess.run([python, "-c", "import bpy"], capture_output=True).returncode != 0:
        sys.exit(f"{python} cannot import bpy: see Setup at the top of this benchmark")


def import_asset(path):
    """A fresh scene holding `path` (glTF, GLB or OBJ); returns its mesh objects."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    if path.endswith(".obj"):
        bpy.ops.wm.obj_import(filepath=path)
    else:
        bpy.ops.import_scene.gltf(filepath=path)
    return [o for o in bpy.context.scene.objects if o.type == "MESH"]


def joined_decimated(meshes, target, copy):
    """`meshes` joined into one object in world space (a copy of them when `copy`, leaving the originals
    for a selected-to-active bake), without modifiers (a skinned mesh stays in its bind pose), merged by
    distance (1e-4), triangulated and decimated (collapse) to about `target` triangles."""
    import bpy

    bpy.ops.object.select_all(action="DESELECT")
    for o in meshes:
        o.select_set(True)
    bpy.context.view_layer.objects.active = meshes[0]
    if copy:
        bpy.ops.object.duplicate()
    bpy.ops.object.parent_clear(type="CLEAR_KEEP_TRANSFORM")
    for o in bpy.context.selected_objects:
        for modifier in list(o.modifiers):
            o.modifiers.remove(modifier)
    bpy.ops.object.join()
    low = bpy.context.view_layer.objects.active
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.remove_doubles(threshold=0.0001)
    bpy.ops.mesh.quads_convert_to_tris()
    bpy.ops.object.mode_set(mode="OBJECT")
    count = sum(len(p.vertices) - 2 for p in low.data.polygons)
    decimate = low.modifiers.new("decimate", "DECIMATE")
    decimate.ratio = min(1.0, target / max(count, 1))
    bpy.ops.object.modifier_apply(modifier=decimate.name)
    return low
