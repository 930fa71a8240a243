//! An edit of the interaction parameters (docs/editor.md, `POST /api/update`): only what
//! changed, every field optional, unknown fields rejected. JSON has no NaN or infinity, so a
//! non-finite number arrives as `null` (JavaScript's `JSON.stringify`) or out of range
//! (`1e999`); both are errors naming the field, never a default.

use serde::{Deserialize, Deserializer};

/// The changed parameters of one edit.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edit {
    /// Rayleigh damping's mass coefficient α ≥ 0 (thesis eq. 2.8).
    #[serde(default, deserialize_with = "present")]
    pub alpha: Option<Option<f64>>,
    /// Rayleigh damping's stiffness coefficient β ≥ 0.
    #[serde(default, deserialize_with = "present")]
    pub beta: Option<Option<f64>>,
    /// The stiffness scale `s ≥ 0` (`K → sK`, `G → sG`, thesis §2.6).
    #[serde(default, deserialize_with = "present")]
    pub stiffness_scale: Option<Option<f64>>,
    /// Changes of keyframes, by id (the keyframe list of `GET /api/scene`, sorted by time).
    #[serde(default)]
    pub keyframes: Vec<KeyframeEdit>,
}

/// The changes of one keyframe.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeEdit {
    /// The keyframe's id.
    pub id: usize,
    /// A new time (s).
    #[serde(default, deserialize_with = "present")]
    pub time: Option<Option<f64>>,
    /// A new soft weight `w ≥ 0` (soft and partial keyframes, §2.5.2).
    #[serde(default, deserialize_with = "present")]
    pub weight: Option<Option<f64>>,
    /// A new velocity vector (one per point, on the keyframe's vertex set), or `null` for none
    /// (0 at a piece's end, free inside it; §2.5.3).
    #[serde(default, deserialize_with = "present")]
    pub velocity: Option<Option<Vec<f64>>>,
}

/// A field that is present: `Some(value)`, `Some(None)` for an explicit `null`.
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<Option<T>>, D::Error> {
    Option::<T>::deserialize(d).map(Some)
}

impl Edit {
    /// Parse an edit from a request body; the error names the line and column.
    pub fn from_json(bytes: &[u8]) -> crate::Result<Edit> {
        serde_json::from_slice(bytes).map_err(|e| {
            crate::error::edit_error(format!("line {} column {}", e.line(), e.column()), {
                let text = e.to_string();
                // serde_json appends " at line L column C"; the field names them already.
                match text.rfind(" at line ") {
                    Some(i) => text[..i].to_string(),
                    None => text,
                }
            })
        })
    }

    /// Whether the edit changes nothing.
    pub fn is_empty(&self) -> bool {
        self.alpha.is_none()
            && self.beta.is_none()
            && self.stiffness_scale.is_none()
            && self.keyframes.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_null_and_values_are_told_apart() {
        let e =
            Edit::from_json(br#"{"alpha": null, "keyframes": [{"id": 2, "time": 0.5}]}"#).unwrap();
        assert_eq!(e.alpha, Some(None));
        assert_eq!(e.beta, None);
        assert_eq!(e.keyframes[0].time, Some(Some(0.5)));
        assert_eq!(e.keyframes[0].weight, None);
        let v = Edit::from_json(br#"{"keyframes": [{"id": 0, "velocity": null}]}"#).unwrap();
        assert_eq!(v.keyframes[0].velocity, Some(None));
    }

    #[test]
    fn unknown_fields_and_out_of_range_numbers_are_errors() {
        let e = Edit::from_json(br#"{"alpah": 1}"#).unwrap_err().to_string();
        assert!(e.contains("alpah"), "{e}");
        let e = Edit::from_json(br#"{"beta": 1e999}"#).unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
        assert!(Edit::from_json(b"{").is_err());
        assert!(Edit::from_json(br#"{"keyframes": [{"time": 1}]}"#).is_err(), "id required");
    }
}
