//! Recipes: the TOML a build system hands to `lodbake run`. Parsed strictly (an unknown key is an error
//! naming its line), then checked and turned into a [`Plan`] whose paths are resolved against the recipe's
//! folder, so that a recipe means the same thing whatever the working directory.
//!
//! ```toml
//! [input]                      # exactly one of `file` or `generator`
//! generator = "bumpy-sphere"   # "bumpy-sphere" or "relief-plane"
//! triangles = 4000000          # generator only
//! # file = "meshes/statue.obj" # glTF/GLB, OBJ or PLY, relative to this recipe
//!
//! [bake]
//! samples = 4                  # rays per texel (supersampling), default 4
//! height_map = true            # also bake the 16-bit height map, default true
//! material = true              # a textured input's look (base colour, ORM, emissive) too, default true
//! ao = false                   # ambient occlusion of the input into the ORM map's red channel, default false
//!
//! [render]
//! size = 512                   # square renders, pixels, default 512
//! azimuths_deg = [0, 90, 180, 270]
//! elevation_deg = 20
//!
//! [[level]]                    # one LOD per entry, finest first
//! triangles = 500
//! map_size = 2048              # normal/height map width = height, texels
//!
//! [output]
//! dir = "out/demo"             # relative to this recipe
//! glb = "low.glb"              # every level as one mesh of this file
//! html = true                  # report.html, default true
//! timings = true               # wall time and peak memory in report.json, default false
//! ```

use crate::limits;
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RecipeFile {
    input: Spanned<InputSection>,
    #[serde(default)]
    bake: BakeSection,
    #[serde(default)]
    render: RenderSection,
    #[serde(rename = "level")]
    levels: Spanned<Vec<LevelSection>>,
    output: OutputSection,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InputSection {
    file: Option<Spanned<PathBuf>>,
    generator: Option<Spanned<String>>,
    triangles: Option<Spanned<usize>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BakeSection {
    #[serde(default = "default_samples")]
    samples: Spanned<u32>,
    #[serde(default = "default_true")]
    height_map: bool,
    #[serde(default = "default_true")]
    material: bool,
    #[serde(default)]
    ao: bool,
}

impl Default for BakeSection {
    fn default() -> BakeSection {
        BakeSection { samples: default_samples(), height_map: true, material: true, ao: false }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderSection {
    #[serde(default = "default_render_size")]
    size: Spanned<u32>,
    #[serde(default = "default_azimuths")]
    azimuths_deg: Spanned<Vec<f32>>,
    #[serde(default = "default_elevation")]
    elevation_deg: Spanned<f32>,
}

impl Default for RenderSection {
    fn default() -> RenderSection {
        RenderSection {
            size: default_render_size(),
            azimuths_deg: default_azimuths(),
            elevation_deg: default_elevation(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LevelSection {
    triangles: Spanned<usize>,
    map_size: Spanned<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSection {
    dir: PathBuf,
    #[serde(default = "default_glb")]
    glb: Spanned<String>,
    #[serde(default = "default_true")]
    html: bool,
    #[serde(default)]
    timings: bool,
}

fn default_samples() -> Spanned<u32> {
    Spanned::new(0..0, 4)
}
fn default_true() -> bool {
    true
}
fn default_render_size() -> Spanned<u32> {
    Spanned::new(0..0, 512)
}
fn default_azimuths() -> Spanned<Vec<f32>> {
    Spanned::new(0..0, vec![0.0, 90.0, 180.0, 270.0])
}
fn default_elevation() -> Spanned<f32> {
    Spanned::new(0..0, 20.0)
}
fn default_glb() -> Spanned<String> {
    Spanned::new(0..0, "low.glb".to_string())
}

/// Where the high-poly mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum InputSource {
    /// A mesh file (glTF/GLB, OBJ, PLY). `shown` is the path as the recipe wrote it, for reports: the
    /// resolved path depends on where the recipe lies, and reports must not.
    File { path: PathBuf, shown: String },
    /// A procedural mesh of about `triangles` triangles.
    Generator { kind: Generator, triangles: usize },
}

/// The procedural meshes (`lodbake generate SHAPE`, recipe `generator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Generator {
    /// Closed, welded, 2-manifold: a sphere displaced by ridges of several frequencies, with its
    /// analytic normals as vertex normals.
    BumpySphere,
    /// An open height field over x, z in [-1, 1] (+Y up) with UVs and analytic normals.
    ReliefPlane,
}

impl Generator {
    pub fn name(self) -> &'static str {
        match self {
            Generator::BumpySphere => "bumpy-sphere",
            Generator::ReliefPlane => "relief-plane",
        }
    }
}

/// One LOD to build: simplify to `target_triangles`, bake a `map_size`^2 normal map.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelPlan {
    pub target_triangles: usize,
    pub map_size: u32,
}

/// Bake options shared by every level.
#[derive(Clone, Debug, PartialEq)]
pub struct BakePlan {
    /// Rays per texel (1 = one ray through the texel centre).
    pub samples: u32,
    /// Also bake and write the height map.
    pub height_map: bool,
    /// For a textured input, also bake the maps its look needs (base colour, ORM, emissive).
    pub material: bool,
    /// Also bake ambient occlusion of the input (the ORM map's red channel).
    pub ao: bool,
}

impl BakePlan {
    /// The defaults of a recipe's `[bake]` section with `samples` rays per texel.
    pub fn with_samples(samples: u32) -> BakePlan {
        BakePlan { samples, height_map: true, material: true, ao: false }
    }
}

/// The views every mesh is rendered from; the camera frames the ORIGINAL mesh's bounding box, so that
/// the renders of every level line up pixel for pixel with those of the original.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderPlan {
    /// Width = height of each render, pixels.
    pub size: u32,
    /// One view per azimuth, degrees around +Y, 0 = looking from +Z.
    pub azimuths_deg: Vec<f32>,
    /// Camera elevation above the XZ plane, degrees.
    pub elevation_deg: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct OutputPlan {
    /// Folder every output goes to (created if missing).
    pub dir: PathBuf,
    /// File name of the GLB holding every level.
    pub glb: String,
    /// Write report.html.
    pub html: bool,
    /// Record wall time and peak memory per stage in report.json and report.html. Off by default: they
    /// differ from run to run, and everything else a recipe writes is byte-identical across runs.
    pub timings: bool,
}

/// A checked recipe with resolved paths: what the orchestrator runs. `lodbake demo` builds one directly.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Shown in reports: the recipe's file stem, or "demo".
    pub name: String,
    pub input: InputSource,
    pub levels: Vec<LevelPlan>,
    pub bake: BakePlan,
    pub render: RenderPlan,
    pub output: OutputPlan,
}

/// A value of a [`Plan`] that [`Plan::check`] can refuse: where it came from in a recipe, or which
/// option set it on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    GeneratorTriangles,
    LevelTriangles(usize),
    LevelMapSize(usize),
    Samples,
    RenderSize,
    Azimuths,
    Elevation,
}

impl Field {
    /// The recipe key of the field, as messages about a recipe name it.
    pub fn recipe_key(self) -> &'static str {
        match self {
            Field::GeneratorTriangles | Field::LevelTriangles(_) => "`triangles`",
            Field::LevelMapSize(_) => "`map_size`",
            Field::Samples => "`samples`",
            Field::RenderSize => "`size`",
            Field::Azimuths => "`azimuths_deg`",
            Field::Elevation => "`elevation_deg`",
        }
    }
}

/// A value of a plan outside its [`limits`] bound.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanError {
    pub field: Field,
    pub message: String,
}

impl Plan {
    /// Checks every value against the [`limits`] table, naming a refused one with `name` (recipe keys
    /// for recipes, options for `demo`). Run before any work: a plan that passes runs to the end unless
    /// its input is bad.
    pub fn check(&self, name: impl Fn(Field) -> &'static str) -> Result<(), PlanError> {
        let at = |field: Field| move |message: String| PlanError { field, message };
        if let InputSource::Generator { triangles, .. } = self.input {
            let field = Field::GeneratorTriangles;
            limits::GENERATED_TRIANGLES.check(name(field), triangles).map_err(at(field))?;
        }
        for (i, level) in self.levels.iter().enumerate() {
            let field = Field::LevelTriangles(i);
            limits::TARGET_TRIANGLES.check(name(field), level.target_triangles).map_err(at(field))?;
            let field = Field::LevelMapSize(i);
            limits::MAP_SIZE.check(name(field), level.map_size).map_err(at(field))?;
        }
        limits::SAMPLES.check(name(Field::Samples), self.bake.samples).map_err(at(Field::Samples))?;
        let size = limits::RENDER_SIZE
            .check(name(Field::RenderSize), self.render.size)
            .map_err(at(Field::RenderSize))?;
        let azimuths = &self.render.azimuths_deg;
        for &azimuth in azimuths {
            limits::AZIMUTH_DEG.check(name(Field::Azimuths), azimuth).map_err(at(Field::Azimuths))?;
        }
        limits::check_views(name(Field::Azimuths), azimuths.len(), size).map_err(at(Field::Azimuths))?;
        limits::ELEVATION_DEG
            .check(name(Field::Elevation), self.render.elevation_deg)
            .map_err(at(Field::Elevation))?;
        Ok(())
    }
}

/// Reads and checks the recipe at `path`. Errors are one line: `PATH:LINE:COLUMN: problem`.
pub fn load(path: &Path) -> Result<Plan, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let base = path.parent().unwrap_or(Path::new(""));
    parse(&text, &name, base).map_err(|e| e.located(path, &text))
}

/// A recipe problem and the bytes of the recipe it is about (None: the whole file).
#[derive(Debug)]
pub struct RecipeError {
    pub span: Option<Range<usize>>,
    pub message: String,
}

impl RecipeError {
    fn at(span: Range<usize>, message: impl Into<String>) -> RecipeError {
        // Defaulted values carry the empty span 0..0: they have no place in the file.
        let span = if span.is_empty() { None } else { Some(span) };
        RecipeError { span, message: message.into() }
    }

    /// `PATH:LINE:COLUMN: message`, 1-based like compilers print them.
    pub fn located(&self, path: &Path, text: &str) -> String {
        match &self.span {
            Some(span) => {
                let (line, column) = line_and_column(text, span.start);
                format!("{}:{line}:{column}: {}", path.display(), self.message)
            }
            None => format!("{}: {}", path.display(), self.message),
        }
    }
}

/// 1-based line and column (in characters) of byte `offset` of `text`.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Parses and checks recipe `text`; relative paths are taken from `base` (the recipe's folder).
pub fn parse(text: &str, name: &str, base: &Path) -> Result<Plan, RecipeError> {
    let file: RecipeFile = toml::from_str(text).map_err(|e| RecipeError {
        span: e.span(),
        // toml's message is a single line; its Display adds a multi-line snippet we do not want.
        message: e.message().trim().to_string(),
    })?;

    // Where each checked value lies in the text, for the message of [`Plan::check`].
    let mut spans = Spans::default();
    let input_span = file.input.span();
    let input = file.input.into_inner();
    let input = match (input.file, input.generator) {
        (Some(file), None) => {
            if let Some(t) = input.triangles {
                return Err(RecipeError::at(
                    t.span(),
                    "`triangles` is for a generator, not for an input file",
                ));
            }
            let shown = file.get_ref().display().to_string();
            InputSource::File { path: base.join(file.into_inner()), shown }
        }
        (None, Some(generator)) => {
            let kind = match generator.get_ref().as_str() {
                "bumpy-sphere" => Generator::BumpySphere,
                "relief-plane" => Generator::ReliefPlane,
                other => {
                    return Err(RecipeError::at(
                        generator.span(),
                        format!("unknown generator `{other}`, expected `bumpy-sphere` or `relief-plane`"),
                    ));
                }
            };
            let triangles = input.triangles.ok_or_else(|| {
                RecipeError::at(input_span.clone(), "a generator needs `triangles` (how many to generate)")
            })?;
            spans.generator_triangles = triangles.span();
            InputSource::Generator { kind, triangles: triangles.into_inner() }
        }
        _ => return Err(RecipeError::at(input_span, "[input] needs exactly one of `file` or `generator`")),
    };

    if file.levels.get_ref().is_empty() {
        return Err(RecipeError::at(file.levels.span(), "a recipe needs at least one [[level]]"));
    }
    let mut levels = Vec::new();
    for level in file.levels.into_inner() {
        spans.levels.push((level.triangles.span(), level.map_size.span()));
        levels.push(LevelPlan {
            target_triangles: level.triangles.into_inner(),
            map_size: level.map_size.into_inner(),
        });
    }
    spans.samples = file.bake.samples.span();
    spans.render_size = file.render.size.span();
    spans.azimuths = file.render.azimuths_deg.span();
    spans.elevation = file.render.elevation_deg.span();
    if file.render.azimuths_deg.get_ref().is_empty() {
        return Err(RecipeError::at(spans.azimuths.clone(), "`azimuths_deg` needs at least one angle"));
    }

    let glb = file.output.glb;
    let glb_name = glb.get_ref();
    if glb_name.contains(['/', '\\']) || !glb_name.to_ascii_lowercase().ends_with(".glb") {
        return Err(RecipeError::at(
            glb.span(),
            format!("`glb` = \"{glb_name}\" must be a file name ending in .glb"),
        ));
    }

    let plan = Plan {
        name: name.to_string(),
        input,
        levels,
        bake: BakePlan {
            samples: file.bake.samples.into_inner(),
            height_map: file.bake.height_map,
            material: file.bake.material,
            ao: file.bake.ao,
        },
        render: RenderPlan {
            size: file.render.size.into_inner(),
            azimuths_deg: file.render.azimuths_deg.into_inner(),
            elevation_deg: file.render.elevation_deg.into_inner(),
        },
        output: OutputPlan {
            dir: base.join(file.output.dir),
            glb: glb.into_inner(),
            html: file.output.html,
            timings: file.output.timings,
        },
    };
    plan.check(Field::recipe_key).map_err(|e| RecipeError::at(spans.of(e.field), e.message))?;
    Ok(plan)
}

/// The byte ranges of a recipe's checked values (empty: defaulted, not in the file).
#[derive(Default)]
struct Spans {
    generator_triangles: Range<usize>,
    /// (triangles, map_size) of each level.
    levels: Vec<(Range<usize>, Range<usize>)>,
    samples: Range<usize>,
    render_size: Range<usize>,
    azimuths: Range<usize>,
    elevation: Range<usize>,
}

impl Spans {
    fn of(&self, field: Field) -> Range<usize> {
        match field {
            Field::GeneratorTriangles => self.generator_triangles.clone(),
            Field::LevelTriangles(i) => self.levels[i].0.clone(),
            Field::LevelMapSize(i) => self.levels[i].1.clone(),
            Field::Samples => self.samples.clone(),
            Field::RenderSize => self.render_size.clone(),
            Field::Azimuths => self.azimuths.clone(),
            Field::Elevation => self.elevation.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CHAIN: &str = r#"
[input]
file = "meshes/statue.obj"

[render]
size = 256

[[level]]
triangles = 5000
map_size = 1024

[[level]]
triangles = 500
map_size = 256

[output]
dir = "out/chain"
"#;

    fn error_of(text: &str) -> String {
        parse(text, "t", Path::new("recipes")).unwrap_err().located(Path::new("t.toml"), text)
    }

    #[test]
    fn a_chain_parses_with_paths_relative_to_the_recipe_and_defaults_filled() {
        let plan = parse(CHAIN, "chain", Path::new("/r/recipes")).unwrap();
        assert_eq!(
            plan.input,
            InputSource::File {
                path: PathBuf::from("/r/recipes/meshes/statue.obj"),
                shown: "meshes/statue.obj".into()
            }
        );
        assert_eq!(
            plan.levels,
            vec![
                LevelPlan { target_triangles: 5000, map_size: 1024 },
                LevelPlan { target_triangles: 500, map_size: 256 }
            ]
        );
        assert_eq!(plan.bake, BakePlan::with_samples(4));
        assert_eq!(plan.render.size, 256);
        assert_eq!(plan.render.azimuths_deg, vec![0.0, 90.0, 180.0, 270.0]);
        assert_eq!(plan.output.dir, PathBuf::from("/r/recipes/out/chain"));
        assert_eq!(plan.output.glb, "low.glb");
        assert!(plan.output.html && !plan.output.timings);
    }

    #[test]
    fn an_unknown_key_names_its_line_and_column() {
        let text = CHAIN.replace("map_size = 256", "map_size = 256\nsmoothing = 3");
        let message = error_of(&text);
        assert!(message.starts_with("t.toml:15:1: "), "{message}");
        assert!(message.contains("unknown field `smoothing`"), "{message}");
        assert!(!message.contains('\n'), "one line: {message}");
        let text = CHAIN.replace("[render]", "[rendr]");
        assert!(error_of(&text).starts_with("t.toml:5:"), "{}", error_of(&text));
    }

    #[test]
    fn out_of_range_values_and_bad_inputs_name_their_line() {
        let message = error_of(&CHAIN.replace("map_size = 1024", "map_size = 100000"));
        assert_eq!(message, "t.toml:10:12: `map_size` = 100000 is outside [16, 16384] (texels a side)");
        let message = error_of(&CHAIN.replace("file = \"meshes/statue.obj\"", "generator = \"torus\""));
        assert!(message.starts_with("t.toml:3:13: unknown generator `torus`"), "{message}");
        let message =
            error_of(&CHAIN.replace("file = \"meshes/statue.obj\"", "generator = \"bumpy-sphere\""));
        assert!(message.contains("needs `triangles`"), "{message}");
        let message = error_of(&CHAIN.replace("file = \"meshes/statue.obj\"", ""));
        assert!(message.contains("exactly one of `file` or `generator`"), "{message}");
        let message = error_of(&CHAIN.replace("dir = \"out/chain\"", "dir = \"o\"\nglb = \"a/b.glb\""));
        assert!(message.starts_with("t.toml:18:7: `glb`"), "{message}");
        let message = error_of(&CHAIN.replace("[render]\nsize = 256", "[render]\nsize = \"big\""));
        assert!(message.starts_with("t.toml:6:8: "), "{message}");
    }

    #[test]
    fn a_generator_input_needs_no_file() {
        let text =
            CHAIN.replace("file = \"meshes/statue.obj\"", "generator = \"relief-plane\"\ntriangles = 20000");
        let plan = parse(&text, "t", Path::new("")).unwrap();
        assert_eq!(plan.input, InputSource::Generator { kind: Generator::ReliefPlane, triangles: 20000 });
    }

    #[test]
    fn the_shipped_recipes_parse() {
        let recipes = Path::new(env!("CARGO_MANIFEST_DIR")).join("recipes");
        for name in ["reproduce-4m-vs-500.toml", "lod-chain.toml"] {
            let plan = load(&recipes.join(name)).unwrap_or_else(|e| panic!("{e}"));
            assert!(!plan.levels.is_empty(), "{name}");
        }
    }
}
