//! A PID controller as practitioners use it: derivative on the measurement (or a weighted
//! error) through a first-order filter of coefficient N, anti-windup, output and rate limits,
//! bumpless enable.
//!
//! The continuous law (parallel form, Åström & Hägglund 2006 §3.3–3.5, with set-point weight
//! c on the derivative):
//!
//! ```text
//! u = Kp e + Ki ∫ e dt + D,     D(s) = Kd N s / (s + N) · (c r − y),     e = r − y
//! ```
//!
//! c = 1 puts the derivative on the error (Simulink's PID block, which the seed 001 tables
//! use); c = 0 puts it on the measurement only (no derivative kick at a set-point step).
//!
//! The discrete form over a step h (what [`Pid::update`] computes):
//!
//! ```text
//! D_k = (D_{k-1} + Kd N (d_k − d_{k-1})) / (1 + N h)     backward difference, d = c r − y:
//!                                                         stable for every N h
//! v_k = Kp e_k + I_k + D_k
//! u_k = clamp(clamp(v_k, u_min, u_max), u_{k-1} − ρ h, u_{k-1} + ρ h)   ρ: rate limit
//! I_{k+1} = I_k + Ki h e_k                                 forward Euler, and anti-windup:
//!   clamping:          the increment is skipped while u_k ≠ v_k and e_k pushes further out
//!   back-calculation:  I_{k+1} = I_k + h (Ki e_k + (u_k − v_k) / T_t)
//! ```
//!
//! The discrete law converges to the continuous one at first order in h
//! (`discrete_pid_converges_to_the_continuous_law_at_first_order`).

use serde::{Deserialize, Serialize};

/// How the integrator is kept from winding up while the output is limited.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum AntiWindup {
    /// No protection: the integral keeps integrating while the output is limited.
    None,
    /// Conditional integration: no integration while the output is limited and the error
    /// pushes it further out.
    Clamping,
    /// Back-calculation with tracking time constant T_t \[s\] (Åström & Hägglund 2006 §3.5).
    BackCalculation {
        /// Tracking time constant T_t \[s\] (> 0; a common choice is √(Ti·Td)).
        tracking_time: f64,
    },
}

/// Gains and limits of a [`Pid`].
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain Kp [output unit / error unit].
    pub kp: f64,
    /// Integral gain Ki [output unit / (error unit · s)].
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain Kd [output unit · s / error unit].
    #[serde(default)]
    pub kd: f64,
    /// Derivative filter coefficient N \[1/s\] (the seed's "filter gain"); the filter is
    /// N/(s + N). Infinite: no filter (a pure backward difference).
    #[serde(default = "infinite", skip_serializing_if = "is_infinite")]
    pub n: f64,
    /// Set-point weight c of the derivative (0: on the measurement, 1: on the error) \[-\].
    #[serde(default)]
    pub derivative_weight: f64,
    /// Output limits (min, max) [output unit].
    #[serde(default = "unlimited", skip_serializing_if = "is_unlimited")]
    pub output_limits: (f64, f64),
    /// Largest rate of change of the output [output unit / s]; infinite: none.
    #[serde(default = "infinite", skip_serializing_if = "is_infinite")]
    pub rate_limit: f64,
    /// Anti-windup scheme.
    #[serde(default = "clamping")]
    pub anti_windup: AntiWindup,
}

// Infinite defaults are left out when serialized (JSON, which the overrides go through, has
// no infinity), and come back as the default.
pub(crate) fn infinite() -> f64 {
    f64::INFINITY
}
pub(crate) fn is_infinite(v: &f64) -> bool {
    *v == f64::INFINITY
}
fn unlimited() -> (f64, f64) {
    (f64::NEG_INFINITY, f64::INFINITY)
}
fn is_unlimited(v: &(f64, f64)) -> bool {
    *v == unlimited()
}
fn clamping() -> AntiWindup {
    AntiWindup::Clamping
}

impl PidGains {
    /// A P controller with gain `kp`, no limits.
    pub fn p(kp: f64) -> Self {
        Self::pid(kp, 0.0, 0.0, f64::INFINITY)
    }

    /// Kp, Ki, Kd and filter N, derivative on the measurement, no limits, clamping anti-windup.
    pub fn pid(kp: f64, ki: f64, kd: f64, n: f64) -> Self {
        Self {
            kp,
            ki,
            kd,
            n,
            derivative_weight: 0.0,
            output_limits: unlimited(),
            rate_limit: f64::INFINITY,
            anti_windup: AntiWindup::Clamping,
        }
    }

    /// The same with output limits [output unit].
    pub fn with_limits(mut self, min: f64, max: f64) -> Self {
        self.output_limits = (min, max);
        self
    }

    /// Checks the values; names the field (relative to the gains).
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        for (name, v) in [
            ("kp", self.kp),
            ("ki", self.ki),
            ("kd", self.kd),
            ("derivative_weight", self.derivative_weight),
        ] {
            if !v.is_finite() {
                return bad(name, format!("{v} is not a finite number"));
            }
        }
        if self.n.is_nan() || self.n <= 0.0 {
            return bad(
                "n",
                format!("{}: the filter coefficient must be > 0", self.n),
            );
        }
        let (lo, hi) = self.output_limits;
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return bad(
                "output_limits",
                format!("({lo}, {hi}): min must be below max"),
            );
        }
        if self.rate_limit.is_nan() || self.rate_limit <= 0.0 {
            return bad("rate_limit", format!("{}: must be > 0", self.rate_limit));
        }
        if let AntiWindup::BackCalculation { tracking_time } = self.anti_windup
            && !(tracking_time.is_finite() && tracking_time > 0.0)
        {
            return bad(
                "anti_windup.tracking_time",
                format!("{tracking_time} s: must be > 0"),
            );
        }
        Ok(())
    }
}

/// A discrete PID controller with explicit state (see the module docs for the law).
#[derive(Clone, Debug, PartialEq)]
pub struct Pid {
    /// Gains and limits.
    pub gains: PidGains,
    /// Integral term I_k [output unit].
    pub integral: f64,
    /// Filtered derivative term D_{k-1} [output unit].
    pub derivative: f64,
    /// Last derivative input d_{k-1} = c r − y; `None` before the first step.
    last_d_input: Option<f64>,
    /// Last output u_{k-1}; `None` before the first step (no rate limit then).
    last_output: Option<f64>,
}

impl Pid {
    /// A controller at rest (integral and derivative 0).
    pub fn new(gains: PidGains) -> Self {
        Self {
            gains,
            integral: 0.0,
            derivative: 0.0,
            last_d_input: None,
            last_output: None,
        }
    }

    /// Forgets the state (as [`Pid::new`]).
    pub fn reset(&mut self) {
        *self = Self::new(self.gains);
    }

    /// Bumpless enable: the state is set so that the first output, for this set-point and
    /// measurement, equals `output` (the command in force when the controller takes over):
    /// no derivative kick, the integral holds the difference (clamped to the output limits).
    pub fn enable_bumpless(&mut self, setpoint: f64, measurement: f64, output: f64) {
        let d_input = self.gains.derivative_weight * setpoint - measurement;
        self.enable_bumpless_parts(setpoint - measurement, d_input, output);
    }

    /// [`Pid::enable_bumpless`] from the error and the derivative's input, as
    /// [`Pid::update_parts`] takes them.
    pub fn enable_bumpless_parts(&mut self, error: f64, d_input: f64, output: f64) {
        let (lo, hi) = self.gains.output_limits;
        let output = output.clamp(lo, hi);
        self.derivative = 0.0;
        self.last_d_input = Some(d_input);
        self.integral = output - self.gains.kp * error;
        self.last_output = Some(output);
    }

    /// One step of length `dt` \[s\]: the output for this set-point and measurement.
    pub fn update(&mut self, setpoint: f64, measurement: f64, dt: f64) -> f64 {
        let error = setpoint - measurement;
        let d_input = self.gains.derivative_weight * setpoint - measurement;
        self.update_parts(error, d_input, dt)
    }

    /// One step from the error e = r − y and the derivative's input d = c r − y, for
    /// controllers that compute them themselves (a wrapped heading error).
    pub fn update_parts(&mut self, error: f64, d_input: f64, dt: f64) -> f64 {
        let g = self.gains;
        let last = self.last_d_input.unwrap_or(d_input);
        // backward difference of Kd N s/(s + N): D_k (1 + N h) = D_{k-1} + Kd N (d_k − d_{k-1})
        self.derivative = if g.n.is_finite() {
            (self.derivative + g.kd * g.n * (d_input - last)) / (1.0 + g.n * dt)
        } else {
            g.kd * (d_input - last) / dt
        };
        self.last_d_input = Some(d_input);
        let v = g.kp * error + self.integral + self.derivative;
        let (lo, hi) = g.output_limits;
        let mut u = v.clamp(lo, hi);
        if let Some(prev) = self.last_output
            && g.rate_limit.is_finite()
        {
            let step = g.rate_limit * dt;
            u = u.clamp(prev - step, prev + step);
        }
        self.last_output = Some(u);
        self.integrate(error, u, v, dt);
        u
    }

    /// I_{k+1} from I_k with the anti-windup scheme.
    fn integrate(&mut self, error: f64, u: f64, v: f64, dt: f64) {
        let g = &self.gains;
        let increment = g.ki * error * dt;
        match g.anti_windup {
            AntiWindup::None => self.integral += increment,
            AntiWindup::Clamping => {
                let limited = u != v;
                let outwards = (v - u) * increment > 0.0;
                if !(limited && outwards) {
                    self.integral += increment;
                }
            }
            AntiWindup::BackCalculation { tracking_time } => {
                self.integral += increment + (u - v) * dt / tracking_time;
            }
        }
    }

    /// The last output, if it has run.
    pub fn last_output(&self) -> Option<f64> {
        self.last_output
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The continuous law for r = 0, y = −sin ωt (so e = sin ωt, and with c = 0 the derivative
    /// input −y = sin ωt), started at rest at t = 0: Kp sin ωt + Ki (1 − cos ωt)/ω + D(t),
    /// D' = N (Kd d' − D), D(0) = 0 → D = Kd N ω (N cos ωt + ω sin ωt − N e^{−Nt})/(N² + ω²).
    fn continuous(g: &PidGains, w: f64, t: f64) -> f64 {
        let n = g.n;
        let d = g.kd * n * w * (n * (w * t).cos() + w * (w * t).sin() - n * (-n * t).exp())
            / (n * n + w * w);
        g.kp * (w * t).sin() + g.ki * (1.0 - (w * t).cos()) / w + d
    }

    /// Largest |discrete − continuous| over 0 < t ≤ 2 s at step h. The discrete output at
    /// step k (time t_k) is compared with the continuous output at t_k.
    fn discrete_error(h: f64) -> f64 {
        let g = PidGains::pid(2.0, 1.5, 0.4, 20.0);
        let w = 3.0;
        let mut pid = Pid::new(g);
        let steps = (2.0 / h).round() as usize;
        let mut worst: f64 = 0.0;
        // the first step sees d_0 = d_{-1}: start at rest at t = 0 (y = 0)
        pid.update(0.0, 0.0, h);
        for k in 1..=steps {
            let t = k as f64 * h;
            let u = pid.update(0.0, -(w * t).sin(), h);
            // the discrete integral lags by one step (I_k holds e up to t_{k-1})
            worst = worst.max((u - continuous(&g, w, t)).abs());
        }
        worst
    }

    #[test]
    fn discrete_pid_converges_to_the_continuous_law_at_first_order() {
        let (e1, e2, e3) = (
            discrete_error(1e-3),
            discrete_error(5e-4),
            discrete_error(2.5e-4),
        );
        // output amplitude ≈ 2 + 0.5 + 1.2: 1e-3 of it at h = 0.25 ms
        assert!(e3 < 3e-3, "error {e3} at h = 0.25 ms");
        // first order: halving h halves the error
        for (a, b) in [(e1, e2), (e2, e3)] {
            let ratio = a / b;
            assert!((1.8..2.2).contains(&ratio), "ratio {ratio} ({a}, {b})");
        }
    }

    /// A first-order plant ẏ = (−y + K u)/T, stepped exactly over h with u held.
    fn plant(y: f64, u: f64, h: f64) -> f64 {
        let (k, t) = (2.0, 1.5);
        let a = (-h / t).exp();
        a * y + (1.0 - a) * k * u
    }

    /// Runs the loop to time `seconds` from y = 0 to r = 1; returns (outputs, measurements).
    fn closed_loop(g: PidGains, seconds: f64) -> (Vec<f64>, Vec<f64>) {
        let h = 0.01;
        let mut pid = Pid::new(g);
        let (mut y, mut us, mut ys) = (0.0, vec![], vec![]);
        for _ in 0..(seconds / h).round() as usize {
            let u = pid.update(1.0, y, h);
            y = plant(y, u, h);
            us.push(u);
            ys.push(y);
        }
        (us, ys)
    }

    #[test]
    fn integral_action_removes_the_steady_state_error() {
        let (_, p_only) = closed_loop(PidGains::p(1.0), 20.0);
        let (_, pi) = closed_loop(PidGains::pid(1.0, 1.0, 0.0, 10.0), 20.0);
        // P alone: y → K Kp/(1 + K Kp) = 2/3
        let last = p_only.last().copied().unwrap_or(0.0);
        assert!((last - 2.0 / 3.0).abs() < 1e-6, "P: y = {last}");
        let last = pi.last().copied().unwrap_or(0.0);
        assert!((last - 1.0).abs() < 1e-4, "PI: y = {last}");
    }

    #[test]
    fn output_and_rate_limits_hold() {
        let mut g = PidGains::pid(10.0, 2.0, 1.0, 10.0).with_limits(-0.3, 0.4);
        g.rate_limit = 2.0;
        let (us, _) = closed_loop(g, 10.0);
        let h = 0.01;
        assert!(us.iter().all(|u| (-0.3..=0.4).contains(u)));
        // the first output starts from nothing; then at most ρ h per step
        let worst = us
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 2.0 * h + 1e-12, "step {worst}");
        assert!(us.contains(&0.4), "the limit is reached");
    }

    /// Overshoot of a step response to 1.
    fn overshoot(ys: &[f64]) -> f64 {
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) - 1.0
    }

    #[test]
    fn anti_windup_cuts_the_overshoot_of_a_saturated_loop() {
        let base = PidGains::pid(2.0, 3.0, 0.0, 10.0).with_limits(-0.6, 0.6);
        let none = AntiWindup::None;
        let back = AntiWindup::BackCalculation { tracking_time: 0.3 };
        let with = |anti_windup| PidGains {
            anti_windup,
            ..base
        };
        let (_, wound) = closed_loop(with(none), 30.0);
        let (_, clamped) = closed_loop(with(AntiWindup::Clamping), 30.0);
        let (_, tracked) = closed_loop(with(back), 30.0);
        let (o_none, o_clamp, o_back) =
            (overshoot(&wound), overshoot(&clamped), overshoot(&tracked));
        assert!(o_none > 0.1, "without anti-windup: {o_none}");
        assert!(o_clamp < 0.5 * o_none, "clamping: {o_clamp} vs {o_none}");
        assert!(
            o_back < 0.5 * o_none,
            "back-calculation: {o_back} vs {o_none}"
        );
        for ys in [&wound, &clamped, &tracked] {
            let last = ys.last().copied().unwrap_or(0.0);
            assert!((last - 1.0).abs() < 1e-3, "settles: {last}");
        }
    }

    #[test]
    fn bumpless_enable_starts_from_the_command_in_force() {
        let g = PidGains::pid(-1.2, -0.3, -0.8, 20.0).with_limits(-0.5, 0.5);
        let mut pid = Pid::new(g);
        pid.enable_bumpless(0.2, -0.1, 0.17);
        let u = pid.update(0.2, -0.1, 0.01);
        // first output: the command in force, plus one step of integral (Ki e h)
        assert!((u - 0.17).abs() < 1e-12, "u = {u}");
        // a controller enabled cold jumps to Kp e
        let mut cold = Pid::new(g);
        let jump = cold.update(0.2, -0.1, 0.01);
        assert!((jump - g.kp * 0.3).abs() < 1e-12);
    }

    #[test]
    fn derivative_on_the_measurement_has_no_set_point_kick() {
        let mut on_y = Pid::new(PidGains::pid(0.0, 0.0, 1.0, 50.0));
        let mut on_e = Pid::new(PidGains {
            derivative_weight: 1.0,
            ..PidGains::pid(0.0, 0.0, 1.0, 50.0)
        });
        on_y.update(0.0, 0.0, 0.01);
        on_e.update(0.0, 0.0, 0.01);
        // a set-point step of 1 with the measurement still
        assert_eq!(on_y.update(1.0, 0.0, 0.01), 0.0);
        // on the error: Kd N Δe/(1 + N h) = 50/1.5
        let kick = on_e.update(1.0, 0.0, 0.01);
        assert!((kick - 50.0 / 1.5).abs() < 1e-9, "kick {kick}");
    }

    #[test]
    fn bad_gains_name_their_field() {
        let mut g = PidGains::p(1.0);
        g.n = -1.0;
        assert_eq!(g.validate().map_err(|e| e.0), Err("n".to_string()));
        let g = PidGains::p(1.0).with_limits(1.0, -1.0);
        assert_eq!(
            g.validate().map_err(|e| e.0),
            Err("output_limits".to_string())
        );
    }
}
