//! Accumulators whose merge is exact, so a report does not depend on how trials were
//! split over threads or shards.
//!
//! Every accumulator merges through one trait, [`Merge`]: counts add, [`Stat`]s and
//! [`Histogram`]s merge exactly, [`FirstFailure`] keeps the smallest trial index, and
//! the [`accumulator!`](crate::accumulator) macro derives the merge of a struct from the
//! merges of its fields.

use serde::{Deserialize, Serialize};

/// The quantum of [`ExactSum`]: values are summed as integer multiples of 1e-15.
const QUANTUM: f64 = 1e-15;

/// A sum of f64 values, each rounded to a multiple of 1e-15 and added as an integer, so
/// that any order of addition gives the same bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExactSum(i128);

impl ExactSum {
    /// Add one value (|x| < 1.7e23).
    pub fn add(&mut self, x: f64) {
        self.0 = self.0.saturating_add((x / QUANTUM).round() as i128);
    }

    /// Add another sum.
    pub fn merge(&mut self, other: &Self) {
        // Saturating: no sum of real trials comes near i128::MAX, and a forged partial
        // must not overflow (a merge checks the digest first).
        self.0 = self.0.saturating_add(other.0);
    }

    /// The sum as f64.
    pub fn value(&self) -> f64 {
        self.0 as f64 * QUANTUM
    }
}

impl Serialize for ExactSum {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.to_string())
    }
}

impl<'de> Deserialize<'de> for ExactSum {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map(Self).map_err(serde::de::Error::custom)
    }
}

/// Count, extremes and exact sum of a figure over trials; non-finite values are counted
/// apart and kept out of the rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Finite values seen.
    pub count: u64,
    /// NaN or infinite values seen.
    pub non_finite: u64,
    /// Smallest finite value (+∞ when none; `null` in JSON).
    #[serde(
        serialize_with = "finite_or_null",
        deserialize_with = "null_is_pos_inf"
    )]
    pub min: f64,
    /// Largest finite value (−∞ when none; `null` in JSON).
    #[serde(
        serialize_with = "finite_or_null",
        deserialize_with = "null_is_neg_inf"
    )]
    pub max: f64,
    /// Exact sum of the finite values.
    pub sum: ExactSum,
}

fn finite_or_null<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else {
        s.serialize_none()
    }
}

fn null_is_pos_inf<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

fn null_is_neg_inf<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
}

impl Default for Stat {
    fn default() -> Self {
        Self {
            count: 0,
            non_finite: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: ExactSum::default(),
        }
    }
}

impl Stat {
    /// One value.
    pub fn of(x: f64) -> Self {
        let mut s = Self::default();
        s.push(x);
        s
    }

    /// Record a value.
    pub fn push(&mut self, x: f64) {
        if x.is_finite() {
            self.count += 1;
            self.min = self.min.min(x);
            self.max = self.max.max(x);
            self.sum.add(x);
        } else {
            self.non_finite += 1;
        }
    }

    /// Merge another accumulator.
    pub fn merge(&mut self, o: &Self) {
        self.count = self.count.saturating_add(o.count);
        self.non_finite = self.non_finite.saturating_add(o.non_finite);
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        self.sum.merge(&o.sum);
    }

    /// The mean of the finite values (NaN when none).
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            self.sum.value() / self.count as f64
        }
    }

    /// As JSON: count, mean, min, max (null where undefined).
    pub fn to_json(&self) -> serde_json::Value {
        let f = |x: f64| {
            if x.is_finite() {
                serde_json::json!(x)
            } else {
                serde_json::Value::Null
            }
        };
        serde_json::json!({
            "count": self.count,
            "non_finite": self.non_finite,
            "mean": f(self.mean()),
            "min": f(self.min),
            "max": f(self.max),
        })
    }
}

/// Accumulators that fold together exactly: any grouping and order of merges gives the
/// same value.
pub trait Merge {
    /// Fold `other` into `self`.
    fn merge(&mut self, other: &Self);
}

impl Merge for u64 {
    fn merge(&mut self, other: &Self) {
        *self = self.saturating_add(*other);
    }
}

impl Merge for Stat {
    fn merge(&mut self, other: &Self) {
        Stat::merge(self, other);
    }
}

impl Merge for Histogram {
    fn merge(&mut self, other: &Self) {
        Histogram::merge(self, other);
    }
}

impl<T: Merge, const N: usize> Merge for [T; N] {
    fn merge(&mut self, other: &Self) {
        for (a, b) in self.iter_mut().zip(other) {
            a.merge(b);
        }
    }
}

/// A result that only one trial produces (a fixed run of the check): the first one seen.
impl<T: Clone> Merge for Option<T> {
    fn merge(&mut self, other: &Self) {
        if self.is_none() {
            self.clone_from(other);
        }
    }
}

/// Results keyed by trial index (each index is run by exactly one shard).
impl<K: Ord + Clone, V: Clone> Merge for std::collections::BTreeMap<K, V> {
    fn merge(&mut self, other: &Self) {
        for (k, v) in other {
            self.entry(k.clone()).or_insert_with(|| v.clone());
        }
    }
}

/// What reproduces one failing trial on its own, outside the validation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Repro {
    /// A complete scenario file (TOML): `nswrist simulate --scenario FILE` runs the trial
    /// again, with the same numbers (checks whose trial is a simulation run).
    Scenario(String),
    /// The trial's inputs, as `nswrist` commands where a command computes what the trial
    /// computes, else as values (the text says which).
    Inputs(String),
}

/// `text` as `#` comment lines of a scenario file or a shell script: every line commented,
/// so that a message of several lines cannot end the comment.
pub fn comment(text: &str) -> String {
    text.lines().map(|l| format!("# {l}\n")).collect()
}

/// A failing trial: its index, why it failed and, where the check can say, what
/// reproduces it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The trial's index in its check.
    pub index: u64,
    /// Why it failed.
    pub why: String,
    /// What reproduces it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repro: Option<Repro>,
}

/// The first failing trial (smallest index, so the merge is order-independent; within a
/// trial, the first failure recorded).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FirstFailure(pub Option<Failure>);

impl FirstFailure {
    /// Record that trial `index` failed, and why.
    pub fn set(&mut self, index: u64, why: String) {
        self.record(index, why, None);
    }

    /// Record that trial `index` failed, why, and what reproduces it.
    pub fn set_with(&mut self, index: u64, why: String, repro: Repro) {
        self.record(index, why, Some(repro));
    }

    fn record(&mut self, index: u64, why: String, repro: Option<Repro>) {
        if self.0.as_ref().is_none_or(|f| index < f.index) {
            self.0 = Some(Failure { index, why, repro });
        }
    }

    /// As report text: `trial I: why`.
    pub fn text(&self) -> Option<String> {
        self.0
            .as_ref()
            .map(|f| format!("trial {}: {}", f.index, f.why))
    }

    /// What reproduces the first failure, if the check said.
    pub fn repro(&self) -> Option<&Repro> {
        self.0.as_ref().and_then(|f| f.repro.as_ref())
    }
}

impl Merge for FirstFailure {
    fn merge(&mut self, other: &Self) {
        if let Some(f) = &other.0 {
            self.record(f.index, f.why.clone(), f.repro.clone());
        }
    }
}

/// Define an accumulator struct whose [`Merge`] merges every field and whose `Default`
/// takes the given initial values (`field: Type = expr`), else each field's default.
///
/// ```
/// nswrist_validate::accumulator! {
///     /// Example.
///     pub struct Acc {
///         /// Trials.
///         pub trials: u64,
///         /// Times.
///         pub times: nswrist_validate::stats::Histogram =
///             nswrist_validate::stats::Histogram::new(0.0, 1.0, 4),
///     }
/// }
/// use nswrist_validate::stats::Merge;
/// let mut a = Acc { trials: 1, ..Acc::default() };
/// a.times.push(0.3);
/// a.merge(&a.clone());
/// assert_eq!((a.trials, a.times.bins[1]), (2, 2));
/// ```
#[macro_export]
macro_rules! accumulator {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(
                $(#[$fmeta:meta])*
                $fvis:vis $field:ident : $ty:ty $(= $init:expr)?
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        $vis struct $name {
            $( $(#[$fmeta])* $fvis $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $crate::accumulator!(@init $ty $(, $init)?), )* }
            }
        }

        impl $crate::stats::Merge for $name {
            fn merge(&mut self, other: &Self) {
                $( $crate::stats::Merge::merge(&mut self.$field, &other.$field); )*
            }
        }
    };
    (@init $ty:ty) => { <$ty as Default>::default() };
    (@init $ty:ty, $init:expr) => { $init };
}

/// A histogram with fixed, equal bins over [lo, hi); values outside land in the end bins.
/// The default has no bins and takes the layout of the first histogram merged into it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Counts per bin.
    pub bins: Vec<u64>,
}

impl Histogram {
    /// `n` equal bins over [lo, hi).
    pub fn new(lo: f64, hi: f64, n: usize) -> Self {
        Self {
            lo,
            hi,
            bins: vec![0; n],
        }
    }

    /// Record a finite value.
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() || self.bins.is_empty() {
            return;
        }
        let n = self.bins.len();
        let i = ((x - self.lo) / (self.hi - self.lo) * n as f64).floor();
        let i = if i < 0.0 { 0 } else { (i as usize).min(n - 1) };
        self.bins[i] += 1;
    }

    /// Merge a histogram of the same layout (an empty one takes the other's layout;
    /// other layouts are ignored).
    pub fn merge(&mut self, o: &Self) {
        if self.bins.is_empty() {
            self.clone_from(o);
        } else if o.bins.len() == self.bins.len() {
            for (a, b) in self.bins.iter_mut().zip(&o.bins) {
                *a = a.saturating_add(*b);
            }
        }
    }

    /// The value below which a fraction `q` of the counts lies (bin upper edges).
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let total = self.bins.iter().fold(0u64, |a, b| a.saturating_add(*b));
        if total == 0 {
            return None;
        }
        let target = (q * total as f64).ceil().max(1.0) as u64;
        let width = (self.hi - self.lo) / self.bins.len() as f64;
        let mut seen = 0u64;
        for (i, b) in self.bins.iter().enumerate() {
            seen = seen.saturating_add(*b);
            if seen >= target {
                return Some(self.lo + width * (i + 1) as f64);
            }
        }
        Some(self.hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_sum_ignores_order() {
        let xs = [0.1, 1e-9, 3.3, -2.7, 1e7, 0.30000000000000004];
        let mut a = ExactSum::default();
        let mut b = ExactSum::default();
        for x in xs {
            a.add(x);
        }
        for x in xs.iter().rev() {
            b.add(*x);
        }
        assert_eq!(a, b);
        assert!((a.value() - xs.iter().sum::<f64>()).abs() < 1e-8);
        let json = serde_json::to_string(&a).unwrap();
        assert_eq!(serde_json::from_str::<ExactSum>(&json).unwrap(), a);
    }

    #[test]
    fn stat_and_histogram() {
        let mut s = Stat::default();
        for x in [1.0, 3.0, f64::NAN, 2.0] {
            s.push(x);
        }
        assert_eq!((s.count, s.non_finite, s.min, s.max), (3, 1, 1.0, 3.0));
        assert!((s.mean() - 2.0).abs() < 1e-12);
        let mut h = Histogram::new(0.0, 10.0, 10);
        for x in [0.5, 1.5, 1.6, 9.9, 42.0, -1.0] {
            h.push(x);
        }
        assert_eq!(h.bins[0], 2);
        assert_eq!(h.bins[1], 2);
        assert_eq!(h.bins[9], 2);
        assert_eq!(h.quantile(0.5), Some(2.0));
    }

    #[test]
    fn first_failure_keeps_the_smallest_index_and_its_repro_in_any_order() {
        let mut late = FirstFailure::default();
        late.set_with(7, "late".into(), Repro::Scenario("name = \"b\"".into()));
        let mut early = FirstFailure::default();
        early.set_with(3, "early".into(), Repro::Inputs("nswrist plan".into()));
        // Within a trial, the first failure recorded stays.
        early.set(3, "second".into());
        let mut a = late.clone();
        a.merge(&early);
        let mut b = early.clone();
        b.merge(&late);
        assert_eq!(a, b);
        assert_eq!(a.text().as_deref(), Some("trial 3: early"));
        assert_eq!(a.repro(), Some(&Repro::Inputs("nswrist plan".into())));
        let json = serde_json::to_string(&a).unwrap();
        assert_eq!(serde_json::from_str::<FirstFailure>(&json).unwrap(), a);
        // A message of several lines stays inside its comment.
        assert_eq!(comment("why\nsecond line"), "# why\n# second line\n");
        // No repro: not written.
        let mut plain = FirstFailure::default();
        plain.set(1, "x".into());
        assert!(!serde_json::to_string(&plain).unwrap().contains("repro"));
    }

    #[test]
    fn empty_stat_round_trips_through_json() {
        let s = Stat::default();
        let back: Stat = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        let one = Stat::of(2.5);
        let back: Stat = serde_json::from_str(&serde_json::to_string(&one).unwrap()).unwrap();
        assert_eq!(back, one);
    }
}
