//! The one table of accepted parameter ranges, shared by every subcommand and by recipes: a value is
//! checked against its [`Bound`] before any file is read or written, and refused with exit status 2 and a
//! one-line message naming the option (or the recipe key and line). Each bound says why it stops where it
//! does; the README's "Limits" table is this file's.
//!
//! | parameter | range | unit | where |
//! |---|---|---|---|
//! | [`MAP_SIZE`] | 16 ..= 16384 | texels a side | `bake --size`, `demo --size`, `sweep --sizes`, `uv --resolution`, recipe `map_size` |
//! | [`SAMPLES`] | 1 ..= 64 | rays per texel | `bake`/`demo`/`sweep --samples`, recipe `samples` |
//! | [`RENDER_SIZE`] | 16 ..= 8192 | pixels a side | `render`/`figure --size`, `demo`/`sweep --render-size`, recipe `size` |
//! | [`VIEWS`] | 1 ..= 360 | views | `render --views`, recipe `azimuths_deg` (its length) |
//! | [`RENDERED_PIXELS`] | ..= 2^28 | views x size^2 | `render --views` x `--size`^2, recipe views x `size`^2 |
//! | [`TARGET_TRIANGLES`] | 1 ..= 100,000,000 | triangles | `simplify --target`/`--lods`, `demo --target`, `sweep --targets`, recipe level `triangles` |
//! | [`GENERATED_TRIANGLES`] | 2 ..= 100,000,000 | triangles | `generate --triangles`, recipe generator `triangles` |
//! | [`RATIO`] | (0, 1] | fraction of the input's triangles | `simplify --ratio`, ratio entries of `--lods` |
//! | [`LOD_LEVELS`] | 1 ..= 16 | levels | `simplify --lods` entries |
//! | [`ELEVATION_DEG`] | -89 ..= 89 | degrees | `render`/`figure --elevation`, recipe `elevation_deg` |
//! | [`AZIMUTH_DEG`] | -360 ..= 360 | degrees | `render`/`figure --azimuth`, recipe `azimuths_deg` entries |
//! | [`SHININESS`] | 1 ..= 4096 | Blinn-Phong exponent | `render`/`figure --shininess` |
//! | [`PIXELS_PER_DEGREE`] | 1 ..= 1000 | pixels per degree | `compare --pixels-per-degree` |
//! | [`MESH_SAMPLES`] | 1 ..= 10,000,000 | points per surface | `compare --meshes --samples` |
//! | [`JOBS`] | 1 ..= 1024 | assets at once | `batch --jobs` |
//! | [`BAKE_DISTANCE_REL`] | 0 ..= 1 | fraction of the low mesh's bounding-box diagonal | `bake --cage`, `--max-distance` |
//!
//! Every float is also refused when it is NaN or infinite (the range comparison fails for them).

use std::fmt::Display;

/// An inclusive range of accepted values for one parameter, with its unit (each bound's doc says why its
/// ends are where they are).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound<T> {
    pub min: T,
    pub max: T,
    /// What the value counts, for messages and docs ("texels a side").
    pub unit: &'static str,
}

impl<T: PartialOrd + Display + Copy> Bound<T> {
    /// `value` if it lies in the range, else a one-line message naming `name` (an option such as
    /// `--size`, or a recipe key such as `` `map_size` ``). NaN is outside every range.
    pub fn check(&self, name: &str, value: T) -> Result<T, String> {
        // Written so that a NaN (for which every comparison is false) fails.
        if value >= self.min && value <= self.max {
            Ok(value)
        } else {
            Err(format!("{name} = {value} is outside [{}, {}] ({})", self.min, self.max, self.unit))
        }
    }
}

/// Each job of `lodbake batch` is a process with its own renderer; past 1024 a machine runs out of
/// process and file-descriptor limits before it runs out of cores.
pub const JOBS: Bound<u32> = Bound { min: 1, max: 1024, unit: "assets at once" };

/// Under 16 a chart has no room for padding; 16384^2 of f32 normals already takes 3 GiB in the bake.
pub const MAP_SIZE: Bound<u32> = Bound { min: 16, max: lodbake_bake::MAX_SIZE, unit: "texels a side" };

/// Beyond 64 the map no longer changes visibly while the bake time grows linearly.
pub const SAMPLES: Bound<u32> = Bound { min: 1, max: 64, unit: "rays per texel" };

/// 8192 is the largest 2D texture every wgpu adapter (and lavapipe) accepts by default.
pub const RENDER_SIZE: Bound<u32> = Bound { min: 16, max: 8192, unit: "pixels a side" };

/// One view per degree of azimuth; more only multiplies output files.
pub const VIEWS: Bound<usize> = Bound { min: 1, max: 360, unit: "views" };

/// Total pixels of one command's renders, views x size^2: 2^28 is 1 GiB of RGBA8 in one run.
pub const RENDERED_PIXELS: Bound<u64> = Bound { min: 1, max: 1 << 28, unit: "views x pixels" };

/// The simplifier's output is a LOD: 100 million triangles is more than any input it is given.
pub const TARGET_TRIANGLES: Bound<usize> = Bound { min: 1, max: 100_000_000, unit: "triangles" };

/// The generators' smallest tessellation has 2 triangles; 100 million take 5 GB to hold.
pub const GENERATED_TRIANGLES: Bound<usize> = Bound { min: 2, max: 100_000_000, unit: "triangles" };

/// A ratio above 1 asks for more triangles than the input has. The lower end is exclusive:
/// [`check_ratio`] refuses 0.
pub const RATIO: Bound<f64> =
    Bound { min: 0.0, max: 1.0, unit: "fraction of the input's triangles, above 0" };

/// Each level halves the triangles at least: 16 reach 1.
pub const LOD_LEVELS: Bound<usize> = Bound { min: 1, max: 16, unit: "levels" };

/// At +-90 the orbit camera looks along its up vector and has no orientation.
pub const ELEVATION_DEG: Bound<f32> = Bound { min: -89.0, max: 89.0, unit: "degrees" };

/// One turn either way covers every view.
pub const AZIMUTH_DEG: Bound<f32> = Bound { min: -360.0, max: 360.0, unit: "degrees" };

/// Below 1 the highlight covers the whole object; above 4096 it is under a pixel.
pub const SHININESS: Bound<f32> = Bound { min: 1.0, max: 4096.0, unit: "Blinn-Phong exponent" };

/// FLIP's filters are sized from it: beyond 1000 they exceed any render.
pub const PIXELS_PER_DEGREE: Bound<f32> = Bound { min: 1.0, max: 1000.0, unit: "pixels per degree" };

/// A part as large as the whole mesh is the whole mesh: nothing beyond it means anything.
pub const PRUNE_SMALLER_THAN_REL: Bound<f32> =
    Bound { min: 0.0, max: 1.0, unit: "of the bounding-box diagonal" };

/// Surface-fitting passes after simplification: each costs about one closest-point query per sampled
/// input vertex, and 2 to 4 are enough.
pub const FIT_PASSES: Bound<usize> = Bound { min: 0, max: 8, unit: "passes" };

/// 10 million points take about 1 GB per side; the error converges long before.
pub const MESH_SAMPLES: Bound<usize> = Bound { min: 1, max: 10_000_000, unit: "points per surface" };

/// Rays that start or search farther than the whole mesh hit its other side.
pub const BAKE_DISTANCE_REL: Bound<f32> =
    Bound { min: 0.0, max: 1.0, unit: "fraction of the low mesh's bounding-box diagonal" };

/// `ratio` if it is in (0, 1].
pub fn check_ratio(name: &str, ratio: f64) -> Result<f64, String> {
    if ratio > 0.0 {
        RATIO.check(name, ratio)
    } else {
        Err(format!("{name} = {ratio} is outside (0, 1] ({})", RATIO.unit))
    }
}

/// Checks `views` renders of `size`^2 pixels against [`VIEWS`] and [`RENDERED_PIXELS`].
pub fn check_views(name: &str, views: usize, size: u32) -> Result<(), String> {
    VIEWS.check(name, views)?;
    let pixels = views as u64 * size as u64 * size as u64;
    if pixels > RENDERED_PIXELS.max {
        return Err(format!(
            "{name}: {views} views of {size}^2 pixels are {pixels} pixels, over the limit of {} (1 GiB of RGBA8)",
            RENDERED_PIXELS.max
        ));
    }
    Ok(())
}

/// A finite float (any value), for options whose range is checked later against the input.
pub fn check_finite(name: &str, value: f32) -> Result<f32, String> {
    if value.is_finite() { Ok(value) } else { Err(format!("{name} = {value} is not a finite number")) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_inclusive_and_refuse_nan_and_infinity() {
        assert_eq!(MAP_SIZE.check("--size", 16), Ok(16));
        assert_eq!(MAP_SIZE.check("--size", 16384), Ok(16384));
        assert_eq!(
            MAP_SIZE.check("--size", 0).unwrap_err(),
            "--size = 0 is outside [16, 16384] (texels a side)"
        );
        assert!(ELEVATION_DEG.check("--elevation", 89.0).is_ok());
        for bad in [90.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(ELEVATION_DEG.check("--elevation", bad).is_err(), "{bad}");
        }
        assert!(check_ratio("--ratio", 0.0).is_err() && check_ratio("--ratio", f64::NAN).is_err());
        assert!(check_ratio("--ratio", 1e30).is_err() && check_ratio("--ratio", 1.0).is_ok());
        assert!(check_finite("--cage", f32::INFINITY).is_err() && check_finite("--cage", 1e30).is_ok());
    }

    #[test]
    fn views_are_bounded_in_count_and_in_pixels() {
        assert!(check_views("--views", 360, 16).is_ok());
        assert!(check_views("--views", 100_000, 16).is_err());
        assert!(check_views("--views", 4, 8192).is_ok());
        let e = check_views("--views", 5, 8192).unwrap_err();
        assert!(e.contains("over the limit"), "{e}");
    }

    #[test]
    fn the_map_size_limit_is_the_bakes_own() {
        assert_eq!(MAP_SIZE.max, lodbake_bake::MAX_SIZE);
        const { assert!(SAMPLES.max <= lodbake_bake::MAX_SAMPLES) };
    }
}
