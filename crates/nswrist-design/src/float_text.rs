//! Serde for figures that may be infinite or NaN: a number when finite, else the text
//! `"inf"`, `"-inf"` or `"NaN"`. JSON has no non-finite numbers (serde_json writes them as
//! `null` and cannot read that back), and an exact singularity's condition number is
//! infinite, so a shard holding one must still merge.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// What is written.
#[derive(Serialize)]
#[serde(untagged)]
enum Float {
    Number(f64),
    Text(&'static str),
}

/// What is read (owned: a streaming reader cannot lend its text).
#[derive(Deserialize)]
#[serde(untagged)]
enum ReadFloat {
    Number(f64),
    Text(String),
}

fn to_float(x: f64) -> Float {
    if x.is_finite() {
        Float::Number(x)
    } else if x.is_nan() {
        Float::Text("NaN")
    } else if x > 0.0 {
        Float::Text("inf")
    } else {
        Float::Text("-inf")
    }
}

fn from_float<E: serde::de::Error>(f: ReadFloat) -> Result<f64, E> {
    match f {
        ReadFloat::Number(x) => Ok(x),
        ReadFloat::Text(text) => match text.as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "NaN" => Ok(f64::NAN),
            _ => Err(E::custom(format!(
                "expected a number, \"inf\", \"-inf\" or \"NaN\", found {text:?}"
            ))),
        },
    }
}

/// One `f64`.
pub(crate) fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    to_float(*x).serialize(s)
}

/// One `f64`.
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    from_float(ReadFloat::deserialize(d)?)
}

/// A pair `[f64; 2]`.
pub(crate) mod pair {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(x: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        [to_float(x[0]), to_float(x[1])].serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let [a, b] = <[ReadFloat; 2]>::deserialize(d)?;
        Ok([from_float(a)?, from_float(b)?])
    }
}
