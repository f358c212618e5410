//! Heading autopilot: a reference heading that turns towards the set-point the short way round
//! at no more than the commanded turn rate, and a PID on the wrapped error between it and the
//! measured heading, its derivative on the measured yaw rate.
//!
//! ```text
//! ψ_ref,k = ψ_ref,k-1 + clamp(wrap(ψ_d − ψ_ref,k-1), −r_max h, r_max h)
//! e_k     = wrap(ψ_ref,k − ψ_k)                 wrap to (−π, π]
//! u_k     = PID(e_k), derivative input d_k = −ψ_k unwrapped (Σ of wrapped increments)
//! ```
//!
//! The output is in the actuator's unit with the gains' sign: for REMUS's rudder (+δr turns to
//! port, ψ decreasing) the gains are negative; for a yaw moment N (+ turns to starboard)
//! positive.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::pid::{Pid, PidGains};

/// An angle wrapped to (−π, π] \[rad\].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

/// A heading autopilot's design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeadingGains {
    /// The PID on the heading error [output unit / rad].
    pub pid: PidGains,
    /// Largest turn rate of the reference heading \[rad/s\]; infinite: the set-point at once.
    #[serde(
        default = "super::pid::infinite",
        skip_serializing_if = "super::pid::is_infinite"
    )]
    pub max_turn_rate: f64,
}

/// Heading autopilot with a turn-rate-limited reference.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadingAutopilot {
    /// Its design.
    pub gains: HeadingGains,
    /// The PID.
    pub pid: Pid,
    /// Reference heading ψ_ref \[rad\]; `None` until the first step (then the measured ψ).
    pub reference: Option<f64>,
    /// The measured heading, unwrapped \[rad\].
    unwrapped: Option<f64>,
}

impl HeadingAutopilot {
    /// An autopilot at rest.
    pub fn new(gains: HeadingGains) -> Self {
        Self {
            gains,
            pid: Pid::new(gains.pid),
            reference: None,
            unwrapped: None,
        }
    }

    /// Takes over bumplessly at the measured heading ψ \[rad\] from the command in force
    /// `output`: the reference starts at ψ, the first output is `output`.
    pub fn engage(&mut self, psi: f64, output: f64) {
        self.reference = Some(psi);
        self.unwrapped = Some(psi);
        self.pid.enable_bumpless_parts(0.0, -psi, output);
    }

    /// One step of length `dt` \[s\] towards the set-point ψ_d \[rad\] from the measured ψ \[rad\]:
    /// the output (rudder angle or yaw moment, per the gains).
    pub fn update(&mut self, psi_d: f64, psi: f64, dt: f64) -> f64 {
        let reference = self.reference.unwrap_or(psi);
        let step = self.gains.max_turn_rate * dt;
        let reference = wrap_angle(reference + wrap_angle(psi_d - reference).clamp(-step, step));
        self.reference = Some(reference);
        let unwrapped = match self.unwrapped {
            Some(last) => last + wrap_angle(psi - wrap_angle(last)),
            None => psi,
        };
        self.unwrapped = Some(unwrapped);
        self.pid
            .update_parts(wrap_angle(reference - psi), -unwrapped, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_the_short_way() {
        assert!((wrap_angle(350f64.to_radians()) + 10f64.to_radians()).abs() < 1e-12);
        assert!((wrap_angle(-190f64.to_radians()) - 170f64.to_radians()).abs() < 1e-12);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(7.0 * PI) - PI).abs() < 1e-12);
    }

    /// A Nomoto ship, T ṙ + r = K u (u: yaw moment command, + to starboard), integrated with
    /// the exact first-order step and ψ by the trapezoid; ψ reported wrapped as a compass would.
    /// Returns (ψ, r) per step; checks that the reference turns at no more than the limit.
    fn turn(psi0: f64, psi_d: f64, max_rate: f64, seconds: f64) -> Vec<(f64, f64)> {
        let (k, t, h) = (0.5, 2.0, 0.01);
        let gains = HeadingGains {
            // a PD: the Nomoto plant has an integrator of its own (no integral needed)
            pid: PidGains::pid(8.0, 0.0, 12.0, 20.0).with_limits(-1.0, 1.0),
            max_turn_rate: max_rate,
        };
        let mut ap = HeadingAutopilot::new(gains);
        let (mut psi, mut r) = (psi0, 0.0);
        let mut out = vec![];
        for _ in 0..(seconds / h).round() as usize {
            let before = ap.reference;
            let u = ap.update(psi_d, wrap_angle(psi), h);
            if let (Some(a), Some(b)) = (before, ap.reference) {
                assert!(wrap_angle(b - a).abs() <= max_rate * h * (1.0 + 1e-12));
            }
            let a = (-h / t).exp();
            let r_new = a * r + (1.0 - a) * k * u;
            psi += 0.5 * (r + r_new) * h;
            r = r_new;
            out.push((wrap_angle(psi), r));
        }
        out
    }

    #[test]
    fn heading_turns_the_short_way_across_north() {
        // from 350° to 10°: +20° through north, never by the long way
        let run = turn(350f64.to_radians(), 10f64.to_radians(), 0.1, 60.0);
        assert!(run.iter().all(|&(_, r)| r > -0.01), "never turns to port");
        let (psi, r) = run.last().copied().unwrap_or_default();
        assert!(
            wrap_angle(psi - 10f64.to_radians()).abs() < 1e-3,
            "ψ = {psi}"
        );
        assert!(r.abs() < 1e-3);
    }

    #[test]
    fn turn_rate_follows_the_commanded_limit() {
        let limit = 3f64.to_radians();
        let run = turn(0.0, 90f64.to_radians(), limit, 60.0);
        let fastest = run.iter().map(|&(_, r)| r.abs()).fold(0.0, f64::max);
        // the reference ramps at the limit; the ship follows it, its rate overshooting the
        // ramp's by its loop's damping (ζ ≈ 0.8 here) only
        assert!(
            fastest < 1.10 * limit,
            "fastest {fastest} rad/s vs limit {limit}"
        );
        assert!(fastest > 0.95 * limit, "turns at the limit: {fastest}");
        // on the ramp the loop lags by the type-1 loop's velocity error: in steady turning
        // ρ = K (Kp e − Kd ρ), so e = ρ (1 + K Kd)/(K Kp) (K = 0.5, Kp = 8, Kd = 12);
        // at 15 s the reference is at 45° (1501 steps of ρ h)
        let lag = limit * (1.0 + 0.5 * 12.0) / (0.5 * 8.0);
        let (psi_15, _) = run[1500];
        let expected = 1501.0 * limit * 0.01 - lag;
        assert!(
            (psi_15 - expected).abs() < 0.1f64.to_radians(),
            "ψ(15 s) = {}°, expected {}°",
            psi_15.to_degrees(),
            expected.to_degrees()
        );
        let (psi, _) = run.last().copied().unwrap_or_default();
        assert!((psi - 90f64.to_radians()).abs() < 1e-3);
    }
}
