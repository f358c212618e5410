//! The response every actuator kind shares: a state that follows its command through a
//! first-order lag and a rate limit, `ẋ = clamp((x_c − x)/T, −R, R)`, solved exactly over a
//! step (so a step response is `1 − e^{−t/T}` at every sample, whatever dt).

use serde::{Deserialize, Serialize};

/// How an actuator's state follows its command. Both parts are optional: a file that gives
/// neither makes the state jump to the command at once (an ideal actuator).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Response {
    /// First-order time constant T \[s\] (none or 0: no lag).
    #[serde(default)]
    pub time_constant: Option<f64>,
    /// Largest rate of change R [state unit/s] (none: unlimited).
    #[serde(default)]
    pub rate_limit: Option<f64>,
}

impl Response {
    /// Checks both parts for finite, non-negative (time constant) or positive (rate) values.
    pub fn validate(&self, field: &str) -> Result<(), super::super::SpecError> {
        if let Some(t) = self.time_constant
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(super::spec_error(
                format!("{field}.time_constant"),
                format!("{t} s: a time constant must be finite and ≥ 0"),
            ));
        }
        if let Some(r) = self.rate_limit
            && !(r.is_finite() && r > 0.0)
        {
            return Err(super::spec_error(
                format!("{field}.rate_limit"),
                format!("{r}: a rate limit must be finite and positive"),
            ));
        }
        Ok(())
    }

    /// The state `dt` \[s\] after `x` while the command `target` is held: the exact solution of
    /// `ẋ = clamp((target − x)/T, −R, R)` — a ramp at the rate limit while the lag would ask
    /// for more, then the exponential approach.
    pub fn advance(&self, x: f64, target: f64, dt: f64) -> f64 {
        let t = self.time_constant.unwrap_or(0.0);
        let r = self.rate_limit.unwrap_or(f64::INFINITY);
        let error = target - x;
        if error == 0.0 || dt <= 0.0 {
            return x;
        }
        let sign = error.signum();
        // the ramp lasts while |error| > R T (the lag's rate (target − x)/T exceeds R)
        let ramp_until = (error.abs() - r * t).max(0.0) / r;
        if t == 0.0 {
            return if dt >= ramp_until {
                target
            } else {
                x + sign * r * dt
            };
        }
        if dt <= ramp_until {
            return x + sign * r * dt;
        }
        let left = error.abs().min(r * t);
        target - sign * left * (-(dt - ramp_until) / t).exp()
    }

    /// `∫₀^dt x(t) dt` [state unit · s] along the same exact solution from `x` towards
    /// `target`: what a phase integrates from a frequency.
    pub fn integral(&self, x: f64, target: f64, dt: f64) -> f64 {
        let t = self.time_constant.unwrap_or(0.0);
        let r = self.rate_limit.unwrap_or(f64::INFINITY);
        let error = target - x;
        if dt <= 0.0 {
            return 0.0;
        }
        if error == 0.0 {
            return x * dt;
        }
        let sign = error.signum();
        let ramp_until = (error.abs() - r * t).max(0.0) / r;
        let ramp = dt.min(ramp_until);
        let (mut sum, after_ramp) = if ramp > 0.0 {
            (x * ramp + 0.5 * sign * r * ramp * ramp, x + sign * r * ramp)
        } else {
            (0.0, x)
        };
        let rest = dt - ramp;
        if rest > 0.0 {
            sum += if t == 0.0 {
                target * rest
            } else {
                // x = target − e₀ e^{−s/T}: ∫ = target s − e₀ T (1 − e^{−s/T})
                let e0 = target - after_ramp;
                target * rest - e0 * t * (1.0 - (-rest / t).exp())
            };
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_actuator_jumps_to_its_command() {
        assert_eq!(Response::default().advance(0.3, 2.0, 0.01), 2.0);
    }

    #[test]
    fn first_order_lag_is_exact_at_every_sample() {
        let resp = Response {
            time_constant: Some(0.4),
            rate_limit: None,
        };
        let (mut x, dt) = (0.0, 0.013);
        for k in 1..=200 {
            x = resp.advance(x, 3.0, dt);
            let exact = 3.0 * (1.0 - (-(k as f64) * dt / 0.4).exp());
            assert!((x - exact).abs() < 1e-12, "step {k}: {x} vs {exact}");
        }
    }

    #[test]
    fn rate_limit_ramps_then_the_lag_takes_over() {
        let resp = Response {
            time_constant: Some(0.5),
            rate_limit: Some(2.0),
        };
        // |error| = 3 > R T = 1: ramp at 2/s for 1 s, then e^{−t/T} from an error of 1
        let x = resp.advance(0.0, 3.0, 0.5);
        assert!((x - 1.0).abs() < 1e-12);
        let x = resp.advance(0.0, 3.0, 1.0);
        assert!((x - 2.0).abs() < 1e-12);
        let x = resp.advance(0.0, 3.0, 1.5);
        assert!((x - (3.0 - (-1.0f64).exp())).abs() < 1e-12);
        // one long step equals many short ones
        let mut y = 0.0;
        for _ in 0..150 {
            y = resp.advance(y, 3.0, 0.01);
        }
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }

    #[test]
    fn pure_rate_limit_stops_at_the_target() {
        let resp = Response {
            time_constant: None,
            rate_limit: Some(0.1),
        };
        assert!((resp.advance(0.0, -1.0, 2.0) + 0.2).abs() < 1e-15);
        assert_eq!(resp.advance(0.0, -1.0, 20.0), -1.0);
    }

    #[test]
    fn integral_matches_a_fine_sum_of_the_solution() {
        for resp in [
            Response::default(),
            Response {
                time_constant: Some(0.3),
                rate_limit: None,
            },
            Response {
                time_constant: None,
                rate_limit: Some(1.5),
            },
            Response {
                time_constant: Some(0.2),
                rate_limit: Some(2.0),
            },
        ] {
            let (x0, target, dt) = (0.5, 3.0, 1.2);
            let n = 200_000;
            let h = dt / n as f64;
            // midpoint rule on the exact solution x(s) = advance(x0, target, s)
            let fine: f64 = (0..n)
                .map(|k| resp.advance(x0, target, (k as f64 + 0.5) * h) * h)
                .sum();
            let exact = resp.integral(x0, target, dt);
            assert!((exact - fine).abs() < 1e-8, "{resp:?}: {exact} vs {fine}");
            // and it adds up over pieces
            let half = resp.integral(x0, target, 0.5 * dt)
                + resp.integral(resp.advance(x0, target, 0.5 * dt), target, 0.5 * dt);
            assert!((half - exact).abs() < 1e-12, "{resp:?}");
        }
    }
}
