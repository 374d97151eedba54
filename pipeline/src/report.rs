//! report.json: what a run did, level by level, with every stage's own report and every metric. File
//! names are relative to the output folder and nothing depends on the machine or the clock unless the
//! plan asks for timings, so two runs of one recipe write the same bytes.

use super::meter::StageTiming;
use serde::Serialize;

#[derive(Serialize)]
pub struct PipelineReport {
    /// Recipe file stem, or "demo".
    pub recipe: String,
    pub input: InputReport,
    pub render: RenderSettings,
    pub levels: Vec<LevelReport>,
    /// Renders of the original mesh, one per view, in `render.azimuths_deg` order.
    pub original_renders: Vec<String>,
    /// The three-panel figure (original / simplified / simplified + normal map) of the last level.
    pub figure: Option<String>,
    /// Every file of the folder written before this report, with its size and SHA-256: what a reader
    /// checks the folder against. `manifest.json` lists these, report.json and report.html.
    pub files: Vec<lodbake_io::ManifestEntry>,
    /// Only when the plan asked for timings: they differ from run to run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timings: Option<Timings>,
}

#[derive(Serialize)]
pub struct InputReport {
    /// The file as the recipe names it, or the generator and its triangle count.
    pub source: String,
    pub triangles: usize,
    pub vertices: usize,
    pub bbox_diagonal: f32,
    /// The loader's or generator's own report.
    pub stage: serde_json::Value,
}

#[derive(Serialize)]
pub struct RenderSettings {
    pub size_px: u32,
    pub azimuths_deg: Vec<f32>,
    pub elevation_deg: f32,
}

#[derive(Serialize)]
pub struct LevelReport {
    pub level: usize,
    pub target_triangles: usize,
    pub triangles: usize,
    pub vertices: usize,
    pub map_size_px: u32,
    /// The mesh's name inside the GLB.
    pub mesh_name: String,
    pub normal_map: String,
    pub height_map: Option<String>,
    /// The material maps baked from a textured input, by map (`base_color`, `orm`, `emissive`).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub material_maps: std::collections::BTreeMap<String, String>,
    /// How the level's mesh was made: `source` (`keep_topology` or `proxy`), the `reason`, and the
    /// remeshing proxy's report (`null` when the topology was kept).
    pub source: serde_json::Value,
    /// Each stage's own report, as that stage serialises it.
    pub simplify: serde_json::Value,
    pub atlas: serde_json::Value,
    pub tangents: serde_json::Value,
    pub bake: serde_json::Value,
    /// Metro-style distances between the original and this level (metrics crate).
    pub geometric_error: serde_json::Value,
    pub views: Vec<ViewReport>,
    pub summary: LevelSummary,
}

/// Image scores of one render against the original's render of the same view.
#[derive(Clone, Serialize)]
pub struct ImageScores {
    pub render: String,
    pub flip_heat_map: String,
    /// Mean FLIP over the union of the foreground masks (0 = identical, 1 = maximally different).
    pub flip_mean: f64,
    /// SSIM on luminance over the same pixels (1 = identical).
    pub ssim: f64,
    pub psnr_db: f64,
    /// The metrics crate's full report (percentiles, pixel counts).
    pub detail: serde_json::Value,
}

#[derive(Serialize)]
pub struct ViewReport {
    pub azimuth_deg: f32,
    /// The simplified mesh, Phong-shaded with its vertex normals.
    pub without_map: ImageScores,
    /// The simplified mesh shaded with its baked normal map.
    pub with_map: ImageScores,
}

/// Means over the views: the figures a build system chooses levels by.
#[derive(Serialize)]
pub struct LevelSummary {
    pub flip_mean_without_map: f64,
    pub flip_mean_with_map: f64,
    /// flip_mean_with_map / flip_mean_without_map: below 1 when the map brings detail back.
    pub flip_ratio_with_to_without: f64,
    pub ssim_without_map: f64,
    pub ssim_with_map: f64,
    pub psnr_db_without_map: f64,
    pub psnr_db_with_map: f64,
    /// Symmetric Hausdorff distance between original and level, relative to the bbox diagonal.
    pub hausdorff_rel: f64,
    /// RMS surface distance, relative to the bbox diagonal.
    pub rms_distance_rel: f64,
}

impl LevelSummary {
    /// Averages the per-view scores; `hausdorff_rel` and `rms_distance_rel` come from the geometric error.
    pub fn of_views(views: &[ViewReport], hausdorff_rel: f64, rms_distance_rel: f64) -> LevelSummary {
        // A view where neither the original nor the level shows anything (a flat asset seen edge-on)
        // scores as identical; counting it would flatter the level.
        let seen: Vec<&ViewReport> = views.iter().filter(|v| !v.with_map.nothing_seen()).collect();
        let mean = |score: fn(&ViewReport) -> f64| {
            if seen.is_empty() {
                f64::NAN
            } else {
                seen.iter().map(|v| score(v)).sum::<f64>() / seen.len() as f64
            }
        };
        let flip_without = mean(|v| v.without_map.flip_mean);
        let flip_with = mean(|v| v.with_map.flip_mean);
        LevelSummary {
            flip_mean_without_map: flip_without,
            flip_mean_with_map: flip_with,
            flip_ratio_with_to_without: flip_with / flip_without,
            ssim_without_map: mean(|v| v.without_map.ssim),
            ssim_with_map: mean(|v| v.with_map.ssim),
            psnr_db_without_map: mean(|v| v.without_map.psnr_db),
            psnr_db_with_map: mean(|v| v.with_map.psnr_db),
            hausdorff_rel,
            rms_distance_rel,
        }
    }
}

impl ImageScores {
    /// Whether neither render had a foreground pixel (the scores are then those of identical images).
    pub fn nothing_seen(&self) -> bool {
        self.detail["foreground_pixels"] == 0
    }
}

#[derive(Serialize)]
pub struct Timings {
    pub stages: Vec<StageTiming>,
    pub total_seconds: f64,
    pub cpu_seconds: Option<f64>,
    pub peak_memory_bytes: Option<u64>,
}

/// The closing table printed on stderr: one row per level, the with/without-map comparison the demo
/// exists to show.
pub fn summary_table(report: &PipelineReport) -> String {
    let mut text = format!(
        "{}: {} ({} triangles)\n{:>6} {:>9} {:>9} {:>10} {:>10} {:>7} {:>8} {:>8} {:>10}\n",
        report.recipe,
        report.input.source,
        report.input.triangles,
        "level",
        "triangles",
        "map",
        "FLIP plain",
        "FLIP map",
        "ratio",
        "SSIM pl.",
        "SSIM map",
        "Hausd. rel"
    );
    for l in &report.levels {
        let s = &l.summary;
        text += &format!(
            "{:>6} {:>9} {:>9} {:>10.4} {:>10.4} {:>7.3} {:>8.4} {:>8.4} {:>10.5}\n",
            l.level,
            l.triangles,
            format!("{0}^2", l.map_size_px),
            s.flip_mean_without_map,
            s.flip_mean_with_map,
            s.flip_ratio_with_to_without,
            s.ssim_without_map,
            s.ssim_with_map,
            s.hausdorff_rel
        );
    }
    if let Some(t) = &report.timings {
        text += &format!("{:<24} {:>9} {:>9} {:>9}\n", "stage", "seconds", "CPU s", "peak MiB");
        for s in &t.stages {
            text += &format!(
                "{:<24} {:>9.3} {:>9} {:>9}\n",
                s.stage,
                s.seconds,
                s.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
                mib(s.peak_memory_bytes)
            );
        }
        text += &format!(
            "{:<24} {:>9.3} {:>9} {:>9}\n",
            "total",
            t.total_seconds,
            t.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
            mib(t.peak_memory_bytes)
        );
    }
    text
}

pub fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("-".to_string(), |b| format!("{:.0}", b as f64 / (1024.0 * 1024.0)))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn scores(name: &str, flip: f64, ssim: f64) -> ImageScores {
        ImageScores {
            render: format!("{name}.png"),
            flip_heat_map: format!("{name}_flip.png"),
            flip_mean: flip,
            ssim,
            psnr_db: 30.0,
            detail: serde_json::Value::Null,
        }
    }

    /// A two-view, one-level report, for this module's and report_html's tests.
    pub(crate) fn sample_report() -> PipelineReport {
        let views = vec![
            ViewReport {
                azimuth_deg: 0.0,
                without_map: scores("plain_0", 0.2, 0.8),
                with_map: scores("mapped_0", 0.05, 0.95),
            },
            ViewReport {
                azimuth_deg: 90.0,
                without_map: scores("plain_90", 0.4, 0.7),
                with_map: scores("mapped_90", 0.15, 0.85),
            },
        ];
        let summary = LevelSummary::of_views(&views, 0.01, 0.002);
        PipelineReport {
            recipe: "demo".into(),
            input: InputReport {
                source: "bumpy-sphere <4000000>".into(),
                triangles: 4_000_000,
                vertices: 2_000_002,
                bbox_diagonal: 3.4,
                stage: serde_json::Value::Null,
            },
            render: RenderSettings { size_px: 64, azimuths_deg: vec![0.0, 90.0], elevation_deg: 20.0 },
            levels: vec![LevelReport {
                level: 0,
                target_triangles: 500,
                triangles: 498,
                vertices: 251,
                map_size_px: 256,
                mesh_name: "LOD0".into(),
                normal_map: "normal.png".into(),
                height_map: None,
                material_maps: Default::default(),
                source: serde_json::Value::Null,
                simplify: serde_json::Value::Null,
                atlas: serde_json::Value::Null,
                tangents: serde_json::Value::Null,
                bake: serde_json::Value::Null,
                geometric_error: serde_json::Value::Null,
                views,
                summary,
            }],
            original_renders: vec!["original_0.png".into(), "original_90.png".into()],
            figure: None,
            files: Vec::new(),
            timings: Some(Timings {
                stages: vec![StageTiming {
                    stage: "bake".into(),
                    seconds: 1.5,
                    cpu_seconds: Some(2.5),
                    peak_memory_bytes: Some(3 << 20),
                    peak_is_per_stage: true,
                }],
                total_seconds: 1.5,
                cpu_seconds: Some(2.5),
                peak_memory_bytes: Some(3 << 20),
            }),
        }
    }

    #[test]
    fn the_summary_averages_views_and_the_table_shows_both_flips() {
        let report = sample_report();
        let s = &report.levels[0].summary;
        assert!((s.flip_mean_without_map - 0.3).abs() < 1e-12);
        assert!((s.flip_mean_with_map - 0.1).abs() < 1e-12);
        assert!((s.flip_ratio_with_to_without - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.ssim_with_map - 0.9).abs() < 1e-12 && (s.ssim_without_map - 0.75).abs() < 1e-12);
        let table = summary_table(&report);
        assert!(table.contains("0.3000") && table.contains("0.1000") && table.contains("0.333"), "{table}");
        assert!(table.contains("bake") && table.contains("1.500") && table.contains("2.50"), "{table}");
    }

    #[test]
    fn timings_are_left_out_of_the_json_when_not_asked_for() {
        let mut report = sample_report();
        assert!(serde_json::to_string(&report).unwrap().contains("\"timings\""));
        report.timings = None;
        let json: serde_json::Value = serde_json::to_value(&report).unwrap();
        assert!(json.get("timings").is_none());
        assert_eq!(json["levels"][0]["triangles"], 498);
    }
}
