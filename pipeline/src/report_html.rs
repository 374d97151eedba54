//! report.html: one self-contained page (every image inlined as a base64 data URI, no script, no external
//! style) showing the figure, the renders of each view side by side with their FLIP heat maps, and tables
//! of metrics and timings. The images are read back from the files the run wrote, so the page shows
//! exactly what is on disk.

use super::report::{PipelineReport, mib};
use std::fmt::Write;
use std::path::PathBuf;

/// The page for `report`, whose file named `name` is at `path_of(name)` (the run's staged files); `json`
/// is report.json's text, shown at the bottom.
pub fn render_page(
    report: &PipelineReport,
    json: &str,
    path_of: impl Fn(&str) -> PathBuf,
) -> Result<String, String> {
    let image = |name: &str| -> Result<String, String> {
        let path = path_of(name);
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(format!(
            "<img src=\"data:image/png;base64,{}\" alt=\"{}\" title=\"{}\">",
            base64(&bytes),
            escape(name),
            escape(name)
        ))
    };
    let mut page = String::new();
    let title = format!("lodbake: {} ({})", report.recipe, report.input.source);
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>{STYLE}</style></head><body>\n<h1>{}</h1>\n<p>Input: {} triangles, {} vertices, bounding-box diagonal {:.4}.</p>\n",
        escape(&title),
        escape(&title),
        report.input.triangles,
        report.input.vertices,
        report.input.bbox_diagonal
    );
    if let Some(figure) = &report.figure {
        let _ = writeln!(
            page,
            "<h2>Figure</h2><p>Original / simplified / simplified + normal map.</p><div class=\"figure\">{}</div>",
            image(figure)?
        );
    }

    page += "<h2>Levels</h2>\n<table><tr><th>level</th><th>triangles</th><th>map</th><th>FLIP without map</th><th>FLIP with map</th><th>ratio</th><th>SSIM without</th><th>SSIM with</th><th>PSNR without (dB)</th><th>PSNR with (dB)</th><th>Hausdorff (rel)</th><th>RMS (rel)</th></tr>\n";
    for l in &report.levels {
        let s = &l.summary;
        let _ = writeln!(
            page,
            "<tr><td>{}</td><td>{}</td><td>{}&sup2;</td><td>{:.4}</td><td>{:.4}</td><td>{:.3}</td><td>{:.4}</td><td>{:.4}</td><td>{:.2}</td><td>{:.2}</td><td>{:.5}</td><td>{:.5}</td></tr>",
            l.level,
            l.triangles,
            l.map_size_px,
            s.flip_mean_without_map,
            s.flip_mean_with_map,
            s.flip_ratio_with_to_without,
            s.ssim_without_map,
            s.ssim_with_map,
            s.psnr_db_without_map,
            s.psnr_db_with_map,
            s.hausdorff_rel,
            s.rms_distance_rel
        );
    }
    page += "</table>\n";

    for l in &report.levels {
        let _ = writeln!(
            page,
            "<h2>Level {}: {} triangles, {}&sup2; map</h2>\n<div class=\"maps\">{}{}{}</div>",
            l.level,
            l.triangles,
            l.map_size_px,
            image(&l.normal_map)?,
            match &l.height_map {
                Some(h) => image(h)?,
                None => String::new(),
            },
            l.material_maps.values().map(|m| image(m)).collect::<Result<String, _>>()?
        );
        page += "<table class=\"views\"><tr><th>view</th><th>original</th><th>simplified</th><th>simplified + normal map</th><th>FLIP, simplified</th><th>FLIP, with map</th></tr>\n";
        for (view, original) in l.views.iter().zip(&report.original_renders) {
            let _ = writeln!(
                page,
                "<tr><td>{}&deg;<br>FLIP {:.4} / {:.4}<br>SSIM {:.4} / {:.4}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                view.azimuth_deg,
                view.without_map.flip_mean,
                view.with_map.flip_mean,
                view.without_map.ssim,
                view.with_map.ssim,
                image(original)?,
                image(&view.without_map.render)?,
                image(&view.with_map.render)?,
                image(&view.without_map.flip_heat_map)?,
                image(&view.with_map.flip_heat_map)?
            );
        }
        page += "</table>\n";
    }

    if let Some(t) = &report.timings {
        page += "<h2>Timings</h2>\n<table><tr><th>stage</th><th>seconds</th><th>CPU seconds</th><th>peak memory (MiB)</th></tr>\n";
        for s in &t.stages {
            let _ = writeln!(
                page,
                "<tr><td>{}</td><td>{:.3}</td><td>{}</td><td>{}</td></tr>",
                escape(&s.stage),
                s.seconds,
                s.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
                mib(s.peak_memory_bytes)
            );
        }
        let _ = writeln!(
            page,
            "<tr><th>total</th><th>{:.3}</th><th>{}</th><th>{}</th></tr></table>",
            t.total_seconds,
            t.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
            mib(t.peak_memory_bytes)
        );
    }

    let _ = write!(
        page,
        "<details><summary>report.json</summary><pre>{}</pre></details>\n</body></html>\n",
        escape(json)
    );
    Ok(page)
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em;background:#fafafa;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}\
.views img{width:256px;image-rendering:pixelated}.maps img{width:384px;margin-right:8px}\
.figure img{max-width:100%}pre{font-size:12px}";

/// Escapes text for HTML element content and attribute values.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out += "&amp;",
            '<' => out += "&lt;",
            '>' => out += "&gt;",
            '"' => out += "&quot;",
            '\'' => out += "&#39;",
            c => out.push(c),
        }
    }
    out
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let n = (chunk[0] as u32) << 16
            | (*chunk.get(1).unwrap_or(&0) as u32) << 8
            | *chunk.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::report::tests::sample_report;
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn the_page_inlines_every_image_the_report_names() {
        let dir = std::env::temp_dir().join(format!("lodbake-html-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let report = sample_report();
        let mut names = report.original_renders.clone();
        names.push(report.levels[0].normal_map.clone());
        for v in &report.levels[0].views {
            for s in [&v.without_map, &v.with_map] {
                names.push(s.render.clone());
                names.push(s.flip_heat_map.clone());
            }
        }
        for name in &names {
            std::fs::write(dir.join(name), name.as_bytes()).unwrap();
        }
        let page = render_page(&report, "{\"recipe\": \"demo\"}", |name| dir.join(name)).unwrap();
        assert_eq!(page.matches("data:image/png;base64,").count(), names.len());
        for name in &names {
            assert!(page.contains(&base64(name.as_bytes())), "{name}");
        }
        assert!(page.contains("<td>0.3000</td><td>0.1000</td><td>0.333</td>"), "level table");
        assert!(page.contains("<td>bake</td><td>1.500</td><td>2.50</td><td>3</td>"), "timings table");
        assert!(!page.contains("src=\"http") && !page.contains("<script"), "self-contained");
        assert!(page.contains("<pre>{&quot;recipe&quot;: &quot;demo&quot;}</pre>"), "report.json, escaped");
        std::fs::remove_file(dir.join(&names[0])).unwrap();
        let missing = render_page(&report, "{\"recipe\": \"demo\"}", |name| dir.join(name)).unwrap_err();
        assert!(missing.contains("original_0.png"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn escaping_neutralises_markup() {
        assert_eq!(escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }
}
