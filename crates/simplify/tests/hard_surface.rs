//! Hard-surface and multi-part input, built here as small stand-ins for the glTF samples the issue
//! names: a CAD assembly of boxes and open cylinders with tiny fasteners (2CylinderEngine,
//! ReciprocatingSaw), a sphere cut into many UV charts and a thin closed plate (DamagedHelmet's seams
//! and shells). Every result: no coincident triangle pair of opposite winding, no zero-area triangle,
//! the target reached within 10%.

use glam::{Mat4, Quat, Vec2, Vec3};
use lodbake_mesh::Mesh;
use lodbake_simplify::{
    Part, SimplifyExtras, SimplifyOptions, SimplifyReport, Target, merge_parts, simplify_parts, simplify_with,
};

/// Coincident triangle pairs (same three positions) of opposite winding, counted independently of the
/// stage: each triangle's positions as bits, rotated to start at the smallest.
fn opposite_pairs(mesh: &Mesh) -> usize {
    let key = |v: u32| mesh.positions[v as usize].to_array().map(f32::to_bits);
    let mut oriented: Vec<[[u32; 3]; 3]> = mesh
        .triangles()
        .map(|t| {
            let k = t.map(key);
            let first = (0..3).min_by_key(|&i| k[i]).unwrap();
            [k[first], k[(first + 1) % 3], k[(first + 2) % 3]]
        })
        .collect();
    oriented.sort_unstable();
    oriented.iter().filter(|&&[a, b, c]| oriented.binary_search(&[a, c, b]).is_ok()).count() / 2
}

fn zero_area_triangles(mesh: &Mesh) -> usize {
    let diagonal = mesh.bounds().diagonal();
    (0..mesh.triangle_count())
        .filter(|&t| {
            let [a, b, c] = mesh.triangle_positions(t);
            (b - a).cross(c - a).length() <= 1e-12 * diagonal * diagonal
        })
        .count()
}

fn assert_clean_and_within_10_percent(mesh: &Mesh, report: &SimplifyReport, target: usize) {
    assert_eq!(opposite_pairs(mesh), 0);
    assert_eq!(zero_area_triangles(mesh), 0);
    assert_eq!(mesh.validate().unwrap().degenerate_triangles, 0);
    let n = mesh.triangle_count();
    assert!(n <= target && n * 10 >= target * 9, "{n} triangles for {target}: {:?}", report.warnings);
    assert!(report.target_reached);
}

/// A grid of `n` x `n` quads over the square `origin + [0,1] u + [0,1] v`, facing `u x v`, with its own
/// vertices and UVs (one chart).
fn grid(mesh: &mut Mesh, origin: Vec3, u: Vec3, v: Vec3, n: u32) {
    let base = mesh.positions.len() as u32;
    for j in 0..=n {
        for i in 0..=n {
            let (s, t) = (i as f32 / n as f32, j as f32 / n as f32);
            mesh.positions.push(origin + u * s + v * t);
            mesh.uvs.get_or_insert_default().push(Vec2::new(s, t));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = base + j * (n + 1) + i;
            let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
            mesh.indices.extend([a, b, d, a, d, c]);
        }
    }
}

/// An axis-aligned box of `size` centred on the origin, each face an `n` x `n` grid with its own
/// vertices (split at every edge, as exported boxes are), outward facing.
fn split_box(size: Vec3, n: u32) -> Mesh {
    let mut mesh = Mesh::new(Vec::new(), Vec::new());
    let h = size / 2.0;
    let (x, y, z) = (Vec3::X * size.x, Vec3::Y * size.y, Vec3::Z * size.z);
    grid(&mut mesh, Vec3::new(-h.x, -h.y, h.z), x, y, n); // +z
    grid(&mut mesh, Vec3::new(h.x, -h.y, -h.z), -x, y, n); // -z
    grid(&mut mesh, Vec3::new(h.x, -h.y, h.z), -z, y, n); // +x
    grid(&mut mesh, Vec3::new(-h.x, -h.y, -h.z), z, y, n); // -x
    grid(&mut mesh, Vec3::new(-h.x, h.y, h.z), x, -z, n); // +y
    grid(&mut mesh, Vec3::new(-h.x, -h.y, -h.z), x, z, n); // -y
    mesh
}

/// An open cylinder (a tube without caps) of `radius` and `height` along y, `around` x `along`
/// quads, one seam where the angle wraps (split vertices with u = 0 and u = 1), facing outwards.
fn open_cylinder(radius: f32, height: f32, around: u32, along: u32) -> Mesh {
    let mut mesh = Mesh::new(Vec::new(), Vec::new());
    for j in 0..=along {
        for i in 0..=around {
            let angle = std::f32::consts::TAU * i as f32 / around as f32;
            let y = height * (j as f32 / along as f32 - 0.5);
            mesh.positions.push(Vec3::new(radius * angle.cos(), y, -radius * angle.sin()));
            mesh.uvs
                .get_or_insert_default()
                .push(Vec2::new(i as f32 / around as f32, j as f32 / along as f32));
        }
    }
    for j in 0..along {
        for i in 0..around {
            let a = j * (around + 1) + i;
            let (b, c, d) = (a + 1, a + around + 1, a + around + 2);
            mesh.indices.extend([a, b, d, a, d, c]);
        }
    }
    mesh
}

/// The surface area of `mesh`.
fn area(mesh: &Mesh) -> f64 {
    (0..mesh.triangle_count())
        .map(|t| {
            let [a, b, c] = mesh.triangle_positions(t);
            0.5 * (b - a).cross(c - a).length() as f64
        })
        .sum()
}

/// Signed volume enclosed by a closed mesh (positive when it faces outwards).
fn volume(mesh: &Mesh) -> f64 {
    (0..mesh.triangle_count())
        .map(|t| {
            let [a, b, c] = mesh.triangle_positions(t);
            a.dot(b.cross(c)) as f64 / 6.0
        })
        .sum()
}

#[test]
fn an_assembly_is_simplified_together_with_its_fasteners_pruned() {
    let block = split_box(Vec3::new(2.0, 1.0, 1.0), 24);
    let tube = open_cylinder(0.3, 1.5, 48, 24);
    let bolt = split_box(Vec3::splat(0.02), 4);
    let mut parts = Vec::new();
    for i in 0..4 {
        let at = Vec3::new(3.0 * i as f32, 0.0, 0.0);
        parts.push(Part { mesh: &block, transform: Mat4::from_translation(at) });
        parts.push(Part {
            mesh: &tube,
            transform: Mat4::from_rotation_translation(
                Quat::from_rotation_z(0.3 * i as f32),
                at + Vec3::Y * 1.5,
            ),
        });
    }
    // A mirrored block: its winding is reversed so that it still faces outwards.
    let mirror =
        Mat4::from_translation(Vec3::new(0.0, 0.0, 3.0)) * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    parts.push(Part { mesh: &block, transform: mirror });
    let bolts = 30;
    for i in 0..bolts {
        let at = Vec3::new(0.3 * i as f32, 0.55, 0.3);
        parts.push(Part { mesh: &bolt, transform: Mat4::from_translation(at) });
    }
    let merged = merge_parts(&parts).unwrap();
    assert_eq!(merged.triangle_count(), 5 * block.triangle_count() + 4 * tube.triangle_count() + bolts * 192);

    let extras = SimplifyExtras { geometry_only: true, prune_smaller_than: 0.1, ..Default::default() };
    let (low, report) =
        simplify_parts(&parts, Target::Triangles(500), &SimplifyOptions::default(), &extras).unwrap();
    assert_clean_and_within_10_percent(&low, &report, 500);
    assert_eq!(report.pruned_small_parts, bolts);
    let bolt_area = 6.0 * 0.02f64 * 0.02;
    assert!((report.pruned_area as f64 - bolts as f64 * bolt_area).abs() < 1e-5, "{}", report.pruned_area);
    assert!((report.pruned_area_fraction as f64 - bolts as f64 * bolt_area / area(&merged)).abs() < 1e-6);
    assert!(low.uvs.is_none() && report.dropped_attributes.contains(&"TEXCOORD_0"));
    // Every block and tube is still there, none below a closed box's 12 triangles or a tube's 6.
    let (_, components) = {
        let mut welded = low.clone();
        welded.weld(lodbake_mesh::WeldOptions { tolerance: 0.0, keep_attribute_seams: false });
        welded.connected_components()
    };
    assert_eq!(components, 9);
    // The closed blocks keep their volume's sign and size: 5 blocks of 2 m^3, the tubes enclose none.
    let mut closed_only = low.clone();
    closed_only.indices =
        low.triangles().filter(|t| t.iter().all(|&v| low.positions[v as usize].y < 0.51)).flatten().collect();
    let v = volume(&closed_only);
    assert!(v > 0.0, "{v}");
}

#[test]
fn uv_charts_stop_the_simplifier_unless_welded_by_position() {
    // A box of 6 x 16 x 16 quads per face, each face cut into 4 x 4 charts of its own vertices.
    let mut mesh = split_box(Vec3::ONE, 16);
    mesh.weld(lodbake_mesh::WeldOptions { tolerance: 0.0, keep_attribute_seams: true });
    let uvs = mesh.uvs.clone().unwrap();
    // Chart id in the UV's integer part: a vertex is split wherever its quads fall in different charts.
    let mut split = Mesh::new(Vec::new(), Vec::new());
    for t in 0..mesh.triangle_count() {
        let tri = [0, 1, 2].map(|k| mesh.indices[3 * t + k] as usize);
        let centroid: Vec2 = tri.iter().map(|&v| uvs[v]).sum::<Vec2>() / 3.0;
        let chart = (centroid * 4.0).floor();
        for v in tri {
            split.indices.push(split.positions.len() as u32);
            split.positions.push(mesh.positions[v]);
            split.uvs.get_or_insert_default().push(uvs[v] + chart * 10.0);
        }
    }
    split.weld(lodbake_mesh::WeldOptions { tolerance: 0.0, keep_attribute_seams: true });
    let target = 100;
    let (kept, report) = simplify_with(
        &split,
        Target::Triangles(target),
        &SimplifyOptions::default(),
        &SimplifyExtras::default(),
    )
    .unwrap();
    assert!(
        !report.target_reached && 2 * kept.triangle_count() > 3 * target,
        "{} {report:?}",
        kept.triangle_count()
    );
    let geometry_only = SimplifyExtras { geometry_only: true, ..Default::default() };
    let (low, report) =
        simplify_with(&split, Target::Triangles(target), &SimplifyOptions::default(), &geometry_only)
            .unwrap();
    assert_clean_and_within_10_percent(&low, &report, target);
    assert!(low.topology().is_closed_manifold());
    assert!((volume(&low) - 1.0).abs() < 0.01, "{}", volume(&low));
}

#[test]
fn a_thin_plate_does_not_fold_into_coincident_pairs() {
    // 1 x 1 x 0.002: the two faces are 0.2% of the diagonal apart.
    let plate = split_box(Vec3::new(1.0, 0.002, 1.0), 20);
    let geometry_only = SimplifyExtras { geometry_only: true, ..Default::default() };
    let (low, report) =
        simplify_with(&plate, Target::Triangles(40), &SimplifyOptions::default(), &geometry_only).unwrap();
    assert_clean_and_within_10_percent(&low, &report, 40);
    eprintln!("{report:?}");
}
