//! The baker against ground truth: analytic normals of the bumpy sphere, exact planes, the tangent /
//! object space round trip, coverage and padding invariants, bad input, thread-count determinism.

mod support;

use glam::{Vec2, Vec3, Vec4};
use lodbake_bake::NoProgress;
use lodbake_bake::{
    BakeError, BakeOptions, BakeOutput, BakeTracer, Bits, Green, MapSet, RayWalk, Space, TexelCoverage,
    bake_maps, bake_maps_traced, decode_normal, primary_rays, texel_centre_points,
};
use lodbake_mesh::Mesh;
use lodbake_procedural::BumpySphere;
use std::sync::OnceLock;

/// The bumpy sphere at 120k triangles and its ~500-triangle simplification with an atlas and tangents.
fn sphere() -> &'static (BumpySphere, Mesh, Mesh) {
    static SPHERE: OnceLock<(BumpySphere, Mesh, Mesh)> = OnceLock::new();
    SPHERE.get_or_init(|| {
        let surface = BumpySphere::default();
        let high = surface.mesh(120_000);
        let low = support::low_poly(&high, 500, 256);
        (surface, high, low)
    })
}

fn bake(high: &Mesh, low: &Mesh, options: &BakeOptions) -> BakeOutput {
    bake_maps(high, low, options, &NoProgress).unwrap()
}

fn rgb(map: &image::DynamicImage, texel: usize) -> [f32; 3] {
    let p = &map.to_rgb32f().into_raw()[3 * texel..3 * texel + 3];
    [p[0], p[1], p[2]]
}

/// Decoded heights, object units.
fn heights(out: &BakeOutput) -> Vec<f32> {
    let (lo, hi) = out.height_range;
    let map = out.height_map.as_ref().unwrap().as_luma16().unwrap();
    map.as_raw().iter().map(|&c| lo + (hi - lo) * c as f32 / 65535.0).collect()
}

fn percentile(sorted: &[f32], q: f64) -> f32 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

#[test]
fn bumpy_sphere_normals_match_the_analytic_surface() {
    let (surface, high, low) = sphere();
    assert!((400..=600).contains(&low.triangle_count()), "{} low triangles", low.triangle_count());
    let size = 256;
    let options = BakeOptions { size, samples: 1, bits: Bits::Sixteen, ..BakeOptions::default() };
    let out = bake(high, low, &options);
    let points = texel_centre_points(low, size).unwrap();
    let normal_map = out.normal_map.as_ref().unwrap().to_rgb32f().into_raw();
    let heights = heights(&out);
    let mut errors_deg = Vec::new();
    for (t, point) in points.iter().enumerate() {
        let Some(point) = point else { continue };
        assert_eq!(out.coverage[t], TexelCoverage::Covered);
        let encoded = [normal_map[3 * t], normal_map[3 * t + 1], normal_map[3 * t + 2]];
        let baked = point.to_object_space(decode_normal(encoded, Green::Up)).normalize();
        let hit = point.position + point.normal * heights[t];
        errors_deg.push(baked.angle_between(surface.normal_at(hit)).to_degrees());
    }
    errors_deg.sort_by(f32::total_cmp);
    let r = &out.report;
    let (median, p99) = (percentile(&errors_deg, 0.5), percentile(&errors_deg, 0.99));
    eprintln!(
        "{} texels: median {median:.3} deg, p99 {p99:.3} deg, misses {} ({:.4}%), cage {:.4} max {:.4}",
        errors_deg.len(),
        r.misses,
        100.0 * r.miss_fraction,
        r.cage_distance,
        r.max_distance
    );
    assert_eq!(errors_deg.len() as u64, r.texels_covered);
    assert!(r.texels_covered > (size * size / 3) as u64, "atlas covers {} texels", r.texels_covered);
    assert!(median <= 1.0 && p99 <= 5.0, "median {median} deg, p99 {p99} deg");
    assert!(r.miss_fraction < 0.001, "misses {}", r.miss_fraction);
    assert!(r.distances_measured && r.cage_distance > 0.0 && r.max_distance > 0.0);
    // The low sphere lies inside the bumps' crests and outside their troughs.
    assert!(r.height_min < 0.0 && r.height_max > 0.0, "{:?}", out.height_range);
}

/// A `cells` x `cells` grid over x, z in [-extent, extent] on the plane y = slope.dot((x, z)).
fn plane_grid(cells: u32, extent: f32, slope: Vec2) -> Mesh {
    let normal = Vec3::new(-slope.x, 1.0, -slope.y).normalize();
    let n = cells + 1;
    let mut positions = Vec::new();
    for k in 0..n {
        for i in 0..n {
            let x = -extent + 2.0 * extent * i as f32 / cells as f32;
            let z = -extent + 2.0 * extent * k as f32 / cells as f32;
            positions.push(Vec3::new(x, slope.dot(Vec2::new(x, z)), z));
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
    mesh.normals = Some(vec![normal; mesh.vertex_count()]);
    mesh
}

/// The quad x, z in [-1, 1] at y = 0 facing +Y, with u = (x + 1) / 2, v = (z + 1) / 2: T = +X and
/// B = w * cross(N, T) = cross(Y, X) = -Z, towards decreasing v, with w = +1.
fn unit_quad() -> Mesh {
    let mut quad = plane_grid(1, 1.0, Vec2::ZERO);
    quad.uvs = Some(quad.positions.iter().map(|p| Vec2::new(p.x + 1.0, p.z + 1.0) * 0.5).collect());
    quad.tangents = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]);
    quad
}

#[test]
fn flat_plane_bakes_to_the_flat_normal() {
    let high = plane_grid(100, 1.2, Vec2::ZERO);
    let options = BakeOptions { size: 128, samples: 4, ..BakeOptions::default() };
    let out = bake(&high, &unit_quad(), &options);
    assert_eq!(out.report.texels_covered, 128 * 128);
    assert_eq!(out.report.misses, 0);
    let map = out.normal_map.unwrap().into_rgb8();
    for p in map.pixels() {
        let off = (p[0] as i32 - 128).abs().max((p[1] as i32 - 128).abs()).max((p[2] as i32 - 255).abs());
        assert!(off <= 1, "{p:?}");
    }
    assert!(out.height_range.0 > -1e-4 && out.height_range.1 < 1e-4, "{:?}", out.height_range);
}

/// The rays handed out for other tracers are the bake's: one per sample of each covered texel, from
/// the cage straight down the low normal, and the bake's tracer finds the high plane under each at
/// the cage's distance plus the gap.
#[test]
fn primary_rays_are_the_bakes_and_its_tracer_hits_the_plane_under_them() {
    let high = plane_grid(20, 1.2, Vec2::ZERO);
    let mut low = unit_quad();
    low.positions.iter_mut().for_each(|p| p.y = 0.1);
    let options = BakeOptions {
        size: 32,
        samples: 2,
        cage: Some(0.05),
        max_distance: Some(0.5),
        ..BakeOptions::default()
    };
    let rays = primary_rays(&high, &low, &options).unwrap();
    let baked = bake(&high, &low, &options);
    assert_eq!(rays.origins.len() as u64, baked.report.samples);
    assert_eq!(rays.origins.len(), 32 * 32 * 2);
    for ((origin, direction), t_max) in rays.origins.iter().zip(&rays.directions).zip(&rays.t_max) {
        assert!((origin.y - 0.15).abs() < 1e-6 && origin.x.abs() <= 1.0 && origin.z.abs() <= 1.0, "{origin}");
        assert_eq!((*direction, *t_max), (Vec3::NEG_Y, 0.55));
    }
    let tracer = BakeTracer::build(&high).unwrap();
    let distances = tracer.nearest_hits(&rays, RayWalk::InFours);
    assert!(distances.iter().all(|&t| (t - 0.15).abs() < 1e-5), "{:?}", &distances[..4]);
    assert_eq!(tracer.nearest_hits(&rays, RayWalk::Alone), distances);
}

#[test]
fn a_bake_through_a_tracer_built_before_is_the_same_bake_and_its_hits_are_the_surfaces() {
    let (_, high, low) = sphere();
    let options = BakeOptions { size: 64, samples: 2, ..BakeOptions::default() };
    let tracer = BakeTracer::build(high).unwrap();
    let traced = bake_maps_traced(&tracer, high, None, low, &options, &NoProgress).unwrap();
    let built = bake(high, low, &options);
    assert_eq!(traced.normal_map, built.normal_map);
    assert_eq!(traced.height_map, built.height_map);
    assert_eq!(traced.report.rays, built.report.rays);
    assert_eq!(traced.report.timings.bvh_build_seconds, 0.0);
    // Another mesh's tracer is refused, not traced against.
    let other = BakeTracer::build(low).unwrap();
    let refused = bake_maps_traced(&other, high, None, low, &options, &NoProgress);
    assert!(matches!(refused, Err(BakeError::BadOption(_))), "{:?}", refused.err());
    // A ray from outside straight at the centre meets the sphere's surface, its normal facing back.
    let (origin, direction) = (Vec3::new(0.0, 0.0, 3.0), Vec3::NEG_Z);
    let hit = tracer.hit(origin, direction, 10.0).unwrap();
    let radius = high.positions.iter().map(|p| p.length()).fold(0.0f32, f32::max);
    assert!(hit.distance >= 3.0 - radius && hit.distance < 3.0, "{hit:?}");
    assert!(hit.face_normal.dot(direction) < 0.0 && hit.normal.dot(direction) < 0.0, "{hit:?}");
    // On the hit triangle's plane, the hit itself: the same distance and normal.
    let (t, normal) = tracer.on_plane(&hit, origin, direction).unwrap();
    assert!((t - hit.distance).abs() < 1e-4 && normal.abs_diff_eq(hit.normal, 1e-4), "{t} {normal}");
    assert_eq!(tracer.hit(origin, Vec3::Z, 10.0), None);
}

#[test]
fn slopes_along_u_and_v_land_in_red_and_green_with_the_gltf_sign() {
    let a = 0.25;
    let options = BakeOptions {
        size: 64,
        samples: 1,
        cage: Some(0.5),
        max_distance: Some(0.5),
        bits: Bits::Sixteen,
        ..BakeOptions::default()
    };
    let low = unit_quad();
    // Rising towards +z (increasing v, the bottom of the image): the surface faces the top, green up.
    let rising_v = bake(&plane_grid(40, 1.2, Vec2::new(0.0, a)), &low, &options);
    let expected = Vec3::new(0.0, a, 1.0).normalize();
    let centre = 32 * 64 + 32;
    let got = decode_normal(rgb(rising_v.normal_map.as_ref().unwrap(), centre), Green::Up);
    assert!(got.distance(expected) < 1e-3, "{got} vs {expected}");
    // Height along the low normal is a * z: at the texel centre (32.5 / 64 -> z = 1/64).
    let h = heights(&rising_v)[centre];
    assert!((h - a / 64.0).abs() < 1e-3, "height {h}");
    // DirectX green negates y only.
    let directx = bake(
        &plane_grid(40, 1.2, Vec2::new(0.0, a)),
        &low,
        &BakeOptions { green: Green::Down, ..options.clone() },
    );
    let raw = rgb(directx.normal_map.as_ref().unwrap(), centre);
    assert!(raw[1] < 0.5 && decode_normal(raw, Green::Down).distance(expected) < 1e-3);
    // Rising towards +x (increasing u): the surface faces -u, red down.
    let rising_u = bake(&plane_grid(40, 1.2, Vec2::new(a, 0.0)), &low, &options);
    let got = decode_normal(rgb(rising_u.normal_map.as_ref().unwrap(), centre), Green::Up);
    assert!(got.distance(Vec3::new(-a, 0.0, 1.0).normalize()) < 1e-3, "{got}");
}

#[test]
fn tangent_space_map_converts_to_the_object_space_map() {
    let (_, high, low) = sphere();
    let size = 128;
    let options = BakeOptions {
        size,
        samples: 4,
        maps: MapSet { normal: true, height: false, ..MapSet::NONE },
        ..BakeOptions::default()
    };
    let tangent = bake(high, low, &options).normal_map.unwrap().to_rgb32f().into_raw();
    let object = bake(high, low, &BakeOptions { space: Space::Object, ..options }).normal_map.unwrap();
    let object = object.to_rgb32f().into_raw();
    let points = texel_centre_points(low, size).unwrap();
    let mut worst = 0.0f32;
    for (t, point) in points.iter().enumerate() {
        let Some(point) = point else { continue };
        let n = decode_normal([tangent[3 * t], tangent[3 * t + 1], tangent[3 * t + 2]], Green::Up);
        let converted = point.to_object_space(n).normalize() * 0.5 + 0.5;
        for c in 0..3 {
            worst = worst.max((converted[c] - object[3 * t + c]).abs());
        }
    }
    assert!(worst <= 2.0 / 255.0, "worst channel difference {} / 255", worst * 255.0);
}

#[test]
fn every_border_texel_is_covered_and_padding_reaches_exactly_its_width() {
    let (_, high, low) = sphere();
    let (size, padding) = (96u32, 3u32);
    let out = bake(high, low, &BakeOptions { size, samples: 1, padding, ..BakeOptions::default() });
    let n = size as i64;
    // Conservative coverage: a texel with any of 8 x 8 interior points inside a UV triangle is covered.
    let uvs = low.uvs.as_ref().unwrap();
    let mut overlapped = vec![false; (n * n) as usize];
    for [a, b, c] in low.triangles() {
        let [a, b, c] = [a, b, c].map(|i| uvs[i as usize] * size as f32);
        let inside = |p: Vec2| {
            let d = [(b - a).perp_dot(p - a), (c - b).perp_dot(p - b), (a - c).perp_dot(p - c)];
            d.iter().all(|&x| x > 0.0) || d.iter().all(|&x| x < 0.0)
        };
        let (lo, hi) = (a.min(b).min(c).floor(), a.max(b).max(c).ceil());
        for y in lo.y.max(0.0) as i64..(hi.y as i64).min(n) {
            for x in lo.x.max(0.0) as i64..(hi.x as i64).min(n) {
                let hit = (0..64).any(|s| {
                    inside(Vec2::new(
                        x as f32 + (s % 8) as f32 / 8.0 + 1.0 / 16.0,
                        y as f32 + (s / 8) as f32 / 8.0 + 1.0 / 16.0,
                    ))
                });
                overlapped[(y * n + x) as usize] |= hit;
            }
        }
    }
    let map = out.normal_map.as_ref().unwrap().to_rgb8();
    let covered: Vec<bool> = out.coverage.iter().map(|&c| c == TexelCoverage::Covered).collect();
    let mut counts = [0usize; 3];
    for y in 0..n {
        for x in 0..n {
            let t = (y * n + x) as usize;
            if overlapped[t] {
                assert!(covered[t], "texel ({x}, {y}) overlaps a triangle but is not covered");
            }
            let window = |r: i64| {
                (-r..=r)
                    .flat_map(move |dy| (-r..=r).map(move |dx| (x + dx, y + dy)))
                    .filter(|&(qx, qy)| (0..n).contains(&qx) && (0..n).contains(&qy))
                    .map(|(qx, qy)| (qy * n + qx) as usize)
            };
            let near_chart = window(padding as i64).any(|q| covered[q]);
            counts[out.coverage[t] as usize] += 1;
            match out.coverage[t] {
                TexelCoverage::Covered => {}
                TexelCoverage::Padding => {
                    assert!(near_chart);
                    assert!(
                        window(padding as i64).any(|q| covered[q]
                            && map.as_raw()[3 * q..3 * q + 3] == map.as_raw()[3 * t..3 * t + 3]),
                        "padding texel ({x}, {y}) copies no covered texel"
                    );
                }
                TexelCoverage::Empty => {
                    assert!(!near_chart, "texel ({x}, {y}) is within the padding but empty");
                    assert_eq!(map.as_raw()[3 * t..3 * t + 3], [128, 128, 255]);
                }
            }
        }
    }
    assert_eq!(counts[1] as u64, out.report.texels_padded);
    assert!(counts[1] > 0 && counts[0] > 0, "{counts:?}");
}

#[test]
fn short_search_distances_fall_back_and_count_their_rays() {
    let (_, high, low) = sphere();
    let options =
        BakeOptions { size: 64, cage: Some(1e-4), max_distance: Some(1e-4), ..BakeOptions::default() };
    let r = bake(high, low, &options).report;
    assert!(r.misses > r.samples / 2, "{} misses of {}", r.misses, r.samples);
    assert_eq!(r.rays, r.samples + r.misses);
    // Fallback rays look outwards only: the troughs inside the low surface take the closest point of
    // the high surface instead, so nothing stays unresolved and the heights go below the low surface.
    assert!(
        r.nearest_point_fallbacks > 0 && r.nearest_point_fallbacks < r.misses,
        "{} nearest of {} misses",
        r.nearest_point_fallbacks,
        r.misses
    );
    assert_eq!(r.unresolved, 0);
    assert!(r.height_min < 0.0 && r.height_max > 0.0, "{} .. {}", r.height_min, r.height_max);
    // The per-chart counts add up to the totals.
    let sum = |f: fn(&lodbake_bake::ChartMisses) -> u64| r.misses_by_chart.iter().map(f).sum::<u64>();
    assert_eq!(sum(|c| c.misses), r.misses);
    assert_eq!(sum(|c| c.nearest_point_fallbacks), r.nearest_point_fallbacks);
    assert!(
        sum(|c| c.samples) <= r.samples && r.misses_by_chart.iter().all(|c| (c.chart as usize) < r.charts)
    );
    assert!(!r.distances_measured && r.cage_distance == 1e-4);
}

/// `mesh` moved by `by`.
fn shifted(mut mesh: Mesh, by: Vec3) -> Mesh {
    mesh.positions.iter_mut().for_each(|p| *p += by);
    mesh
}

/// The parts as one mesh (all with normals, and UVs and tangents where the first has them).
fn joined(parts: &[Mesh]) -> Mesh {
    let mut all = parts[0].clone();
    for part in &parts[1..] {
        let base = all.vertex_count() as u32;
        all.indices.extend(part.indices.iter().map(|i| i + base));
        all.positions.extend(&part.positions);
        all.normals.as_mut().unwrap().extend(part.normals.as_ref().unwrap());
        if let Some(uvs) = all.uvs.as_mut() {
            uvs.extend(part.uvs.as_ref().unwrap());
            all.tangents.as_mut().unwrap().extend(part.tangents.as_ref().unwrap());
        }
    }
    all
}

/// Two charts, one just above a plane and one far above it: only the far one misses, all its samples
/// do, and each takes the plane's closest point, straight below.
#[test]
fn misses_are_reported_for_the_chart_that_has_them() {
    let high = plane_grid(20, 1.2, Vec2::ZERO);
    let mut near = unit_quad();
    near.uvs.as_mut().unwrap().iter_mut().for_each(|uv| uv.x *= 0.45);
    let mut far = shifted(unit_quad(), Vec3::new(0.0, 0.6, 0.0));
    far.uvs.as_mut().unwrap().iter_mut().for_each(|uv| uv.x = 0.55 + 0.45 * uv.x);
    let low = joined(&[near, far]);
    let options = BakeOptions {
        size: 64,
        samples: 2,
        cage: Some(0.05),
        max_distance: Some(0.2),
        ..BakeOptions::default()
    };
    let out = bake(&high, &low, &options);
    let r = &out.report;
    assert_eq!(r.charts, 2);
    assert_eq!(r.misses_by_chart.len(), 1, "{:?}", r.misses_by_chart);
    let far_chart = &r.misses_by_chart[0];
    assert_eq!(far_chart.chart, 1);
    assert_eq!((far_chart.misses, far_chart.miss_fraction), (far_chart.samples, 1.0));
    assert_eq!(far_chart.nearest_point_fallbacks, far_chart.misses);
    assert_eq!(far_chart.cage_distance, 0.05, "the given cage");
    assert_eq!(r.misses, far_chart.misses);
    assert!((r.height_min + 0.6).abs() < 1e-4, "{}", r.height_min);
    // Both charts bake the plane's flat normal.
    let map = out.normal_map.unwrap().into_rgb8();
    for p in map.pixels() {
        let off = (p[0] as i32 - 128).abs().max((p[1] as i32 - 128).abs()).max((p[2] as i32 - 255).abs());
        assert!(off <= 1, "{p:?}");
    }
}

/// Each chart gets its own cage. Chart A lies just above its plane, under a lid (another part) a
/// little higher; chart B lies below its own plane, so it needs a cage of twice that gap. With one
/// cage for the whole mesh, A's rays would start above the lid and bake it (height +0.043); with its
/// own, A's cage stays the minimum, under the lid, and A bakes its plane.
#[test]
fn each_chart_measures_its_own_cage_and_a_close_chart_does_not_start_beyond_a_neighbour() {
    let (gap_a, lid, gap_b) = (0.002, 0.045, 0.03);
    let high = joined(&[
        plane_grid(12, 1.2, Vec2::ZERO),
        shifted(plane_grid(12, 1.2, Vec2::ZERO), Vec3::new(0.0, lid, 0.0)),
        shifted(plane_grid(12, 1.2, Vec2::ZERO), Vec3::new(4.0, 0.0, 0.0)),
    ]);
    let mut a = shifted(unit_quad(), Vec3::new(0.0, gap_a, 0.0));
    a.uvs.as_mut().unwrap().iter_mut().for_each(|uv| uv.x *= 0.45);
    let mut b = shifted(unit_quad(), Vec3::new(4.0, -gap_b, 0.0));
    b.uvs.as_mut().unwrap().iter_mut().for_each(|uv| uv.x = 0.55 + 0.45 * uv.x);
    let low = joined(&[a, b]);
    let diagonal = low.bounds().diagonal();
    let options = BakeOptions { size: 64, samples: 2, ..BakeOptions::default() };
    let out = bake(&high, &low, &options);
    let r = &out.report;
    assert_eq!((r.charts, r.misses, r.unresolved), (2, 0, 0));
    assert!(r.distances_measured);
    // The whole mesh's cage is B's: twice its gap.
    assert!((r.cage_distance - 2.0 * gap_b).abs() < 1e-4, "cage {}", r.cage_distance);
    assert!(2.0 * gap_b > lid + gap_a - 0.0001, "the test needs B's cage to reach over the lid");
    // A's heights are -gap_a (its plane, not the lid), B's +gap_b.
    let (lowest, highest) = out.height_range;
    assert!((lowest + gap_a).abs() < 1e-4, "{lowest}");
    assert!((highest - gap_b).abs() < 1e-4, "{highest} (the lid would be {})", lid - gap_a);
    // A given cage applies to every chart: then A's rays start above the lid and bake it.
    let given = BakeOptions { cage: Some(2.0 * gap_b), max_distance: Some(0.005 * diagonal), ..options };
    let through_lid = bake(&high, &low, &given);
    assert!((through_lid.height_range.1 - (lid - gap_a)).abs() < 1e-4, "{:?}", through_lid.height_range);
}

/// A ray that starts inside a part standing out of the low surface meets the part's inner side first,
/// a surface facing away from the low one: it is passed for the first surface behind it that faces
/// the low surface, and kept where there is none.
#[test]
fn a_surface_facing_away_is_passed_for_the_one_behind_it_that_faces_the_low_surface() {
    let (below, underside) = (0.002, 0.01);
    let plane = shifted(plane_grid(12, 1.2, Vec2::ZERO), Vec3::new(0.0, -below, 0.0));
    // The underside of a part over the whole quad: facing down, wound clockwise seen from above.
    let mut part = shifted(plane_grid(12, 1.2, Vec2::ZERO), Vec3::new(0.0, underside, 0.0));
    part.normals.as_mut().unwrap().iter_mut().for_each(|n| *n = -*n);
    part.indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
    let options = BakeOptions {
        size: 32,
        samples: 2,
        maps: MapSet { normal: true, height: true, ..MapSet::default() },
        cage: Some(0.02),
        max_distance: Some(0.02),
        ..BakeOptions::default()
    };
    let out = bake(&joined(&[part.clone(), plane]), &unit_quad(), &options);
    let r = &out.report;
    assert_eq!((r.misses, r.unresolved), (0, 0));
    // One more ray for each sample, past the underside.
    assert_eq!(r.rays, 2 * r.samples);
    assert!((out.height_range.0 + below).abs() < 1e-5 && (out.height_range.1 + below).abs() < 1e-5);
    let map = out.normal_map.unwrap().into_rgb8();
    for p in map.pixels() {
        let off = (p[0] as i32 - 128).abs().max((p[1] as i32 - 128).abs()).max((p[2] as i32 - 255).abs());
        assert!(off <= 1, "{p:?}");
    }
    // With nothing behind it, the underside is what the ray found.
    let out = bake(&part, &unit_quad(), &options);
    assert_eq!(out.report.misses, 0);
    assert!((out.height_range.1 - underside).abs() < 1e-5, "{:?}", out.height_range);
}

#[test]
fn bad_input_is_a_clear_error() {
    let (_, high, low) = sphere();
    let options = BakeOptions { size: 16, ..BakeOptions::default() };
    let error = |high: &Mesh, low: &Mesh, options: &BakeOptions| {
        bake_maps(high, low, options, &NoProgress).unwrap_err().to_string()
    };
    let mut no_uvs = low.clone();
    no_uvs.uvs = None;
    assert!(error(high, &no_uvs, &options).contains("low mesh has no UVs"));
    let mut no_tangents = low.clone();
    no_tangents.tangents = None;
    assert!(error(high, &no_tangents, &options).contains("low mesh has no tangents"));
    let mut nan = plane_grid(4, 1.0, Vec2::ZERO);
    nan.positions[3].y = f32::NAN;
    let message = error(&nan, low, &options);
    assert!(message.starts_with("high mesh: POSITION of vertex 3 is not finite"), "{message}");
    assert!(error(high, low, &BakeOptions { size: 0, ..options.clone() }).contains("size must be"));
    assert!(error(high, low, &BakeOptions { samples: 0, ..options.clone() }).contains("samples must be"));
    let none = MapSet::NONE;
    assert!(matches!(
        bake_maps(high, low, &BakeOptions { maps: none, ..options.clone() }, &NoProgress),
        Err(BakeError::BadOption(_))
    ));
    let mut flat_uvs = low.clone();
    flat_uvs.uvs = Some(vec![Vec2::splat(0.5); low.vertex_count()]);
    assert!(error(high, &flat_uvs, &options).contains("zero area in UV space"));
}

#[test]
fn output_is_identical_whatever_the_thread_count() {
    let (_, high, low) = sphere();
    let options = BakeOptions { size: 96, samples: 4, ..BakeOptions::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| bake(high, low, &options))
    };
    let (one, two) = (run(1), run(3));
    assert_eq!(one.normal_map.unwrap().as_bytes(), two.normal_map.unwrap().as_bytes());
    assert_eq!(one.height_map.unwrap().as_bytes(), two.height_map.unwrap().as_bytes());
    assert_eq!(one.coverage, two.coverage);
    assert_eq!((one.report.rays, one.report.misses), (two.report.rays, two.report.misses));
}
