//! The z2* setting: a number or `"auto"`.

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The level z2* = sin β held during stage S2 (eqs. 22–24).
///
/// In a scenario file it is a number (`z2_star = 0.2`) or the string `"auto"`
/// (`z2_star = "auto"`), which picks z2* from the start (see
/// [`auto_z2_star`](crate::auto_z2_star)).
///
/// ```
/// use nswrist_control::Z2Star;
/// use serde::de::{IntoDeserializer, value::Error};
/// use serde::Deserialize;
/// let auto = Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer("auto")).unwrap();
/// assert_eq!(auto, Z2Star::Auto);
/// let v = Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(0.3f64)).unwrap();
/// assert_eq!(v, Z2Star::Value(0.3));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Z2Star {
    /// A fixed z2* (dimensionless, 0 < |z2*| ≤ sin c); its sign is used as given.
    Value(f64),
    /// Chosen at [`Controller::start`](crate::Controller::start): the fastest feasible z2*.
    Auto,
}

impl Default for Z2Star {
    /// The paper's z2* = 0.2 (Section VI).
    fn default() -> Self {
        Self::Value(0.2)
    }
}

impl Serialize for Z2Star {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Value(v) => s.serialize_f64(*v),
            Self::Auto => s.serialize_str("auto"),
        }
    }
}

struct Z2StarVisitor;

impl Visitor<'_> for Z2StarVisitor {
    type Value = Z2Star;

    fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("a number or the string \"auto\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Z2Star, E> {
        Ok(Z2Star::Value(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Z2Star, E> {
        Ok(Z2Star::Value(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Z2Star, E> {
        Ok(Z2Star::Value(v as f64))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Z2Star, E> {
        if v == "auto" {
            Ok(Z2Star::Auto)
        } else {
            Err(E::invalid_value(de::Unexpected::Str(v), &self))
        }
    }
}

impl<'de> Deserialize<'de> for Z2Star {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(Z2StarVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::IntoDeserializer;
    use serde::de::value::Error;

    /// Any number is a value (unsigned ones too); anything else names what was expected.
    #[test]
    fn numbers_are_values_and_other_types_say_what_was_expected() {
        let z = Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(1u64)).unwrap();
        assert_eq!(z, Z2Star::Value(1.0));
        let z = Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(-1i64)).unwrap();
        assert_eq!(z, Z2Star::Value(-1.0));
        let e =
            Z2Star::deserialize(IntoDeserializer::<Error>::into_deserializer(true)).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected a number or the string \"auto\""),
            "{e}"
        );
    }
}
