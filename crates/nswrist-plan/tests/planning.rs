//! The validation's planning judgements over deterministic pseudo-random starts and goals:
//! energy plans never use more energy than the feasible plan at its duration, time plans are
//! never longer than its T*, every plan replays through the Euler kinematics to 1e-9 rad and
//! meets every limit on a dense resampling.
#![allow(clippy::unwrap_used)]

use nswrist_geometry::Euler;
use nswrist_plan::{PlanLimits, planning_trial};

/// SplitMix64: a fixed, seeded stream of uniform numbers in [−1, 1).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn pose(&mut self) -> Euler {
        Euler::new(0.95 * self.next(), 0.95 * self.next(), self.next())
    }
}

/// Pairs in the trial (each solves three plans, 0.2 to 0.7 s a pair here): a smoke test
/// of every judgement; the statistics over 1,000 pairs and more are the `planning` check
/// of `nswrist validate`.
const PAIRS: usize = 20;

#[test]
fn every_pair_passes_every_planning_judgement() {
    let mut rng = Stream(0x5eed_0015);
    let limits = PlanLimits::default();
    let (mut energy_ratio, mut time_ratio) = (Vec::new(), Vec::new());
    let mut worst_replay = 0.0f64;
    let mut worst_limit = 0.0f64;
    for i in 0..PAIRS {
        let (a, b) = (rng.pose(), rng.pose());
        // Half the pairs at the feasible plan's T*, half with room to spare.
        let stretch = if i % 2 == 0 { 1.0 } else { 1.5 };
        let o = planning_trial(&a, &b, limits, stretch).unwrap();
        assert!(o.passes(1e-9), "pair {i}: {a:?} -> {b:?}: {o:#?}");
        energy_ratio.push(o.energy_ratio);
        time_ratio.push(o.time_ratio);
        worst_replay = worst_replay.max(o.energy_replay).max(o.time_replay);
        worst_limit = worst_limit
            .max(o.energy_limit_ratio)
            .max(o.time_limit_ratio)
            .max(o.feasible_limit_ratio);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "{PAIRS} pairs: energy ratio mean {:.4} max {:.4}; time / lower bound mean {:.4} max {:.4}; worst replay {worst_replay:e} rad; worst limit ratio {worst_limit:.12}",
        mean(&energy_ratio),
        max(&energy_ratio),
        mean(&time_ratio),
        max(&time_ratio),
    );
    // The optimisation does improve on the feasible family on average.
    assert!(mean(&energy_ratio) < 0.9, "{}", mean(&energy_ratio));
}

/// Below the feasible T* (1.875 s) but above the least time, the energy objective starts
/// from the least-time plan; below the least time it is refused with that time.
#[test]
fn energy_plans_exist_down_to_the_least_time() {
    use nswrist_plan::{Objective, PlanError, Planner, limit_ratio, replay};
    let planner = Planner::new(PlanLimits::default()).unwrap();
    let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    let least = planner.solve(&a, &b, 1.0, Objective::Time).unwrap();
    let plan = planner.solve(&a, &b, 1.5, Objective::Energy).unwrap();
    assert_eq!(plan.duration(), 1.5);
    assert!(limit_ratio(&plan, 30_000) <= 1.0 + 1e-9);
    assert!(replay(&plan, 6000).max_error <= 1e-9);
    // Stretching the least-time plan to 1.5 s alone would scale its energy by 1/1.5.
    assert!(plan.energy() <= least.energy() * least.duration() / 1.5);
    let end = plan.sample(1.5).euler;
    assert!(end.alpha.abs() < 1e-12 && end.beta.abs() < 1e-12 && end.gamma.abs() < 1e-12);
    match planner.solve(&a, &b, 1.1, Objective::Energy) {
        Err(PlanError::TooShort { shortest, .. }) => assert_eq!(shortest, least.duration()),
        other => panic!("{other:?}"),
    }
}

/// A `[plan]` table without the new keys keeps today's planner and gains the default
/// acceleration limits; the keys parse when given; unknown objectives are refused.
#[test]
fn plan_spec_defaults_keep_the_feasible_planner() {
    use nswrist_plan::{DEFAULT_ACCEL, Objective, PlanSpec};
    let spec: PlanSpec = toml::from_str("duration = 6.0").unwrap();
    assert_eq!(spec.objective, Objective::Feasible);
    assert_eq!((spec.a1_max, spec.a2_max), (DEFAULT_ACCEL, DEFAULT_ACCEL));
    assert_eq!(spec.limits(), PlanLimits::default());
    let spec: PlanSpec =
        toml::from_str("duration = 6.0\nobjective = \"energy\"\na1_max = 3.0\na2_max = 4.0")
            .unwrap();
    assert_eq!(spec.objective, Objective::Energy);
    assert_eq!((spec.limits().a1_max, spec.limits().a2_max), (3.0, 4.0));
    let plan = spec.plan(&Euler::new(1.0, 0.5, 0.1), &Euler::ZERO).unwrap();
    assert_eq!(plan.objective(), Objective::Energy);
    assert!(plan.peaks().a1 <= 3.0 * (1.0 + 1e-9) && plan.peaks().a2 <= 4.0 * (1.0 + 1e-9));
    assert!(toml::from_str::<PlanSpec>("duration = 6.0\nobjective = \"fast\"").is_err());
}

/// The optimised sweeps obey the chain form and their own rates by central differences:
/// ż = (u1, u2, z2·u1), u̇ = u_dot, v̇ = v_dot, at instants off the joints of the window
/// pieces (where the third derivative of x jumps).
#[test]
fn optimal_plans_obey_the_chain_form_by_finite_differences() {
    use nswrist_plan::{Objective, Planner, Reference};
    let planner = Planner::new(PlanLimits::default()).unwrap();
    let cases = [
        (Euler::new(1.0, 0.5, 0.1), Euler::ZERO, 6.0),
        (Euler::new(-0.3, 0.2, -0.4), Euler::new(0.6, -0.7, 1.2), 8.0),
        (Euler::new(0.0, 0.5, 0.0), Euler::ZERO, 9.0),
    ];
    let h = 1e-6;
    for (a, b, t) in cases {
        for objective in [Objective::Energy, Objective::Time] {
            let plan = planner.solve(&a, &b, t, objective).unwrap();
            let d = |t: f64, f: &dyn Fn(&Reference) -> f64| {
                (f(&plan.sample(t + h)) - f(&plan.sample(t - h))) / (2.0 * h)
            };
            let mut worst = 0.0f64;
            for s in plan.sweeps() {
                let joints = [s.ramp, 1.0 - s.ramp];
                for i in 1..400 {
                    let tau = f64::from(i) / 400.0;
                    if joints.iter().any(|j| (tau - j).abs() < 1e-3) {
                        continue;
                    }
                    let t = s.t0 + s.duration * tau;
                    let r = plan.sample(t);
                    let pairs = [
                        (d(t, &|r| r.z.z1), r.u.u1),
                        (d(t, &|r| r.z.z2), r.u.u2),
                        (d(t, &|r| r.z.z3), r.z.z2 * r.u.u1),
                        (d(t, &|r| r.u.u1), r.u_dot.u1),
                        (d(t, &|r| r.u.u2), r.u_dot.u2),
                        (d(t, &|r| r.euler.beta), r.v.v2),
                        (d(t, &|r| r.v.v1), r.v_dot.v1),
                        (d(t, &|r| r.v.v2), r.v_dot.v2),
                    ];
                    for (fd, exact) in pairs {
                        worst = worst.max((fd - exact).abs() / (1.0 + exact.abs()));
                    }
                }
            }
            assert!(worst < 1e-5, "{objective:?} {a:?}: {worst}");
        }
    }
}

/// Limb lengths against the kinematics layer's IK, limb rates against central differences
/// of that IK; a binding limb speed lengthens the least time and holds on a dense
/// resampling; a stroke the path leaves is refused.
#[test]
fn limb_limits_hold_along_every_objective() {
    use nswrist_geometry::Geometry;
    use nswrist_kinematics::limb_lengths;
    use nswrist_plan::{LimbLimits, Objective, PlanError, Planner};
    let g = Geometry::default();
    let loose = LimbLimits::new(&g, [0.0, 1.0], 1.0).unwrap();
    let (a, b) = (Euler::new(1.0, 0.5, 0.1), Euler::ZERO);
    let free = Planner::new(PlanLimits::default()).unwrap();
    let time_free = free.solve(&a, &b, 6.0, Objective::Time).unwrap();
    // IK and its rate along the plan.
    let h = 1e-6;
    for i in 1..100 {
        let t = time_free.duration() * f64::from(i) / 100.0;
        let r = time_free.sample(t);
        let (d, d_dot) = loose.at(&r);
        let ik = limb_lengths(&g, &r.euler.rotation());
        let fd = (limb_lengths(&g, &time_free.sample(t + h).euler.rotation())
            - limb_lengths(&g, &time_free.sample(t - h).euler.rotation()))
            / (2.0 * h);
        for k in 0..2 {
            assert!((d[k] - ik[k]).abs() < 1e-14);
            assert!(
                (d_dot[k] - fd[k]).abs() < 1e-7,
                "{t}: {} vs {}",
                d_dot[k],
                fd[k]
            );
        }
    }
    let peak = |p: &nswrist_plan::Plan| {
        (0..=20_000)
            .map(|i| {
                let (_, dd) = loose.at(&p.sample(p.duration() * f64::from(i) / 20_000.0));
                dd[0].abs().max(dd[1].abs())
            })
            .fold(0.0f64, f64::max)
    };
    let free_speed = peak(&time_free);
    // Half the free plan's limb speed: every objective must slow down.
    let limit = 0.5 * free_speed;
    let limbs = LimbLimits::new(&g, [0.0, 1.0], limit).unwrap();
    let slow = free.with_limbs(limbs);
    let least = slow.solve(&a, &b, 1.0, Objective::Time).unwrap();
    assert!(least.duration() > time_free.duration());
    assert!(
        peak(&least) <= limit * (1.0 + 1e-6),
        "{} {limit}",
        peak(&least)
    );
    let t_star = slow.shortest_duration(&a, &b).unwrap();
    assert!(least.duration() <= t_star);
    for objective in [Objective::Feasible, Objective::Energy] {
        let p = slow.solve(&a, &b, t_star, objective).unwrap();
        assert!(
            peak(&p) <= limit * (1.0 + 1e-6),
            "{objective:?}: {}",
            peak(&p)
        );
    }
    eprintln!(
        "limb speed {free_speed:.4} m/s free; limited to {limit:.4}: least time {:.4} -> {:.4} s",
        time_free.duration(),
        least.duration()
    );
    // The paper's start has limb 2 at about 0.212 m: a stroke from 0.25 m refuses it.
    let short = free.with_limbs(LimbLimits::new(&g, [0.25, 1.0], 1.0).unwrap());
    assert!(matches!(
        short.solve(&a, &b, 6.0, Objective::Energy),
        Err(PlanError::LimbStroke { .. })
    ));
    assert!(LimbLimits::new(&g, [0.3, 0.2], 1.0).is_err());
    assert!(LimbLimits::new(&g, [0.0, 1.0], f64::NAN).is_err());
}

#[test]
fn a_path_searched_once_plans_as_the_planner_does() {
    use nswrist_plan::{LimbLimits, Objective, PlanError, Planner};
    let plain = Planner::new(PlanLimits::default()).unwrap();
    let limbs = LimbLimits::new(&nswrist_geometry::Geometry::default(), [0.2, 0.6], 0.5).unwrap();
    let mut d = Stream(11);
    let mut pairs: Vec<(Euler, Euler)> = (0..3).map(|_| (d.pose(), d.pose())).collect();
    // The paper's move, and start = goal (no sweep at all).
    pairs.push((Euler::new(1.0, 0.5, 0.1), Euler::ZERO));
    pairs.push((Euler::new(0.2, 0.1, 0.3), Euler::new(0.2, 0.1, 0.3)));
    for (i, (a, b)) in pairs.iter().enumerate() {
        for planner in [plain, plain.with_limbs(limbs)] {
            let path = planner.path(a, b).unwrap();
            assert_eq!(path.planner(), &planner);
            let shortest = planner.shortest_duration(a, b).unwrap();
            assert_eq!(path.shortest_duration().to_bits(), shortest.to_bits());
            // Too short, exactly T*, stretched.
            for t in [0.5 * shortest, shortest, 1.5 * shortest, 6.0] {
                if t > 0.0 {
                    assert_eq!(path.plan(t), planner.plan(a, b, t), "{i}: in {t}");
                }
            }
            for bad in [0.0, -1.0, f64::NAN] {
                assert!(matches!(
                    path.plan(bad),
                    Err(PlanError::InvalidParameter {
                        parameter: "duration",
                        ..
                    })
                ));
            }
        }
        // The optimal objectives (searches of seconds in a debug build): energy below T*
        // (from the least-time shapes) and above it, and the least time.
        let path = plain.path(a, b).unwrap();
        let shortest = path.shortest_duration().max(1.0);
        for (t, objective) in [
            (0.9 * shortest, Objective::Energy),
            (1.5 * shortest, Objective::Energy),
            (shortest, Objective::Time),
            (shortest, Objective::Feasible),
        ] {
            assert_eq!(
                path.solve(t, objective),
                plain.solve(a, b, t, objective),
                "{i}: in {t}, {objective:?}"
            );
        }
    }
}
