//! The validation's ODE steps: the project's one RK4 ([`nswrist_model::rk4_step`]) on
//! plain arrays.

use nalgebra::SVector;

/// One RK4 step of ẋ = f(t, x) from (t, x) over h.
pub(crate) fn rk4_step<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let x = SVector::<f64, N>::from(*x);
    nswrist_model::rk4_step(x, t, h, |t, x| SVector::from(f(t, &(*x).into()))).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_on_a_rotation() {
        // ẋ = (−y, x) + t-dependence-free: exact solution a rotation.
        let f = |_t: f64, x: &[f64; 2]| [-x[1], x[0]];
        let error = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut x = [1.0, 0.0];
            for k in 0..n {
                x = rk4_step(f, k as f64 * h, &x, h);
            }
            ((x[0] - 1f64.cos()).powi(2) + (x[1] - 1f64.sin()).powi(2)).sqrt()
        };
        let order = (error(0.02) / error(0.01)).log2();
        assert!((3.8..4.2).contains(&order), "order {order}");
        // Time enters through t: ẋ = t gives x = t²/2 exactly.
        let x = rk4_step(|t, _: &[f64; 1]| [t], 0.5, &[0.125], 0.25);
        assert!((x[0] - 0.75f64.powi(2) / 2.0).abs() < 1e-15);
    }
}
