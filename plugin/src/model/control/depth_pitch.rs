//! REMUS depth/pitch cascade (seed 001 ch. 4, Prestero 2001 ch. 9): an outer loop from the
//! depth error to a commanded pitch, an inner PID from the pitch error to the stern planes.
//!
//! ```text
//! θ_d = clamp(PID_z(z_d − z), −θ_max, θ_max)     seed 001 §4.5.1: θ_d/e_z = γ (P: Kp = γ,
//!                                                 γ = −0.772 rad/m, Prestero ch. 9)
//! δs  = PID_θ(θ_d − θ)                            seed 001 §4.5.3, Table 4.4 (Kp, Ki, Kd < 0)
//! ```
//!
//! Signs (SNAME): z down, θ nose up; z_d > z needs the nose down (θ_d < 0, so γ < 0), and a
//! nose-down pitch error needs δs > 0 (trailing edge down), so the inner gains are negative.
//! The seed's outer loop is proportional only; an outer integral (Ki ≠ 0) removes the depth
//! offset a net buoyancy leaves (with B ≠ W the vehicle holds depth at a non-zero pitch).

use serde::{Deserialize, Serialize};

use super::pid::{Pid, PidGains};

/// Prestero's depth-loop gain γ [rad/m] (θ_d = γ (z_d − z)).
pub const PRESTERO_GAMMA: f64 = -0.772;

/// The cascade's design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DepthPitchGains {
    /// The outer loop: depth error \[m\] → commanded pitch \[rad\] (seed: `PidGains::p(γ)`).
    pub depth: PidGains,
    /// Largest |θ_d| \[rad\].
    pub max_pitch: f64,
    /// The inner loop: pitch error \[rad\] → stern-plane angle \[rad\] (seed Table 4.4).
    pub pitch: PidGains,
}

/// One of the seed's Table 4.4 PID cases for the pitch loop: (Kp, Ki, Kd, N).
pub const SEED_TABLE_4_4: [(f64, f64, f64, f64); 5] = [
    (-0.299, -0.0374, -0.4702, 205.8),
    (-0.5647, -0.00773, -0.1008, 1.568),
    (-0.1803, -0.02528, -0.2475, 129.9),
    (-1.199, -0.0365, -1.158, 3.58),
    (-8.729, -4.398, -3.965, 13.51),
];

/// Seed 001 Table 4.5 per case: (rise time \[s\], settling time \[s\], overshoot [%]).
pub const SEED_TABLE_4_5: [(f64, f64, f64); 5] = [
    (1.8760, 3.1114, 0.2972),
    (1.1468, 9.8925, 24.7772),
    (2.1846, 4.8266, 2.2222),
    (1.8294, 3.1016, 0.0),
    (1.7139, 3.2756, 0.003),
];

impl DepthPitchGains {
    /// The seed's cascade for one Table 4.4 case (0-based), as Simulink's PID block runs it
    /// (derivative on the error, c = 1), with γ = −0.772 rad/m and no limits.
    pub fn seed_case(case: usize) -> Self {
        let (kp, ki, kd, n) = SEED_TABLE_4_4[case];
        Self {
            depth: PidGains::p(PRESTERO_GAMMA),
            max_pitch: f64::INFINITY,
            pitch: PidGains {
                derivative_weight: 1.0,
                ..PidGains::pid(kp, ki, kd, n)
            },
        }
    }
}

/// The cascade with its state.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthPitchCascade {
    /// Its design.
    pub gains: DepthPitchGains,
    /// The depth loop.
    pub depth: Pid,
    /// The pitch loop.
    pub pitch: Pid,
    /// The last commanded pitch θ_d \[rad\].
    pub pitch_command: f64,
}

impl DepthPitchCascade {
    /// A cascade at rest.
    pub fn new(gains: DepthPitchGains) -> Self {
        let mut depth = gains.depth;
        let (lo, hi) = depth.output_limits;
        depth.output_limits = (lo.max(-gains.max_pitch), hi.min(gains.max_pitch));
        Self {
            gains,
            depth: Pid::new(depth),
            pitch: Pid::new(gains.pitch),
            pitch_command: 0.0,
        }
    }

    /// Takes over at the measured state, depth `z` \[m\] and pitch θ \[rad\], from the command in
    /// force `output`: each loop as if its set-point were what it measures (no error), the
    /// depth loop's integral holding θ (its pitch command), the pitch loop's `output`. The next
    /// [`Self::update`] then acts on the whole depth error, as on a step given at that moment:
    /// a set-point away from the state at engagement is a step to fly, and one at the state
    /// leaves the command where it was. Pitched beyond `max_pitch`, the pitch command starts at
    /// the limit (the depth loop's output range), and the loop brings the pitch back to it.
    pub fn engage(&mut self, z: f64, theta: f64, output: f64) {
        let (lo, hi) = self.depth.gains.output_limits;
        let command = theta.clamp(lo, hi);
        self.depth.enable_bumpless(z, z, command);
        self.pitch.enable_bumpless(command, theta, output);
        self.pitch_command = command;
    }

    /// One step of length `dt` \[s\]: the stern-plane angle \[rad\] for depth set-point `z_d` \[m\],
    /// measured depth `z` \[m\] and pitch `theta` \[rad\].
    pub fn update(&mut self, z_d: f64, z: f64, theta: f64, dt: f64) -> f64 {
        self.pitch_command = self.depth.update(z_d, z, dt);
        self.pitch.update(self.pitch_command, theta, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::super::pitch_model::LinearPitchModel;
    use super::super::step_response::{step_figures, stepinfo};
    use super::*;

    /// The cascade on the linear model, a 1 m depth step from rest, at step h for `seconds`:
    /// (t, z) samples.
    fn linear_step(
        model: &LinearPitchModel,
        gains: DepthPitchGains,
        h: f64,
        seconds: f64,
    ) -> Vec<(f64, f64)> {
        let mut c = DepthPitchCascade::new(gains);
        // at rest at the set-point before the step (z_d = 0 = z), so that the step in z_d
        // reaches the derivative as Simulink's PID block sees it (the kick of c = 1)
        c.update(0.0, 0.0, 0.0, h);
        let mut x = [0.0; 3];
        let mut out = vec![(0.0, 0.0)];
        for k in 1..=(seconds / h).round() as usize {
            let ds = c.update(1.0, x[2], x[0], h);
            x = model.step(x, ds, h);
            out.push((k as f64 * h, x[2]));
        }
        out
    }

    /// Table 4.5 is MATLAB's `stepinfo` of a 10 s Simulink run: figures relative to the
    /// depth at 10 s, which for cases 1–3 has not converged (1.03, 1.08, 1.05 m). Run so,
    /// eq 4.15's model and Table 4.4's gains give the published figures for every case:
    /// rise time within 1 % and settling time within 2 %, overshoot within 0.05 points.
    #[test]
    fn seed_table_4_5_is_stepinfo_of_a_10_s_run_of_the_cascade() {
        let model = LinearPitchModel::seed_eq_4_15();
        for (case, &(rise, settle, over)) in SEED_TABLE_4_5.iter().enumerate() {
            let samples = linear_step(&model, DepthPitchGains::seed_case(case), 1e-3, 10.0);
            let f = stepinfo(&samples).expect("a step");
            let (r, s) = (f.rise_time.unwrap_or(0.0), f.settling_time.unwrap_or(0.0));
            println!(
                "case {}: rise {r:.4} s (seed {rise}), settling {s:.4} s (seed {settle}), overshoot {:.4} % (seed {over}), z(10 s) = {:.4} m",
                case + 1,
                f.overshoot_percent,
                f.to
            );
            assert!(
                (r - rise).abs() < 0.01 * rise,
                "case {}: rise {r} s vs {rise}",
                case + 1
            );
            assert!(
                (s - settle).abs() < 0.02 * settle,
                "case {}: settling {s} s vs {settle}",
                case + 1
            );
            assert!(
                (f.overshoot_percent - over).abs() < 0.05,
                "case {}: overshoot {} % vs {over}",
                case + 1,
                f.overshoot_percent
            );
        }
    }

    /// The same cascades run to convergence (200 s), figures relative to the 1 m set-point:
    /// every case is stable and reaches 1 m (integral action), but cases 1–3 take far longer
    /// to settle than Table 4.5 says (a slow integral tail that a 10 s window cuts off). The
    /// rise time and overshoot do not depend on the step (the same at h = 1 ms and 0.5 ms), and the model
    /// built from Table 4.1 (whose coefficients do not give eq 4.15's) is printed beside.
    #[test]
    fn seed_table_4_4_cascades_converge_to_the_set_point() {
        for (name, model) in [
            ("eq 4.15", LinearPitchModel::seed_eq_4_15()),
            ("Table 4.1", LinearPitchModel::from_table_4_1()),
        ] {
            for case in 0..5 {
                let gains = DepthPitchGains::seed_case(case);
                let f =
                    step_figures(&linear_step(&model, gains, 1e-3, 200.0), 1.0).expect("a step");
                let g =
                    step_figures(&linear_step(&model, gains, 5e-4, 200.0), 1.0).expect("a step");
                println!(
                    "{name} case {}: rise {:.4} s, settling {:.4} s, overshoot {:.3} %, error at 200 s {:.1e} m",
                    case + 1,
                    f.rise_time.unwrap_or(f64::NAN),
                    f.settling_time.unwrap_or(f64::NAN),
                    f.overshoot_percent,
                    f.steady_state_error
                );
                assert!(
                    f.steady_state_error.abs() < 1e-3,
                    "{name} case {}: {f:?}",
                    case + 1
                );
                let (a, b) = (f.rise_time.unwrap_or(0.0), g.rise_time.unwrap_or(0.0));
                assert!(
                    (a - b).abs() < 0.002 * a,
                    "{name} case {}: {a} vs {b} s",
                    case + 1
                );
                let (a, b) = (f.overshoot_percent, g.overshoot_percent);
                // first order in h: the 1 ms figure is within 0.5 % of the continuous one
                assert!(
                    (a - b).abs() < 0.005 * a + 0.01,
                    "{name} case {}: {a} vs {b} %",
                    case + 1
                );
            }
        }
    }
}
