//! Workspace analysis: the maps of [`PoseFigures`] over |α|, |β| ≤ c and every γ, their
//! worst values with poses, shares above thresholds, and the singular set.

use nalgebra::Rotation3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use nswrist_geometry::{Euler, Geometry, GeometrySpec};
/// The most shards an analysis is split into (a merge allocates a slot per shard), and
/// the shard type it shares with the validation.
pub use nswrist_geometry::{MAX_SHARDS, Shard};

use crate::DesignError;
use crate::error::{in_range, interval};
use crate::pose::PoseFigures;

/// The most poses one analysis holds (a grid's product or a sample's count): 32 times the
/// 62,197 of the default grid, about 12 s on this project's 2 cores, 112 MB of figures
/// and a shard file of at most about 600 MB; the memory of a map, its files and the
/// Python arrays stay in proportion.
pub const MAX_POSES: u64 = 2_000_000;
/// The most points on one grid axis.
pub const MAX_AXIS_POINTS: u64 = 100_001;
/// Bisection steps that locate a crossing of the singular set on a grid edge: the edge is
/// at most 2c / 1 rad long, so 52 halvings reach round-off.
const BISECTIONS: u32 = 52;
/// The most located singular poses a report lists (all of them are in the map).
pub const MAX_LISTED_SINGULAR: usize = 64;
/// The most poses tied with the worst that a [`FigureSummary`] lists.
pub const MAX_LISTED_TIES: usize = 8;

/// How the workspace |α|, |β| ≤ c, γ ∈ [−π, π] is covered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Sampling {
    /// A regular grid with both ends of every axis: α and β from −c to c, γ from −π to π
    /// (so the γ = ±π slices hold the same orientations, and a γ slice is closed).
    Grid {
        /// Points on the α axis (at least 2).
        alpha: u64,
        /// Points on the β axis (at least 2).
        beta: u64,
        /// Points on the γ axis (at least 2).
        gamma: u64,
    },
    /// Uniform random poses, pose k drawn from its own ChaCha8 stream (seed, k), so a
    /// pose does not depend on the thread count or the shard.
    Random {
        /// Number of poses.
        count: u64,
        /// The seed.
        seed: u64,
    },
}

/// The points on the α, β and γ axes of [`Sampling::DEFAULT_GRID`].
pub const DEFAULT_GRID_POINTS: [u64; 3] = [41, 41, 37];

impl Sampling {
    /// A grid of `[alpha, beta, gamma]` points on the three axes.
    pub const fn grid([alpha, beta, gamma]: [u64; 3]) -> Self {
        Self::Grid { alpha, beta, gamma }
    }

    /// The grid of the design notes' figures: 41 × 41 × 37 = 62,197 poses, steps of 0.05
    /// rad in α and β (c = 1) and 10° in γ.
    pub const DEFAULT_GRID: Self = Self::grid(DEFAULT_GRID_POINTS);

    /// Number of poses.
    pub fn len(&self) -> u64 {
        match *self {
            Self::Grid { alpha, beta, gamma } => alpha * beta * gamma,
            Self::Random { count, .. } => count,
        }
    }

    /// Whether there are no poses (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn validate(&self) -> Result<(), DesignError> {
        match *self {
            Self::Grid { alpha, beta, gamma } => {
                for n in [alpha, beta, gamma] {
                    if !(2..=MAX_AXIS_POINTS).contains(&n) {
                        return Err(DesignError::CountOutOfRange {
                            parameter: "grid",
                            value: n,
                            expected: "2 to 100001 points per axis",
                        });
                    }
                }
                let total = alpha
                    .checked_mul(beta)
                    .and_then(|x| x.checked_mul(gamma))
                    .unwrap_or(u64::MAX);
                if total > MAX_POSES {
                    return Err(DesignError::CountOutOfRange {
                        parameter: "grid",
                        value: total,
                        expected: "at most 2000000 poses in all",
                    });
                }
            }
            Self::Random { count, .. } => {
                if !(1..=MAX_POSES).contains(&count) {
                    return Err(DesignError::CountOutOfRange {
                        parameter: "samples",
                        value: count,
                        expected: "1 to 2000000 poses",
                    });
                }
            }
        }
        Ok(())
    }
}

/// What to analyse: the workspace bound, how it is covered, the stroke and the thresholds.
///
/// ```
/// use nswrist_design::{Sampling, WorkspaceSpec};
/// let spec = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.15, 0.6]).unwrap();
/// assert_eq!(spec.sampling().len(), 62_197);
/// assert!(WorkspaceSpec::new(2.0, Sampling::DEFAULT_GRID, [0.15, 0.6]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceSpec {
    c: f64,
    sampling: Sampling,
    stroke: [f64; 2],
    thresholds: Vec<f64>,
}

impl WorkspaceSpec {
    /// The thresholds of cond(D⁻¹N) and of the FK Newton matrix whose shares are reported
    /// unless [`WorkspaceSpec::with_thresholds`] says otherwise.
    pub const DEFAULT_THRESHOLDS: [f64; 4] = [50.0, 100.0, 1e3, 1e6];

    /// The workspace |α|, |β| ≤ `c` (rad, in (0, π/2)), covered by `sampling`, with the
    /// actuator `stroke` [min, max] (m, 0 < min < max).
    ///
    /// # Errors
    /// [`DesignError`] naming `c`, `grid`, `samples` or `stroke`.
    pub fn new(c: f64, sampling: Sampling, stroke: [f64; 2]) -> Result<Self, DesignError> {
        if !(c.is_finite() && c > 0.0 && c < std::f64::consts::FRAC_PI_2) {
            return Err(DesignError::OutOfRange {
                parameter: "c",
                value: c,
                expected: "in (0, pi/2) rad",
            });
        }
        sampling.validate()?;
        let stroke = interval("stroke", stroke)?;
        in_range(
            "stroke",
            stroke[0],
            f64::MIN_POSITIVE,
            100.0,
            "0 < min < max <= 100 m",
        )?;
        in_range(
            "stroke",
            stroke[1],
            f64::MIN_POSITIVE,
            100.0,
            "0 < min < max <= 100 m",
        )?;
        Ok(Self {
            c,
            sampling,
            stroke,
            thresholds: Self::DEFAULT_THRESHOLDS.to_vec(),
        })
    }

    /// The same with other thresholds (each finite and ≥ 1, at most 16; sorted here).
    ///
    /// # Errors
    /// [`DesignError`] naming `thresholds`.
    pub fn with_thresholds(mut self, thresholds: &[f64]) -> Result<Self, DesignError> {
        if thresholds.len() > 16 {
            return Err(DesignError::CountOutOfRange {
                parameter: "thresholds",
                value: thresholds.len() as u64,
                expected: "at most 16 thresholds",
            });
        }
        for &t in thresholds {
            in_range("thresholds", t, 1.0, 1e300, "finite numbers >= 1")?;
        }
        let mut t = thresholds.to_vec();
        t.sort_by(f64::total_cmp);
        t.dedup();
        self.thresholds = t;
        Ok(self)
    }

    /// The bound c, rad.
    pub fn c(&self) -> f64 {
        self.c
    }

    /// How the workspace is covered.
    pub fn sampling(&self) -> Sampling {
        self.sampling
    }

    /// The stroke [min, max], m.
    pub fn stroke(&self) -> [f64; 2] {
        self.stroke
    }

    /// The thresholds, increasing.
    pub fn thresholds(&self) -> &[f64] {
        &self.thresholds
    }

    /// Pose `k` (0 ≤ k < [`Sampling::len`]). Grid poses are numbered with α fastest and
    /// γ slowest, so one γ slice is a contiguous run of α·β poses.
    pub fn pose(&self, k: u64) -> Euler {
        let c = self.c;
        match self.sampling {
            Sampling::Grid { alpha, beta, gamma } => {
                let i = k % alpha;
                let j = (k / alpha) % beta;
                let l = k / (alpha * beta);
                Euler::new(
                    axis(-c, c, i, alpha),
                    axis(-c, c, j, beta),
                    axis(-std::f64::consts::PI, std::f64::consts::PI, l, gamma),
                )
            }
            Sampling::Random { seed, .. } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(k);
                Euler::new(
                    rng.random_range(-c..=c),
                    rng.random_range(-c..=c),
                    rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI),
                )
            }
        }
    }
}

/// Point `i` of `n` from `lo` to `hi`, both ends included, exact at both ends.
fn axis(lo: f64, hi: f64, i: u64, n: u64) -> f64 {
    if i + 1 == n {
        hi
    } else {
        lo + (hi - lo) * (i as f64) / ((n - 1) as f64)
    }
}

/// Parse the shard `I/N` of an analysis ([`Shard::parse`]).
///
/// # Errors
/// [`DesignError::BadText`] naming `shard`, with the text given.
///
/// # Example
/// ```
/// let shard = nswrist_design::parse_shard("1/4").unwrap();
/// assert_eq!((shard.index, shard.count), (1, 4));
/// assert!(nswrist_design::parse_shard("4/4").is_err());
/// ```
pub fn parse_shard(text: &str) -> Result<Shard, DesignError> {
    Shard::parse(text).map_err(|_| DesignError::BadText {
        parameter: "shard",
        text: text.chars().take(40).collect(),
        expected: "I/N with whole numbers 0 <= I < N <= 4096",
    })
}

/// The figures of one shard of an analysis, with what they were computed from: merged by
/// [`merge`] into a [`WorkspaceMap`], which refuses parts of different analyses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspacePartial {
    /// The analysis.
    pub spec: WorkspaceSpec,
    /// The wrist analysed.
    pub geometry: GeometrySpec,
    /// Which poses: k ≡ shard.index (mod shard.count).
    pub shard: Shard,
    /// Their figures, in increasing k.
    pub figures: Vec<PoseFigures>,
}

/// The figures at every pose of an analysis, in pose order ([`WorkspaceSpec::pose`]).
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceMap {
    /// The analysis.
    pub spec: WorkspaceSpec,
    /// The wrist analysed.
    pub geometry: Geometry,
    /// Figures of pose k at index k.
    pub figures: Vec<PoseFigures>,
}

/// Compute the figures of the poses of `shard` (on rayon's pool; the result does not
/// depend on the thread count).
pub fn analyse_shard(geometry: &Geometry, spec: &WorkspaceSpec, shard: Shard) -> WorkspacePartial {
    let n = spec.sampling.len();
    let count = n.saturating_sub(shard.index).div_ceil(shard.count);
    let figures = (0..count)
        .into_par_iter()
        .map(|m| {
            let k = shard.index + m * shard.count;
            PoseFigures::at(geometry, &spec.pose(k).rotation())
        })
        .collect();
    WorkspacePartial {
        spec: spec.clone(),
        geometry: geometry.clone().into(),
        shard,
        figures,
    }
}

/// The whole map of `geometry` over `spec`.
///
/// ```
/// use nswrist_design::{analyse, Sampling, WorkspaceSpec};
/// use nswrist_geometry::Geometry;
/// let spec = WorkspaceSpec::new(1.0, Sampling::Grid { alpha: 5, beta: 5, gamma: 5 }, [0.15, 0.6]).unwrap();
/// let map = analyse(&Geometry::default(), &spec);
/// assert_eq!(map.figures.len(), 125);
/// let report = map.report();
/// assert!(report.lengths.min > 0.15 && report.lengths.max < 0.6);
/// ```
pub fn analyse(geometry: &Geometry, spec: &WorkspaceSpec) -> WorkspaceMap {
    let part = analyse_shard(geometry, spec, Shard::WHOLE);
    WorkspaceMap {
        spec: part.spec,
        geometry: geometry.clone(),
        figures: part.figures,
    }
}

/// Fold the shards of one analysis into its map.
///
/// # Errors
/// [`DesignError::Mismatch`] when the parts differ in analysis, wrist or shard count, a
/// shard is repeated or missing, or a part holds the wrong number of poses.
pub fn merge(parts: &[WorkspacePartial]) -> Result<WorkspaceMap, DesignError> {
    let first = parts
        .first()
        .ok_or_else(|| DesignError::Mismatch("no shard given".into()))?;
    // A part read from a file was never validated: check its analysis as `new` would.
    let checked = WorkspaceSpec::new(first.spec.c, first.spec.sampling, first.spec.stroke)?
        .with_thresholds(&first.spec.thresholds)?;
    if checked != first.spec {
        return Err(DesignError::Mismatch(
            "the thresholds are not sorted and distinct".into(),
        ));
    }
    let count = first.shard.count;
    let n = first.spec.sampling.len();
    // Bounded before a slot is allocated: a file may claim any count.
    if count == 0 || count > MAX_SHARDS {
        return Err(DesignError::Mismatch(format!(
            "shard count {count}: expected 1 to {MAX_SHARDS}"
        )));
    }
    let mut slots: Vec<Option<&WorkspacePartial>> = vec![None; count as usize];
    for p in parts {
        if p.spec != first.spec {
            return Err(DesignError::Mismatch(
                "the shards analyse different workspaces".into(),
            ));
        }
        if p.geometry != first.geometry {
            return Err(DesignError::Mismatch(
                "the shards analyse different wrists".into(),
            ));
        }
        if p.shard.count != count || p.shard.index >= count {
            return Err(DesignError::Mismatch(format!(
                "shard {}/{} among shards of {count}",
                p.shard.index, p.shard.count
            )));
        }
        let expected = n.saturating_sub(p.shard.index).div_ceil(count);
        if p.figures.len() as u64 != expected {
            return Err(DesignError::Mismatch(format!(
                "shard {}/{count} holds {} poses, expected {expected}",
                p.shard.index,
                p.figures.len()
            )));
        }
        let slot = &mut slots[p.shard.index as usize];
        if slot.is_some() {
            return Err(DesignError::Mismatch(format!(
                "shard {}/{count} given twice",
                p.shard.index
            )));
        }
        *slot = Some(p);
    }
    let missing: Vec<String> = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(DesignError::Mismatch(format!(
            "missing shards {} of {count}",
            missing.join(", ")
        )));
    }
    let geometry = Geometry::try_from(first.geometry.clone())?;
    let mut figures = Vec::with_capacity(usize::try_from(n).unwrap_or(0));
    for k in 0..n {
        let part = slots[(k % count) as usize]
            .ok_or_else(|| DesignError::Mismatch("missing shard".into()))?;
        figures.push(part.figures[(k / count) as usize]);
    }
    Ok(WorkspaceMap {
        spec: first.spec.clone(),
        geometry,
        figures,
    })
}

/// The largest value of one figure, where it is, and its distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FigureSummary {
    /// The median over the poses (mean of the two middle values for an even count).
    pub median: f64,
    /// The 99th percentile (linear between order statistics).
    pub p99: f64,
    /// The largest value (infinite at an exact singularity).
    pub max: f64,
    /// The first pose (in pose order) with the largest value, (α, β, γ) rad.
    pub worst_pose: [f64; 3],
    /// The other poses whose value is within 1e-6 (relative) of the largest, at most
    /// [`MAX_LISTED_TIES`]: a mirror-symmetric layout has its worst poses in pairs,
    /// (α, β, γ) and (−α, β, −γ).
    pub tied_poses: Vec<[f64; 3]>,
    /// For each threshold t of the spec, the share of poses with a value above t.
    pub share_above: Vec<(f64, f64)>,
}

/// The limb lengths over the workspace against the stroke.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LengthSummary {
    /// The shortest limb length, m, and its pose.
    pub min: f64,
    /// Where the shortest length is.
    pub min_pose: [f64; 3],
    /// The longest limb length, m.
    pub max: f64,
    /// Where the longest length is.
    pub max_pose: [f64; 3],
    /// The stroke [min, max], m.
    pub stroke: [f64; 2],
    /// (max − min) / (stroke max − stroke min): the share of the stroke the workspace uses.
    pub stroke_use: f64,
    /// The share of poses with a limb outside the stroke.
    pub share_outside: f64,
}

/// Where det H changes sign between neighbours of the grid, located by bisection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SingularSet {
    /// Grid edges (neighbours along α, β or γ) across which det H changes sign.
    pub crossings: u64,
    /// The crossings along each axis (α, β, γ).
    pub crossings_by_axis: [u64; 3],
    /// The smallest and largest α, β, γ of the located poses, rad (empty: none).
    pub extent: Option<[[f64; 2]; 3]>,
    /// The first located singular poses in grid order, at most [`MAX_LISTED_SINGULAR`],
    /// each with cond(D⁻¹N) there.
    pub poses: Vec<([f64; 3], f64)>,
    /// Whether the set could be searched: only a grid has neighbours.
    pub searched: bool,
}

/// Everything `nswrist workspace` reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceReport {
    /// Poses analysed.
    pub poses: u64,
    /// The workspace bound c, rad.
    pub c: f64,
    /// How it was covered.
    pub sampling: Sampling,
    /// cond₂(D⁻¹N) (eq. 10).
    pub condition: FigureSummary,
    /// cond₂ of the FK Newton matrix at φ = 0.
    pub fk_condition: FigureSummary,
    /// The limb speed needed for a unit rotation rate, m/s per rad/s.
    pub speed: FigureSummary,
    /// The least distance from O to a limb, m, and its pose.
    pub clearance: (f64, [f64; 3]),
    /// cond(D⁻¹N) at home (R = I).
    pub home_condition: f64,
    /// The limb lengths against the stroke.
    pub lengths: LengthSummary,
    /// The singular set found.
    pub singular: SingularSet,
}

impl WorkspaceMap {
    /// The γ values of the grid's slices (a random sampling has none).
    pub fn gamma_slices(&self) -> Vec<f64> {
        match self.spec.sampling {
            Sampling::Grid { alpha, beta, gamma } => (0..gamma)
                .map(|l| self.spec.pose(l * alpha * beta).gamma)
                .collect(),
            Sampling::Random { .. } => Vec::new(),
        }
    }

    /// The report: worst values with poses, distributions, shares, the singular set.
    pub fn report(&self) -> WorkspaceReport {
        let pose = |k: usize| self.spec.pose(k as u64).to_array();
        let summary = |value: &dyn Fn(&PoseFigures) -> f64| -> FigureSummary {
            let mut values: Vec<f64> = self.figures.iter().map(value).collect();
            let (mut worst, mut max) = (0, f64::NEG_INFINITY);
            for (k, &v) in values.iter().enumerate() {
                // NaN counts as worst: a pose the figure cannot be computed at.
                if v > max || (v.is_nan() && !max.is_nan()) {
                    max = v;
                    worst = k;
                }
            }
            let tied_poses = if max.is_finite() {
                values
                    .iter()
                    .enumerate()
                    .filter(|&(k, &v)| k != worst && v >= max * (1.0 - 1e-6))
                    .take(MAX_LISTED_TIES)
                    .map(|(k, _)| pose(k))
                    .collect()
            } else {
                Vec::new()
            };
            let n = values.len() as f64;
            let share_above = self
                .spec
                .thresholds
                .iter()
                .map(|&t| {
                    (
                        t,
                        values.iter().filter(|&&v| v > t || v.is_nan()).count() as f64 / n,
                    )
                })
                .collect();
            values.sort_by(f64::total_cmp);
            FigureSummary {
                median: quantile(&values, 0.5),
                p99: quantile(&values, 0.99),
                max,
                worst_pose: pose(worst),
                tied_poses,
                share_above,
            }
        };
        let stroke = self.spec.stroke;
        let (mut lo, mut lo_k, mut hi, mut hi_k) = (f64::INFINITY, 0, f64::NEG_INFINITY, 0);
        let (mut clear, mut clear_k) = (f64::INFINITY, 0);
        let mut outside = 0u64;
        for (k, f) in self.figures.iter().enumerate() {
            for &d in &f.lengths {
                if d < lo {
                    (lo, lo_k) = (d, k);
                }
                if d > hi {
                    (hi, hi_k) = (d, k);
                }
            }
            if f.clearance < clear {
                (clear, clear_k) = (f.clearance, k);
            }
            if f.stroke_margin(stroke) < 0.0 {
                outside += 1;
            }
        }
        let n = self.figures.len() as f64;
        WorkspaceReport {
            poses: self.figures.len() as u64,
            c: self.spec.c,
            sampling: self.spec.sampling,
            condition: summary(&|f| f.condition),
            fk_condition: summary(&|f| f.fk_condition),
            speed: summary(&|f| f.speed),
            clearance: (clear, pose(clear_k)),
            home_condition: PoseFigures::at(&self.geometry, &Rotation3::identity()).condition,
            lengths: LengthSummary {
                min: lo,
                min_pose: pose(lo_k),
                max: hi,
                max_pose: pose(hi_k),
                stroke,
                stroke_use: (hi - lo) / (stroke[1] - stroke[0]),
                share_outside: outside as f64 / n,
            },
            singular: self.singular_set(),
        }
    }

    /// Every located singular pose: for each grid edge across which det H changes sign,
    /// the point of the edge where it vanishes (bisection on the straight Euler segment).
    pub fn singular_poses(&self) -> Vec<[f64; 3]> {
        self.crossings().into_iter().map(|(_, p)| p).collect()
    }

    /// (axis, located pose) of every crossing, in grid order.
    fn crossings(&self) -> Vec<(usize, [f64; 3])> {
        let Sampling::Grid { alpha, beta, gamma } = self.spec.sampling else {
            return Vec::new();
        };
        let strides = [1, alpha, alpha * beta];
        let sizes = [alpha, beta, gamma];
        let n = self.figures.len() as u64;
        let edges: Vec<(u64, usize)> = (0..n)
            .flat_map(|k| {
                let coords = [k % alpha, (k / alpha) % beta, k / (alpha * beta)];
                (0..3).filter_map(move |axis| (coords[axis] + 1 < sizes[axis]).then_some((k, axis)))
            })
            .filter(|&(k, axis)| {
                let a = self.figures[k as usize].det;
                let b = self.figures[(k + strides[axis]) as usize].det;
                a.signum() != b.signum() || a == 0.0
            })
            .collect();
        edges
            .par_iter()
            .map(|&(k, axis)| {
                let p = self.spec.pose(k).to_array();
                let q = self.spec.pose(k + strides[axis]).to_array();
                (axis, locate(&self.geometry, p, q))
            })
            .collect()
    }

    fn singular_set(&self) -> SingularSet {
        let searched = matches!(self.spec.sampling, Sampling::Grid { .. });
        let found = self.crossings();
        let mut by_axis = [0u64; 3];
        let mut extent: Option<[[f64; 2]; 3]> = None;
        for (axis, p) in &found {
            by_axis[*axis] += 1;
            let e = extent.get_or_insert([[p[0]; 2], [p[1]; 2], [p[2]; 2]]);
            for (range, &x) in e.iter_mut().zip(p) {
                range[0] = range[0].min(x);
                range[1] = range[1].max(x);
            }
        }
        SingularSet {
            crossings: found.len() as u64,
            crossings_by_axis: by_axis,
            extent,
            poses: found
                .iter()
                .take(MAX_LISTED_SINGULAR)
                .map(|(_, p)| {
                    (
                        *p,
                        PoseFigures::at(&self.geometry, &Euler::from_array(*p).rotation())
                            .condition,
                    )
                })
                .collect(),
            searched,
        }
    }
}

/// The point between poses `p` and `q` (whose det H differ in sign) where det H = 0.
fn locate(g: &Geometry, p: [f64; 3], q: [f64; 3]) -> [f64; 3] {
    let at = |t: f64| -> [f64; 3] { [0, 1, 2].map(|j| p[j] + t * (q[j] - p[j])) };
    let det = |t: f64| PoseFigures::at(g, &Euler::from_array(at(t)).rotation()).det;
    let (mut lo, mut hi) = (0.0, 1.0);
    let s = det(lo).signum();
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if det(mid).signum() == s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(0.5 * (lo + hi))
}

/// The q-quantile of sorted `values` (linear between order statistics).
fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let pos = q * (values.len() - 1) as f64;
    let i = pos.floor() as usize;
    let frac = pos - i as f64;
    match values.get(i + 1) {
        Some(&next) if frac > 0.0 => values[i] + frac * (next - values[i]),
        _ => values[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_poses_have_both_ends_and_gamma_slowest() {
        let spec = WorkspaceSpec::new(
            1.0,
            Sampling::Grid {
                alpha: 3,
                beta: 2,
                gamma: 2,
            },
            [0.1, 0.7],
        )
        .unwrap();
        assert_eq!(spec.pose(0).to_array(), [-1.0, -1.0, -std::f64::consts::PI]);
        assert_eq!(spec.pose(1).to_array(), [0.0, -1.0, -std::f64::consts::PI]);
        assert_eq!(spec.pose(5).to_array(), [1.0, 1.0, -std::f64::consts::PI]);
        assert_eq!(spec.pose(11).to_array(), [1.0, 1.0, std::f64::consts::PI]);
    }

    #[test]
    fn random_poses_stay_in_the_workspace_and_repeat() {
        let spec = WorkspaceSpec::new(
            0.5,
            Sampling::Random {
                count: 100,
                seed: 3,
            },
            [0.1, 0.7],
        )
        .unwrap();
        for k in 0..100 {
            let q = spec.pose(k);
            assert!(
                q.alpha.abs() <= 0.5
                    && q.beta.abs() <= 0.5
                    && q.gamma.abs() <= std::f64::consts::PI
            );
            assert_eq!(q, spec.pose(k));
        }
        assert_ne!(spec.pose(0), spec.pose(1));
    }

    /// The analysis of an `alpha` × `beta` × `gamma` grid over |α|, |β| ≤ `c`.
    fn grid_spec(c: f64, [alpha, beta, gamma]: [u64; 3]) -> WorkspaceSpec {
        WorkspaceSpec::new(c, Sampling::Grid { alpha, beta, gamma }, [0.15, 0.6]).unwrap()
    }

    /// Every one of `count` shards of the analysis.
    fn shards(g: &Geometry, spec: &WorkspaceSpec, count: u64) -> Vec<WorkspacePartial> {
        (0..count)
            .map(|index| analyse_shard(g, spec, Shard { index, count }))
            .collect()
    }

    #[test]
    fn shards_merge_into_the_whole_map_and_mismatches_are_refused() {
        let g = Geometry::default();
        let spec = grid_spec(1.0, [7, 5, 9]);
        let whole = analyse(&g, &spec);
        let parts = shards(&g, &spec, 4);
        let mut shuffled = parts.clone();
        shuffled.reverse();
        assert_eq!(merge(&shuffled).unwrap(), whole);
        assert!(
            matches!(merge(&parts[..3]), Err(DesignError::Mismatch(m)) if m.contains("missing shards 3"))
        );
        let mut twice = parts.clone();
        twice[1] = parts[0].clone();
        assert!(merge(&twice).is_err());
        let other = grid_spec(0.9, [7, 5, 9]);
        let mut mixed = parts.clone();
        mixed[2] = analyse_shard(&g, &other, Shard { index: 2, count: 4 });
        assert!(
            matches!(merge(&mixed), Err(DesignError::Mismatch(m)) if m.contains("different workspaces"))
        );
        let mut short = parts.clone();
        short[0].figures.pop();
        assert!(merge(&short).is_err());
        // A shard count read from a file is bounded before anything is allocated for it.
        let mut huge = parts[0].clone();
        huge.shard = Shard {
            index: 0,
            count: u64::MAX,
        };
        assert!(
            matches!(merge(&[huge]), Err(DesignError::Mismatch(m)) if m.contains("expected 1 to 4096"))
        );
    }

    #[test]
    fn a_shard_with_non_finite_figures_round_trips_through_json() {
        let g = Geometry::default();
        let spec = grid_spec(1.0, [3, 3, 3]);
        let mut parts = shards(&g, &spec, 2);
        // An exact singularity's condition is infinite; JSON has no such number.
        parts[0].figures[0].condition = f64::INFINITY;
        parts[0].figures[1].det = f64::NEG_INFINITY;
        parts[1].figures[0].fk_condition = f64::NAN;
        parts[1].figures[1].lengths[1] = f64::INFINITY;
        let text: Vec<String> = parts
            .iter()
            .map(|p| serde_json::to_string(p).unwrap())
            .collect();
        assert!(
            text[0].contains(r#""condition":"inf""#),
            "{}",
            &text[0][..300]
        );
        let back: Vec<WorkspacePartial> = text
            .iter()
            .map(|t| serde_json::from_str(t).unwrap())
            .collect();
        let map = merge(&back).unwrap();
        assert_eq!(map.figures[0].condition, f64::INFINITY);
        assert_eq!(map.figures[2].det, f64::NEG_INFINITY);
        assert!(map.figures[1].fk_condition.is_nan());
        assert_eq!(map.figures[3].lengths[1], f64::INFINITY);
        // Every other figure comes back to the bit.
        assert_eq!(map.figures[4], parts[0].figures[2]);
        let bad = text[0].replacen(r#""inf""#, r#""huge""#, 1);
        let e = serde_json::from_str::<WorkspacePartial>(&bad).unwrap_err();
        assert!(e.to_string().contains("huge"), "{e}");
    }

    #[test]
    fn quantiles_interpolate() {
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
        assert_eq!(quantile(&[1.0, 2.0, 3.0], 0.5), 2.0);
        assert_eq!(quantile(&[5.0], 0.99), 5.0);
        assert!(
            (quantile(&(0..101).map(f64::from).collect::<Vec<_>>(), 0.99) - 99.0).abs() < 1e-12
        );
    }

    #[test]
    fn bad_specs_name_their_parameter() {
        let e = WorkspaceSpec::new(
            1.0,
            Sampling::Grid {
                alpha: 1,
                beta: 5,
                gamma: 5,
            },
            [0.1, 0.6],
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("`grid` = 1"), "{e}");
        let e = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.6, 0.1]).unwrap_err();
        assert_eq!(e.to_string(), "`stroke` = [0.6, 0.1]: expected min < max");
        let e = WorkspaceSpec::new(f64::NAN, Sampling::DEFAULT_GRID, [0.1, 0.6]).unwrap_err();
        assert!(e.to_string().starts_with("`c` = NaN"), "{e}");
        let e = WorkspaceSpec::new(1.0, Sampling::Random { count: 0, seed: 1 }, [0.1, 0.6])
            .unwrap_err();
        assert!(e.to_string().starts_with("`samples` = 0"), "{e}");
        let e = WorkspaceSpec::new(
            1.0,
            Sampling::Grid {
                alpha: 100_001,
                beta: 100_001,
                gamma: 2,
            },
            [0.1, 0.6],
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains(&format!("at most {MAX_POSES} poses in all")),
            "{e}"
        );
        let e = WorkspaceSpec::new(
            1.0,
            Sampling::Random {
                count: MAX_POSES + 1,
                seed: 1,
            },
            [0.1, 0.6],
        )
        .unwrap_err();
        assert!(
            e.to_string().contains(&format!("1 to {MAX_POSES} poses")),
            "{e}"
        );
        let spec = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.1, 0.6]).unwrap();
        assert!(spec.clone().with_thresholds(&[0.5]).is_err());
        assert_eq!(
            spec.with_thresholds(&[100.0, 10.0]).unwrap().thresholds(),
            [10.0, 100.0]
        );
        assert_eq!(
            parse_shard("2/2").unwrap_err().to_string(),
            "`shard` = `2/2`: expected I/N with whole numbers 0 <= I < N <= 4096"
        );
        assert!(parse_shard("x").is_err() && parse_shard("0/0").is_err());
        assert!(parse_shard("0/4097").is_err() && parse_shard("4095/4096").is_ok());
        assert_eq!(parse_shard(" 1/ 3").unwrap(), Shard { index: 1, count: 3 });
    }
}
