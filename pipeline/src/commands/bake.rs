//! `lodbake bake --high HIGH --low LOW -o OUT.glb`: bakes the high mesh's normals (and heights) into the
//! low mesh's UV space and writes OUT.glb (the low mesh with TANGENT, the normal map as its material's
//! `normalTexture`, the height map referenced from the material's extras with its range) plus the maps
//! as OUT_normal.png and OUT_height.png next to it, all three as one output set (see
//! `lodbake_io::OutputSet`): replaced together or not at all.

use crate::cli::{BarProgress, CliError, Output};
use crate::{limits, stages};
use lodbake_bake::{BakeOptions, BakeReport, Bits, Green, MapSet, Space};
use lodbake_io::{GlbMesh, HeightRange, LoadReport, SaveReport, SceneLayout};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The detailed mesh whose normals are baked (.glb, .gltf, .obj or .ply); normals are computed when
    /// it has none.
    #[arg(long)]
    pub high: PathBuf,
    /// The low-poly mesh to bake into: needs UVs, normals and tangents (`lodbake uv`, `lodbake tangents`).
    #[arg(long)]
    pub low: PathBuf,
    /// Output .glb; the maps are also written as OUT_normal.png and OUT_height.png beside it.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Width and height of the maps, texels (16 to 16384).
    #[arg(long, default_value_t = BakeOptions::default().size)]
    pub size: u32,
    /// Stratified jittered rays per texel, averaged (1 to 64).
    #[arg(long, default_value_t = BakeOptions::default().samples)]
    pub samples: u32,
    /// Frame of the normal map. Only tangent-space maps go into the .glb's normalTexture.
    #[arg(long, value_enum, default_value_t = SpaceArg::Tangent)]
    pub space: SpaceArg,
    /// Maps to bake, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [MapArg::Normal, MapArg::Height])]
    pub maps: Vec<MapArg>,
    /// Distance outside the low surface where rays start, object units, at most the low mesh's
    /// bounding-box diagonal [default: measured].
    #[arg(long)]
    pub cage: Option<f32>,
    /// Distance inside the low surface rays still search, object units, at most the low mesh's
    /// bounding-box diagonal [default: measured].
    #[arg(long)]
    pub max_distance: Option<f32>,
    /// Texels of edge padding around the charts.
    #[arg(long, default_value_t = BakeOptions::default().padding)]
    pub padding: u32,
    /// Bits per channel of the normal map (the height map is always 16-bit).
    #[arg(long, value_enum, default_value_t = BitsArg::Eight)]
    pub bits: BitsArg,
    /// Green channel of the PNG: +y (OpenGL, glTF) or -y (DirectX). The .glb always gets +y, as glTF
    /// requires.
    #[arg(long, value_enum, default_value_t = GreenArg::Up, allow_hyphen_values = true)]
    pub green: GreenArg,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SpaceArg {
    Tangent,
    Object,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MapArg {
    Normal,
    Height,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BitsArg {
    #[value(name = "8")]
    Eight,
    #[value(name = "16")]
    Sixteen,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GreenArg {
    #[value(name = "+y")]
    Up,
    #[value(name = "-y")]
    Down,
}

#[derive(serde::Serialize)]
struct Report<'a> {
    high: &'a Path,
    low: &'a Path,
    output: &'a Path,
    normal_png: Option<PathBuf>,
    height_png: Option<PathBuf>,
    /// Whether the .glb carries the normal map as `normalTexture` (tangent space only).
    glb_normal_texture: bool,
    high_load: LoadReport,
    low_load: LoadReport,
    bake: BakeReport,
    save: SaveReport,
}

impl Args {
    /// The bake's options, checked against the limits before anything is read.
    pub fn options(&self, out: &Output) -> Result<BakeOptions, CliError> {
        let bad = CliError::bad_input;
        if stages::mesh_output_format(&self.output)? != lodbake_io::Format::Glb {
            return Err(bad(format!("{}: the bake writes a .glb", self.output.display())));
        }
        for suffix in ["normal", "height"] {
            stages::check_png_output(&sibling(&self.output, suffix))?;
        }
        limits::MAP_SIZE.check("--size", self.size).map_err(bad)?;
        out.limits.check_texture_size("--size", self.size)?;
        limits::SAMPLES.check("--samples", self.samples).map_err(bad)?;
        for (name, value) in [("--cage", self.cage), ("--max-distance", self.max_distance)] {
            if let Some(d) = value {
                limits::check_finite(name, d).map_err(bad)?;
            }
        }
        let options = BakeOptions {
            size: self.size,
            samples: self.samples,
            space: match self.space {
                SpaceArg::Tangent => Space::Tangent,
                SpaceArg::Object => Space::Object,
            },
            maps: MapSet {
                normal: self.maps.contains(&MapArg::Normal),
                height: self.maps.contains(&MapArg::Height),
                ..MapSet::NONE
            },
            cage: self.cage,
            max_distance: self.max_distance,
            padding: self.padding,
            bits: match self.bits {
                BitsArg::Eight => Bits::Eight,
                BitsArg::Sixteen => Bits::Sixteen,
            },
            green: match self.green {
                GreenArg::Up => Green::Up,
                GreenArg::Down => Green::Down,
            },
            ..BakeOptions::default()
        };
        options.check().map_err(|e| bad(format!("bake: {e}")))?;
        Ok(options)
    }
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let options = args.options(out)?;
    let high = stages::load(&args.high, &out.limits.load())?;
    let low = stages::load(&args.low, &out.limits.load())?;
    // The search distances are object units: bounded by the low mesh's size, known once it is read.
    let diagonal = low.mesh.bounds().diagonal();
    for (name, value) in [("--cage", options.cage), ("--max-distance", options.max_distance)] {
        if let Some(d) = value
            && limits::BAKE_DISTANCE_REL.check(name, d / diagonal).is_err()
        {
            return Err(CliError::bad_input(format!(
                "{name} = {d} object units is beyond the low mesh's bounding-box diagonal ({diagonal}): \
                 rays would reach its other side"
            )));
        }
    }
    // Taken before the bake, so that a second run writing the same outputs fails at once, not after it.
    let mut set = stages::output_files_beside(&args.output)?;
    let progress = out.progress("bake", 0);
    let names = stages::BakeNames { high: &args.high.to_string_lossy(), low: &args.low.to_string_lossy() };
    let baked = stages::bake(&high.mesh, &low.mesh, &options, &BarProgress(&progress), &names)?;

    let png =
        |suffix: &str, image: &image::DynamicImage| stages::png_bytes(&sibling(&args.output, suffix), image);
    let normal_png = baked.normal_map.as_ref().map(|m| png("normal", m)).transpose()?;
    let height_png = baked.height_map.as_ref().map(|m| png("height", m)).transpose()?;
    // glTF's normalTexture is tangent space with +Y green: a DirectX map is flipped back for the .glb.
    let glb_normal_png = match (&baked.normal_map, options.space, options.green) {
        (Some(map), Space::Tangent, Green::Down) => Some(png("normal", &invert_green(map))?),
        (Some(_), Space::Tangent, Green::Up) => normal_png.clone(),
        _ => None,
    };
    let height_range = HeightRange::from(baked.height_range);
    let material = stages::glb_material(
        "baked",
        glb_normal_png.as_deref(),
        height_png.as_deref().map(|png| (png, height_range)),
    );
    // The maps and the .glb are one set: a kill, a full disk or a failure at any point leaves the old
    // files or the new ones, never a new map beside an old .glb.
    let mut add_png = |suffix: &str, bytes: &Option<Vec<u8>>| -> Result<Option<PathBuf>, CliError> {
        let Some(bytes) = bytes else { return Ok(None) };
        let path = sibling(&args.output, suffix);
        set.add(&stages::file_name(&path)?, bytes)?;
        Ok(Some(path))
    };
    let normal_png_path = add_png("normal", &normal_png)?;
    let height_png_path = add_png("height", &height_png)?;
    let save = lodbake_io::add_glb_scene(
        &mut set,
        &stages::file_name(&args.output)?,
        &[GlbMesh { name: "low", mesh: &low.mesh, material: Some(material) }],
        SceneLayout::OneScene,
    )?;
    set.commit()?;
    let report = Report {
        high: &args.high,
        low: &args.low,
        output: &args.output,
        normal_png: normal_png_path,
        height_png: height_png_path,
        glb_normal_texture: glb_normal_png.is_some(),
        high_load: high.report,
        low_load: low.report,
        bake: baked.report,
        save,
    };
    out.report(&report, || human_summary(&report))
}

/// `OUT.glb` -> `OUT_<suffix>.png` in the same folder.
fn sibling(output: &Path, suffix: &str) -> PathBuf {
    let stem = output.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default();
    output.with_file_name(format!("{stem}_{suffix}.png"))
}

/// The map with its green channel complemented: -Y <-> +Y.
fn invert_green(map: &image::DynamicImage) -> image::DynamicImage {
    let mut map = map.clone();
    match &mut map {
        image::DynamicImage::ImageRgb8(m) => m.pixels_mut().for_each(|p| p[1] = u8::MAX - p[1]),
        image::DynamicImage::ImageRgb16(m) => m.pixels_mut().for_each(|p| p[1] = u16::MAX - p[1]),
        _ => unreachable!("the bake writes Rgb8 or Rgb16 normal maps"),
    }
    map
}

fn human_summary(r: &Report) -> String {
    let b = &r.bake;
    let t = &b.timings;
    let mut text = format!(
        "{}: {}^2 {} map from {} onto {} triangles, {} samples/texel\n\
         {} texels covered ({:.1}%), {} padded; {} rays, {} misses ({:.3}%), {} unresolved\n\
         cage {:.5} ({:.2}% of diagonal), max distance {:.5} ({:.2}%){}; heights {:.5} .. {:.5}\n\
         BVH {:.2} s, rays {:.2} s ({:.2} Mrays/s), dilation {:.3} s, encode {:.3} s, total {:.2} s",
        r.output.display(),
        b.size,
        match b.space {
            Space::Tangent => "tangent-space",
            Space::Object => "object-space",
        },
        b.high_triangles,
        b.low_triangles,
        b.samples_per_texel,
        b.texels_covered,
        100.0 * b.coverage_fraction,
        b.texels_padded,
        b.rays,
        b.misses,
        100.0 * b.miss_fraction,
        b.unresolved,
        b.cage_distance,
        100.0 * b.cage_distance_rel,
        b.max_distance,
        100.0 * b.max_distance_rel,
        if b.distances_measured { " (measured)" } else { "" },
        b.height_min,
        b.height_max,
        t.bvh_build_seconds,
        t.rays_seconds,
        t.mrays_per_second,
        t.dilation_seconds,
        t.encode_seconds,
        t.total_seconds
    );
    for path in [&r.normal_png, &r.height_png].into_iter().flatten() {
        text.push_str(&format!("\nwrote {}", path.display()));
    }
    if b.high_normals_computed {
        text.push_str("\nthe high mesh had no normals: computed them (angle-weighted)");
    }
    if b.low_triangles_without_uv_area > 0 {
        text.push_str(&format!(
            "\n{} low triangles have no UV area: nothing baked for them",
            b.low_triangles_without_uv_area
        ));
    }
    if b.space == Space::Object {
        text.push_str("\nobject-space map: not used as the .glb's normalTexture (glTF's is tangent space)");
    }
    text
}
