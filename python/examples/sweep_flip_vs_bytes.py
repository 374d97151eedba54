"""Sweep triangle counts x normal-map sizes on the repo's 20k-triangle bumpy sphere and plot the render
error (FLIP, lower is better) against the bytes the LOD costs (GLB mesh + PNG normal map).

    python python/examples/sweep_flip_vs_bytes.py [--output sweep.png]

Every LOD is rendered with its normal map from the same views as the original (framed by the original's
bounding box) and compared with the original's renders. Needs matplotlib for the plot (skipped with a
message otherwise); the table is printed either way.
"""

from __future__ import annotations

import argparse
import pathlib
import tempfile

import lodbake

ASSET = pathlib.Path(__file__).resolve().parents[2] / "assets" / "bumpy-sphere-20k.ply"
TARGETS = [100, 250, 500, 1000, 2000]
MAP_SIZES = [128, 256, 512]
VIEWS = [(0.0, 20.0), (90.0, 20.0), (180.0, 20.0), (270.0, 20.0)]
RENDER_SIZE = 256


def lod_bytes(mesh: lodbake.Mesh, maps: dict) -> int:
    """Bytes of the LOD as shipped: the mesh as GLB plus the normal map as PNG."""
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "lod.glb"
        lodbake.save(path, mesh)
        return path.stat().st_size + len(lodbake.encode_png(maps["normal"]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default="sweep_flip_vs_bytes.png", help="where to write the plot")
    args = parser.parse_args()

    high = lodbake.load(ASSET)
    references = [lodbake.render(high, view=v, size=RENDER_SIZE, shading="phong") for v in VIEWS]
    rows = []
    print(f"{'triangles':>9} {'map':>5} {'bytes':>9} {'FLIP':>7} {'FLIP no map':>11}")
    for target in TARGETS:
        low, _ = lodbake.simplify(high, target=target)
        plain = [lodbake.render(low, view=v, size=RENDER_SIZE, shading="phong", frame=high) for v in VIEWS]
        flip_plain = sum(lodbake.flip(r, p) for r, p in zip(references, plain)) / len(VIEWS)
        for size in MAP_SIZES:
            low_uv, _ = lodbake.atlas(low, resolution=size, padding=max(2, size // 128))
            low_t, _ = lodbake.tangents(low_uv)
            maps, _ = lodbake.bake(high, low_t, size=size, samples=4, maps=["normal"], progress=False)
            renders = [lodbake.render(low_t, maps, view=v, size=RENDER_SIZE, frame=high) for v in VIEWS]
            flip = sum(lodbake.flip(r, t) for r, t in zip(references, renders)) / len(VIEWS)
            size_bytes = lod_bytes(low_t, maps)
            rows.append((low.triangle_count, size, size_bytes, flip))
            print(f"{low.triangle_count:>9} {size:>5} {size_bytes:>9} {flip:>7.4f} {flip_plain:>11.4f}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for size in MAP_SIZES:
        # In triangle order: a coarser LOD's PNG can cost more bytes than a finer one's.
        points = sorted((t, b, f) for t, s, b, f in rows if s == size)
        ax.plot([b for _, b, _ in points], [f for _, _, f in points], marker="o", label=f"{size}² normal map")
    for triangles, size, size_bytes, flip in rows:
        if size == MAP_SIZES[0]:
            ax.annotate(f"{triangles} tris", (size_bytes, flip), fontsize=7, textcoords="offset points", xytext=(4, 4))
    ax.set_xscale("log")
    ax.set_xlabel("LOD bytes (GLB mesh + PNG normal map)")
    ax.set_ylabel(f"mean FLIP vs the {high.triangle_count}-triangle original")
    ax.set_title("Render error against size")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
