//! Speed control through the shaft speed: a feedforward from the steady-state relation plus a
//! PI(D) on the surge-speed error.
//!
//! With thrust `T = K_T ρ D⁴ n|n|` and drag `X_u|u| u|u|` the steady surge speed is
//! proportional to n (seed 001 / Prestero: X_prop = −X_u|u| U² at 1500 rpm), so the
//! feedforward is `n_ff = u_d · n_nom / u_nom`, and the PID trims what the model misses:
//!
//! ```text
//! n_k = n_ff(u_d) + PID(u_d − u_k)
//! ```

use serde::{Deserialize, Serialize};

use super::pid::{Pid, PidGains};

/// A speed controller's design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedGains {
    /// The PID on the surge-speed error [(rev/s) / (m/s)]; its output limits are the shaft's.
    pub pid: PidGains,
    /// Feedforward n_nom / u_nom: shaft speed per surge speed in steady motion
    /// [(rev/s) / (m/s)] (REMUS: 25 rev/s at 1.54 m/s → 16.2). 0: none.
    #[serde(default)]
    pub feedforward: f64,
}

/// Surge-speed controller commanding a shaft speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedController {
    /// Its design.
    pub gains: SpeedGains,
    /// The PID, whose output adds to the feedforward.
    pub pid: Pid,
}

impl SpeedController {
    /// A controller at rest.
    pub fn new(gains: SpeedGains) -> Self {
        Self {
            gains,
            pid: Pid::new(gains.pid),
        }
    }

    /// The shaft speed the feedforward alone gives for `u_d` \[m/s\] → \[rev/s\].
    pub fn feedforward(&self, u_d: f64) -> f64 {
        self.gains.feedforward * u_d
    }

    /// Takes over at the measured speed `u` \[m/s\] from the shaft speed in force `output`
    /// \[rev/s\]: as if the set-point were `u` (no error: the feedforward of `u` and the integral
    /// make `output`); the next [`Self::update`] acts on the whole step to its set-point.
    pub fn engage(&mut self, u: f64, output: f64) {
        let ff = self.split_range(u);
        self.pid.enable_bumpless(u, u, output - ff);
    }

    /// The feedforward for set-point `u_d`, within the output limits, with the PID's limits set
    /// to what it leaves of the range, so that its anti-windup sees the shaft's limits.
    fn split_range(&mut self, u_d: f64) -> f64 {
        let (lo, hi) = self.gains.pid.output_limits;
        let ff = self.feedforward(u_d).clamp(lo, hi);
        self.pid.gains.output_limits = (lo - ff, hi - ff);
        ff
    }

    /// One step of length `dt` \[s\]: shaft speed \[rev/s\] for set-point `u_d` and measured `u`
    /// \[m/s\], within the output limits of the gains.
    pub fn update(&mut self, u_d: f64, u: f64, dt: f64) -> f64 {
        let ff = self.split_range(u_d);
        ff + self.pid.update(u_d, u, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Surge of REMUS alone: (m − X_u̇) u̇ = X_prop (n/25)² − |X_u|u|| u|u| (Prestero's
    /// thrust law scaled by n², seed 001 eq 5.1 in pure surge), explicit midpoint over h.
    fn surge(u: f64, n: f64, h: f64) -> f64 {
        let (m, xud, xuu, xprop) = (30.48, -0.93, -1.62, 3.86);
        let f = |u: f64| (xprop * (n / 25.0) * (n / 25.0).abs() + xuu * u * u.abs()) / (m - xud);
        let mid = u + 0.5 * h * f(u);
        u + h * f(mid)
    }

    #[test]
    fn speed_reaches_the_set_point_with_the_shaft_within_its_range() {
        let gains = SpeedGains {
            pid: PidGains::pid(20.0, 4.0, 0.0, 10.0).with_limits(-25.0, 25.0),
            // 25 rev/s at √(3.86/1.62) = 1.5436 m/s
            feedforward: 25.0 / (3.86f64 / 1.62).sqrt(),
        };
        let mut c = SpeedController::new(gains);
        let (mut u, h) = (0.0, 0.01);
        let mut shaft = vec![];
        // the closed loop's slowest pole is at −0.14 1/s: 100 s leave e^{−14} of the step
        for _ in 0..10000 {
            let n = c.update(1.2, u, h);
            shaft.push(n);
            u = surge(u, n, h);
        }
        assert!((u - 1.2).abs() < 1e-4, "u = {u}");
        assert!(shaft.iter().all(|n| (-25.0..=25.0).contains(n)));
        // it needs the feedforward's shaft speed at the end: 25 · 1.2/1.5436
        let last = shaft.last().copied().unwrap_or_default();
        assert!((last - 25.0 * 1.2 / 1.5436).abs() < 0.01, "n = {last}");
        // and it used the full shaft speed to accelerate
        assert!(shaft.contains(&25.0));
    }
}
