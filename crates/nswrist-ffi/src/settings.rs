//! The controller and plan of a configuration, by their scenario-file keys: the C side
//! sets `controller.kind`, `controller.k1`, `plan.duration`, … one by one, and they are
//! read here through serde into `nswrist_control::ControllerSpec` and
//! `nswrist_plan::PlanSpec`, the very types a scenario file is read into. So every law
//! of `nswrist-control` and every parameter it has is reachable from C without a line
//! of C-ABI code per law.

use std::collections::BTreeMap;

use nswrist_control::{ControllerSpec, PredictiveParams};
use nswrist_plan::PlanSpec;
use serde::Deserialize;
use serde::de::value::{Error, MapDeserializer, SeqDeserializer};
use serde::de::{self, IntoDeserializer, Visitor};

/// The kind a configuration without `controller.kind` runs (the paper's law).
pub(crate) const DEFAULT_KIND: &str = nswrist_control::names::HIERARCHICAL_SMC;

/// One setting's value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    Number(f64),
    Text(String),
    /// `key[0]`, `key[1]`, …: a list of numbers (the poles of the σ-process law).
    List(Vec<f64>),
}

/// A [`Value`] as a serde deserializer.
pub(crate) struct ValueDeserializer(Value);

impl<'de> de::Deserializer<'de> for ValueDeserializer {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            Value::Number(x) => visitor.visit_f64(x),
            Value::Text(s) => visitor.visit_string(s),
            Value::List(v) => visitor.visit_seq(SeqDeserializer::new(v.into_iter())),
        }
    }

    /// A name of a unit variant (`plan.objective = "energy"`).
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        match self.0 {
            Value::Text(s) => s
                .into_deserializer()
                .deserialize_enum(name, variants, visitor),
            other => ValueDeserializer(other).deserialize_any(visitor),
        }
    }

    // Counts (`estimator.max_rejections`, `estimator.sensor_delay`): C passes a double,
    // taken when it is a whole number; anything else is the visitor's type error.
    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        match self.0 {
            // 2^64 is exact as an f64; below it every whole f64 converts exactly.
            Value::Number(x)
                if x.fract() == 0.0 && (0.0..18_446_744_073_709_551_616.0).contains(&x) =>
            {
                visitor.visit_u64(x as u64)
            }
            other => ValueDeserializer(other).deserialize_any(visitor),
        }
    }

    fn deserialize_u32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_u16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        self.deserialize_u64(visitor)
    }

    fn deserialize_u8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        self.deserialize_u64(visitor)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct
        identifier ignored_any
    }
}

impl IntoDeserializer<'_, Error> for Value {
    type Deserializer = ValueDeserializer;

    fn into_deserializer(self) -> ValueDeserializer {
        ValueDeserializer(self)
    }
}

/// The settings of one table (`controller` or `plan`): key (without the table) → value,
/// `key[i]` gathered into a list.
fn table(settings: &[(String, Value)], prefix: &str) -> Result<BTreeMap<String, Value>, String> {
    let mut out = BTreeMap::new();
    let mut lists: BTreeMap<String, BTreeMap<usize, f64>> = BTreeMap::new();
    for (key, value) in settings {
        let Some(key) = key.strip_prefix(prefix) else {
            continue;
        };
        if let Some((name, index)) = key.strip_suffix(']').and_then(|k| k.split_once('[')) {
            let index: usize = index.parse().map_err(|_| format!("{prefix}{key}"))?;
            let Value::Number(x) = value else {
                return Err(format!("{prefix}{key}"));
            };
            lists.entry(name.to_string()).or_default().insert(index, *x);
        } else {
            out.insert(key.to_string(), value.clone());
        }
    }
    for (name, items) in lists {
        if items.keys().copied().ne(0..items.len()) {
            return Err(format!("{prefix}{name}"));
        }
        out.insert(name, Value::List(items.into_values().collect()));
    }
    Ok(out)
}

/// The controller of the settings: `controller.kind` (default [`DEFAULT_KIND`]) with its
/// defaults, and the other `controller.*` settings over them.
///
/// # Errors
/// The serde message (an unknown kind or key, a wrong type).
pub(crate) fn controller(settings: &[(String, Value)]) -> Result<ControllerSpec, String> {
    let mut fields = table(settings, "controller.")?;
    let kind = match fields.remove("kind") {
        Some(Value::Text(kind)) => kind,
        Some(_) => return Err("controller.kind is a name".into()),
        None => DEFAULT_KIND.into(),
    };
    let entries = std::iter::once(("kind".to_string(), Value::Text(kind))).chain(fields);
    ControllerSpec::deserialize(MapDeserializer::<_, Error>::new(entries))
        .map_err(|e| e.to_string())
}

/// The plan of the settings (`plan.*`), if any was given.
///
/// # Errors
/// The serde message (a missing `plan.duration`, an unknown key).
pub(crate) fn plan(settings: &[(String, Value)]) -> Result<Option<PlanSpec>, String> {
    let fields = table(settings, "plan.")?;
    if fields.is_empty() {
        return Ok(None);
    }
    PlanSpec::deserialize(MapDeserializer::<_, Error>::new(fields.into_iter()))
        .map(Some)
        .map_err(|e| e.to_string())
}

/// True when any `estimator.*` setting was given.
pub(crate) fn has_estimator(settings: &[(String, Value)]) -> bool {
    settings
        .iter()
        .any(|(key, _)| key.starts_with("estimator."))
}

/// The predictive estimator's parameters: the `estimator.*` settings over `devices` (the
/// drives' and the sensor's delays as the configuration gives them: `sensor_delay`,
/// `actuator_lag`, `actuator_delay`, `actuator_rate_limit`) and
/// `PredictiveParams::default()` for the rest, as a scenario's `[estimator]` table is
/// read over its `[actuator]` and `[sensor]`. Not validated here (`Predictive::new` does).
///
/// # Errors
/// The serde message (an unknown key, a count that is not a whole number).
pub(crate) fn estimator(
    settings: &[(String, Value)],
    devices: [(&str, f64); 4],
) -> Result<PredictiveParams, String> {
    let mut fields = table(settings, "estimator.")?;
    for (key, value) in devices {
        fields
            .entry(key.to_string())
            .or_insert(Value::Number(value));
    }
    PredictiveParams::deserialize(MapDeserializer::<_, Error>::new(fields.into_iter()))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nswrist_control::{DiscontinuousParams, SmcParams, Z2Star};

    fn set(pairs: &[(&str, Value)]) -> Vec<(String, Value)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect()
    }

    #[test]
    fn settings_read_as_a_scenario_table() {
        assert_eq!(
            controller(&[]),
            Ok(ControllerSpec::HierarchicalSmc(SmcParams::default()))
        );
        let s = set(&[
            ("controller.k1", Value::Number(30.0)),
            ("controller.z2_star", Value::Text("auto".into())),
        ]);
        let Ok(ControllerSpec::HierarchicalSmc(p)) = controller(&s) else {
            panic!("{:?}", controller(&s))
        };
        assert_eq!((p.k1, p.z2_star), (30.0, Z2Star::Auto));
        let s = set(&[
            ("controller.kind", Value::Text("discontinuous".into())),
            ("controller.poles[1]", Value::Number(-3.0)),
            ("controller.poles[0]", Value::Number(-1.5)),
        ]);
        assert_eq!(
            controller(&s),
            Ok(ControllerSpec::Discontinuous(DiscontinuousParams {
                k: 0.5,
                poles: [-1.5, -3.0]
            }))
        );
        let bad = set(&[("controller.phi", Value::Number(0.1))]);
        assert!(controller(&bad).unwrap_err().contains("phi"));
        let gap = set(&[("controller.poles[1]", Value::Number(-3.0))]);
        assert!(controller(&gap).is_err());
        let unknown = set(&[("controller.kind", Value::Text("sliding".into()))]);
        assert!(controller(&unknown).unwrap_err().contains("sliding"));
        assert_eq!(plan(&[]), Ok(None));
        let p = plan(&set(&[("plan.duration", Value::Number(6.0))])).unwrap();
        assert_eq!(p.map(|p| p.duration), Some(6.0));
        assert!(plan(&set(&[("plan.c", Value::Number(1.0))])).is_err());
        let energy = set(&[
            ("plan.duration", Value::Number(6.0)),
            ("plan.objective", Value::Text("energy".into())),
        ]);
        assert_eq!(
            plan(&energy).map(|p| p.map(|p| p.objective)),
            Ok(Some(nswrist_plan::Objective::Energy))
        );
    }

    #[test]
    fn estimator_settings_read_over_the_devices_and_the_defaults() {
        let none = [
            ("sensor_delay", 0.0),
            ("actuator_lag", 0.0),
            ("actuator_delay", 0.0),
            ("actuator_rate_limit", 0.0),
        ];
        assert_eq!(estimator(&[], none), Ok(PredictiveParams::default()));
        assert!(!has_estimator(&[]));
        let devices = [
            ("sensor_delay", 2.0),
            ("actuator_lag", 0.01),
            ("actuator_delay", 3.0),
            ("actuator_rate_limit", 50.0),
        ];
        let s = set(&[
            ("estimator.length_std", Value::Number(1e-5)),
            ("estimator.max_rejections", Value::Number(5.0)),
            ("estimator.actuator_delay", Value::Number(1.0)),
        ]);
        assert!(has_estimator(&s));
        assert_eq!(
            estimator(&s, devices),
            Ok(PredictiveParams {
                length_std: 1e-5,
                max_rejections: 5,
                sensor_delay: 2,
                actuator_lag: 0.01,
                // The setting wins over the configuration's drive.
                actuator_delay: 1,
                actuator_rate_limit: 50.0,
                ..PredictiveParams::default()
            })
        );
        for bad in [
            ("estimator.max_rejections", Value::Number(2.5)),
            ("estimator.sensor_delay", Value::Number(-1.0)),
            ("estimator.gates", Value::Number(1.0)),
            ("estimator.gate", Value::Text("wide".into())),
        ] {
            let key = bad.0;
            let e = estimator(&set(&[bad]), none);
            assert!(e.is_err(), "{key}: {e:?}");
        }
    }
}
