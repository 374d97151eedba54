//! `lodbake bake --high HIGH --low LOW -o OUT.glb [--maps ...]`: bakes the high asset's detail into the
//! low mesh's UV space and writes OUT.glb (the low mesh with TANGENT and one material using every map
//! baked: `normalTexture`, `baseColorTexture`, the ORM image as `metallicRoughnessTexture` and/or
//! `occlusionTexture`, `emissiveTexture`, and the height map referenced from the material's extras with
//! its range) plus each map as OUT_<map>.png beside it, all as one output set (see
//! `lodbake_io::OutputSet`): replaced together or not at all.
//!
//! The material maps come from the high asset's materials (glTF, OBJ + MTL, PLY vertex colours), read
//! as a scene with its textures decoded and looked up at every ray's hit; a multi-material high becomes
//! one material. A glTF or OBJ high is read that way for the normal map too, so that its own normal maps
//! go into the LOD's.

use crate::cli::{BarProgress, CliError, Output};
use crate::{limits, stages};
use lodbake_bake::{BakeOptions, BakeReport, Bits, Green, MapSet, SceneMaterial, Space};
use lodbake_io::{GlbMesh, HeightRange, LoadReport, OrmSlots, SaveReport, SceneLayout};
use lodbake_mesh::Mesh;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The detailed asset whose surface and materials are baked (.glb, .gltf, .obj or .ply); normals are
    /// computed when it has none.
    #[arg(long)]
    pub high: PathBuf,
    /// The low-poly mesh to bake into: needs UVs, normals and tangents (`lodbake uv`, `lodbake tangents`).
    #[arg(long)]
    pub low: PathBuf,
    /// Output .glb; each map is also written beside it as OUT_normal.png, OUT_height.png,
    /// OUT_base_color.png, OUT_orm.png (occlusion, roughness, metallic) and OUT_emissive.png.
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
    /// Maps to bake, comma-separated: the material maps read the high asset's materials (factors,
    /// textures, vertex colours); `ao` is ambient occlusion of the high geometry, into the ORM image's red
    /// channel (times the material's occlusion when both are asked for).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [MapArg::Normal, MapArg::Height])]
    pub maps: Vec<MapArg>,
    /// Ambient-occlusion rays per bake sample (1 to 4096), cosine-weighted over the hemisphere.
    #[arg(long, default_value_t = BakeOptions::default().ao_rays)]
    pub ao_rays: u32,
    /// How far an occluder still darkens ambient occlusion, object units [default: unlimited].
    #[arg(long)]
    pub ao_distance: Option<f32>,
    /// Distance outside the low surface where rays start, object units, at most the low mesh's
    /// bounding-box diagonal, on every chart [default: measured for each chart].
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
    BaseColor,
    MetallicRoughness,
    Occlusion,
    Emissive,
    Ao,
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
    /// The PNG files written, by map (`normal`, `height`, `base_color`, `orm`, `emissive`).
    maps: std::collections::BTreeMap<&'static str, PathBuf>,
    /// Whether the .glb carries the normal map as `normalTexture` (tangent space only).
    glb_normal_texture: bool,
    /// How the high asset was read: as a mesh, or as a scene whose materials the rays sampled.
    high_load: HighLoad,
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
        let maps = self.map_set();
        for suffix in maps.image_names() {
            stages::check_png_output(&sibling(&self.output, suffix))?;
        }
        limits::MAP_SIZE.check("--size", self.size).map_err(bad)?;
        out.limits.check_texture_size("--size", self.size)?;
        limits::SAMPLES.check("--samples", self.samples).map_err(bad)?;
        for (name, value) in [
            ("--cage", self.cage),
            ("--max-distance", self.max_distance),
            ("--ao-distance", self.ao_distance),
        ] {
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
            maps,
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
            ao_rays: self.ao_rays,
            ao_distance: self.ao_distance,
            ..BakeOptions::default()
        };
        options.check().map_err(|e| bad(format!("bake: {e}")))?;
        Ok(options)
    }
}

impl Args {
    fn map_set(&self) -> MapSet {
        let has = |map| self.maps.contains(&map);
        MapSet {
            normal: has(MapArg::Normal),
            height: has(MapArg::Height),
            base_color: has(MapArg::BaseColor),
            metallic_roughness: has(MapArg::MetallicRoughness),
            occlusion: has(MapArg::Occlusion),
            emissive: has(MapArg::Emissive),
            ao: has(MapArg::Ao),
        }
    }
}

/// How the high asset was read.
#[derive(serde::Serialize)]
#[serde(rename_all = "snake_case")]
enum HighLoad {
    /// As one mesh (no map needed its materials).
    Mesh(LoadReport),
    /// As a scene, flattened, its materials looked up at every hit.
    Scene {
        primitives: usize,
        materials: usize,
        textures: usize,
        /// Material properties the LOD's one material does not carry (alpha modes: the LOD is opaque,
        /// its base colour map keeps the alpha).
        not_carried: Vec<String>,
        /// Whether a high material is double-sided, and so the LOD's.
        double_sided: bool,
    },
}

/// The high asset: its mesh (a scene flattened in its default scene) and, when read as a scene, the
/// scene whose materials the bake samples.
struct High {
    mesh: Mesh,
    scene: Option<lodbake_io::Scene>,
    load: HighLoad,
}

/// Reads the high asset as a scene when a map needs its materials, or when it is a glTF or OBJ file
/// (its own normal maps go into the normal map); else as a mesh.
fn load_high(path: &std::path::Path, maps: &MapSet, out: &Output) -> Result<High, CliError> {
    if !(maps.needs_material() || (maps.normal && stages::has_materials_format(path))) {
        let loaded = stages::load(path, &out.limits.load())?;
        return Ok(High { mesh: loaded.mesh, scene: None, load: HighLoad::Mesh(loaded.report) });
    }
    let stages::TexturedAsset { scene, mesh, primitives, .. } =
        stages::load_textured(path, &out.limits.load())?;
    let mut not_carried = Vec::new();
    for (i, material) in scene.materials.iter().enumerate() {
        let name = material.name.clone().unwrap_or_else(|| format!("material {i}"));
        if material.alpha_mode != lodbake_scene::AlphaMode::Opaque {
            not_carried.push(format!("{name}: alpha mode {:?} (the LOD is opaque)", material.alpha_mode));
        }
    }
    let load = HighLoad::Scene {
        primitives,
        materials: scene.materials.len(),
        textures: scene.textures.len(),
        not_carried,
        double_sided: stages::lod_is_double_sided(&scene),
    };
    Ok(High { mesh, scene: Some(scene), load })
}

pub fn run(args: &Args, out: &Output) -> Result<(), CliError> {
    let options = args.options(out)?;
    let high = load_high(&args.high, &options.maps, out)?;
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
    let material = high
        .scene
        .as_ref()
        .map(|scene| SceneMaterial::new(scene, None, &high.mesh))
        .transpose()
        .map_err(|e| CliError::bad_input(format!("{}: {e}", args.high.display())))?;
    // Taken before the bake, so that a second run writing the same outputs fails at once, not after it.
    let mut set = stages::output_files_beside(&args.output)?;
    let progress = out.progress("bake", 0);
    let names = stages::BakeNames { high: &args.high.to_string_lossy(), low: &args.low.to_string_lossy() };
    let material = material.as_ref().map(|m| m as &dyn lodbake_bake::HighMaterial);
    let baked =
        stages::bake(&high.mesh, None, material, &low.mesh, &options, &BarProgress(&progress), &names)?;

    let png =
        |suffix: &str, image: &image::DynamicImage| stages::png_bytes(&sibling(&args.output, suffix), image);
    let encoded = baked
        .images()
        .into_iter()
        .map(|(suffix, map)| Ok((suffix, png(suffix, map)?)))
        .collect::<Result<Vec<(&str, Vec<u8>)>, CliError>>()?;
    let encoded_map =
        |suffix: &str| encoded.iter().find(|(s, _)| *s == suffix).map(|(_, png)| png.as_slice());
    // glTF's normalTexture is tangent space with +Y green: a DirectX map is flipped back for the .glb.
    let flipped_normal_png = match (&baked.normal_map, options.space, options.green) {
        (Some(map), Space::Tangent, Green::Down) => Some(png("normal", &invert_green(map))?),
        _ => None,
    };
    let glb_normal_png = match (options.space, options.green) {
        (Space::Tangent, Green::Down) => flipped_normal_png.as_deref(),
        (Space::Tangent, Green::Up) => encoded_map("normal"),
        (Space::Object, _) => None,
    };
    let height_range = HeightRange::from(baked.height_range);
    let material = lodbake_io::GlbMaterial {
        base_color_png: encoded_map("base_color"),
        orm_png: encoded_map("orm"),
        orm_slots: OrmSlots {
            occlusion: options.maps.occlusion || options.maps.ao,
            metallic_roughness: options.maps.metallic_roughness,
        },
        emissive_png: encoded_map("emissive"),
        double_sided: matches!(high.load, HighLoad::Scene { double_sided: true, .. }),
        ..stages::glb_material("baked", glb_normal_png, encoded_map("height").map(|png| (png, height_range)))
    };
    // The maps and the .glb are one set: a kill, a full disk or a failure at any point leaves the old
    // files or the new ones, never a new map beside an old .glb.
    let mut maps = std::collections::BTreeMap::new();
    for (suffix, bytes) in &encoded {
        let path = sibling(&args.output, suffix);
        set.add(&stages::file_name(&path)?, bytes)?;
        maps.insert(*suffix, path);
    }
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
        maps,
        glb_normal_texture: glb_normal_png.is_some(),
        high_load: high.load,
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
         {} texels covered ({:.1}%), {} padded; {} rays, {} misses ({:.3}%) in {} of {} charts, {} took \
         the closest point, {} unresolved\n\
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
        b.misses_by_chart.len(),
        b.charts,
        b.nearest_point_fallbacks,
        b.unresolved,
        b.cage_distance,
        100.0 * b.cage_distance_rel,
        b.max_distance,
        100.0 * b.max_distance_rel,
        if b.distances_measured { " (measured; the cage chart by chart, the largest shown)" } else { "" },
        b.height_min,
        b.height_max,
        t.bvh_build_seconds,
        t.rays_seconds,
        t.mrays_per_second,
        t.dilation_seconds,
        t.encode_seconds,
        t.total_seconds
    );
    if let HighLoad::Scene { primitives, materials, textures, not_carried, .. } = &r.high_load {
        text.push_str(&format!(
            "\nmaterials of {primitives} primitives sampled at every hit ({materials} materials, {textures} textures)"
        ));
        for what in not_carried {
            text.push_str(&format!("\nnot carried: {what}"));
        }
    }
    if let Some(rays) = b.ao_rays_per_sample {
        text.push_str(&format!("\nambient occlusion: {rays} rays a sample, {} in all", b.ao_rays));
    }
    for path in r.maps.values() {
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
