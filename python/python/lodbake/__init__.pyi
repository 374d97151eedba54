"""Type stubs of lodbake. Units: positions and distances in object units; `_rel` report figures relative
to the bounding-box diagonal; angles in degrees; map and render sizes in texels / pixels."""

import os
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_F32 = npt.NDArray[np.float32]
_U32 = npt.NDArray[np.uint32]
_Image = Union[npt.NDArray[np.uint8], npt.NDArray[np.uint16]]
_MetricImage = Union[npt.NDArray[np.uint8], npt.NDArray[np.float32]]
_Report = Dict[str, Any]

class Mesh:
    """An indexed triangle mesh as NumPy arrays (kept as given, not copied), in glTF's conventions."""

    def __init__(
        self,
        positions: _F32,
        indices: _U32,
        normals: Optional[_F32] = None,
        uvs: Optional[_F32] = None,
        colors: Optional[_F32] = None,
        tangents: Optional[_F32] = None,
    ) -> None:
        """positions (n, 3) float32, indices (m, 3) uint32, normals (n, 3) unit float32, uvs (n, 2)
        float32 (origin top-left, v down), colors (n, 3|4) float32 in [0, 1] (carried, no stage uses
        them), tangents (n, 4) float32 (xyz along +u, w = +-1). ValueError for a wrong dtype or shape, a
        non-contiguous array, a non-finite value or an index out of range."""
    @property
    def positions(self) -> _F32: ...
    @property
    def indices(self) -> _U32: ...
    @property
    def normals(self) -> Optional[_F32]: ...
    @property
    def uvs(self) -> Optional[_F32]: ...
    @property
    def colors(self) -> Optional[_F32]: ...
    @property
    def tangents(self) -> Optional[_F32]: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]:
        """((min x, y, z), (max x, y, z)) in object units."""

def load(path: _Path) -> Mesh:
    """Reads .glb, .gltf, .obj or .ply (by extension). ValueError: `PATH: PROBLEM`, as the CLI."""

def save(path: _Path, mesh: Mesh) -> _Report:
    """Writes .glb, .ply (binary little-endian) or .obj atomically; returns bytes_written and the
    attributes the format dropped. ValueError for a bad extension or mesh, OSError when writing fails."""

def generate_bumpy_sphere(triangles: int) -> Mesh:
    """The procedural bumpy sphere with analytic normals, closest tessellation to `triangles` (2..1e8)."""

def generate_relief_plane(triangles: int) -> Mesh:
    """The procedural relief plane over x, z in [-1, 1] with UVs and analytic normals."""

def simplify(
    positions: Union[_F32, Mesh],
    indices: Optional[_U32] = None,
    *,
    target: Optional[int] = None,
    ratio: Optional[float] = None,
    max_error: Optional[float] = None,
    absolute: bool = False,
    lock_border: bool = False,
    prune: bool = False,
    allow_sloppy: bool = False,
    carry_normals: bool = False,
    uv_weight: float = 1.0,
    normal_weight: float = 0.5,
    weld_tolerance: float = 1e-6,
    regularize: str = "adaptive",
    keep_positions: bool = False,
) -> Tuple[Mesh, _Report]:
    """`lodbake simplify`. Exactly one of: target (at most this many triangles), ratio (fraction of
    the input's triangles, > 0), max_error (meshoptimizer's relative error, a fraction of the largest
    bounding-box side; object units with absolute=True). uv_weight: a UV change of 0.01 costs as much
    as moving 1% of the extent (0: UVs out of the metric). normal_weight: per normal component with
    carry_normals. weld_tolerance: weld grid cell relative to the diagonal (0: equal positions only).
    regularize: "off", "light", "full" or "adaptive" (light unless it costs twice the error of off). Returns the LOD (colours dropped) and the stage report."""

def atlas(
    mesh: Mesh, *, resolution: int = 2048, padding: int = 8, force: bool = False, max_chart_angle: float = 70.0
) -> Tuple[Mesh, _Report]:
    """`lodbake uv`: charts packed into [0, 1]^2 for a `resolution`^2 texture with `padding` empty
    texels (< resolution / 4) between charts; max_chart_angle in degrees, in (0, 90). A mesh with UVs
    passes through unless force."""

def tangents(mesh: Mesh, *, mode: str = "mikktspace") -> Tuple[Mesh, _Report]:
    """`lodbake tangents`: mode "mikktspace" (what glTF viewers decode with) or "per-vertex"; vertices
    split where frames differ; normals computed when absent. The mesh needs UVs."""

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
) -> Tuple[Dict[str, Any], _Report]:
    """`lodbake bake`: maps["normal"] (size, size, 3) uint8|uint16, maps["height"] (size, size) uint16,
    maps["height_range"] (min, max) object units; and the bake report. size in texels (1..16384),
    samples rays per texel (1..256), cage / max_distance in object units (None: measured, the cage per chart), padding in
    texels, bits 8 or 16, green "+y" or "-y"; a tqdm bar when tqdm is installed unless progress=False."""

def render(
    mesh: Mesh,
    maps: Optional[Dict[str, Any]] = None,
    *,
    shading: Optional[str] = None,
    view: Tuple[float, float] = (30.0, 20.0),
    size: int = 1024,
    msaa: int = 4,
    light: Tuple[float, float, float] = (-0.4, 0.5, 1.0),
    shininess: float = 32.0,
    normal_space: str = "tangent",
    frame: Optional[Mesh] = None,
) -> npt.NDArray[np.uint8]:
    """`lodbake render`: (size, size, 4) uint8 sRGB, alpha 0 on the background. maps as bake returns
    them. shading: flat, gouraud, phong, normal-map, bump (default normal-map with a normal map, else
    phong). view: (azimuth, elevation) degrees of the orbit camera (azimuth 0 looks from +Z). light:
    direction towards the light in camera space. frame: the mesh whose bounding box frames the camera
    (pass the original when rendering its LOD). RuntimeError when no GPU adapter (or lavapipe) exists."""

def compare_images(
    reference: _MetricImage, test: _MetricImage, *, pixels_per_degree: float = 67.0, heatmap: bool = False
) -> _Report:
    """`lodbake compare`: psnr_db (inf when identical), ssim, flip_mean, flip_p95, flip_max,
    foreground_pixels, width, height over the pixels with alpha > 0 in either image; "heatmap" (h, w, 3)
    uint8 with heatmap=True. Images (h, w, 3|4) uint8, or float32 in [0, 1] (rounded to 8 bits)."""

def flip(reference: _MetricImage, test: _MetricImage, *, pixels_per_degree: float = 67.0) -> float:
    """Mean FLIP error in [0, 1] (0 = identical) at `pixels_per_degree` of visual angle."""

def ssim(reference: _MetricImage, test: _MetricImage) -> float:
    """Mean SSIM of luma in [-1, 1] (1 = identical)."""

def geometric_error(reference: Mesh, test: Mesh, *, samples: int = 200000, seed: int = ...) -> _Report:
    """`lodbake compare --meshes`: Metro error (Hausdorff, mean, RMS; object units and `_rel` to the
    reference's diagonal; normal angles in degrees), `samples` points per surface, fixed seed."""

def encode_png(image: _Image) -> bytes:
    """PNG bytes of an (h, w), (h, w, 3) or (h, w, 4) uint8 / uint16 image, as the CLI encodes them."""

def load_image(path: _Path) -> _Image:
    """An image file as an array of its own sample type (uint8 or uint16)."""

def demo(
    output: _Path = "out/demo",
    *,
    input: Optional[_Path] = None,
    target: int = 500,
    size: int = 2048,
    samples: int = 4,
    render_size: int = 512,
) -> _Report:
    """`lodbake demo` (runs the binary: $LODBAKE_BIN or PATH; NotImplementedError without one)."""

def run(recipe: _Path) -> _Report:
    """`lodbake run RECIPE` (runs the binary: $LODBAKE_BIN or PATH; NotImplementedError without one)."""
