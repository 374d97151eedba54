//! The bake's own rays in its tracer, written out for other tracers (issue 16's Embree comparison,
//! `benches/peers/embree_rays.py`): the 4M-triangle bumpy sphere and its 500-triangle simplification,
//! the first ray of every sample of a 2048^2 x 4 bake ([`lodbake_bake::primary_rays`]), then the BVH
//! build and the nearest hits of those rays in [`lodbake_bake::BakeTracer`], best of 3: four
//! consecutive rays walked together (a texel's four samples, as the bake walks them) on 1 thread and
//! on all, and one by one on 1 thread, checked to find the same distances bit for bit. With `-- --write DIR` the high mesh and the rays go to DIR as raw little-endian arrays
//! (`high_positions.f32` n x 3, `high_indices.u32` m x 3, `ray_origins.f32` and `ray_directions.f32`
//! k x 3, `ray_t_max.f32` k, and the hit distances found, `ray_hit_distances.f32` k, infinity for a
//! miss; `high_normals.f32` n x 3) with `lodbake.json`, the figures printed here. With `-- --read DIR`
//! the mesh and rays come from such a folder instead of being made again (a minute of meshing and
//! simplifying), for comparing changes to the tracer in turns. With `-- --twice` every four rays are
//! traced twice in a row, the second time with their nodes and triangles in cache: a walk bound by
//! memory would take less than twice the time (on this machine, one ray at a time on one thread, it
//! took twice: that walk was bound by its branches; on two threads the second trace was some 20%
//! cheaper).
//!
//! `cargo bench -p lodbake-bake --bench rays [-- --write DIR | --read DIR] [--twice]`

#[path = "../tests/support/mod.rs"]
mod support;

use glam::Vec3;
use lodbake_bake::{BakeOptions, BakeTracer, RayWalk, Rays, primary_rays};
use lodbake_mesh::Mesh;
use lodbake_procedural::BumpySphere;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// The best of 3 wall times of `work`, seconds, and its last result.
fn best_of_3<T>(mut work: impl FnMut() -> T) -> (f64, T) {
    let mut best = (f64::INFINITY, None);
    for _ in 0..3 {
        let start = Instant::now();
        let result = work();
        best = (best.0.min(start.elapsed().as_secs_f64()), Some(result));
    }
    (best.0, best.1.expect("three runs"))
}

fn write_raw(dir: &Path, name: &str, bytes: &[u8]) {
    let mut file = std::fs::File::create(dir.join(name)).expect("cannot create the output file");
    file.write_all(bytes).expect("cannot write the output file");
}

fn read_raw(dir: &Path, name: &str) -> Vec<[u8; 4]> {
    let path = dir.join(name);
    let bytes = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("cannot read {} ({e}): write the folder first", path.display()));
    bytes.chunks_exact(4).map(|word| word.try_into().expect("4 bytes")).collect()
}

fn read_vec3(dir: &Path, name: &str) -> Vec<Vec3> {
    let floats: Vec<f32> = read_raw(dir, name).into_iter().map(f32::from_le_bytes).collect();
    floats.chunks_exact(3).map(Vec3::from_slice).collect()
}

/// The high mesh and the rays that `--write` left in `dir`.
fn read(dir: &Path) -> (Mesh, Rays) {
    let indices = read_raw(dir, "high_indices.u32").into_iter().map(u32::from_le_bytes).collect();
    let mut high = Mesh::new(read_vec3(dir, "high_positions.f32"), indices);
    high.normals = Some(read_vec3(dir, "high_normals.f32"));
    let rays = Rays {
        origins: read_vec3(dir, "ray_origins.f32"),
        directions: read_vec3(dir, "ray_directions.f32"),
        t_max: read_raw(dir, "ray_t_max.f32").into_iter().map(f32::from_le_bytes).collect(),
    };
    (high, rays)
}

/// Every four rays of `rays` (what the tracer walks together) twice in a row.
fn twice(rays: &Rays) -> Rays {
    fn doubled<T: Copy>(v: &[T]) -> Vec<T> {
        v.chunks(4).flat_map(|four| four.iter().chain(four)).copied().collect()
    }
    Rays {
        origins: doubled(&rays.origins),
        directions: doubled(&rays.directions),
        t_max: doubled(&rays.t_max),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let folder =
        |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).map(Path::new);
    let write = folder("--write");
    let (high, rays) = match folder("--read") {
        Some(dir) => read(dir),
        None => {
            let high = BumpySphere::default().mesh(4_000_000);
            let low = support::low_poly(&high, 500, 2048);
            let rays = primary_rays(&high, &low, &BakeOptions::default()).expect("the bake's rays");
            (high, rays)
        }
    };
    let doubled = args.iter().any(|a| a == "--twice");
    assert!(!(doubled && write.is_some()), "--twice traces the rays for timing only: not with --write");
    let rays = if doubled { twice(&rays) } else { rays };
    let threads = rayon::current_num_threads();
    println!("{} high triangles, {} rays (2048^2 x 4)", high.triangle_count(), rays.origins.len());
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a 1-thread pool");
    // The build runs on every thread (obvhs's `parallel` feature), as the bake's does.
    let (build_seconds, tracer) = best_of_3(|| BakeTracer::build(&high).expect("BVH"));
    let (one_seconds, distances) = best_of_3(|| one.install(|| tracer.nearest_hits(&rays, RayWalk::InFours)));
    let (all_seconds, _) = best_of_3(|| tracer.nearest_hits(&rays, RayWalk::InFours));
    let (alone_seconds, alone) = best_of_3(|| one.install(|| tracer.nearest_hits(&rays, RayWalk::Alone)));
    let same = distances.iter().zip(&alone).all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(same, "the rays walked four together found other hits than walked alone");
    let hits = distances.iter().filter(|d| d.is_finite()).count();
    let mrays = |seconds: f64| rays.origins.len() as f64 / seconds / 1e6;
    println!("BVH build {build_seconds:.3} s");
    println!(
        "rays four together on 1 thread {one_seconds:.3} s ({:.2} Mrays/s); \
         on {threads} threads {all_seconds:.3} s ({:.2} Mrays/s)",
        mrays(one_seconds),
        mrays(all_seconds)
    );
    println!(
        "rays one by one on 1 thread {alone_seconds:.3} s ({:.2} Mrays/s): the same distances, bit for bit",
        mrays(alone_seconds)
    );
    println!("{hits} hits ({:.4}% missed)", 100.0 * (1.0 - hits as f64 / rays.origins.len() as f64));
    let Some(dir) = write else { return };
    std::fs::create_dir_all(dir).expect("cannot create the output folder");
    let floats = |v: &[glam::Vec3]| {
        v.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect::<Vec<u8>>()
    };
    write_raw(dir, "high_positions.f32", &floats(&high.positions));
    write_raw(dir, "high_normals.f32", &floats(high.normals.as_deref().expect("the sphere's normals")));
    write_raw(
        dir,
        "high_indices.u32",
        &high.indices.iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>(),
    );
    write_raw(dir, "ray_origins.f32", &floats(&rays.origins));
    write_raw(dir, "ray_directions.f32", &floats(&rays.directions));
    write_raw(dir, "ray_t_max.f32", &rays.t_max.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>());
    write_raw(
        dir,
        "ray_hit_distances.f32",
        &distances.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(),
    );
    let report = format!(
        "{{\"high_triangles\": {}, \"rays\": {}, \"hits\": {hits}, \"threads\": {threads}, \
         \"bvh_build_seconds\": {build_seconds}, \"rays_seconds_1_thread\": {one_seconds}, \
         \"rays_seconds_all_threads\": {all_seconds}, \
         \"rays_seconds_1_thread_one_by_one\": {alone_seconds}}}",
        high.triangle_count(),
        rays.origins.len()
    );
    write_raw(dir, "lodbake.json", report.to_string().as_bytes());
    println!("written to {}", dir.display());
}
