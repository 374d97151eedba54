//! What the caller chooses: map size, samples, space, maps, search distances, padding, bit depth, green.

use crate::BakeError;

/// The frame the baked normals are expressed in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    /// In the low mesh's interpolated (T, B, N) frame, B = w * cross(N, T): what glTF's `normalTexture`
    /// expects, survives deformation and mirroring.
    #[default]
    Tangent,
    /// In the mesh's object coordinates, with no frame.
    Object,
}

/// Which way the green channel of a tangent-space map points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Green {
    /// +Y: green grows towards the top of the image (decreasing v). OpenGL, glTF, Blender.
    #[default]
    #[serde(rename = "+y")]
    Up,
    /// -Y: the green channel inverted. DirectX, Unreal.
    #[serde(rename = "-y")]
    Down,
}

/// Bits per channel of the normal map. The height map is always 16-bit: 8 bits would quantise a bump
/// map into visible terraces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Bits {
    #[default]
    #[serde(rename = "8")]
    Eight,
    #[serde(rename = "16")]
    Sixteen,
}

/// The maps to produce. The material maps (all but `normal` and `height`) need the high asset's
/// material ([`crate::HighMaterial`]), except `ao`, which only needs its geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MapSet {
    /// Tangent- or object-space normal map; with a material whose [`crate::MaterialSample::normal`] is
    /// set, of the high's shading normal (its own normal map included).
    pub normal: bool,
    /// Signed low-to-high distance along the low normal.
    pub height: bool,
    /// Base colour (sRGB) and alpha.
    pub base_color: bool,
    /// Roughness (green) and metallic (blue), linear.
    pub metallic_roughness: bool,
    /// The high material's occlusion texture (red, linear), times `ao` when both are asked for.
    pub occlusion: bool,
    /// Emissive colour (sRGB).
    pub emissive: bool,
    /// Ambient occlusion of the high geometry (red, linear), see [`BakeOptions::ao_rays`].
    pub ao: bool,
}

impl MapSet {
    /// No map at all: the start of a set built field by field.
    pub const NONE: MapSet = MapSet {
        normal: false,
        height: false,
        base_color: false,
        metallic_roughness: false,
        occlusion: false,
        emissive: false,
        ao: false,
    };

    /// Whether any map needs the high material.
    pub fn needs_material(&self) -> bool {
        self.base_color || self.metallic_roughness || self.occlusion || self.emissive
    }

    /// The names of the images this set produces, in [`crate::BakeOutput::images`]'s order: `normal`,
    /// `height`, `base_color`, `orm` (any of its channels), `emissive`.
    pub fn image_names(&self) -> Vec<&'static str> {
        [
            (self.normal, "normal"),
            (self.height, "height"),
            (self.base_color, "base_color"),
            (self.orm(), "orm"),
            (self.emissive, "emissive"),
        ]
        .into_iter()
        .filter_map(|(asked, name)| asked.then_some(name))
        .collect()
    }

    /// Whether the occlusion-roughness-metallic image is produced (any of its channels is asked for).
    pub fn orm(&self) -> bool {
        self.metallic_roughness || self.occlusion || self.ao
    }

    fn any(&self) -> bool {
        self.normal || self.height || self.needs_material() || self.ao
    }
}

impl Default for MapSet {
    /// The normal and height maps.
    fn default() -> MapSet {
        MapSet { normal: true, height: true, ..MapSet::NONE }
    }
}

/// Everything [`crate::bake_maps`] can be told. `BakeOptions::default()` is the documented default of
/// every field.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeOptions {
    /// Width and height of the maps in texels. Default 2048.
    pub size: u32,
    /// Rays per covered texel, on stratified jittered positions inside the texel with a fixed seed
    /// (a k x k grid when the count is a square, n-rooks otherwise; 1 sample is the texel centre),
    /// averaged and renormalised. Default 4.
    pub samples: u32,
    /// Default [`Space::Tangent`].
    pub space: Space,
    /// Default both maps.
    pub maps: MapSet,
    /// How far outside the low surface, in object units along the interpolated low normal, rays start
    /// (the cage), on every chart. `None`: measured from the meshes, chart by chart (see
    /// [`crate::BakeReport::distances_measured`]).
    pub cage: Option<f32>,
    /// How far inside the low surface, in object units, rays still look for the high surface.
    /// `None`: measured from the meshes, over the whole mesh.
    pub max_distance: Option<f32>,
    /// Texels outside every chart that take the value of the nearest covered texel, out to this
    /// Chebyshev distance in texels, so that bilinear filtering and mipmaps never see the background.
    /// Default 16.
    pub padding: u32,
    /// Default 8 bits per channel.
    pub bits: Bits,
    /// Default [`Green::Up`] (glTF).
    pub green: Green,
    /// Seed of the sample jitter. Default 0x1234_5678; the same seed gives byte-identical maps.
    pub seed: u64,
    /// Ambient-occlusion rays per bake sample (cosine-weighted over the hemisphere of the high surface
    /// at the hit), 1..=[`MAX_AO_RAYS`]; only used for [`MapSet::ao`]. Default 32: with 4 samples per
    /// texel, 128 rays a texel, a standard deviation under 0.05 of the occlusion value.
    pub ao_rays: u32,
    /// How far, object units, an occluder still darkens ambient occlusion. `None`: unlimited (the high
    /// mesh's bounding-box diagonal). Must be > 0.
    pub ao_distance: Option<f32>,
}

impl Default for BakeOptions {
    fn default() -> BakeOptions {
        BakeOptions {
            size: 2048,
            samples: 4,
            space: Space::Tangent,
            maps: MapSet::default(),
            cage: None,
            max_distance: None,
            padding: 16,
            bits: Bits::Eight,
            green: Green::Up,
            seed: 0x1234_5678,
            ao_rays: 32,
            ao_distance: None,
        }
    }
}

/// Largest map side accepted: 16384^2 texels of f32 normals already take 3 GiB.
pub const MAX_SIZE: u32 = 16384;
/// Largest sample count accepted per texel.
pub const MAX_SAMPLES: u32 = 256;
/// Largest ambient-occlusion ray count accepted per sample.
pub const MAX_AO_RAYS: u32 = 4096;

impl BakeOptions {
    /// Refuses sizes, sample counts and distances out of range, and a bake of no map.
    pub fn check(&self) -> Result<(), BakeError> {
        if self.size == 0 || self.size > MAX_SIZE {
            return Err(BakeError::BadOption(format!(
                "size must be 1..={MAX_SIZE} texels, got {}",
                self.size
            )));
        }
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(BakeError::BadOption(format!(
                "samples must be 1..={MAX_SAMPLES} per texel, got {}",
                self.samples
            )));
        }
        if !self.maps.any() {
            return Err(BakeError::BadOption("no map to bake (ask for at least one)".into()));
        }
        if self.ao_rays == 0 || self.ao_rays > MAX_AO_RAYS {
            return Err(BakeError::BadOption(format!(
                "ao rays must be 1..={MAX_AO_RAYS} per sample, got {}",
                self.ao_rays
            )));
        }
        if let Some(d) = self.ao_distance
            && !(d.is_finite() && d > 0.0)
        {
            return Err(BakeError::BadOption(format!("ao distance must be a finite distance > 0, got {d}")));
        }
        for (name, value) in [("cage", self.cage), ("max distance", self.max_distance)] {
            if let Some(d) = value
                && !(d.is_finite() && d >= 0.0)
            {
                return Err(BakeError::BadOption(format!("{name} must be a finite distance >= 0, got {d}")));
            }
        }
        if self.cage == Some(0.0) && self.max_distance == Some(0.0) {
            return Err(BakeError::BadOption(
                "cage and max distance are both 0: rays would see nothing".into(),
            ));
        }
        Ok(())
    }
}
