//! JSON has no NaN and no infinity: serde_json writes a non-finite float as `null`. The
//! records that can carry an undetermined number (a standard error of a singular
//! covariance, a ratio over an empty window) read that `null` back as NaN through
//! [`f64_or_nan`] and [`Float`], so that a summary.json round-trips typed.

use serde::{Deserialize, Deserializer};

/// Read a float, `null` as NaN (`#[serde(deserialize_with = "crate::nullable::f64_or_nan")]`).
pub fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|v| v.unwrap_or(f64::NAN))
}

/// A float read with `null` as NaN, for containers (maps of standard errors, say).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Float(pub f64);

impl<'de> Deserialize<'de> for Float {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        f64_or_nan(d).map(Float)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct R {
        #[serde(deserialize_with = "f64_or_nan")]
        x: f64,
        v: Vec<Float>,
    }

    /// `null` reads as NaN, numbers as themselves; a missing field is still an error.
    #[test]
    fn null_reads_as_nan() {
        let r: R = serde_json::from_str(r#"{"x": null, "v": [1.5, null]}"#).unwrap();
        assert!(r.x.is_nan() && r.v[0].0 == 1.5 && r.v[1].0.is_nan());
        let r: R = serde_json::from_str(r#"{"x": 2.0, "v": []}"#).unwrap();
        assert_eq!(r.x, 2.0);
        assert!(serde_json::from_str::<R>(r#"{"v": []}"#).is_err());
    }
}
