//! The default layout's workspace figures of the design notes, each against an
//! independent computation.

use nalgebra::{Matrix2, Rotation3, Vector3};
use nswrist_design::{PoseFigures, Sampling, WorkspaceSpec, analyse};
use nswrist_geometry::{Euler, Geometry};
use nswrist_kinematics::{Jacobian, limb_lengths};

/// The limb rates per unit Euler input (v1, v2) at `q` by central differences of eq. 5
/// along α̇ = v1, β̇ = v2, γ̇ = sin β·v1 (eq. 16): no Jacobian code involved.
fn euler_input_map(g: &Geometry, q: Euler) -> Matrix2<f64> {
    let h = 1e-7;
    let lengths = |q: Euler| limb_lengths(g, &q.rotation());
    let mut m = Matrix2::zeros();
    for (j, (v1, v2)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        let step = |s: f64| {
            Euler::new(
                q.alpha + s * v1,
                q.beta + s * v2,
                q.gamma + s * q.beta.sin() * v1,
            )
        };
        let d = (lengths(step(h)) - lengths(step(-h))) / (2.0 * h);
        m.set_column(j, &d);
    }
    m
}

#[test]
fn the_default_layout_is_singular_inside_its_workspace() {
    let spec = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.15, 0.6]).unwrap();
    let map = analyse(&Geometry::default(), &spec);
    let r = map.report();
    assert_eq!(r.poses, 62_197);
    assert!(
        (r.condition.median - 13.0).abs() < 0.05,
        "{}",
        r.condition.median
    );
    assert!((r.condition.p99 - 552.0).abs() < 1.0, "{}", r.condition.p99);
    assert!(
        r.condition.max > 4.2e6 && r.condition.max < 4.4e6,
        "{}",
        r.condition.max
    );
    // The worst pose and its mirror image (α, β, γ) → (−α, β, −γ) of the symmetric layout.
    let mut worst = vec![r.condition.worst_pose];
    worst.extend(&r.condition.tied_poses);
    let near = |p: &[f64; 3], q: [f64; 3]| (0..3).all(|j| (p[j] - q[j]).abs() < 1e-9);
    let third = 2.0 * std::f64::consts::FRAC_PI_3;
    assert!(
        worst.iter().any(|p| near(p, [0.7, -0.8, third])),
        "{worst:?}"
    );
    assert!(
        worst.iter().any(|p| near(p, [-0.7, -0.8, -third])),
        "{worst:?}"
    );
    // There the map from the Euler inputs to the limb rates is singular: its singular
    // values by finite differences are about 0.072 and 2e-7.
    let sv = euler_input_map(&Geometry::default(), Euler::new(0.7, -0.8, third)).singular_values();
    let (big, small) = (sv.max(), sv.min());
    assert!((big - 0.072).abs() < 0.001, "{sv}");
    assert!(small < 1e-6, "{sv}");
    // Lengths as the design notes give them, inside the 0.15–0.6 m stroke.
    assert!((r.lengths.min - 0.204).abs() < 1e-3 && (r.lengths.max - 0.519).abs() < 1e-3);
    assert_eq!(r.lengths.share_outside, 0.0);
    // The singular set: det H changes sign on grid edges, and at each located pose the
    // condition number is at round-off's limit.
    assert!(r.singular.crossings > 100, "{}", r.singular.crossings);
    for (p, cond) in &r.singular.poses {
        assert!(*cond > 1e8, "{p:?}: {cond}");
        assert!(p[0].abs() <= 1.0 && p[1].abs() <= 1.0);
    }
}

#[test]
fn the_speed_needed_is_the_largest_limb_rate_over_unit_horizontal_rates() {
    let g = Geometry::default();
    for k in 0..200 {
        let t = f64::from(k);
        let q = Euler::new((0.37 * t).sin(), (0.53 * t).cos(), 3.0 * (0.11 * t).sin());
        let r: Rotation3<f64> = q.rotation();
        let f = PoseFigures::at(&g, &r);
        // The largest limb rate over unit horizontal ω, by scanning the directions (no
        // row norms involved).
        let j = Jacobian::at(&g, &r);
        let scan = (0..3600)
            .map(|s| {
                let a = f64::from(s) * std::f64::consts::TAU / 3600.0;
                j.limb_rates(&Vector3::new(a.cos(), a.sin(), 0.0)).amax()
            })
            .fold(0.0, f64::max);
        assert!(
            scan <= f.speed * (1.0 + 1e-12) && scan > f.speed * (1.0 - 1e-6),
            "{scan} vs {}",
            f.speed
        );
    }
}
