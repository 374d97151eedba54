"""lodbake: simplify huge meshes and bake their lost detail into normal maps, from NumPy arrays.

Meshes are float32 (n, 3) positions and uint32 (m, 3) triangles in glTF's conventions (right-handed, +Y
up, counter-clockwise front faces, UV origin top-left with v downwards). Arrays are read in place: they
must already be C-contiguous and of exactly these dtypes (anything else is a ValueError that says how
to convert it). Every function releases the GIL while the Rust stage works and returns the same report
as the CLI's ``--json`` (as a dict). Bad input raises ValueError with the CLI's one-line message.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

# Without a desktop session (no XDG_RUNTIME_DIR: servers, CI, containers, notebooks over ssh) Mesa's
# Vulkan device-select layer asks libwayland for the default GPU when the first render opens a device,
# and libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment." twice, which
# reads as lodbake's error. The layer only orders GPUs for a desktop session (wgpu picks the adapter
# itself), so it is turned off when there is none, through its documented switch, as the lodbake
# binary does; before the extension is loaded, and a value the user set is kept.
if not os.path.isdir(os.environ.get("XDG_RUNTIME_DIR", "")):
    os.environ.setdefault("NODEVICE_SELECT", "1")

from ._lodbake import (
    Mesh,
    atlas,
    compare_images,
    encode_png,
    flip,
    generate_bumpy_sphere,
    generate_relief_plane,
    geometric_error,
    load,
    load_image,
    render,
    save,
    simplify,
    ssim,
    tangents,
)
from ._lodbake import bake as _bake

__all__ = [
    "Mesh",
    "atlas",
    "bake",
    "compare_images",
    "demo",
    "encode_png",
    "flip",
    "generate_bumpy_sphere",
    "generate_relief_plane",
    "geometric_error",
    "load",
    "load_image",
    "render",
    "run",
    "save",
    "simplify",
    "ssim",
    "tangents",
]


def _tqdm_callback(enabled: Optional[bool]) -> Tuple[Optional[Callable[[int, Optional[int], str], None]], Any]:
    """A progress callback drawing a tqdm bar, when tqdm is installed and progress is not turned off."""
    if enabled is False:
        return None, None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=None, unit="tile", desc="bake")

    def update(done: int, total: Optional[int], phase: str) -> None:
        if total is not None and bar.total != total:
            bar.total = total
        bar.n = done
        bar.set_description(f"bake: {phase}" if phase else "bake", refresh=False)
        bar.refresh()

    return update, bar


def bake(
    high: Mesh,
    low: Mesh,
    *,
    size: int = 2048,
    samples: int = 4,
    maps: Sequence[str] = ("normal", "height"),
    space: str = "tangent",
    cage: Optional[float] = None,
    max_distance: Optional[float] = None,
    padding: int = 16,
    bits: int = 8,
    green: str = "+y",
    progress: Optional[bool] = None,
) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """Bakes ``high``'s normals (and heights) into ``low``'s UV space, as ``lodbake bake``.

    ``low`` needs UVs, normals and tangents (:func:`atlas`, :func:`tangents`). ``size``: map width and
    height in texels (1 to 16384). ``samples``: stratified jittered rays per texel (1 to 256). ``maps``:
    any of "normal", "height". ``space``: "tangent" (glTF's normalTexture) or "object". ``cage`` /
    ``max_distance``: object units outside / inside the low surface where rays start / still search
    (None: measured from the meshes, the cage chart by chart). ``padding``: texels of dilation around the charts. ``bits``: 8 or
    16 per normal-map channel. ``green``: "+y" (OpenGL, glTF) or "-y" (DirectX). ``progress``: a tqdm
    bar when tqdm is installed (None or True), never with False.

    Returns ``(maps, report)``: maps["normal"] (size, size, 3) uint8 or uint16 encoded rgb = n * 0.5 +
    0.5, maps["height"] (size, size) uint16 with maps["height_range"] = (min, max) in object units (pixel
    0 and 65535), the same pixels as the PNGs the CLI writes; report as ``lodbake bake --json``'s "bake".
    """
    callback, bar = _tqdm_callback(progress)
    try:
        return _bake(
            high,
            low,
            size=size,
            samples=samples,
            maps=list(maps),
            space=space,
            cage=cage,
            max_distance=max_distance,
            padding=padding,
            bits=bits,
            green=green,
            progress=callback,
        )
    finally:
        if bar is not None:
            bar.close()


def _cli(what: str) -> str:
    """The lodbake binary for demo/run: $LODBAKE_BIN, else `lodbake` on PATH."""
    binary = os.environ.get("LODBAKE_BIN") or shutil.which("lodbake")
    if not binary:
        raise NotImplementedError(
            f"lodbake.{what} runs the lodbake command line for now: install it (cargo install --path "
            "pipeline) or set LODBAKE_BIN to its path"
        )
    return binary


def _run_cli(what: str, arguments: Sequence[str]) -> Dict[str, Any]:
    command = [_cli(what), "--json", "--quiet", *arguments]
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        # The CLI's one-line message: its `lodbake: error: ...` line (clap's usage errors add more lines).
        lines = done.stderr.strip().splitlines()
        errors = [line for line in lines if line.startswith(("lodbake: error: ", "error: "))]
        message = (errors or lines or [f"exit {done.returncode}"])[0]
        for prefix in ("lodbake: error: ", "error: "):
            if message.startswith(prefix):
                message = message[len(prefix):]
        error = ValueError if done.returncode == 2 else RuntimeError
        raise error(message)
    return json.loads(done.stdout)


def demo(
    output: "os.PathLike[str] | str" = "out/demo",
    *,
    input: "os.PathLike[str] | str | None" = None,
    target: int = 500,
    size: int = 2048,
    samples: int = 4,
    render_size: int = 512,
) -> Dict[str, Any]:
    """The whole pipeline on one mesh, as ``lodbake demo``: returns its report.json as a dict.

    Without ``input``, a generated 4M-triangle bumpy sphere. ``target``: triangles of the LOD. ``size``:
    map side in texels (16 to the recipe maximum). ``samples``: rays per texel. ``render_size``: render
    side in pixels. Writes figure.png, the renders, report.json and report.html into ``output``. Runs the
    ``lodbake`` binary ($LODBAKE_BIN or PATH) until the pipeline crate exposes it as a library.
    """
    arguments = ["demo", "-o", os.fspath(output), "--target", str(target), "--size", str(size)]
    arguments += ["--samples", str(samples), "--render-size", str(render_size)]
    if input is not None:
        arguments += ["--input", os.fspath(input)]
    return _run_cli("demo", arguments)


def run(recipe: "os.PathLike[str] | str") -> Dict[str, Any]:
    """Runs a recipe (TOML), as ``lodbake run``: returns its report as a dict. Runs the ``lodbake``
    binary ($LODBAKE_BIN or PATH) until the pipeline crate exposes it as a library."""
    return _run_cli("run", ["run", os.fspath(recipe)])
