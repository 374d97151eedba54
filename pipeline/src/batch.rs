//! Batch manifests: the TOML a build system hands to `lodbake batch`, naming many inputs by glob with one
//! recipe for all of them and per-pattern overrides.
//!
//! In: the manifest's path. Out: one [`Asset`] per matched input, sorted by its path: the recipe it
//! runs, resolved into the text of an ordinary `lodbake run` recipe and parsed by [`recipe::parse`]
//! (so a manifest has no recipe schema of its own: its `[recipe]` holds a recipe's keys), the canonical
//! text its cache key is computed over, and its output folder.
//!
//! ```toml
//! inputs = ["scans/*.ply", "props/**/*.glb"]  # globs relative to this file; `**` crosses folders
//! output = "out/{stem}"          # one folder per asset, relative to this file: {stem} is the input's
//!                                # file name without extension, {parent} its folder's name; a layout
//!                                # ending in NAME.glb also names the GLB (`out/{stem}/lods.glb`)
//! cache = "out/.lodbake-cache"   # optional; default: `.lodbake-cache` in the layout's fixed prefix
//!
//! [recipe]                       # a `lodbake run` recipe without [input] and `output.dir`
//! bake = { samples = 1 }
//! render = { size = 128, azimuths_deg = [0, 180] }
//! [[recipe.level]]
//! triangles = 500
//! map_size = 256
//!
//! [[override]]                   # applied in order to the inputs whose path matches `pattern`
//! pattern = "scans/statue*.ply"
//! recipe.bake.samples = 4        # tables merged key by key; other values (the level list) replaced
//! ```
//!
//! Determinism and hermeticity: paths inside a resolved recipe are relative to the manifest's folder,
//! so an asset's report (and its key) is the same whichever folder the manifest lies in.

use crate::recipe::{self, Plan, RecipeError};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    inputs: toml::Spanned<Vec<String>>,
    output: toml::Spanned<String>,
    cache: Option<PathBuf>,
    #[serde(default = "empty_table")]
    recipe: toml::Spanned<toml::Table>,
    #[serde(default, rename = "override")]
    overrides: Vec<OverrideSection>,
}

fn empty_table() -> toml::Spanned<toml::Table> {
    toml::Spanned::new(0..0, toml::Table::new())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OverrideSection {
    pattern: toml::Spanned<String>,
    recipe: toml::Table,
}

/// A checked manifest.
#[derive(Debug)]
pub struct Manifest {
    /// The manifest's path, for messages.
    pub path: PathBuf,
    /// The folder every relative path of the manifest is taken from.
    pub base: PathBuf,
    pub assets: Vec<Asset>,
    /// The cache folder the manifest names, or its default.
    pub cache: PathBuf,
}

/// One input of a manifest, with the recipe it runs.
#[derive(Debug)]
pub struct Asset {
    /// The input's path relative to the manifest's folder, as reports show it.
    pub shown: String,
    /// The input's path as a process in the current folder opens it.
    pub path: PathBuf,
    /// The input's file stem: the recipe name in its report.json.
    pub name: String,
    /// The recipe, checked, with resolved paths.
    pub plan: Plan,
    /// The resolved recipe as TOML text, paths relative to the manifest's folder: what the worker
    /// process parses (with [`recipe::parse`]) and runs.
    pub recipe_text: String,
    /// The resolved recipe without its output folder, with sorted keys: what the asset's outputs
    /// depend on besides its files, part of its cache key.
    pub canonical_recipe: String,
}

/// Reads and checks the manifest at `path` and resolves every asset's recipe. Errors are one line naming
/// the manifest (with the line, where the problem has one) or the input whose recipe is refused.
pub fn load(path: &Path) -> Result<Manifest, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let located = |e: RecipeError| e.located(path, &text);
    let at =
        |span: std::ops::Range<usize>, message: String| located(RecipeError { span: Some(span), message });
    let file: ManifestFile = toml::from_str(&text)
        .map_err(|e| located(RecipeError { span: e.span(), message: e.message().trim().to_string() }))?;

    let recipe_table = file.recipe.get_ref();
    let output_dir =
        recipe_table.get("output").and_then(|o| o.as_table()).is_some_and(|o| o.contains_key("dir"));
    if recipe_table.contains_key("input") || output_dir {
        let problem = match output_dir {
            false => "[recipe.input] is set by the manifest's `inputs`",
            true => "`recipe.output.dir` is set by the manifest's `output` (layout)",
        };
        return Err(at(file.recipe.span(), problem.to_string()));
    }
    let layout = Layout::parse(file.output.get_ref()).map_err(|e| at(file.output.span(), e))?;
    let mut overrides = Vec::new();
    for o in &file.overrides {
        let pattern = glob::Pattern::new(o.pattern.get_ref())
            .map_err(|e| at(o.pattern.span(), format!("`pattern`: {e}")))?;
        overrides.push((pattern, &o.recipe));
    }

    let mut inputs: Vec<String> = Vec::new();
    for pattern in file.inputs.get_ref() {
        let matched = expand(&base, pattern).map_err(|e| at(file.inputs.span(), e))?;
        if matched.is_empty() {
            return Err(at(file.inputs.span(), format!("`{pattern}` matches no file")));
        }
        inputs.extend(matched);
    }
    inputs.sort();
    inputs.dedup();

    let mut assets: Vec<Asset> = Vec::new();
    for shown in inputs {
        let mut table = file.recipe.get_ref().clone();
        for (pattern, recipe) in &overrides {
            if pattern.matches_with(&shown, MATCH) {
                merge(&mut table, recipe);
            }
        }
        let asset = resolve(&base, &shown, table, &layout)
            .map_err(|e| format!("{}: the recipe of {shown}: {e}", path.display()))?;
        if let Some(other) = assets.iter().find(|a| a.plan.output.dir == asset.plan.output.dir) {
            return Err(format!(
                "{}: {} and {} would both be written to {}: give the layout a placeholder that tells them \
                 apart ({{stem}}, {{parent}})",
                path.display(),
                other.shown,
                asset.shown,
                asset.plan.output.dir.display()
            ));
        }
        assets.push(asset);
    }
    let cache = match file.cache {
        Some(cache) => base.join(cache),
        None => base.join(layout.fixed_prefix()).join(".lodbake-cache"),
    };
    Ok(Manifest { path: path.to_path_buf(), base, assets, cache })
}

/// How glob patterns match: `*` and `?` stay inside a folder (`**` crosses them), hidden files are
/// matched only by a pattern that names the dot.
const MATCH: glob::MatchOptions = glob::MatchOptions {
    case_sensitive: true,
    require_literal_separator: true,
    require_literal_leading_dot: true,
};

/// The regular files under `base` that `pattern` matches, as paths relative to `base` with `/`
/// separators.
fn expand(base: &Path, pattern: &str) -> Result<Vec<String>, String> {
    if Path::new(pattern).is_absolute() {
        return Err(format!("`{pattern}`: input patterns are relative to the manifest's folder"));
    }
    let full = format!("{}/{pattern}", glob::Pattern::escape(&base.to_string_lossy()));
    let paths = glob::glob_with(&full, MATCH).map_err(|e| format!("`{pattern}`: {e}"))?;
    let mut found = Vec::new();
    for entry in paths {
        let path = entry.map_err(|e| format!("`{pattern}`: {e}"))?;
        if !path.is_file() {
            continue;
        }
        let relative = path.strip_prefix(base).unwrap_or(&path);
        found.push(relative.to_string_lossy().replace('\\', "/"));
    }
    Ok(found)
}

/// Merges `over` into `into`: tables key by key, recursively; any other value replaces.
fn merge(into: &mut toml::Table, over: &toml::Table) {
    for (key, value) in over {
        match (into.get_mut(key), value) {
            (Some(toml::Value::Table(into)), toml::Value::Table(over)) => merge(into, over),
            _ => {
                into.insert(key.clone(), value.clone());
            }
        }
    }
}

/// The output layout: a folder pattern with placeholders, and the GLB's name if the layout gives one.
struct Layout {
    dir: String,
    glb: Option<String>,
}

impl Layout {
    fn parse(text: &str) -> Result<Layout, String> {
        let text = text.trim_end_matches('/');
        let (dir, glb) = match text.rsplit_once('/') {
            Some((dir, file)) if file.to_ascii_lowercase().ends_with(".glb") => {
                (dir.to_string(), Some(file.to_string()))
            }
            _ => (text.to_string(), None),
        };
        if dir.is_empty() || Path::new(&dir).is_absolute() {
            return Err(format!("`output` = \"{text}\" must be a folder relative to the manifest"));
        }
        let mut rest = dir.as_str();
        while let Some(start) = rest.find('{') {
            let end = rest[start..].find('}').ok_or("`output`: a `{` without its `}`")? + start;
            let name = &rest[start + 1..end];
            if !matches!(name, "stem" | "parent") {
                return Err(format!(
                    "`output`: unknown placeholder {{{name}}}, expected {{stem}} or {{parent}}"
                ));
            }
            rest = &rest[end + 1..];
        }
        Ok(Layout { dir, glb })
    }

    /// The folder of the input `shown` (relative to the manifest).
    fn dir_of(&self, shown: &Path) -> String {
        let stem = shown.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default();
        let parent =
            shown.parent().and_then(Path::file_name).map(|s| s.to_string_lossy()).unwrap_or_default();
        self.dir.replace("{stem}", &stem).replace("{parent}", &parent)
    }

    /// The folders before the first placeholder: where the default cache goes.
    fn fixed_prefix(&self) -> PathBuf {
        Path::new(&self.dir)
            .components()
            .take_while(|c| !c.as_os_str().to_string_lossy().contains('{'))
            .collect()
    }
}

/// The recipe of the input `shown` from its merged recipe table.
fn resolve(base: &Path, shown: &str, mut table: toml::Table, layout: &Layout) -> Result<Asset, String> {
    let mut input = toml::Table::new();
    input.insert("file".into(), toml::Value::String(shown.to_string()));
    table.insert("input".into(), toml::Value::Table(input));
    let mut output = match table.remove("output") {
        Some(toml::Value::Table(output)) => output,
        _ => toml::Table::new(),
    };
    if let Some(glb) = &layout.glb {
        output.insert("glb".into(), toml::Value::String(glb.clone()));
    }
    let canonical_recipe = {
        let mut keyed = table.clone();
        keyed.insert("output".into(), toml::Value::Table(output.clone()));
        // serde_json's maps are sorted: the text does not depend on the order of the manifest's keys.
        serde_json::to_string(&keyed).map_err(|e| e.to_string())?
    };
    output.insert("dir".into(), toml::Value::String(layout.dir_of(Path::new(shown))));
    table.insert("output".into(), toml::Value::Table(output));
    let recipe_text = toml::to_string(&table).map_err(|e| e.to_string())?;
    let shown_path = Path::new(shown);
    let name = shown_path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    // The resolved text's spans mean nothing to the user: the message alone says what is wrong.
    let plan = recipe::parse(&recipe_text, &name, base).map_err(|e| e.message)?;
    Ok(Asset { shown: shown.to_string(), path: base.join(shown), name, plan, recipe_text, canonical_recipe })
}

/// The peak resident memory a run of `plan` on an input whose header declares `triangles` is expected
/// to reach, bytes: a fixed part (the binary, the renderer's device), a part per input triangle (the
/// mesh, its welded copy, the simplifier's and the bake's BVH over it, which dominate large inputs),
/// a part per texel of the largest map (the bake's accumulators and the encoded images) and a part per
/// pixel of every view (the renders kept for scoring and the heat maps).
///
/// Calibration: peaks of real runs (VmRSS sampled every 20 ms by `lodbake batch --jobs 1`, debug
/// build, lavapipe, 2026-12-20): the repository's 10k-20k-triangle meshes at 64^2 maps 112-118 MB;
/// bumpy spheres of 1.0M triangles at a 512^2 map and 256^2 x 4 renders 777 MB, the same at 2048^2
/// 810 MB (850 MB with `--jobs 2`, one thread each), 2.0M triangles 1.2 GB (about 450 bytes per
/// triangle between the two, more below). The constants are rounded up from those, so that the
/// estimate is an upper bound for them (805 MB, 895 MB, 1.4 GB); under `--max-memory 2G --jobs 2`
/// the three peaked at 1.4 GB summed. The README's 4M-triangle demo (2.1 GB) is estimated at 2.8 GB.
pub fn estimate_peak_bytes(plan: &Plan, triangles: u64) -> u64 {
    const FIXED: u64 = 120 << 20;
    const PER_TRIANGLE: u64 = 700;
    const PER_TEXEL: u64 = 24;
    const PER_PIXEL: u64 = 48;
    let texels = plan.levels.iter().map(|l| u64::from(l.map_size).pow(2)).max().unwrap_or(0);
    let pixels = u64::from(plan.render.size).pow(2) * plan.render.azimuths_deg.len() as u64;
    FIXED + triangles * PER_TRIANGLE + texels * PER_TEXEL + pixels * PER_PIXEL
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lodbake-batch-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("m/sub")).unwrap();
        for f in ["m/a.ply", "m/b.obj", "m/sub/c.ply", "m/.hidden.ply"] {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        dir
    }

    const MANIFEST: &str = r#"
inputs = ["m/*.ply", "m/**/*.ply", "m/b.obj"]
output = "out/{parent}-{stem}/lods.glb"
[recipe]
render = { size = 64 }
[[recipe.level]]
triangles = 100
map_size = 64
[[override]]
pattern = "m/sub/*"
recipe.render.azimuths_deg = [0]
recipe.level = [{ triangles = 50, map_size = 32 }]
"#;

    #[test]
    fn globs_overrides_and_layout_resolve_into_recipes() {
        let dir = folder("resolve");
        std::fs::write(dir.join("batch.toml"), MANIFEST).unwrap();
        let manifest = load(&dir.join("batch.toml")).unwrap();
        let shown: Vec<&str> = manifest.assets.iter().map(|a| a.shown.as_str()).collect();
        assert_eq!(shown, ["m/a.ply", "m/b.obj", "m/sub/c.ply"]);
        let c = &manifest.assets[2];
        assert_eq!(c.name, "c");
        assert_eq!(c.plan.output.dir, dir.join("out/sub-c"));
        assert_eq!(c.plan.output.glb, "lods.glb");
        assert_eq!(c.plan.render.size, 64, "kept from [recipe]");
        assert_eq!(c.plan.render.azimuths_deg, vec![0.0], "merged from the override");
        assert_eq!(c.plan.levels.len(), 1);
        assert_eq!(c.plan.levels[0].map_size, 32, "the level list replaced");
        assert_eq!(manifest.assets[0].plan.render.azimuths_deg.len(), 4);
        assert_eq!(manifest.cache, dir.join("out/.lodbake-cache"));
        assert!(!c.canonical_recipe.contains("sub-c"), "the key does not depend on the output folder");
    }

    #[test]
    fn the_example_manifest_resolves_over_the_repository_meshes() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../integrations/example/manifest.toml");
        let manifest = load(&path).unwrap_or_else(|e| panic!("{e}"));
        let shown: Vec<&str> = manifest.assets.iter().map(|a| a.shown.as_str()).collect();
        assert_eq!(
            shown,
            [
                "../../assets/bumpy-sphere-20k.ply",
                "../../assets/spot.obj",
                "../../tests/data/nefertiti-10k.ply",
                "../../tests/data/square-torus.ply"
            ]
        );
        let levels: Vec<usize> = manifest.assets.iter().map(|a| a.plan.levels.len()).collect();
        assert_eq!(levels, [1, 2, 1, 1], "the cow's override");
        assert!(manifest.assets.iter().all(|a| !a.plan.output.html));
    }

    #[test]
    fn problems_name_the_manifest_and_line() {
        let dir = folder("problems");
        let path = dir.join("batch.toml");
        let error_of = |text: &str| {
            std::fs::write(&path, text).unwrap();
            load(&path).unwrap_err()
        };
        let message = error_of(&MANIFEST.replace("m/b.obj", "m/nothing*.obj"));
        assert!(message.contains(":2:10: `m/nothing*.obj` matches no file"), "{message}");
        let message = error_of(&MANIFEST.replace("map_size = 64", "map_size = 1"));
        assert!(message.contains("the recipe of m/a.ply: `map_size` = 1 is outside"), "{message}");
        std::fs::write(dir.join("m/sub/a.ply"), "x").unwrap();
        let message = error_of(&MANIFEST.replace("{parent}-{stem}", "{stem}"));
        assert!(message.contains("m/a.ply and m/sub/a.ply would both be written to"), "{message}");
        let message = error_of(&MANIFEST.replace("{parent}", "{dir}"));
        assert!(message.contains("unknown placeholder {dir}"), "{message}");
        let message = error_of(&MANIFEST.replace("[recipe]", "[recipe]\noutput = { dir = \"x\" }"));
        assert!(message.contains("`recipe.output.dir` is set by the manifest"), "{message}");
        assert!(!message.contains('\n'), "{message}");
    }
}
