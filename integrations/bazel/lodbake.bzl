"""`lodbake_lod`: one LOD of one mesh as a hermetic Bazel action (`lodbake run` on a recipe written from
the rule's attributes), so that Bazel can cache it and send it to remote execution.

In: the mesh and the files it references (`srcs`: a glTF's .bin and images, an OBJ's .mtl and
textures), the `lodbake` binary, the level and bake options. Out: a tree artifact NAME/ holding what
`lodbake run` writes (low.glb, the maps, renders, report.json, manifest.json).

Hermetic: lodbake reads only the recipe and the mesh's files, writes only under the output folder's
parent, and writes the same bytes whatever the folder, time, environment and thread count; the recipe's
paths are relative to the recipe, so the action's bytes do not depend on the execution root. While it
runs it holds a lock file beside NAME/ (`.lodbake.lock-*`, see crates/io/src/output_set.rs), removed
when it is done: nothing undeclared stays in bazel-bin, whatever the spawn strategy.

Run with Bazel 4.2.3 (Debian's bazel-bootstrap) in the linux-sandbox: see ./BUILD.bazel.
"""

def _up(path):
    """The relative path from the folder of `path` (relative to the execution root) back to the root."""
    return "/".join([".."] * len(path.split("/")[:-1]))

def _lodbake_lod_impl(ctx):
    out = ctx.actions.declare_directory(ctx.label.name)
    recipe = ctx.actions.declare_file(ctx.label.name + ".recipe.toml")
    up = _up(recipe.path)
    levels = "".join([
        "[[level]]\ntriangles = %d\nmap_size = %d\n" % (t, ctx.attr.map_size)
        for t in ctx.attr.triangles
    ])
    ctx.actions.write(recipe, "\n".join([
        "[input]",
        'file = "%s/%s"' % (up, ctx.file.mesh.path),
        "[bake]",
        "samples = %d" % ctx.attr.samples,
        "[render]",
        "size = %d" % ctx.attr.render_size,
        levels,
        "[output]",
        'dir = "%s/%s"' % (up, out.path),
        "html = false",
        "",
    ]))
    ctx.actions.run(
        executable = ctx.executable.lodbake,
        arguments = ["--quiet", "run", recipe.path],
        inputs = [recipe, ctx.file.mesh] + ctx.files.srcs,
        outputs = [out],
        mnemonic = "LodbakeLod",
        progress_message = "lodbake LOD of %s" % ctx.label,
        # Renders need a Vulkan driver (lavapipe on CPU-only executors): the image must provide it.
        execution_requirements = {"requires-vulkan": "1"},
    )
    return [DefaultInfo(files = depset([out]))]

lodbake_lod = rule(
    implementation = _lodbake_lod_impl,
    attrs = {
        "mesh": attr.label(allow_single_file = [".glb", ".gltf", ".obj", ".ply"], mandatory = True),
        "srcs": attr.label_list(allow_files = True, doc = "Files the mesh references."),
        "triangles": attr.int_list(default = [500], doc = "One level per entry, finest first."),
        "map_size": attr.int(default = 256),
        "samples": attr.int(default = 1),
        "render_size": attr.int(default = 64),
        "lodbake": attr.label(executable = True, cfg = "exec", allow_single_file = True, mandatory = True),
    },
)
