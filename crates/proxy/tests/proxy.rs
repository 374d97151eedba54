//! The proxy on generated inputs that break topology-keeping simplification: every output must be
//! closed, 2-manifold, in one piece, wound outwards, free of zero-area triangles, and the same bytes on
//! any number of threads.

use lodbake_mesh::{Mesh, Vec3};
use lodbake_metrics::{GeometricErrorOptions, geometric_error};
use lodbake_proxy::{
    ProxyOptions, ProxyReport, build_proxy, fit_proxy_lod, non_manifold_vertices, proxy_lod, simplify_proxy,
};
use lodbake_simplify::{SimplifyOptions, Target};
use std::f32::consts::TAU;

/// Triangle soup: no vertex shared, which the proxy must not care about.
#[derive(Default)]
struct Soup {
    positions: Vec<Vec3>,
}

impl Soup {
    fn triangle(&mut self, a: Vec3, b: Vec3, c: Vec3) {
        self.positions.extend([a, b, c]);
    }

    fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }

    /// An axis-aligned box, outward-wound, without the faces `open` lists (0..6: -x, +x, -y, +y, -z, +z).
    fn cuboid(&mut self, min: Vec3, max: Vec3, open: &[usize]) {
        let corner =
            |x: usize, y: usize, z: usize| Vec3::new([min.x, max.x][x], [min.y, max.y][y], [min.z, max.z][z]);
        let faces = [
            [corner(0, 0, 0), corner(0, 0, 1), corner(0, 1, 1), corner(0, 1, 0)],
            [corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, 0, 1)],
            [corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(0, 0, 1)],
            [corner(0, 1, 0), corner(0, 1, 1), corner(1, 1, 1), corner(1, 1, 0)],
            [corner(0, 0, 0), corner(0, 1, 0), corner(1, 1, 0), corner(1, 0, 0)],
            [corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1)],
        ];
        for (k, [a, b, c, d]) in faces.into_iter().enumerate() {
            if !open.contains(&k) {
                self.quad(a, b, c, d);
            }
        }
    }

    /// A tube along y without caps: an open shell.
    fn open_cylinder(&mut self, base: Vec3, radius: f32, height: f32, segments: usize) {
        let at = |k: usize, y: f32| {
            let angle = TAU * k as f32 / segments as f32;
            base + Vec3::new(radius * angle.cos(), y, radius * angle.sin())
        };
        for k in 0..segments {
            self.quad(at(k, 0.0), at(k, height), at(k + 1, height), at(k + 1, 0.0));
        }
    }

    fn sphere(&mut self, centre: Vec3, radius: f32, rings: usize) {
        let at = |i: usize, j: usize| {
            let (theta, phi) =
                (std::f32::consts::PI * i as f32 / rings as f32, TAU * j as f32 / (2 * rings) as f32);
            centre + radius * Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
        };
        for i in 0..rings {
            for j in 0..2 * rings {
                self.quad(at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            }
        }
    }

    fn mesh(self) -> Mesh {
        let n = self.positions.len() as u32;
        Mesh::new(self.positions, (0..n).collect())
    }
}

fn signed_volume(mesh: &Mesh) -> f64 {
    (0..mesh.triangle_count())
        .map(|t| {
            let [a, b, c] = mesh.triangle_positions(t).map(|p| p.as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Every property the proxy promises, with the mesh's name in each failure.
fn assert_closed_single_shell(name: &str, mesh: &Mesh) {
    let topology = mesh.topology();
    assert_eq!(topology.boundary_edges, 0, "{name}: boundary edges");
    assert_eq!(topology.non_manifold_edges, 0, "{name}: non-manifold edges");
    assert_eq!(topology.inconsistently_oriented_edges, 0, "{name}: inconsistently oriented edges");
    assert_eq!(topology.connected_components, 1, "{name}: components");
    assert_eq!(non_manifold_vertices(mesh), 0, "{name}: non-manifold vertices");
    assert!(signed_volume(mesh) > 0.0, "{name}: volume {} (inward winding)", signed_volume(mesh));
    let diagonal = mesh.bounds().diagonal();
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle_positions(t);
        let area = 0.5 * (b - a).cross(c - a).length();
        assert!(area > 1e-9 * diagonal * diagonal, "{name}: triangle {t} has area {area}");
    }
}

fn proxy(name: &str, mesh: &Mesh, resolution: u32) -> (Mesh, ProxyReport) {
    let options = ProxyOptions { resolution, ..Default::default() };
    let (proxy, report) = build_proxy(mesh, &options).unwrap();
    assert_closed_single_shell(name, &proxy);
    assert_eq!(report.output_triangles, proxy.triangle_count());
    (proxy, report)
}

#[test]
fn sphere_proxy_is_within_a_voxel_and_a_half_of_the_sphere() {
    let mut soup = Soup::default();
    soup.sphere(Vec3::new(0.3, -0.2, 0.1), 1.0, 48);
    let sphere = soup.mesh();
    let (proxy, report) = proxy("sphere", &sphere, 128);
    let voxel = report.voxel_size_object_units;
    assert!((voxel - 2.0 / 128.0).abs() < 1e-6, "{voxel}");
    assert_eq!(report.interior_cavities_filled, 1, "the ball's inside");
    assert_eq!((report.pieces, report.bridges, report.islands_dropped), (1, 0, 0));
    // Every proxy vertex sits at the offset (0.75 voxel) outside the true sphere, up to the
    // interpolation of surface nets.
    for p in &proxy.positions {
        let radial = ((*p - Vec3::new(0.3, -0.2, 0.1)).length() - 1.0) / voxel;
        assert!(radial > 0.35 && radial < 1.15, "vertex {p} is {radial} voxels from the sphere");
    }
    let error = geometric_error(
        &sphere,
        &proxy,
        &GeometricErrorOptions { samples_per_side: 20_000, ..Default::default() },
    )
    .unwrap();
    let hausdorff_voxels = error.hausdorff as f32 / voxel;
    assert!(hausdorff_voxels > 0.5 && hausdorff_voxels < 1.5, "Hausdorff {hausdorff_voxels} voxels");
}

#[test]
fn overlapping_boxes_become_one_shell() {
    let mut soup = Soup::default();
    soup.cuboid(Vec3::ZERO, Vec3::new(2.0, 1.0, 1.0), &[]);
    soup.cuboid(Vec3::new(1.0, 0.5, 0.3), Vec3::new(2.5, 1.8, 1.4), &[]);
    let (proxy, report) = proxy("two boxes", &soup.mesh(), 64);
    assert_eq!((report.pieces, report.bridges), (1, 0));
    // The union's volume (2 + 1.5 * 1.3 * 1.1 - 1 * 0.5 * 0.7), grown by the offset all round.
    let union = 2.0 + 1.5 * 1.3 * 1.1 - 1.0 * 0.5 * 0.7;
    let volume = signed_volume(&proxy);
    assert!(volume > union && volume < union * 1.15, "volume {volume} for a union of {union}");
}

#[test]
fn open_box_becomes_closed() {
    let mut soup = Soup::default();
    soup.cuboid(Vec3::ZERO, Vec3::ONE, &[3]);
    let open = soup.mesh();
    assert_eq!(open.triangle_count(), 10);
    let (_, report) = proxy("open box", &open, 64);
    assert_eq!(report.pieces, 1);
}

#[test]
fn assembly_of_separate_open_and_closed_parts_is_one_shell() {
    let mut soup = Soup::default();
    for k in 0..20 {
        let (i, j) = ((k % 5) as f32, (k / 5) as f32);
        // Parts 0.35 apart on a 1.0 pitch, every other row lifted: many gaps wider than the closing.
        let base = Vec3::new(i, 0.3 * (j % 2.0), j);
        if k % 2 == 0 {
            soup.cuboid(base, base + Vec3::new(0.6, 0.5, 0.65), &[]);
        } else {
            soup.open_cylinder(base + Vec3::new(0.3, 0.0, 0.3), 0.3, 0.7, 24);
        }
    }
    let assembly = soup.mesh();
    let (proxy, report) = proxy("assembly", &assembly, 96);
    assert_eq!(report.pieces, 20, "every part is its own piece before bridging");
    assert_eq!((report.bridges, report.islands_dropped), (19, 0));

    // Simplified to a low LOD it keeps all of that. (At 600 triangles for 20 parts and 19 bridges
    // meshoptimizer pinches bridges and the target is eased to about 2 300: see `simplify_proxy`.)
    let target = 3000;
    let (low, _, simplified) = proxy_lod(
        &assembly,
        Target::Triangles(target),
        &ProxyOptions { resolution: 96, ..Default::default() },
        &SimplifyOptions::default(),
    )
    .unwrap();
    assert_eq!(simplified.input_triangles, proxy.triangle_count());
    assert!(
        low.triangle_count() <= target && low.triangle_count() >= target * 9 / 10,
        "{}",
        low.triangle_count()
    );
    assert!(simplified.target_reached && simplified.warnings.is_empty(), "{:?}", simplified.warnings);

    // Lower, meshoptimizer pinches the thin parts: the target is eased until the result is a closed
    // single shell again, and the report says so, its seconds those of every run.
    let start = std::time::Instant::now();
    let (low, eased) = simplify_proxy(&proxy, Target::Triangles(600), &SimplifyOptions::default()).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    assert!(eased.seconds <= seconds && eased.seconds > 0.9 * seconds, "{} of {seconds} s", eased.seconds);
    assert!(eased.meshopt_seconds <= eased.seconds, "{} of {} s", eased.meshopt_seconds, eased.seconds);
    assert_closed_single_shell("assembly at 600", &low);
    assert!(!eased.target_reached && low.triangle_count() > 600);
    assert!(eased.stop_reason.as_deref().is_some_and(|r| r.contains("eased")), "{:?}", eased.stop_reason);
    assert_closed_single_shell("simplified assembly", &low);
}

#[test]
fn sphere_lod_from_the_proxy_stays_closed() {
    let mut soup = Soup::default();
    soup.sphere(Vec3::ZERO, 1.0, 32);
    let (low, proxy_report, simplified) = proxy_lod(
        &soup.mesh(),
        Target::Triangles(100),
        &ProxyOptions { resolution: 48, ..Default::default() },
        &SimplifyOptions::default(),
    )
    .unwrap();
    assert!(proxy_report.output_triangles > 5_000);
    assert!(simplified.target_reached && low.triangle_count() >= 90, "{}", low.triangle_count());
    assert_closed_single_shell("simplified sphere", &low);
}

#[test]
fn a_fitted_proxy_lod_lies_on_the_parts_it_wraps_and_not_on_those_inside() {
    // The unit sphere, alone and with a small sphere at its centre that the shell wraps from 0.8 away.
    let mut outer = Soup::default();
    outer.sphere(Vec3::ZERO, 1.0, 48);
    let mut with_inner = Soup::default();
    with_inner.sphere(Vec3::ZERO, 1.0, 48);
    with_inner.sphere(Vec3::ZERO, 0.2, 12);
    let mean_radius_error = |mesh: &Mesh| {
        mesh.positions.iter().map(|p| (p.length() - 1.0).abs() as f64).sum::<f64>()
            / mesh.vertex_count() as f64
    };
    let options = ProxyOptions { resolution: 48, ..Default::default() };
    // 1,000 triangles: flat triangles on the unit sphere bulge in from it by about 0.005 at their
    // centres, so the fitted corners stand out a few thousandths; the shell is 0.75 voxels (0.03) out.
    let mut fitted_radii = Vec::new();
    for (name, input) in [("sphere", outer.mesh()), ("sphere around a sphere", with_inner.mesh())] {
        let (mut low, proxy_report, mut simplified) =
            proxy_lod(&input, Target::Triangles(1000), &options, &SimplifyOptions::default()).unwrap();
        let before = mean_radius_error(&low);
        // Unfitted, the LOD's corners sit on the shell, about the offset out.
        let offset = proxy_report.offset_object_units as f64;
        assert!((before - offset).abs() < 0.35 * offset, "{name}: {before} against the offset {offset}");
        let triangles = low.triangle_count();
        fit_proxy_lod(&mut low, &mut simplified, &input, None, &proxy_report, 3);
        let after = mean_radius_error(&low);
        assert!(after < 0.2 * before, "{name}: mean |r - 1| {before} -> {after}");
        assert!(
            simplified.fit_rms_after_rel < 0.5 * simplified.fit_rms_before_rel,
            "{name}: {} -> {}",
            simplified.fit_rms_before_rel,
            simplified.fit_rms_after_rel
        );
        assert_eq!(low.triangle_count(), triangles);
        assert_closed_single_shell(name, &low);
        fitted_radii.push(after);
    }
    // The inner sphere is beyond the reach (offset and closing radius, 2.75 voxels of 0.05): it does
    // not pull the shell in.
    assert!((fitted_radii[1] - fitted_radii[0]).abs() < 0.002, "{fitted_radii:?}");
}

#[test]
fn output_is_the_same_on_one_and_two_threads() {
    let mut soup = Soup::default();
    soup.sphere(Vec3::ZERO, 1.0, 24);
    soup.open_cylinder(Vec3::new(1.5, -1.0, 0.0), 0.4, 2.0, 20);
    soup.cuboid(Vec3::new(-0.5, 1.2, -0.5), Vec3::new(0.5, 1.6, 0.5), &[4]);
    let mesh = soup.mesh();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| build_proxy(&mesh, &ProxyOptions { resolution: 64, ..Default::default() }).unwrap().0)
    };
    let (one, two) = (run(1), run(2));
    let bits = |m: &Mesh| m.positions.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>();
    assert_eq!(one.indices, two.indices);
    assert_eq!(bits(&one), bits(&two));
    assert_closed_single_shell("sphere, tube and open box", &one);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let flat_point = Mesh::new(vec![Vec3::ONE; 3], vec![0, 1, 2]);
    let message = build_proxy(&flat_point, &ProxyOptions::default()).unwrap_err().to_string();
    assert!(message.contains("no extent"), "{message}");
    let out_of_range = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 5]);
    assert!(build_proxy(&out_of_range, &ProxyOptions::default()).is_err());
    let nan = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::NAN], vec![0, 1, 2]);
    assert!(build_proxy(&nan, &ProxyOptions::default()).is_err());
    assert!(build_proxy(&Mesh::default(), &ProxyOptions::default()).is_err());
    let resolution = ProxyOptions { resolution: 0, ..Default::default() };
    let triangle = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    assert!(build_proxy(&triangle, &resolution).unwrap_err().to_string().contains("resolution"));
    // A lone triangle is an open surface: its proxy is a closed slab around it.
    let (slab, _) = build_proxy(&triangle, &ProxyOptions { resolution: 16, ..Default::default() }).unwrap();
    assert_closed_single_shell("triangle", &slab);
}
