//! Material baking against ground truth: textured planes baked onto a coarser plane with a rotated
//! atlas (a smooth ramp and a sharp checker), a high normal map of known tilt baked onto its own
//! surface, and ambient occlusion inside an open box against the analytic view factor to its opening.

use glam::{Vec2, Vec3, Vec4};
use lodbake_bake::{
    BakeOptions, BakeOutput, Bits, HighHit, HighMaterial, MapSet, MaterialSample, NoProgress, TexelCoverage,
    bake_maps_with_material, decode_normal, perturbed_normal,
};
use lodbake_mesh::Mesh;

/// The plane y = 0, x and z in [-1, 1], `cells` x `cells` quads, facing +Y, with high UVs
/// u = (x + 1) / 2, v = (z + 1) / 2 and tangents along +X (B = cross(Y, X) = -Z: decreasing v, w = +1).
fn plane(cells: u32) -> Mesh {
    let n = cells + 1;
    let mut positions = Vec::new();
    for k in 0..n {
        for i in 0..n {
            let at = |c: u32| -1.0 + 2.0 * c as f32 / cells as f32;
            positions.push(Vec3::new(at(i), 0.0, at(k)));
        }
    }
    let mut indices = Vec::new();
    for k in 0..cells {
        for i in 0..cells {
            let v = k * n + i;
            indices.extend([v, v + n, v + 1, v + 1, v + n, v + n + 1]);
        }
    }
    let mut mesh = Mesh::new(positions, indices);
    let count = mesh.vertex_count();
    mesh.normals = Some(vec![Vec3::Y; count]);
    mesh.uvs = Some(mesh.positions.iter().map(|p| high_uv(p.x, p.z)).collect());
    mesh.tangents = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); count]);
    mesh
}

fn high_uv(x: f32, z: f32) -> Vec2 {
    Vec2::new(x + 1.0, z + 1.0) * 0.5
}

/// The low plane's atlas: the plane rotated by 30 degrees and scaled into [0, 1]^2.
const ATLAS_ANGLE: f32 = std::f32::consts::FRAC_PI_6;
const ATLAS_SCALE: f32 = 0.35;

/// A 2 x 2-quad plane (8 triangles) with the rotated atlas; tangents along +u, w = +1.
fn rotated_low() -> Mesh {
    let mut low = plane(2);
    let (s, c) = ATLAS_ANGLE.sin_cos();
    low.uvs = Some(
        low.positions
            .iter()
            .map(|p| Vec2::new(p.x * c - p.z * s, p.x * s + p.z * c) * ATLAS_SCALE + 0.5)
            .collect(),
    );
    low.tangents = Some(vec![Vec4::new(c, 0.0, -s, 1.0); low.vertex_count()]);
    low
}

/// Where the centre of texel (i, j) of a `size`^2 map of [`rotated_low`] lies on the high texture.
fn high_uv_of_texel(i: f32, j: f32, size: u32) -> Vec2 {
    let (s, c) = ATLAS_ANGLE.sin_cos();
    let a = ((i + 0.5) / size as f32 - 0.5) / ATLAS_SCALE;
    let b = ((j + 0.5) / size as f32 - 0.5) / ATLAS_SCALE;
    high_uv(c * a + s * b, -s * a + c * b)
}

/// A high material whose base colour is `pattern(uv)` (an sRGB value), the UV interpolated from the
/// high mesh at the hit as a texture lookup would, and whose normal map (if any) is one constant normal.
struct Patterned<'a> {
    high: &'a Mesh,
    pattern: fn(Vec2) -> f32,
    normal_map: Option<Vec3>,
}

impl HighMaterial for Patterned<'_> {
    fn sample(&self, hit: &HighHit) -> MaterialSample {
        let corners = self.high.triangle(hit.triangle as usize).map(|i| i as usize);
        let b = hit.barycentrics;
        let uvs = self.high.uvs.as_ref().unwrap();
        let uv = uvs[corners[0]] * b.x + uvs[corners[1]] * b.y + uvs[corners[2]] * b.z;
        let tangents = self.high.tangents.as_ref().unwrap();
        let tangent = tangents[corners[0]] * b.x + tangents[corners[1]] * b.y + tangents[corners[2]] * b.z;
        let grey = srgb_to_linear((self.pattern)(uv));
        MaterialSample {
            base_color: Vec4::new(grey, grey, grey, 1.0),
            metallic: 0.25,
            roughness: uv.x,
            emissive: Vec3::new(0.0, grey, 0.0),
            normal: self.normal_map.map(|map| perturbed_normal(hit.normal, tangent, map, 1.0)),
            ..MaterialSample::default()
        }
    }
}

fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

fn ramp(uv: Vec2) -> f32 {
    uv.x * 0.8 + uv.y * 0.2
}

fn checker(uv: Vec2) -> f32 {
    (((uv.x * 8.0).floor() + (uv.y * 8.0).floor()) as i32).rem_euclid(2) as f32
}

fn bake(high: &Mesh, material: Option<&dyn HighMaterial>, low: &Mesh, options: &BakeOptions) -> BakeOutput {
    bake_maps_with_material(high, material, low, options, &NoProgress).unwrap()
}

fn colour_options(size: u32) -> BakeOptions {
    BakeOptions {
        size,
        samples: 4,
        maps: MapSet { base_color: true, metallic_roughness: true, emissive: true, ..MapSet::NONE },
        cage: Some(0.01),
        max_distance: Some(0.01),
        ..BakeOptions::default()
    }
}

#[test]
fn a_smooth_ramp_lands_where_the_high_texture_puts_it() {
    let high = plane(16);
    let low = rotated_low();
    let size = 64;
    let material = Patterned { high: &high, pattern: ramp, normal_map: None };
    let out = bake(&high, Some(&material), &low, &colour_options(size));
    let base = out.base_color_map.as_ref().unwrap().as_rgba8().unwrap();
    let orm = out.orm_map.as_ref().unwrap().as_rgb8().unwrap();
    let emissive = out.emissive_map.as_ref().unwrap().as_rgb8().unwrap();
    let mut checked = 0;
    for j in 0..size {
        for i in 0..size {
            if out.coverage[(j * size + i) as usize] != TexelCoverage::Covered {
                continue;
            }
            let uv = high_uv_of_texel(i as f32, j as f32, size);
            if !(uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all()) {
                // Coverage is conservative: a border texel's centre may lie just off the plane.
                continue;
            }
            let expected = (ramp(uv) * 255.0).round() as i32;
            let texel = base.get_pixel(i, j).0;
            assert!((texel[0] as i32 - expected).abs() <= 2, "texel ({i}, {j}): {texel:?} vs {expected}");
            assert_eq!((texel[0], texel[1], texel[3]), (texel[2], texel[2], 255));
            // ORM: unoccluded, roughness = high u (linear), metallic 0.25; emissive green = base colour.
            let [o, r, m] = orm.get_pixel(i, j).0;
            assert_eq!((o, m), (255, 64));
            assert!((r as i32 - (uv.x * 255.0).round() as i32).abs() <= 2, "roughness {r} at u {}", uv.x);
            assert!((emissive.get_pixel(i, j).0[1] as i32 - texel[0] as i32).abs() <= 1);
            checked += 1;
        }
    }
    assert!(checked > size * size / 3, "{checked} covered texels");
}

#[test]
fn a_sharp_checker_keeps_its_edges_within_one_texel() {
    let high = plane(16);
    let low = rotated_low();
    let size = 128;
    let material = Patterned { high: &high, pattern: checker, normal_map: None };
    let out = bake(&high, Some(&material), &low, &colour_options(size));
    let base = out.base_color_map.as_ref().unwrap().as_rgba8().unwrap();
    let (mut mixed, mut pure) = (0, 0);
    for j in 0..size {
        for i in 0..size {
            if out.coverage[(j * size + i) as usize] != TexelCoverage::Covered {
                continue;
            }
            // The pattern over the texel and its neighbours, one texel away.
            let around: Vec<f32> = (-1..=1)
                .flat_map(|dj| (-1..=1).map(move |di| (di, dj)))
                .map(|(di, dj)| {
                    checker(high_uv_of_texel((i as i32 + di) as f32, (j as i32 + dj) as f32, size))
                })
                .collect();
            let value = base.get_pixel(i, j).0[0] as i32;
            if around.iter().all(|&v| v == around[0]) {
                assert!(
                    (value - around[0] as i32 * 255).abs() <= 2,
                    "texel ({i}, {j}) = {value}, {around:?}"
                );
                pure += 1;
            } else if value > 2 && value < 253 {
                mixed += 1;
            }
        }
    }
    // Every blended texel is next to an edge (checked above by elimination); there are many of both.
    assert!(pure > 1000 && mixed > 100, "{pure} pure, {mixed} blended texels");
}

/// The decoded tangent-space normals of the covered texels.
fn covered_normals(out: &BakeOutput) -> Vec<Vec3> {
    let map = out.normal_map.as_ref().unwrap().to_rgb32f();
    map.pixels()
        .zip(&out.coverage)
        .filter(|(_, c)| **c == TexelCoverage::Covered)
        .map(|(p, _)| decode_normal(p.0, lodbake_bake::Green::Up).normalize())
        .collect()
}

#[test]
fn the_highs_own_normal_map_is_baked_onto_its_own_surface() {
    let high = plane(4);
    for tilt in [Vec3::new(0.3, 0.0, 1.0), Vec3::new(0.0, -0.4, 1.0), Vec3::new(0.2, 0.3, 1.0)] {
        let tilt = tilt.normalize();
        let material = Patterned { high: &high, pattern: ramp, normal_map: Some(tilt) };
        let options = BakeOptions {
            size: 32,
            samples: 1,
            bits: Bits::Sixteen,
            maps: MapSet { normal: true, ..MapSet::NONE },
            cage: Some(0.01),
            max_distance: Some(0.01),
            ..BakeOptions::default()
        };
        let normals = covered_normals(&bake(&high, Some(&material), &high, &options));
        assert!(normals.len() > 500);
        for n in &normals {
            let degrees = n.dot(tilt).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(degrees < 1.0, "{n:?} vs {tilt:?}: {degrees} degrees");
        }
        // Without the material the same bake is flat: the tilt came from the high's normal map.
        let flat = covered_normals(&bake(&high, None, &high, &options));
        assert!(flat.iter().all(|n| n.z > 0.9999), "{:?}", flat[0]);
    }
}

/// An open box over the floor x, z in [-1, 1]: the floor and four walls up to y = 2, facing inwards.
fn open_box() -> Mesh {
    let p = Vec3::new;
    let quads = [
        [p(-1., 0., -1.), p(-1., 0., 1.), p(1., 0., 1.), p(1., 0., -1.)],
        [p(-1., 0., -1.), p(1., 0., -1.), p(1., 2., -1.), p(-1., 2., -1.)],
        [p(1., 0., 1.), p(-1., 0., 1.), p(-1., 2., 1.), p(1., 2., 1.)],
        [p(-1., 0., 1.), p(-1., 0., -1.), p(-1., 2., -1.), p(-1., 2., 1.)],
        [p(1., 0., -1.), p(1., 0., 1.), p(1., 2., 1.), p(1., 2., -1.)],
    ];
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for q in quads {
        let base = positions.len() as u32;
        positions.extend(q);
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    Mesh::new(positions, indices)
}

/// The cosine-weighted view factor from the floor point (x, z) to the box's 2 x 2 opening at height 2:
/// four rectangles with a corner straight above the point (the differential-area-to-rectangle formula).
fn opening_view_factor(x: f64, z: f64) -> f64 {
    let corner = |a: f64, b: f64| {
        let (a, b) = (a / 2.0, b / 2.0);
        let term = |a: f64, b: f64| a / (1.0 + a * a).sqrt() * (b / (1.0 + a * a).sqrt()).atan();
        (term(a, b) + term(b, a)) / std::f64::consts::TAU
    };
    corner(1.0 - x, 1.0 - z) + corner(1.0 + x, 1.0 - z) + corner(1.0 - x, 1.0 + z) + corner(1.0 + x, 1.0 + z)
}

#[test]
fn ambient_occlusion_inside_an_open_box_is_the_view_factor_to_its_opening() {
    let high = open_box();
    let low = plane(2);
    let size = 32;
    let options = BakeOptions {
        size,
        samples: 4,
        maps: MapSet { ao: true, ..MapSet::NONE },
        ao_rays: 256,
        cage: Some(0.01),
        max_distance: Some(0.01),
        ..BakeOptions::default()
    };
    let out = bake(&high, None, &low, &options);
    let orm = out.orm_map.as_ref().unwrap().as_rgb8().unwrap();
    let (mut worst, mut sum, mut count) = (0.0f64, 0.0f64, 0);
    for j in 0..size {
        for i in 0..size {
            if out.coverage[(j * size + i) as usize] != TexelCoverage::Covered {
                continue;
            }
            // The low plane's UVs are u = (x + 1) / 2, v = (z + 1) / 2.
            let x = 2.0 * (i as f64 + 0.5) / size as f64 - 1.0;
            let z = 2.0 * (j as f64 + 0.5) / size as f64 - 1.0;
            let error = (orm.get_pixel(i, j).0[0] as f64 / 255.0 - opening_view_factor(x, z)).abs();
            worst = worst.max(error);
            sum += error;
            count += 1;
        }
    }
    assert!(count > 900, "{count} covered texels");
    assert!(worst < 0.05 && sum / (count as f64) < 0.015, "worst {worst}, mean {}", sum / count as f64);
    assert!((opening_view_factor(0.0, 0.0) - 0.2394).abs() < 1e-3, "centre value of the formula");
    assert_eq!(out.report.ao_rays, (out.report.texels_covered * 4 - out.report.unresolved) * 256);

    // On an open plane nothing occludes: ambient occlusion is 1 everywhere.
    let out = bake(&low, None, &low, &options);
    let orm = out.orm_map.as_ref().unwrap().as_rgb8().unwrap();
    assert!(orm.pixels().zip(&out.coverage).all(|(p, c)| *c != TexelCoverage::Covered || p.0[0] == 255));
}

#[test]
fn material_maps_without_a_material_are_refused_and_output_is_thread_independent() {
    let high = plane(8);
    let low = rotated_low();
    let error =
        bake_maps_with_material(&high, None, &low, &colour_options(16), &NoProgress).unwrap_err().to_string();
    assert!(error.contains("need the high mesh's material"), "{error}");

    let material = Patterned { high: &high, pattern: checker, normal_map: Some(Vec3::new(0.2, 0.1, 1.0)) };
    let options = BakeOptions {
        maps: MapSet { normal: true, base_color: true, ao: true, ..MapSet::NONE },
        ao_rays: 16,
        ..colour_options(48)
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| bake(&high, Some(&material), &low, &options))
    };
    let (one, two) = (run(1), run(3));
    for (a, b) in [
        (&one.normal_map, &two.normal_map),
        (&one.base_color_map, &two.base_color_map),
        (&one.orm_map, &two.orm_map),
    ] {
        assert_eq!(a.as_ref().unwrap().as_bytes(), b.as_ref().unwrap().as_bytes());
    }
}

/// Half of the plane [`plane`] covers: x in [x0, x0 + 1], as one glTF primitive.
fn half_plane(x0: f32) -> lodbake_scene::Primitive {
    let mut mesh = plane(2);
    for p in &mut mesh.positions {
        p.x = x0 + (p.x + 1.0) * 0.5;
    }
    lodbake_scene::Primitive::new(mesh)
}

#[test]
fn a_two_material_scene_becomes_one_set_of_maps() {
    use lodbake_scene::{Image, Material, Scene, Texture, TextureRef};
    // Left: a red factor times COLOR_0 of 0.5 grey; right: a 1 x 1 sRGB texture of code 188 (linear 0.5)
    // times a blue-ish factor, and an emissive factor.
    let mut left = half_plane(-1.0);
    left.colors = Some(vec![Vec4::new(0.5, 0.5, 0.5, 1.0); left.mesh.vertex_count()]);
    left.material = Some(0);
    let mut right = half_plane(0.0);
    right.material = Some(1);
    let texel = image::RgbaImage::from_pixel(1, 1, image::Rgba([188, 188, 188, 255]));
    let scene = Scene::single_mesh(
        "high",
        vec![left, right],
        vec![
            Material {
                base_color_factor: Vec4::new(1.0, 0.0, 0.0, 1.0),
                metallic_factor: 0.0,
                ..Material::default()
            },
            Material {
                base_color_factor: Vec4::new(0.0, 0.0, 1.0, 1.0),
                base_color_texture: Some(TextureRef::default()),
                emissive_factor: Vec3::new(1.0, 1.0, 1.0),
                roughness_factor: 0.5,
                ..Material::default()
            },
        ],
    );
    let scene = Scene {
        images: vec![Image::from_pixels(None, image::DynamicImage::ImageRgba8(texel)).unwrap()],
        textures: vec![Texture::default()],
        ..scene
    };
    let high = scene.flatten(None).unwrap().mesh;
    let material = lodbake_bake::SceneMaterial::new(&scene, None, &high).unwrap();
    let low = plane(2);
    let size = 32;
    let options = BakeOptions {
        maps: MapSet { base_color: true, metallic_roughness: true, emissive: true, ..MapSet::NONE },
        ..colour_options(size)
    };
    let out = bake(&high, Some(&material), &low, &options);
    let base = out.base_color_map.as_ref().unwrap().as_rgba8().unwrap();
    let orm = out.orm_map.as_ref().unwrap().as_rgb8().unwrap();
    let emissive = out.emissive_map.as_ref().unwrap().as_rgb8().unwrap();
    // linear 0.5 is sRGB code 188.
    for j in 4..size - 4 {
        for (i, colour, rm, glow) in
            [(4, [188, 0, 0], [255, 0], [0, 0, 0]), (size - 5, [0, 0, 188], [128, 255], [255, 255, 255])]
        {
            let texel = base.get_pixel(i, j).0;
            assert!(
                texel[..3].iter().zip(colour).all(|(&a, b)| (a as i32 - b).abs() <= 1),
                "texel ({i}, {j}) = {texel:?}, expected {colour:?}"
            );
            let [_, r, m] = orm.get_pixel(i, j).0;
            assert_eq!([r, m], rm, "roughness, metallic at ({i}, {j})");
            assert_eq!(emissive.get_pixel(i, j).0, glow);
        }
    }
}
