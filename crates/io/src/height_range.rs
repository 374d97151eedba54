//! The height range of a baked height map: the object-space distances that its values 0 and 1 (0 and
//! 65535 in the 16-bit PNG) stand for. It travels in the material's glTF `extras` as `height_min` and
//! `height_max` (object units, signed, positive outwards), next to `height_texture`; this record is the
//! one place that writes and reads those keys.

use serde_json::{Value, json};

/// Object units of height-map values 0 (`min`) and 1 (`max`); `max > min` for a map the bake wrote.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct HeightRange {
    pub min: f32,
    pub max: f32,
}

impl HeightRange {
    /// The `extras` key of [`HeightRange::min`].
    pub const MIN_KEY: &'static str = "height_min";
    /// The `extras` key of [`HeightRange::max`].
    pub const MAX_KEY: &'static str = "height_max";

    /// The range as material `extras`: `{"height_min": min, "height_max": max}`.
    pub fn to_extras(self) -> Value {
        let mut extras = serde_json::Map::new();
        extras.insert(Self::MIN_KEY.into(), json!(self.min));
        extras.insert(Self::MAX_KEY.into(), json!(self.max));
        Value::Object(extras)
    }

    /// The range stored in material `extras`; `None` when either key is missing or not a number.
    pub fn from_extras(extras: &Value) -> Option<HeightRange> {
        let number = |key: &str| extras.get(key).and_then(Value::as_f64).map(|v| v as f32);
        Some(HeightRange { min: number(Self::MIN_KEY)?, max: number(Self::MAX_KEY)? })
    }
}

impl From<(f32, f32)> for HeightRange {
    fn from((min, max): (f32, f32)) -> HeightRange {
        HeightRange { min, max }
    }
}

impl crate::Asset {
    /// The height range of this asset's height map, from its material's `extras`.
    pub fn height_range(&self) -> Option<HeightRange> {
        HeightRange::from_extras(&self.extras)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_round_trips_through_extras_and_a_missing_key_is_none() {
        let range = HeightRange { min: -0.25, max: 0.1 };
        let extras = range.to_extras();
        assert_eq!(extras, json!({ "height_min": -0.25f32, "height_max": 0.1f32 }));
        assert_eq!(HeightRange::from_extras(&extras), Some(range));
        assert_eq!(HeightRange::from_extras(&json!({ "height_min": 1.0 })), None);
        assert_eq!(HeightRange::from_extras(&Value::Null), None);
    }
}
