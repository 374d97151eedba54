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

/// The maps to produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MapSet {
    pub normal: bool,
    pub height: bool,
}

impl Default for MapSet {
    fn default() -> MapSet {
        MapSet { normal: true, height: true }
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
    /// (the cage). `None`: measured from the meshes (see [`crate::BakeReport::distances_measured`]).
    pub cage: Option<f32>,
    /// How far inside the low surface, in object units, rays still look for the high surface.
    /// `None`: measured from the meshes, like `cage`.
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
        }
    }
}

/// Largest map side accepted: 16384^2 texels of f32 normals already take 3 GiB.
pub const MAX_SIZE: u32 = 16384;
/// Largest sample count accepted per texel.
pub const MAX_SAMPLES: u32 = 256;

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
        if !self.maps.normal && !self.maps.height {
            return Err(BakeError::BadOption("no map to bake (ask for normal, height or both)".into()));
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
