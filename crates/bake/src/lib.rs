//! lodbake-bake: normal and height maps from a high-poly mesh, baked into a low-poly mesh's UV space.
//!
//! In: the high mesh (positions; normals are computed when absent), the low mesh with UVs, normals and
//! tangents (docs/CONVENTIONS.md: glTF UVs, B = w * cross(N, T)), and [`BakeOptions`]. Out
//! ([`bake_maps`] -> [`BakeOutput`]): a tangent- or object-space normal map (rgb = n * 0.5 + 0.5, 8 or 16
//! bits, +Y or -Y green), a 16-bit height map with its range in object units, the per-texel coverage and
//! a [`BakeReport`] of counts and timings. Progress goes to the caller's [`Progress`].
//!
//! How: an obvhs binary BVH (PLOC) over the high triangles, collapsed to 4-wide nodes; every low
//! triangle rasterised conservatively in UV space; per covered texel, stratified jittered samples, each
//! a ray from the cage along the interpolated low normal towards the surface; the hit's interpolated
//! high normal taken into the sample's (T, B, N) frame, averaged and renormalised per texel; empty
//! texels near charts dilated from the nearest covered one. Tiles of 16 x 16 texels run in parallel on rayon; results never depend on the thread count.
//!
//! Material baking ([`bake_maps_with_material`]): the same rays find the high point's material through
//! a caller's [`HighMaterial`] (its textures sampled at the hit's texture coordinates), averaged into
//! base-colour, ORM (occlusion, roughness, metallic) and emissive maps, and the high's own normal map
//! taken into the normal map ([`SceneMaterial`] reads a glTF scene's materials that way); ambient occlusion of the high geometry (cosine-weighted hemisphere rays at
//! each hit) goes into the ORM map's red channel. A multi-material high becomes one set of maps.
//!
//! For comparing tracers: [`primary_rays`] gives the rays a bake casts first (as [`Rays`]), and
//! [`BakeTracer`] casts any rays through the bake's BVH. Built once, it also serves several bakes of one
//! high mesh ([`bake_maps_traced`]).

mod ambient;
mod bake;
mod bvh4;
mod coverage;
mod dilate;
mod distances;
mod encode;
mod error;
mod material;
mod options;
mod progress;
mod report;
mod sampling;
mod scene_material;
mod surface;
mod texels;
mod tracer;

pub use bake::{
    BakeOutput, BakeTracer, RayWalk, Rays, TracedHit, bake_maps, bake_maps_traced, bake_maps_with_material,
    primary_rays,
};
pub use encode::decode_normal;
pub use error::{BakeError, Which};
pub use material::{HighHit, HighMaterial, MaterialSample, perturbed_normal};
pub use options::{BakeOptions, Bits, Green, MAX_AO_RAYS, MAX_SAMPLES, MAX_SIZE, MapSet, Space};
pub use progress::{NoProgress, Progress};
pub use report::{BakeReport, BakeTimings, ChartMisses};
pub use scene_material::SceneMaterial;
pub use surface::SurfacePoint;
pub use texels::{TexelCoverage, texel_centre_points};
