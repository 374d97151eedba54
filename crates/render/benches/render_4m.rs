//! Time to upload and render a 4M-triangle mesh (the procedural bumpy sphere) at 1024^2 with MSAA 4,
//! Phong and flat shading, on whatever adapter `Renderer::new` picks (`WGPU_BACKEND` chooses the
//! backend). Prints the adapter, the seconds, and peak memory (VmHWM).
//!
//! `cargo bench -p lodbake-render --bench render_4m`

use lodbake_procedural::BumpySphere;
use lodbake_render::{Material, RenderOptions, Renderer, Shading, View};
use std::time::Instant;

const TRIANGLES: usize = 4_000_000;

fn main() {
    let start = Instant::now();
    let mesh = BumpySphere::default().mesh(TRIANGLES);
    println!(
        "mesh: {} triangles, {} vertices, generated in {:.2} s",
        mesh.triangle_count(),
        mesh.vertex_count(),
        start.elapsed().as_secs_f64()
    );
    let renderer = match Renderer::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("no adapter, nothing to measure: {e}");
            return;
        }
    };
    println!("adapter: {}", renderer.adapter_name());
    let start = Instant::now();
    let gpu_mesh = renderer.upload_mesh(&mesh).expect("upload");
    let gpu_material = renderer.upload_material(&Material::default()).expect("no textures");
    println!("upload: {:.3} s", start.elapsed().as_secs_f64());
    let view = View::orbit(mesh.bounds(), 30.0, 20.0);
    for shading in [Shading::Phong, Shading::Flat] {
        let options = RenderOptions { shading, ..RenderOptions::new(view) };
        // The first render compiles the pipeline; the second is the steady state.
        for run in ["first (compiles the pipeline)", "second"] {
            let start = Instant::now();
            let image = renderer.render(&gpu_mesh, &gpu_material, &options).expect("render");
            let seconds = start.elapsed().as_secs_f64();
            let foreground = image.pixels().filter(|p| p[3] > 0).count();
            println!(
                "render {shading:?} 1024x1024 MSAA 4, {run}: {seconds:.3} s ({:.1} Mtriangles/s), {:.0}% of pixels covered",
                mesh.triangle_count() as f64 / seconds / 1e6,
                100.0 * foreground as f64 / (1024.0 * 1024.0)
            );
        }
    }
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    if let Some(line) = status.lines().find(|l| l.starts_with("VmHWM")) {
        println!("peak memory: {}", line.trim_start_matches("VmHWM:").trim());
    }
}
