//! The linear depth-plane model of seed 001 ch. 4, for designing and checking the depth/pitch
//! cascade: the pitch transfer function and the depth kinematics
//!
//! ```text
//! G1(s) = θ(s)/δs(s) = b / (s² + a1 s + a0)      seed 001 eq 4.13 / 4.15
//! G2(s) = z(s)/θ(s)  = −U / s                    seed 001 eq 4.14 / 4.16
//! ```
//!
//! as the state equations θ̇ = q, q̇ = −a1 q − a0 θ + b δs, ż = −U θ (seed 001 eq 4.10 with the
//! corrected signs of `remus100_prestero.md`: A(3,1) = +1 since θ̇ = q).

/// The linear pitch/depth model's coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearPitchModel {
    /// Numerator b of G1 [1/s²] (δs → q̇).
    pub b: f64,
    /// Pitch damping a1 \[1/s\].
    pub a1: f64,
    /// Pitch stiffness a0 [1/s²].
    pub a0: f64,
    /// Forward speed U \[m/s\].
    pub u: f64,
}

impl LinearPitchModel {
    /// Seed 001 eq 4.15/4.16 as printed (signs corrected): G1 = −3.18/(s² + 1.09 s + 0.52),
    /// U = 1.54 m/s.
    pub fn seed_eq_4_15() -> Self {
        Self {
            b: -3.18,
            a1: 1.09,
            a0: 0.52,
            u: 1.54,
        }
    }

    /// The same model from Table 4.1's coefficients through eq 4.10 (I_yy = 3.45 kg m²):
    /// b = M_δs/(I_yy − M_q̇) = −34.6/8.33, a1 = −M_q/(I_yy − M_q̇) = 6.87/8.33,
    /// a0 = −M_θ/(I_yy − M_q̇) = 5.77/8.33. (It does not give eq 4.15's numbers.)
    pub fn from_table_4_1() -> Self {
        let i = 3.45 + 4.88;
        Self {
            b: -34.6 / i,
            a1: 6.87 / i,
            a0: 5.77 / i,
            u: 1.54,
        }
    }

    /// State derivative of x = (θ \[rad\], q \[rad/s\], z \[m\]) for stern plane δs \[rad\].
    pub fn derivative(&self, x: [f64; 3], delta_s: f64) -> [f64; 3] {
        let [theta, q, _] = x;
        [
            q,
            -self.a1 * q - self.a0 * theta + self.b * delta_s,
            -self.u * theta,
        ]
    }

    /// One classical Runge–Kutta step of length `h` \[s\] with δs held.
    pub fn step(&self, x: [f64; 3], delta_s: f64, h: f64) -> [f64; 3] {
        let add =
            |a: [f64; 3], k: [f64; 3], s: f64| [a[0] + s * k[0], a[1] + s * k[1], a[2] + s * k[2]];
        let k1 = self.derivative(x, delta_s);
        let k2 = self.derivative(add(x, k1, 0.5 * h), delta_s);
        let k3 = self.derivative(add(x, k2, 0.5 * h), delta_s);
        let k4 = self.derivative(add(x, k3, h), delta_s);
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The open-loop pitch response to a held δs settles at b/a0 · δs (G1's DC gain), and
    /// the RK4 step matches the analytic response of the underdamped pair.
    #[test]
    fn open_loop_pitch_matches_the_transfer_function() {
        let m = LinearPitchModel::seed_eq_4_15();
        let (h, ds) = (0.01, 0.1);
        let mut x = [0.0; 3];
        let (sigma, wd) = (m.a1 / 2.0, (m.a0 - m.a1 * m.a1 / 4.0).sqrt());
        let dc = m.b / m.a0 * ds;
        for k in 1..=3000 {
            x = m.step(x, ds, h);
            let t = k as f64 * h;
            let exact =
                dc * (1.0 - (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin()));
            assert!((x[0] - exact).abs() < 1e-9, "t = {t}: {} vs {exact}", x[0]);
        }
        // positive δs pitches the nose down (θ < 0) and then z grows (dives)
        assert!(x[0] < 0.0 && x[2] > 0.0);
    }
}
