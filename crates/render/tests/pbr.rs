//! `Shading::Pbr` against a CPU reference of glTF 2.0's metallic-roughness BRDF, written here from the
//! specification's appendix B (its `G / (4 |N.L| |N.V|)` form, where the shader uses the simplified
//! visibility term), with the same camera rays intersected with the exact surfaces; and each material
//! input (textures, UV sets, KHR_texture_transform, vertex colours, alpha mask, double-sided, emission,
//! generated tangents, several draws) checked where its effect is known.
//!
//! Like `shading.rs`, these skip without an adapter except in CI.

mod support;

use glam::{Mat4, Vec2, Vec3, Vec4};
use image::{DynamicImage, Rgba, RgbaImage};
use lodbake_render::{
    AlphaMode, Draw, GpuPbrMaterial, GpuPbrMesh, MagFilter, MinFilter, PbrMaterial, PbrMesh, RenderError,
    RenderOptions, Renderer, Sampler, Shading, TextureRef, TextureTransform, View, Wrap, linear_to_srgb8,
    srgb_to_linear,
};
use std::f32::consts::PI;
use support::{
    Hit, compare_with_reference, constant_normal_map, hit_plane, hit_sphere, options, quad, renderer,
    uv_sphere,
};

/// What the material gives the BRDF at one point.
#[derive(Clone, Copy)]
struct Surface {
    base: Vec3,
    metallic: f32,
    roughness: f32,
    occlusion: f32,
    emissive: Vec3,
}

impl Surface {
    fn new(base: Vec3, metallic: f32, roughness: f32) -> Surface {
        Surface { base, metallic, roughness, occlusion: 1.0, emissive: Vec3::ZERO }
    }
}

/// glTF 2.0 appendix B, term by term: Schlick's Fresnel, Trowbridge-Reitz D, the separable Smith-GGX G,
/// `f = (1 - F) c_diff / pi + F D G / (4 |N.L| |N.V|)`, under a white light of irradiance pi from `l`,
/// plus the documented ambient `ambient * (c_diff + F0) * occlusion` and the emission.
fn gltf_brdf(n: Vec3, l: Vec3, v: Vec3, s: Surface, ambient: Vec3) -> Vec3 {
    let black = Vec3::ZERO;
    let c_diff = s.base.lerp(black, s.metallic);
    let f0 = Vec3::splat(0.04).lerp(s.base, s.metallic);
    let alpha = s.roughness * s.roughness;
    let a2 = alpha * alpha;
    let h = (l + v).normalize();
    let (n_l, n_v, n_h, v_h) = (n.dot(l), n.dot(v), n.dot(h), v.dot(h));
    let heaviside = |x: f32| if x > 0.0 { 1.0 } else { 0.0 };
    let fresnel = f0 + (Vec3::ONE - f0) * (1.0 - v_h.abs()).powi(5);
    let d = a2 * heaviside(n_h) / (PI * (n_h * n_h * (a2 - 1.0) + 1.0).powi(2));
    let g1 = |n_x: f32, h_x: f32| {
        2.0 * n_x.abs() * heaviside(h_x) / (n_x.abs() + (a2 + (1.0 - a2) * n_x * n_x).sqrt())
    };
    let g = g1(n_l, h.dot(l)) * g1(n_v, v_h);
    let specular = fresnel * d * g / (4.0 * n_l.abs() * n_v.abs());
    let diffuse = (Vec3::ONE - fresnel) * c_diff / PI;
    let direct = if n_l > 0.0 { PI * (diffuse + specular) * n_l } else { black };
    direct + ambient * (c_diff + f0) * s.occlusion + s.emissive
}

/// Without MSAA: the reference is evaluated at the pixel centre, and a sharp highlight averaged over the
/// pixel's four samples is visibly dimmer than its centre.
fn pbr_options(view: View, size: u32) -> RenderOptions {
    RenderOptions { msaa: 1, ..options(Shading::Pbr, view, size) }
}

/// The shading of `surface(point)` at every point, with the options' light, eye and ambient.
fn reference<'a>(
    o: &'a RenderOptions,
    surface: impl Fn(Vec3) -> Surface + 'a,
) -> impl Fn(Vec3, Vec3) -> Vec3 + 'a {
    let l = o.world_light_dir();
    move |p, n| gltf_brdf(n, l, (o.view.eye - p).normalize(), surface(p), o.colours.ambient)
}

fn upload(renderer: &Renderer, mesh: &PbrMesh, material: &PbrMaterial) -> (GpuPbrMesh, GpuPbrMaterial) {
    let gpu_mesh = renderer.upload_pbr_mesh(mesh, material).unwrap();
    let gpu_material = renderer.upload_pbr_materials(&[*material]).unwrap().pop().unwrap();
    (gpu_mesh, gpu_material)
}

/// Uploads and renders one primitive with one material, untransformed.
fn render_one(renderer: &Renderer, mesh: &PbrMesh, material: &PbrMaterial, o: &RenderOptions) -> RgbaImage {
    let (gpu_mesh, gpu_material) = upload(renderer, mesh, material);
    let draw = Draw { mesh: &gpu_mesh, material: &gpu_material, transform: Mat4::IDENTITY };
    renderer.render_scene(&[draw], o).unwrap()
}

/// Away from the sphere's silhouette (the surface turned more than 73 degrees from the eye).
fn facing(o: &RenderOptions) -> impl Fn(u32, u32, Vec3, Vec3) -> bool + '_ {
    move |_, _, p: Vec3, n: Vec3| n.dot((o.view.eye - p).normalize()) > 0.3
}

fn srgb(c: Vec3) -> Vec3 {
    c.to_array().map(srgb_to_linear).into()
}

/// A texture of `width` x `height` texels, each its own colour (r = 40 + 50 column, g = 40 + 50 row).
fn numbered_texture(width: u32, height: u32) -> DynamicImage {
    DynamicImage::ImageRgba8(RgbaImage::from_fn(width, height, |x, y| {
        Rgba([40 + 50 * x as u8, 40 + 50 * y as u8, 120, 255])
    }))
}

/// The texel of [`numbered_texture`] at `uv` as a nearest, repeating sampler reads it, if `uv` is not
/// within a fifth of a texel of a texel border (where the pixel may straddle two).
fn numbered_texel(uv: Vec2, width: u32, height: u32) -> Option<Vec3> {
    let t = uv * Vec2::new(width as f32, height as f32);
    let f = t - t.floor();
    if f.min_element() < 0.2 || f.max_element() > 0.8 {
        return None;
    }
    let (x, y) = (t.x.floor().rem_euclid(width as f32), t.y.floor().rem_euclid(height as f32));
    Some(srgb(Vec3::new(40.0 + 50.0 * x, 40.0 + 50.0 * y, 120.0) / 255.0))
}

const NEAREST: Sampler = Sampler {
    wrap_s: Wrap::Repeat,
    wrap_t: Wrap::Repeat,
    mag_filter: Some(MagFilter::Nearest),
    min_filter: Some(MinFilter::Nearest),
};

fn texture(image: &DynamicImage) -> TextureRef<'_> {
    TextureRef { image, sampler: NEAREST, tex_coord: 0, transform: None }
}

/// The quad's UV at a point of it (see `support::quad`).
fn quad_uv(p: Vec3) -> Vec2 {
    Vec2::new((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0)
}

/// Compares the pixels of `image` inside the quad where `expected(point)` says what they are (linear RGB).
fn compare_on_quad(
    image: &RgbaImage,
    o: &RenderOptions,
    expected: impl Fn(Vec3) -> Option<Vec3>,
) -> (usize, i32) {
    let hit = |origin, dir| hit_plane(origin, dir).filter(|(p, _)| expected(*p).is_some());
    let inside = |_, _, p: Vec3, _| p.x.abs() < 0.95 && p.y.abs() < 0.95;
    compare_with_reference(image, o, hit, inside, |p, _| expected(p).expect("filtered by hit"))
}

/// A material that shows its emission and nothing else: black metal reflects nothing (F0 = 0; Schlick's
/// grazing term is below 1e-6 at these angles) and has no diffuse colour.
fn emissive_only(emissive: TextureRef) -> PbrMaterial {
    PbrMaterial {
        base_colour_factor: Vec4::new(0.0, 0.0, 0.0, 1.0),
        metallic_factor: 1.0,
        emissive_factor: Vec3::ONE,
        emissive_texture: Some(emissive),
        ..PbrMaterial::default()
    }
}

// ---------- the BRDF ----------

#[test]
fn sphere_matches_the_gltf_brdf_for_several_metals_and_roughnesses() {
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(256, 128);
    let o = pbr_options(View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let cases = [
        (Vec3::new(0.8, 0.3, 0.2), 0.0, 0.5),
        (Vec3::new(0.9, 0.7, 0.3), 1.0, 0.3),
        (Vec3::new(0.2, 0.5, 0.9), 0.5, 0.8),
        (Vec3::ONE, 0.0, 1.0),
        (Vec3::splat(0.6), 1.0, 0.6),
        (Vec3::new(0.1, 0.8, 0.1), 0.0, 0.25),
    ];
    for (base, metallic, roughness) in cases {
        let material = PbrMaterial {
            base_colour_factor: base.extend(1.0),
            metallic_factor: metallic,
            roughness_factor: roughness,
            ..PbrMaterial::default()
        };
        let image = render_one(&renderer, &PbrMesh::new(&mesh), &material, &o);
        let shade = reference(&o, |_| Surface::new(base, metallic, roughness));
        let (compared, worst) = compare_with_reference(&image, &o, hit_sphere, facing(&o), shade);
        assert!(compared > 3000, "only {compared} pixels compared");
        assert!(worst <= 3, "base {base}, metallic {metallic}, roughness {roughness}: {worst}/255 off");
    }
}

#[test]
fn metallic_roughness_and_occlusion_textures_scale_their_factors() {
    // Metalness in blue, roughness in green (0.6 = 153/255), occlusion in red (128/255) at strength 0.5.
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(256, 128);
    let o = pbr_options(View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let mr = DynamicImage::ImageRgba8(RgbaImage::from_pixel(4, 4, Rgba([0, 153, 255, 255])));
    let ao = DynamicImage::ImageRgba8(RgbaImage::from_pixel(4, 4, Rgba([128, 0, 0, 255])));
    let base = Vec3::new(0.9, 0.6, 0.4);
    let material = PbrMaterial {
        base_colour_factor: base.extend(1.0),
        metallic_factor: 0.8,
        roughness_factor: 1.0,
        metallic_roughness_texture: Some(texture(&mr)),
        occlusion_texture: Some(texture(&ao)),
        occlusion_strength: 0.5,
        ..PbrMaterial::default()
    };
    // Bright ambient, so that the occlusion shows.
    let mut o = o;
    o.colours.ambient = Vec3::splat(0.5);
    let image = render_one(&renderer, &PbrMesh::new(&mesh), &material, &o);
    let occlusion = 1.0 + 0.5 * (128.0 / 255.0 - 1.0);
    let shade = reference(&o, |_| Surface { occlusion, ..Surface::new(base, 0.8, 0.6) });
    let (compared, worst) = compare_with_reference(&image, &o, hit_sphere, facing(&o), shade);
    assert!(compared > 3000 && worst <= 3, "{compared} pixels, {worst}/255 off");
}

#[test]
fn emission_adds_to_the_lit_colour() {
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(256, 128);
    let o = pbr_options(View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let (base, emissive) = (Vec3::new(0.3, 0.3, 0.5), Vec3::new(0.25, 0.1, 0.0));
    let material = PbrMaterial {
        base_colour_factor: base.extend(1.0),
        metallic_factor: 0.0,
        roughness_factor: 0.7,
        emissive_factor: emissive,
        ..PbrMaterial::default()
    };
    let image = render_one(&renderer, &PbrMesh::new(&mesh), &material, &o);
    let shade = reference(&o, |_| Surface { emissive, ..Surface::new(base, 0.0, 0.7) });
    let (compared, worst) = compare_with_reference(&image, &o, hit_sphere, facing(&o), shade);
    assert!(compared > 3000 && worst <= 3, "{compared} pixels, {worst}/255 off");
    // The light's far side shows the emission over the ambient only.
    let dark = pbr_options(o.view, 128);
    let dark = RenderOptions { light_dir: Vec3::new(0.0, 0.0, -1.0), ..dark };
    let image = render_one(&renderer, &PbrMesh::new(&mesh), &material, &dark);
    let centre = image.get_pixel(64, 64);
    let expected = linear_to_srgb8(dark.colours.ambient * (base + Vec3::splat(0.04)) + emissive);
    assert!((0..3).all(|c| (centre[c] as i32 - expected[c] as i32).abs() <= 2), "{centre:?} vs {expected:?}");
}

// ---------- textures and UVs ----------

#[test]
fn base_colour_texture_is_srgb_with_its_origin_at_the_top_left() {
    // A 4x4 texture of distinct texels on the quad seen from the front: texel (i, j) (row 0 at the top of
    // the image) covers u in [i/4, (i+1)/4], v in [j/4, (j+1)/4], v = 0 at the quad's top (+Y).
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 0.0, 0.0), 96);
    let tex = numbered_texture(4, 4);
    let material = PbrMaterial {
        base_colour_texture: Some(texture(&tex)),
        metallic_factor: 0.0,
        roughness_factor: 0.9,
        ..PbrMaterial::default()
    };
    let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &material, &o);
    let shade =
        reference(&o, |p| Surface::new(numbered_texel(quad_uv(p), 4, 4).unwrap_or(Vec3::ZERO), 0.0, 0.9));
    let (compared, worst) =
        compare_on_quad(&image, &o, |p| numbered_texel(quad_uv(p), 4, 4).map(|_| shade(p, Vec3::Z)));
    assert!(compared > 1000 && worst <= 2, "{compared} pixels, {worst}/255 off");
    // The top-left of the image is texel (0, 0): red 40, the smallest; bottom-right texel (3, 3).
    let near = |x, y| *image.get_pixel(x, y);
    assert!(near(20, 20)[0] < near(76, 20)[0] && near(20, 20)[1] < near(20, 76)[1]);
}

#[test]
fn texture_transform_moves_texels_where_the_extension_says() {
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 0.0, 0.0), 96);
    let tex = numbered_texture(4, 4);
    let transforms = [
        // The extension's example: the image's lower-left quadrant, turned clockwise by 90 degrees.
        TextureTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: PI / 2.0,
            scale: Vec2::splat(0.5),
            tex_coord: None,
        },
        // TextureTransformTest's "All" quad (repeat wrapping here).
        TextureTransform {
            offset: Vec2::new(-0.2, -0.1),
            rotation: 0.3,
            scale: Vec2::splat(1.5),
            tex_coord: None,
        },
        TextureTransform { offset: Vec2::new(0.5, 0.0), ..TextureTransform::default() },
    ];
    for transform in transforms {
        let emissive = TextureRef { transform: Some(transform), ..texture(&tex) };
        let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &emissive_only(emissive), &o);
        let (compared, worst) =
            compare_on_quad(&image, &o, |p| numbered_texel(transform.apply(quad_uv(p)), 4, 4));
        assert!(compared > 1000 && worst <= 2, "{transform:?}: {compared} pixels, {worst}/255 off");
    }
    // The example pinned on one pixel: the quad's top-left shows the image's bottom-left texel (0, 3).
    let example = TextureRef { transform: Some(transforms[0]), ..texture(&tex) };
    let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &emissive_only(example), &o);
    assert_eq!(image.get_pixel(22, 22).0, [40, 190, 120, 255]);
}

#[test]
fn tex_coord_selects_the_uv_set() {
    // TEXCOORD_1 mirrors u: a texture reading set 1 appears mirrored, one reading set 0 does not.
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 0.0, 0.0), 96);
    let tex = numbered_texture(4, 4);
    let mesh = quad(false);
    let uvs1: Vec<Vec2> = mesh.uvs.as_ref().unwrap().iter().map(|uv| Vec2::new(1.0 - uv.x, uv.y)).collect();
    let with_uv1 = PbrMesh { uvs1: Some(&uvs1), ..PbrMesh::new(&mesh) };
    for set in [0, 1] {
        let emissive = TextureRef { tex_coord: set, ..texture(&tex) };
        let image = render_one(&renderer, &with_uv1, &emissive_only(emissive), &o);
        let uv = |p: Vec3| if set == 0 { quad_uv(p) } else { Vec2::new(1.0 - quad_uv(p).x, quad_uv(p).y) };
        let (compared, worst) = compare_on_quad(&image, &o, |p| numbered_texel(uv(p), 4, 4));
        assert!(compared > 1000 && worst <= 2, "set {set}: {compared} pixels, {worst}/255 off");
    }
    let emissive = TextureRef { tex_coord: 1, ..texture(&tex) };
    let err = renderer.upload_pbr_mesh(&PbrMesh::new(&mesh), &emissive_only(emissive)).err().unwrap();
    assert!(err.to_string().contains("TEXCOORD_1"), "{err}");
}

#[test]
fn vertex_colour_multiplies_the_base_colour() {
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(256, 128);
    let o = pbr_options(View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let (factor, colour) = (Vec3::new(0.9, 0.5, 0.8), Vec3::new(0.5, 1.0, 0.25));
    let colours = vec![colour.extend(1.0); mesh.vertex_count()];
    let material = PbrMaterial {
        base_colour_factor: factor.extend(1.0),
        metallic_factor: 0.0,
        ..PbrMaterial::default()
    };
    let image =
        render_one(&renderer, &PbrMesh { colours: Some(&colours), ..PbrMesh::new(&mesh) }, &material, &o);
    let shade = reference(&o, |_| Surface::new(factor * colour, 0.0, 1.0));
    let (compared, worst) = compare_with_reference(&image, &o, hit_sphere, facing(&o), shade);
    assert!(compared > 3000 && worst <= 3, "{compared} pixels, {worst}/255 off");
}

// ---------- alpha and sides ----------

#[test]
fn alpha_mask_discards_below_the_cutoff_and_blend_keeps_the_coverage() {
    // Left texel alpha 0.25, right 0.75: with cutoff 0.5 the left half of the quad is background.
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 0.0, 0.0), 64);
    let tex = DynamicImage::ImageRgba8(RgbaImage::from_fn(2, 1, |x, _| {
        Rgba([200, 200, 200, [64, 191][x as usize]])
    }));
    for (mode, left, right) in
        [(AlphaMode::Mask, 0, 255), (AlphaMode::Opaque, 255, 255), (AlphaMode::Blend, 64, 191)]
    {
        let material = PbrMaterial {
            base_colour_texture: Some(texture(&tex)),
            alpha_mode: mode,
            alpha_cutoff: 0.5,
            ..PbrMaterial::default()
        };
        let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &material, &o);
        for (x, expected) in [(18, left), (46, right)] {
            let alpha = image.get_pixel(x, 32)[3] as i32;
            assert!((alpha - expected).abs() <= 1, "{mode:?}: alpha {alpha} at x = {x}, expected {expected}");
        }
    }
}

#[test]
fn double_sided_draws_the_back_face_lit_from_behind_and_single_sided_culls_it() {
    let Some(renderer) = renderer() else { return };
    // From behind the quad (it faces +Z, the camera looks from -Z).
    let o = pbr_options(View::orbit(quad(false).bounds(), 180.0, 10.0), 64);
    let base = Vec3::new(0.7, 0.4, 0.2);
    let single =
        PbrMaterial { base_colour_factor: base.extend(1.0), metallic_factor: 0.0, ..PbrMaterial::default() };
    let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &single, &o);
    assert!(image.pixels().all(|p| p[3] == 0), "a single-sided back face was drawn");
    let double = PbrMaterial { double_sided: true, ..single };
    let image = render_one(&renderer, &PbrMesh::new(&quad(false)), &double, &o);
    let back = |origin, dir| hit_plane(origin, dir).map(|(p, _)| (p, -Vec3::Z));
    let inside = |_, _, p: Vec3, _| p.x.abs() < 0.93 && p.y.abs() < 0.93;
    let (compared, worst) =
        compare_with_reference(&image, &o, back, inside, reference(&o, |_| Surface::new(base, 0.0, 1.0)));
    assert!(compared > 1000 && worst <= 2, "{compared} pixels, {worst}/255 off");
}

// ---------- normal maps ----------

#[test]
fn normal_map_without_tangents_gets_mikktspace_tangents() {
    // The quad without TANGENT, its normal map tilted along v and along u, with regular and mirrored UVs:
    // generated tangents must turn each tilt the way the explicit tangents of support::quad do.
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 15.0, 10.0), 96);
    let (s, c) = 30f32.to_radians().sin_cos();
    for mirrored in [false, true] {
        let t = if mirrored { -1.0 } else { 1.0 };
        for (tangent_normal, world_normal) in
            [(Vec3::new(s, 0.0, c), Vec3::new(t * s, 0.0, c)), (Vec3::new(0.0, s, c), Vec3::new(0.0, s, c))]
        {
            let map = constant_normal_map(tangent_normal);
            let material = PbrMaterial {
                base_colour_factor: Vec4::new(0.8, 0.8, 0.8, 1.0),
                metallic_factor: 0.0,
                roughness_factor: 0.5,
                normal_texture: Some(TextureRef { sampler: Sampler::default(), ..texture(&map) }),
                ..PbrMaterial::default()
            };
            let mut mesh = quad(mirrored);
            mesh.tangents = None;
            let (gpu_mesh, gpu_material) = upload(&renderer, &PbrMesh::new(&mesh), &material);
            assert!(gpu_mesh.tangents_generated);
            let draw = Draw { mesh: &gpu_mesh, material: &gpu_material, transform: Mat4::IDENTITY };
            let image = renderer.render_scene(&[draw], &o).unwrap();
            let shade = reference(&o, |_| Surface::new(Vec3::splat(0.8), 0.0, 0.5));
            let (compared, worst) =
                compare_with_reference(&image, &o, hit_plane, support::inside_quad, |p, _| {
                    shade(p, world_normal)
                });
            assert!(compared > 3000 && worst <= 3, "mirrored {mirrored}, {tangent_normal}: {worst}/255 off");
        }
    }
}

// ---------- several draws ----------

#[test]
fn draws_have_their_own_material_and_transform() {
    // One sphere mesh drawn twice: shrunk to the left in red, and to the right in blue through a
    // mirroring transform (x scaled by -0.5), which must keep its outside facing out.
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(256, 128);
    let pbr_mesh = PbrMesh::new(&mesh);
    let colours = [Vec3::new(0.8, 0.1, 0.1), Vec3::new(0.1, 0.2, 0.8)];
    let materials: Vec<PbrMaterial> = colours
        .iter()
        .map(|c| PbrMaterial {
            base_colour_factor: c.extend(1.0),
            metallic_factor: 0.0,
            roughness_factor: 0.6,
            ..PbrMaterial::default()
        })
        .collect();
    let gpu_mesh = renderer.upload_pbr_mesh(&pbr_mesh, &materials[0]).unwrap();
    let gpu_materials = renderer.upload_pbr_materials(&materials).unwrap();
    let centres = [Vec3::new(-0.6, 0.0, 0.0), Vec3::new(0.6, 0.0, 0.0)];
    let transforms = [
        Mat4::from_translation(centres[0]) * Mat4::from_scale(Vec3::splat(0.5)),
        Mat4::from_translation(centres[1]) * Mat4::from_scale(Vec3::new(-0.5, 0.5, 0.5)),
    ];
    let draws: Vec<Draw> = (0..2)
        .map(|k| Draw { mesh: &gpu_mesh, material: &gpu_materials[k], transform: transforms[k] })
        .collect();
    let bounds = lodbake_mesh::Aabb { min: Vec3::new(-1.1, -0.5, -0.5), max: Vec3::new(1.1, 0.5, 0.5) };
    let o = pbr_options(View::orbit(bounds, 20.0, 15.0), 128);
    let image = renderer.render_scene(&draws, &o).unwrap();
    for (k, centre) in centres.into_iter().enumerate() {
        let hit = |origin: Vec3, dir: Vec3| -> Hit {
            hit_sphere((origin - centre) / 0.5, dir).map(|(p, n)| (p * 0.5 + centre, n))
        };
        let shade = reference(&o, |_| Surface::new(colours[k], 0.0, 0.6));
        let (compared, worst) = compare_with_reference(&image, &o, hit, facing(&o), shade);
        assert!(compared > 700 && worst <= 3, "sphere {k}: {compared} pixels, {worst}/255 off");
    }
}

#[test]
fn modes_and_draws_that_do_not_match_are_named() {
    let Some(renderer) = renderer() else { return };
    let o = pbr_options(View::orbit(quad(false).bounds(), 0.0, 0.0), 16);
    let err = renderer.render_mesh(&quad(false), &Default::default(), &o).unwrap_err();
    assert!(matches!(err, RenderError::BadInput(_)) && err.to_string().contains("render_scene"), "{err}");
    let err = renderer.render_scene(&[], &RenderOptions { shading: Shading::Phong, ..o }).unwrap_err();
    assert!(err.to_string().contains("Phong"), "{err}");
    // An empty draw list is a background.
    assert!(renderer.render_scene(&[], &o).unwrap().pixels().all(|p| p[3] == 0));
    let colours = vec![Vec4::ONE; 3];
    let err = renderer
        .upload_pbr_mesh(
            &PbrMesh { colours: Some(&colours), ..PbrMesh::new(&quad(false)) },
            &PbrMaterial::default(),
        )
        .err()
        .unwrap();
    assert!(err.to_string().contains("COLOR_0 has 3 entries for 4 vertices"), "{err}");
}
