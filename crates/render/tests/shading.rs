//! Each shading mode against an analytic CPU reference: the same camera rays intersected with the exact
//! surface (box, sphere, plane), lit with `blinn_phong` and sRGB-encoded, compared pixel by pixel.
//!
//! These run on any adapter, lavapipe included. Without one they skip with a message, except in CI (`CI`
//! set), where they fail: CI installs mesa-vulkan-drivers and must really run them.

mod support;

use image::{DynamicImage, ImageBuffer, Luma, RgbaImage};
use lodbake_mesh::{Mesh, Vec3};
use lodbake_render::{
    Colours, HeightMap, Material, NormalMapSpace, RenderError, RenderOptions, Shading, View, blinn_phong,
};
use support::{
    Hit, compare_with_reference, constant_normal_map, hit_plane, hit_sphere, inside_quad, options, quad,
    renderer, uv_sphere,
};

fn lit(o: &RenderOptions) -> impl Fn(Vec3, Vec3) -> Vec3 + '_ {
    let l = o.world_light_dir();
    move |p, n| blinn_phong(n, l, (o.view.eye - p).normalize(), &o.colours, o.shininess)
}

// ---------- flat: the cube ----------

/// The cube [-1, 1]^3 with four vertices per face (so nothing is shared across its edges).
fn cube() -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
        let a = if n.x.abs() > 0.5 { Vec3::Y } else { Vec3::X };
        let b = n.cross(a); // a x b = n: counter-clockwise seen from outside
        let a = b.cross(n);
        let base = positions.len() as u32;
        positions.extend([n - a - b, n + a - b, n + a + b, n - a + b]);
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    Mesh::new(positions, indices)
}

/// Slab intersection with [-1, 1]^3: entry point and the outward normal of the entered face.
fn hit_cube(origin: Vec3, dir: Vec3) -> Hit {
    let (mut t_near, mut t_far, mut normal) = (f32::NEG_INFINITY, f32::INFINITY, Vec3::ZERO);
    for axis in 0..3 {
        let (t0, t1) = ((-1.0 - origin[axis]) / dir[axis], (1.0 - origin[axis]) / dir[axis]);
        let (enter, exit) = (t0.min(t1), t0.max(t1));
        if enter > t_near {
            t_near = enter;
            normal = Vec3::ZERO;
            normal[axis] = -dir[axis].signum();
        }
        t_far = t_far.min(exit);
    }
    (t_near <= t_far && t_near > 0.0).then(|| (origin + t_near * dir, normal))
}

#[test]
fn flat_cube_faces_are_the_cpu_blinn_phong_colour() {
    let Some(renderer) = renderer() else { return };
    let mesh = cube();
    let o = options(Shading::Flat, View::orbit(mesh.bounds(), 35.0, 25.0), 128);
    let image = renderer.render_mesh(&mesh, &Material::default(), &o).unwrap();
    // Away from the cube's edges: the 3x3 neighbourhood of rays hits the same face.
    let same_face_around = |x: u32, y: u32, _: Vec3, n: Vec3| {
        (-1..=1).all(|dy: i32| {
            (-1..=1).all(|dx: i32| {
                let (ox, oy) = ((x as i32 + dx) as u32, (y as i32 + dy) as u32);
                let (origin, dir) = o.view.pixel_ray(ox, oy, o.width, o.height);
                hit_cube(origin, dir).is_some_and(|(_, m)| m == n)
            })
        })
    };
    let (compared, worst) = compare_with_reference(&image, &o, hit_cube, same_face_around, lit(&o));
    assert!(compared > 3000, "only {compared} face pixels");
    assert!(worst <= 2, "a face pixel is {worst}/255 off the CPU colour");
    // Three faces are seen, with three distinct colours, and the corners are background.
    let mut colours: Vec<[u8; 3]> =
        image.pixels().filter(|p| p[3] == 255).map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() >= 3);
    assert_eq!(image.get_pixel(0, 0)[3], 0);
}

// ---------- Phong and Gouraud: the sphere ----------

fn sphere_test(shading: Shading) -> Option<(usize, i32)> {
    let renderer = renderer()?;
    let mesh = uv_sphere(256, 128);
    let o = options(shading, View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let image = renderer.render_mesh(&mesh, &Material::default(), &o).unwrap();
    // Away from the silhouette: the surface faces the eye by more than acos(0.3) = 73 degrees.
    let facing = |_, _, p: Vec3, n: Vec3| n.dot((o.view.eye - p).normalize()) > 0.3;
    Some(compare_with_reference(&image, &o, hit_sphere, facing, lit(&o)))
}

#[test]
fn phong_sphere_matches_analytic_normals_per_pixel() {
    let Some((compared, worst)) = sphere_test(Shading::Phong) else { return };
    assert!(compared > 3000, "only {compared} pixels compared");
    assert!(worst <= 3, "a pixel is {worst}/255 off the analytic shading");
}

#[test]
fn gouraud_sphere_matches_analytic_shading_at_high_tessellation() {
    // Interpolating colours instead of normals differs by O(h^2): a finely tessellated sphere agrees.
    let Some((compared, worst)) = sphere_test(Shading::Gouraud) else { return };
    assert!(compared > 3000, "only {compared} pixels compared");
    assert!(worst <= 3, "a pixel is {worst}/255 off the analytic shading");
}

// ---------- normal maps ----------

#[test]
fn flat_normal_map_renders_like_phong() {
    let Some(renderer) = renderer() else { return };
    let mesh = uv_sphere(128, 64);
    let o = options(Shading::Phong, View::orbit(mesh.bounds(), 30.0, 20.0), 128);
    let map = constant_normal_map(Vec3::Z);
    let material = Material { normal_map: Some(&map), ..Material::default() };
    let phong = renderer.render_mesh(&mesh, &material, &o).unwrap();
    let mapped =
        renderer.render_mesh(&mesh, &material, &RenderOptions { shading: Shading::NormalMap, ..o }).unwrap();
    // Same coverage everywhere; same colour on opaque pixels (silhouette pixels are un-premultiplied, which
    // scales the 8-bit rounding by 255 / alpha and is no test of the shading).
    assert!(phong.pixels().zip(mapped.pixels()).all(|(a, b)| a[3] == b[3]));
    let opaque = phong.pixels().zip(mapped.pixels()).filter(|(a, _)| a[3] == 255);
    let worst = opaque.flat_map(|(a, b)| (0..3).map(|c| (a[c] as i32 - b[c] as i32).abs())).max().unwrap();
    assert!(worst <= 1, "normal-mapped differs from Phong by {worst}/255");
    assert!(phong.pixels().filter(|p| p[3] == 255).count() > 3000);
}

const TILT_DEG: f32 = 30.0;

/// The tangent-space normals tilted along u and along v, and the world normal each one means on the
/// quad: along u it follows T (so it mirrors with the UVs); along v it follows B = +Y in both cases.
fn tilts(mirrored: bool) -> [(Vec3, Vec3); 2] {
    let (s, c) = TILT_DEG.to_radians().sin_cos();
    let t = if mirrored { -1.0 } else { 1.0 };
    [(Vec3::new(s, 0.0, c), Vec3::new(t * s, 0.0, c)), (Vec3::new(0.0, s, c), Vec3::new(0.0, s, c))]
}

#[test]
fn tilted_normal_map_shades_like_tilted_normals_for_both_handednesses() {
    let Some(renderer) = renderer() else { return };
    let view = View::orbit(quad(false).bounds(), 15.0, 10.0);
    let o = options(Shading::NormalMap, view, 96);
    for mirrored in [false, true] {
        for (tangent_normal, world_normal) in tilts(mirrored) {
            let map = constant_normal_map(tangent_normal);
            let material = Material { normal_map: Some(&map), ..Material::default() };
            let image = renderer.render_mesh(&quad(mirrored), &material, &o).unwrap();
            let shade = |p: Vec3, _| lit(&o)(p, world_normal);
            let (compared, worst) = compare_with_reference(&image, &o, hit_plane, inside_quad, shade);
            assert!(compared > 3000, "only {compared} pixels");
            assert!(worst <= 2, "mirrored {mirrored}, tilt {tangent_normal}: {worst}/255 off");
        }
    }
}

#[test]
fn object_space_normal_map_is_read_without_a_frame() {
    let Some(renderer) = renderer() else { return };
    let o = options(Shading::NormalMap, View::orbit(quad(false).bounds(), 15.0, 10.0), 96);
    let world_normal = Vec3::new(0.3, -0.4, 0.866).normalize();
    let map = constant_normal_map(world_normal);
    let material =
        Material { normal_map: Some(&map), normal_map_space: NormalMapSpace::Object, height_map: None };
    // Mirrored UVs and no tangents: an object-space map does not care.
    let mut mesh = quad(true);
    mesh.tangents = None;
    let image = renderer.render_mesh(&mesh, &material, &o).unwrap();
    let shade = |p: Vec3, _| lit(&o)(p, world_normal);
    let (compared, worst) = compare_with_reference(&image, &o, hit_plane, inside_quad, shade);
    assert!(compared > 3000 && worst <= 2, "{compared} pixels, {worst}/255 off");
}

#[test]
fn normal_map_matches_the_geometry_tilted_by_the_same_angle() {
    // Diffuse only (no highlight), so a plane's shading is one colour whatever the eye position: the
    // mapped quad and the really tilted quad can be compared directly.
    let Some(renderer) = renderer() else { return };
    let colours = Colours { specular: Vec3::ZERO, ..Colours::default() };
    let view = View::orbit(quad(false).bounds(), 0.0, 0.0);
    let o = RenderOptions { colours, ..options(Shading::NormalMap, view, 64) };
    for mirrored in [false, true] {
        for (tangent_normal, world_normal) in tilts(mirrored) {
            let map = constant_normal_map(tangent_normal);
            let material = Material { normal_map: Some(&map), ..Material::default() };
            let mapped = renderer.render_mesh(&quad(mirrored), &material, &o).unwrap();
            // The quad rotated so that its geometric normal is world_normal, drawn flat-shaded.
            let rotation = glam::Quat::from_rotation_arc(Vec3::Z, world_normal);
            let mut tilted = quad(mirrored);
            tilted.positions.iter_mut().for_each(|p| *p = rotation * *p * 0.5);
            tilted.normals = None;
            let geometry = renderer
                .render_mesh(&tilted, &Material::default(), &RenderOptions { shading: Shading::Flat, ..o })
                .unwrap();
            let centre = |img: &RgbaImage| *img.get_pixel(32, 32);
            let (a, b) = (centre(&mapped), centre(&geometry));
            assert!(
                (0..3).all(|c| (a[c] as i32 - b[c] as i32).abs() <= 2),
                "mirrored {mirrored}, tilt {tangent_normal}: {a:?} vs {b:?}"
            );
        }
    }
}

// ---------- bump mapping ----------

#[test]
fn bump_ramp_tilts_the_normal_by_its_slope() {
    let Some(renderer) = renderer() else { return };
    let o = options(Shading::Bump, View::orbit(quad(false).bounds(), 15.0, 10.0), 96);
    let texels = 33;
    let slope_deg: f32 = 20.0;
    // Height over the quad's x (2 units of x per unit u): dh/dx = range * texels / (texels - 1) / 2.
    let range = slope_deg.to_radians().tan() * 2.0 * (texels - 1) as f32 / texels as f32;
    let ramp = |t: u32| Luma([(t as f32 / (texels - 1) as f32 * 65535.0).round() as u16]);
    let along_u = DynamicImage::ImageLuma16(ImageBuffer::from_fn(texels, texels, |x, _| ramp(x)));
    let along_v = DynamicImage::ImageLuma16(ImageBuffer::from_fn(texels, texels, |_, y| ramp(y)));
    let (s, c) = slope_deg.to_radians().sin_cos();
    // Rising along +x tilts the normal towards -x; rising along +v (down the image, -y) tilts it to +y.
    for (map, expected_normal) in [(along_u, Vec3::new(-s, 0.0, c)), (along_v, Vec3::new(0.0, s, c))] {
        let material = Material {
            height_map: Some(HeightMap { image: &map, min: -0.2, max: -0.2 + range }),
            ..Material::default()
        };
        let image = renderer.render_mesh(&quad(false), &material, &o).unwrap();
        let shade = |p: Vec3, _| lit(&o)(p, expected_normal);
        let (compared, worst) = compare_with_reference(&image, &o, hit_plane, inside_quad, shade);
        assert!(compared > 3000 && worst <= 2, "{expected_normal}: {compared} pixels, {worst}/255 off");
    }
}

// ---------- what a mode needs ----------

#[test]
fn missing_inputs_are_named() {
    let Some(renderer) = renderer() else { return };
    let o = options(Shading::NormalMap, View::orbit(quad(false).bounds(), 0.0, 0.0), 16);
    let err = renderer.render_mesh(&quad(false), &Material::default(), &o).unwrap_err();
    assert!(matches!(err, RenderError::BadInput(_)) && err.to_string().contains("normal map"), "{err}");
    let map = constant_normal_map(Vec3::Z);
    let mut untangented = quad(false);
    untangented.tangents = None;
    let material = Material { normal_map: Some(&map), ..Material::default() };
    let err = renderer.render_mesh(&untangented, &material, &o).unwrap_err();
    assert!(err.to_string().contains("Tangent"), "{err}");
    let err = renderer
        .render_mesh(&quad(false), &Material::default(), &RenderOptions { msaa: 3, ..o })
        .unwrap_err();
    assert!(err.to_string().contains("MSAA 3"), "{err}");
}
