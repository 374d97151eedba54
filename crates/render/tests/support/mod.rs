//! Helpers shared by the GPU tests: the renderer (or a skip outside CI), analytic surfaces with their
//! meshes, and the per-pixel comparison with a CPU reference.

#![allow(dead_code)] // each test file uses its own subset

use image::{DynamicImage, ImageBuffer, Rgb, RgbaImage};
use lodbake_mesh::{Mesh, Vec2, Vec3, Vec4};
use lodbake_render::{RenderOptions, Renderer, Shading, View, linear_to_srgb8};

pub fn renderer() -> Option<Renderer> {
    match Renderer::new() {
        Ok(r) => Some(r),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI must render: {e}"),
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

pub fn options(shading: Shading, view: View, size: u32) -> RenderOptions {
    RenderOptions { shading, width: size, height: size, ..RenderOptions::new(view) }
}

/// What a camera ray sees of the exact surface: point and unit normal.
pub type Hit = Option<(Vec3, Vec3)>;

/// Compares every pixel where `surface` is hit and `interior` holds (away from edges and silhouettes)
/// with the CPU shading `shade(point, normal)`. Returns (compared pixels, largest channel difference).
pub fn compare_with_reference(
    image: &RgbaImage,
    o: &RenderOptions,
    surface: impl Fn(Vec3, Vec3) -> Hit,
    interior: impl Fn(u32, u32, Vec3, Vec3) -> bool,
    shade: impl Fn(Vec3, Vec3) -> Vec3,
) -> (usize, i32) {
    let (mut compared, mut worst) = (0, 0);
    for (x, y, pixel) in image.enumerate_pixels() {
        let (origin, dir) = o.view.pixel_ray(x, y, o.width, o.height);
        let Some((point, normal)) = surface(origin, dir) else { continue };
        if !interior(x, y, point, normal) {
            continue;
        }
        let expected = linear_to_srgb8(shade(point, normal));
        assert_eq!(pixel[3], 255, "pixel ({x}, {y}) is foreground");
        for c in 0..3 {
            worst = worst.max((pixel[c] as i32 - expected[c] as i32).abs());
        }
        compared += 1;
    }
    (compared, worst)
}

/// The unit sphere, `segments` around +Y and `rings` from the top: analytic normals, glTF UVs (u along
/// increasing longitude, which moves right on the front; v from the north pole down) and tangents along
/// +u with w = +1 (B = cross(N, T) points north, the image's top).
pub fn uv_sphere(segments: u32, rings: u32) -> Mesh {
    let mut m = Mesh::default();
    let (mut normals, mut uvs, mut tangents) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=rings {
        for i in 0..=segments {
            let (u, v) = (i as f32 / segments as f32, j as f32 / rings as f32);
            let (theta, phi) = (std::f32::consts::PI * v, std::f32::consts::TAU * u);
            let p = Vec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos());
            m.positions.push(p);
            normals.push(p);
            uvs.push(Vec2::new(u, v));
            tangents.push(Vec4::new(phi.cos(), 0.0, -phi.sin(), 1.0));
        }
    }
    let row = segments + 1;
    for j in 0..rings {
        for i in 0..segments {
            let (a, b, c, d) = (j * row + i, (j + 1) * row + i, j * row + i + 1, (j + 1) * row + i + 1);
            m.indices.extend([a, b, c, c, b, d]);
        }
    }
    m.normals = Some(normals);
    m.uvs = Some(uvs);
    m.tangents = Some(tangents);
    m
}

pub fn hit_sphere(origin: Vec3, dir: Vec3) -> Hit {
    let b = origin.dot(dir);
    let disc = b * b - (origin.length_squared() - 1.0);
    (disc >= 0.0).then(|| {
        let p = origin + (-b - disc.sqrt()) * dir;
        (p, p.normalize())
    })
}

/// A 16-bit normal map of one normal everywhere (16 bits: 0.5 encodes within 1e-5 of 0).
pub fn constant_normal_map(n: Vec3) -> DynamicImage {
    let e = (n * 0.5 + 0.5) * 65535.0;
    let texel = Rgb([e.x.round() as u16, e.y.round() as u16, e.z.round() as u16]);
    DynamicImage::ImageRgb16(ImageBuffer::from_pixel(8, 8, texel))
}

/// The quad [-1, 1]^2 at z = 0 facing +Z. Regular UVs: u = (x + 1) / 2, v = (1 - y) / 2 (image top at +Y),
/// so T = +X, B = +Y = cross(N, T), w = +1. Mirrored: u = (1 - x) / 2, so T = -X while B stays +Y:
/// w = -1.
pub fn quad(mirrored: bool) -> Mesh {
    let positions = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    let sign = if mirrored { -1.0 } else { 1.0 };
    let uvs = positions.iter().map(|p| Vec2::new((1.0 + sign * p.x) / 2.0, (1.0 - p.y) / 2.0)).collect();
    let mut m = Mesh::new(positions, vec![0, 1, 2, 0, 2, 3]);
    m.normals = Some(vec![Vec3::Z; 4]);
    m.uvs = Some(uvs);
    m.tangents = Some(vec![Vec4::new(sign, 0.0, 0.0, sign); 4]);
    m
}

pub fn hit_plane(origin: Vec3, dir: Vec3) -> Hit {
    let t = -origin.z / dir.z;
    let p = origin + t * dir;
    (t > 0.0 && p.x.abs() < 1.0 && p.y.abs() < 1.0).then_some((p, Vec3::Z))
}

/// Inside the quad by more than a few pixels' worth.
pub fn inside_quad(_: u32, _: u32, p: Vec3, _: Vec3) -> bool {
    p.x.abs() < 0.93 && p.y.abs() < 0.93
}
