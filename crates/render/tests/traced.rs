//! `trace_phong` against the raster it stands in for: the same mesh, views and options drawn both ways.
//!
//! Runs on any adapter, lavapipe included; without one it skips with a message, except in CI (`CI`
//! set), where it fails.

mod support;

use image::RgbaImage;
use lodbake_bake::BakeTracer;
use lodbake_mesh::{Aabb, Mesh};
use lodbake_procedural::BumpySphere;
use lodbake_render::{
    Material, RenderError, RenderOptions, Renderer, Shading, SrgbArithmetic, View, trace_phong,
};
use support::{options, renderer};

/// Per image: over pixels both cover fully, the mean absolute difference of the colour channels (0-255
/// units) and the fraction of pixels with a channel more than 8 levels off (where the raster's snapping
/// of vertices to its sub-pixel grid turns which of several triangles a sample sees); and the pixels
/// whose coverage (alpha) differs by more than a quarter.
fn differences(raster: &RgbaImage, traced: &RgbaImage) -> (f64, f64, usize) {
    let (mut sum, mut pixels, mut far_off, mut coverage) = (0.0, 0usize, 0usize, 0usize);
    for (a, b) in raster.pixels().zip(traced.pixels()) {
        if a[3].abs_diff(b[3]) > 64 {
            coverage += 1;
        }
        if a[3] == 255 && b[3] == 255 {
            let channels = [0, 1, 2].map(|c| a[c].abs_diff(b[c]));
            sum += channels.iter().map(|&d| d as f64).sum::<f64>() / 3.0;
            far_off += usize::from(channels.iter().any(|&d| d > 8));
            pixels += 1;
        }
    }
    (sum / pixels.max(1) as f64, far_off as f64 / pixels.max(1) as f64, coverage)
}

/// `differences` of the raster and the traced render from each of 4 orbit views.
fn compare(renderer: &Renderer, mesh: &Mesh, size: u32, srgb: SrgbArithmetic) -> Vec<(f64, f64, usize)> {
    let tracer = BakeTracer::build(mesh).unwrap();
    let gpu = renderer.upload_mesh(mesh).unwrap();
    let material = renderer.upload_material(&Material::default()).unwrap();
    View::orbits(mesh.bounds(), 4, 30.0, 20.0)
        .into_iter()
        .map(|view| {
            let o = options(Shading::Phong, view, size);
            let raster = renderer.render(&gpu, &material, &o).unwrap();
            differences(&raster, &trace_phong(&tracer, &o, srgb).unwrap())
        })
        .collect()
}

#[test]
fn traced_phong_renders_match_the_raster() {
    let Some(renderer) = renderer() else { return };
    // Some four triangles to a pixel: the regime the pipeline traces in (and 2x the 512^2 demo's).
    let mesh = BumpySphere::default().mesh(300_000);
    let srgb = renderer.srgb_arithmetic();
    let found = compare(&renderer, &mesh, 256, srgb);
    for (view, (mean, far_off, coverage)) in found.into_iter().enumerate() {
        assert!(mean < 0.1, "view {view}: mean difference {mean} levels");
        assert!(far_off < 0.001, "view {view}: {far_off} of the pixels more than 8 levels off");
        assert_eq!(coverage, 0, "view {view}: {coverage} pixels covered differently");
    }
    if srgb == SrgbArithmetic::Llvmpipe {
        // The standard's arithmetic leaves lavapipe's approximations between the two: that is what
        // closes the gap.
        for (view, (mean, _, _)) in
            compare(&renderer, &mesh, 256, SrgbArithmetic::Exact).into_iter().enumerate()
        {
            assert!(mean > 0.2, "view {view}: mean difference {mean} levels with exact sRGB");
        }
    }
}

#[test]
fn traced_renders_refuse_what_they_do_not_draw() {
    let mesh = BumpySphere::default().mesh(2_000);
    let tracer = BakeTracer::build(&mesh).unwrap();
    let view =
        View::orbit(Aabb { min: lodbake_mesh::Vec3::splat(-1.0), max: lodbake_mesh::Vec3::ONE }, 0.0, 0.0);
    let gouraud = RenderOptions { shading: Shading::Gouraud, ..options(Shading::Phong, view, 32) };
    assert!(matches!(trace_phong(&tracer, &gouraud, SrgbArithmetic::Exact), Err(RenderError::BadInput(_))));
    let msaa8 = RenderOptions { msaa: 8, ..options(Shading::Phong, view, 32) };
    assert!(matches!(trace_phong(&tracer, &msaa8, SrgbArithmetic::Exact), Err(RenderError::BadInput(_))));
}
