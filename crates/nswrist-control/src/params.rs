//! The file form of the sliding-mode family's parameters: one list of the seven gain keys,
//! shared by [`SmcParams`], [`BoundaryLayerParams`], [`MultiPassParams`] and
//! [`SuperTwistingParams`].
//!
//! Each law's table is flat in a scenario file (`k1 = 20`, `phi = 0.01` side by side).
//! `#[serde(flatten)]` would give that, but it cannot be combined with
//! `deny_unknown_fields`, so a misspelt key would be silently ignored. The visitor here
//! reads the flat table into the composed structs and still refuses unknown keys, and
//! needs no allocation.

use core::fmt;
use core::marker::PhantomData;

use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::{BoundaryLayerParams, MultiPassParams, SmcParams, SuperTwistingParams};

/// The seven gain keys of [`SmcParams`], in file order.
const GAIN_KEYS: [&str; 7] = ["c", "z2_star", "k1", "k2", "k3", "k4", "epsilon"];

/// The most keys of its own a law's table has beside the gains.
const MAX_EXTRA: usize = 2;

/// A law whose file table is the seven gains plus at most [`MAX_EXTRA`] keys of its own.
trait GainTable: Default {
    /// The struct name, for serde.
    const NAME: &'static str;
    /// Every accepted key (the gains, then the law's own).
    const KEYS: &'static [&'static str];
    /// The law's own keys, in file order.
    const EXTRA: &'static [&'static str];
    /// The composed gains.
    fn gains_mut(&mut self) -> &mut SmcParams;
    /// The composed gains.
    fn gains(&self) -> &SmcParams;
    /// The value of the law's own key number `i`.
    fn extra(&self, _i: usize) -> f64 {
        0.0
    }
    /// Set the law's own key number `i`.
    fn set_extra(&mut self, _i: usize, _value: f64) {}
}

impl GainTable for SmcParams {
    const NAME: &'static str = "SmcParams";
    const KEYS: &'static [&'static str] = &GAIN_KEYS;
    const EXTRA: &'static [&'static str] = &[];
    fn gains_mut(&mut self) -> &mut SmcParams {
        self
    }
    fn gains(&self) -> &SmcParams {
        self
    }
}

impl GainTable for BoundaryLayerParams {
    const NAME: &'static str = "BoundaryLayerParams";
    const KEYS: &'static [&'static str] =
        &["c", "z2_star", "k1", "k2", "k3", "k4", "epsilon", "phi"];
    const EXTRA: &'static [&'static str] = &["phi"];
    fn gains_mut(&mut self) -> &mut SmcParams {
        &mut self.gains
    }
    fn gains(&self) -> &SmcParams {
        &self.gains
    }
    fn extra(&self, _i: usize) -> f64 {
        self.phi
    }
    fn set_extra(&mut self, _i: usize, value: f64) {
        self.phi = value;
    }
}

impl GainTable for MultiPassParams {
    const NAME: &'static str = "MultiPassParams";
    const KEYS: &'static [&'static str] =
        &["c", "z2_star", "k1", "k2", "k3", "k4", "epsilon", "margin"];
    const EXTRA: &'static [&'static str] = &["margin"];
    fn gains_mut(&mut self) -> &mut SmcParams {
        &mut self.gains
    }
    fn gains(&self) -> &SmcParams {
        &self.gains
    }
    fn extra(&self, _i: usize) -> f64 {
        self.margin
    }
    fn set_extra(&mut self, _i: usize, value: f64) {
        self.margin = value;
    }
}

impl GainTable for SuperTwistingParams {
    const NAME: &'static str = "SuperTwistingParams";
    const KEYS: &'static [&'static str] = &[
        "c",
        "z2_star",
        "k1",
        "k2",
        "k3",
        "k4",
        "epsilon",
        "disturbance_bound",
        "disturbance_rate_bound",
    ];
    const EXTRA: &'static [&'static str] = &["disturbance_bound", "disturbance_rate_bound"];
    fn gains_mut(&mut self) -> &mut SmcParams {
        &mut self.gains
    }
    fn gains(&self) -> &SmcParams {
        &self.gains
    }
    fn extra(&self, i: usize) -> f64 {
        if i == 0 {
            self.disturbance_bound
        } else {
            self.disturbance_rate_bound
        }
    }
    fn set_extra(&mut self, i: usize, value: f64) {
        if i == 0 {
            self.disturbance_bound = value;
        } else {
            self.disturbance_rate_bound = value;
        }
    }
}

/// A key of a gain table: the index of a gain in [`GAIN_KEYS`], or of one of the law's
/// own keys.
enum Key {
    Gain(usize),
    Extra(usize),
}

struct KeySeed<T>(PhantomData<T>);

impl<'de, T: GainTable> DeserializeSeed<'de> for KeySeed<T> {
    type Value = Key;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Key, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl<T: GainTable> Visitor<'_> for KeySeed<T> {
    type Value = Key;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a parameter name")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Key, E> {
        if let Some(i) = GAIN_KEYS.iter().position(|k| *k == v) {
            Ok(Key::Gain(i))
        } else if let Some(i) = T::EXTRA.iter().position(|k| *k == v) {
            Ok(Key::Extra(i))
        } else {
            Err(E::unknown_field(v, T::KEYS))
        }
    }
}

struct TableVisitor<T>(PhantomData<T>);

impl<'de, T: GainTable> Visitor<'de> for TableVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a table of controller parameters ({})", T::NAME)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<T, A::Error> {
        // Absent keys keep the law's defaults, as `#[serde(default)]` would.
        let mut table = T::default();
        let mut seen = [false; GAIN_KEYS.len() + MAX_EXTRA];
        while let Some(key) = map.next_key_seed(KeySeed::<T>(PhantomData))? {
            let (slot, name) = match key {
                Key::Gain(i) => (i, GAIN_KEYS[i]),
                Key::Extra(i) => (GAIN_KEYS.len() + i, T::EXTRA[i]),
            };
            if seen[slot] {
                return Err(de::Error::duplicate_field(name));
            }
            seen[slot] = true;
            let g = table.gains_mut();
            match key {
                Key::Gain(0) => g.c = map.next_value()?,
                Key::Gain(1) => g.z2_star = map.next_value()?,
                Key::Gain(2) => g.k1 = map.next_value()?,
                Key::Gain(3) => g.k2 = map.next_value()?,
                Key::Gain(4) => g.k3 = map.next_value()?,
                Key::Gain(5) => g.k4 = map.next_value()?,
                Key::Gain(_) => g.epsilon = map.next_value()?,
                Key::Extra(i) => {
                    let v = map.next_value()?;
                    table.set_extra(i, v);
                }
            }
        }
        Ok(table)
    }
}

fn deserialize_table<'de, T: GainTable, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_struct(T::NAME, T::KEYS, TableVisitor::<T>(PhantomData))
}

fn serialize_table<T: GainTable, S: Serializer>(t: &T, s: S) -> Result<S::Ok, S::Error> {
    let g = t.gains();
    let mut st = s.serialize_struct(T::NAME, T::KEYS.len())?;
    st.serialize_field(GAIN_KEYS[0], &g.c)?;
    st.serialize_field(GAIN_KEYS[1], &g.z2_star)?;
    st.serialize_field(GAIN_KEYS[2], &g.k1)?;
    st.serialize_field(GAIN_KEYS[3], &g.k2)?;
    st.serialize_field(GAIN_KEYS[4], &g.k3)?;
    st.serialize_field(GAIN_KEYS[5], &g.k4)?;
    st.serialize_field(GAIN_KEYS[6], &g.epsilon)?;
    for (i, extra) in T::EXTRA.iter().enumerate() {
        st.serialize_field(extra, &t.extra(i))?;
    }
    st.end()
}

macro_rules! gain_table_serde {
    ($($t:ty),*) => {$(
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serialize_table(self, s)
            }
        }

        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                deserialize_table(d)
            }
        }
    )*};
}

gain_table_serde!(
    SmcParams,
    BoundaryLayerParams,
    MultiPassParams,
    SuperTwistingParams
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Z2Star;

    #[test]
    fn flat_keys_fill_the_composed_structs_and_absent_keys_default() {
        let p: BoundaryLayerParams = toml::from_str("k1 = 10\nphi = 0.02\n").unwrap();
        assert_eq!(p.gains.k1, 10.0);
        assert_eq!(p.phi, 0.02);
        assert_eq!(p.gains.k2, SmcParams::default().k2);
        let p: MultiPassParams = toml::from_str("margin = 0.1\nz2_star = 0.3").unwrap();
        assert_eq!(p.margin, 0.1);
        assert_eq!(p.gains.z2_star, Z2Star::Value(0.3));
        // The multi-pass default caps z2* automatically.
        let p: MultiPassParams = toml::from_str("").unwrap();
        assert_eq!(p, MultiPassParams::default());
    }

    #[test]
    fn unknown_and_foreign_keys_are_refused_by_name() {
        let e = toml::from_str::<SmcParams>("k5 = 1\n").unwrap_err();
        assert!(e.message().contains("unknown field `k5`"), "{e}");
        // `phi` belongs to the boundary layer, `margin` to the multi-pass law.
        let e = toml::from_str::<SmcParams>("phi = 0.1\n").unwrap_err();
        assert!(e.message().contains("unknown field `phi`"), "{e}");
        let e = toml::from_str::<BoundaryLayerParams>("margin = 0.1\n").unwrap_err();
        assert!(e.message().contains("unknown field `margin`"), "{e}");
        assert!(e.message().contains("`phi`"), "{e}");
        let e = toml::from_str::<MultiPassParams>("phi = 0.1\n").unwrap_err();
        assert!(e.message().contains("unknown field `phi`"), "{e}");
    }

    /// The super-twisting table has two keys of its own, each read, written and refused
    /// by name, with the gains beside them.
    #[test]
    fn super_twisting_table_has_two_keys_of_its_own() {
        let p: SuperTwistingParams =
            toml::from_str("k3 = 2\ndisturbance_rate_bound = 0.6\n").unwrap();
        assert_eq!(p.gains.k3, 2.0);
        assert_eq!(p.disturbance_rate_bound, 0.6);
        assert_eq!(
            p.disturbance_bound,
            SuperTwistingParams::default().disturbance_bound
        );
        // A gain and an extra key side by side: each has a slot of its own.
        let p: SuperTwistingParams = toml::from_str("c = 0.9\ndisturbance_bound = 0.2\n").unwrap();
        assert_eq!((p.gains.c.value(), p.disturbance_bound), (0.9, 0.2));
        let p = SuperTwistingParams {
            gains: SmcParams {
                k1: 30.0,
                ..SmcParams::default()
            },
            disturbance_bound: 0.3,
            disturbance_rate_bound: 0.9,
        };
        let text = toml::to_string(&p).unwrap();
        assert_eq!(text.lines().count(), 9, "{text}");
        assert!(
            text.contains("disturbance_bound = 0.3") && text.contains("k1 = 30.0"),
            "{text}"
        );
        assert_eq!(toml::from_str::<SuperTwistingParams>(&text).unwrap(), p);
        let e = toml::from_str::<SuperTwistingParams>("phi = 0.1\n").unwrap_err();
        assert!(e.message().contains("unknown field `phi`"), "{e}");
        let e = toml::from_str::<SuperTwistingParams>(
            "disturbance_bound = 0.1\ndisturbance_bound = 0.2\n",
        )
        .unwrap_err();
        assert!(e.message().contains("duplicate"), "{e}");
        // The other tables do not take them.
        let e = toml::from_str::<SmcParams>("disturbance_bound = 0.1\n").unwrap_err();
        assert!(e.message().contains("unknown field"), "{e}");
    }

    #[test]
    fn wrong_types_are_refused() {
        assert!(toml::from_str::<SmcParams>("k1 = \"fast\"\n").is_err());
        assert!(toml::from_str::<BoundaryLayerParams>("phi = [1]\n").is_err());
    }

    #[test]
    fn round_trip_writes_flat_keys() {
        let mut p = MultiPassParams::default();
        p.gains.k3 = 1.5;
        p.margin = 0.07;
        let text = toml::to_string(&p).unwrap();
        assert!(
            text.contains("margin = 0.07") && text.contains("k3 = 1.5"),
            "{text}"
        );
        assert!(!text.contains("gains"), "{text}");
        assert_eq!(toml::from_str::<MultiPassParams>(&text).unwrap(), p);
        let b = SmcParams::default().with_boundary_layer(0.03);
        let text = toml::to_string(&b).unwrap();
        assert_eq!(toml::from_str::<BoundaryLayerParams>(&text).unwrap(), b);
        let s = SmcParams::default();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<SmcParams>(&text).unwrap(), s);
        assert_eq!(text.lines().count(), 7, "{text}");
    }

    /// Non-default gains survive a round trip of each table (the gains, not the defaults,
    /// are written).
    #[test]
    fn round_trip_keeps_non_default_gains() {
        let g = SmcParams {
            c: nswrist_geometry::WorkspaceBound::new(0.8).unwrap(),
            z2_star: Z2Star::Value(-0.25),
            k1: 7.0,
            k2: 3.0,
            k3: 1.5,
            k4: 2.5,
            epsilon: 1e-4,
        };
        let text = toml::to_string(&g).unwrap();
        assert_eq!(toml::from_str::<SmcParams>(&text).unwrap(), g, "{text}");
        let b = g.with_boundary_layer(0.125);
        let text = toml::to_string(&b).unwrap();
        assert!(text.contains("k1 = 7.0"), "{text}");
        assert_eq!(
            toml::from_str::<BoundaryLayerParams>(&text).unwrap(),
            b,
            "{text}"
        );
    }

    /// A wrong type says what was expected: a table naming the struct, a key as a name.
    #[test]
    fn wrong_type_errors_say_what_was_expected() {
        use serde::de::IntoDeserializer;
        use serde::de::value::{Error, MapDeserializer};
        let e = SmcParams::deserialize(IntoDeserializer::<Error>::into_deserializer(1.5f64))
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("expected a table of controller parameters (SmcParams)"),
            "{e}"
        );
        let e = MultiPassParams::deserialize(IntoDeserializer::<Error>::into_deserializer(true))
            .unwrap_err();
        assert!(e.to_string().contains("(MultiPassParams)"), "{e}");
        let map = MapDeserializer::<_, Error>::new([(3u32, 1.0f64)].into_iter());
        let e = BoundaryLayerParams::deserialize(map).unwrap_err();
        assert!(e.to_string().contains("expected a parameter name"), "{e}");
    }
}
