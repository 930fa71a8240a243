//! Exact float encoding for the saved preprocess: every `f64` is written as the 16 hexadecimal
//! digits of its IEEE-754 bit pattern (a vector as one string of 16-digit groups). Loading
//! restores the same bits whatever the JSON parser's float rounding, and infinities and signed
//! zeros survive (plain JSON numbers cannot hold `∞`).

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serializer};

fn encode(xs: &[f64]) -> String {
    let mut s = String::with_capacity(16 * xs.len());
    for x in xs {
        s.push_str(&format!("{:016x}", x.to_bits()));
    }
    s
}

fn decode(s: &str) -> Result<Vec<f64>, String> {
    if !s.len().is_multiple_of(16) || !s.is_ascii() {
        return Err(format!("float data of length {} is not a multiple of 16 hex digits", s.len()));
    }
    (0..s.len() / 16)
        .map(|i| {
            u64::from_str_radix(&s[16 * i..16 * i + 16], 16)
                .map(f64::from_bits)
                .map_err(|e| format!("float {i}: {e}"))
        })
        .collect()
}

/// `Vec<f64>` as a hex string.
pub(crate) mod vec {
    use super::*;

    pub fn serialize<S: Serializer>(xs: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&encode(xs))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let s = String::deserialize(d)?;
        decode(&s).map_err(D::Error::custom)
    }
}

/// One `f64` as a hex string.
pub(crate) mod scalar {
    use super::*;

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&encode(&[*x]))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        let s = String::deserialize(d)?;
        match decode(&s).map_err(D::Error::custom)?.as_slice() {
            [x] => Ok(*x),
            v => Err(D::Error::custom(format!("expected one float, got {}", v.len()))),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn exact_round_trip() {
        let xs = [0.1, -0.0, f64::INFINITY, 1e-310, f64::MAX, -3.5e-17, 1.0 / 3.0];
        let back = super::decode(&super::encode(&xs)).unwrap();
        assert_eq!(
            xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(super::decode("123").is_err());
        assert!(super::decode("zzzzzzzzzzzzzzzz").is_err());
    }
}
