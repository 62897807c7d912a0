//! The one ODE integrator of the validation: a classical fourth-order Runge–Kutta step.

/// One RK4 step of ẋ = f(t, x) from (t, x) over h.
pub(crate) fn rk4_step<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let add = |x: &[f64; N], k: &[f64; N], s: f64| -> [f64; N] {
        std::array::from_fn(|i| x[i] + s * k[i])
    };
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = f(t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = f(t + h, &add(x, &k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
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
