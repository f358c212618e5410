//! Figures of a step response: rise time (10–90 %), settling time (2 %), overshoot and
//! steady-state error, as MATLAB's `stepinfo` defines them, but relative to the set-point (not
//! to the final value) so that a response that has not converged shows it.

use serde::Serialize;

/// The figures of one set-point change.
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct StepFigures {
    /// Time of the change \[s\].
    pub t: f64,
    /// Value when it changed [signal unit].
    pub from: f64,
    /// The new set-point [signal unit].
    pub to: f64,
    /// From 10 % to 90 % of the way \[s\]; `None` if 90 % is never reached.
    pub rise_time: Option<f64>,
    /// From the change until the signal stays within 2 % of the step of the set-point \[s\];
    /// `None` if it is outside at the end.
    pub settling_time: Option<f64>,
    /// Largest excursion beyond the set-point, in per cent of the step [%] (≥ 0).
    pub overshoot_percent: f64,
    /// Set-point minus the value at the end of the segment [signal unit].
    pub steady_state_error: f64,
}

/// The time at which the samples first reach `level` going in direction `sign` (linear
/// interpolation between samples).
fn first_crossing(samples: &[(f64, f64)], level: f64, sign: f64) -> Option<f64> {
    if let Some(&(t0, y0)) = samples.first()
        && sign * (y0 - level) >= 0.0
    {
        return Some(t0);
    }
    samples.windows(2).find_map(|w| {
        let ((ta, ya), (tb, yb)) = (w[0], w[1]);
        (sign * (yb - level) >= 0.0).then(|| ta + (tb - ta) * (level - ya) / (yb - ya))
    })
}

/// The figures of a response `samples` = (t, y), from the change at the first sample, towards
/// the set-point `to`. `None` for a step of zero size or no samples.
pub fn step_figures(samples: &[(f64, f64)], to: f64) -> Option<StepFigures> {
    let &(t0, from) = samples.first()?;
    let &(_, last) = samples.last()?;
    let step = to - from;
    if step == 0.0 || !step.is_finite() {
        return None;
    }
    let sign = step.signum();
    let rise = first_crossing(samples, from + 0.1 * step, sign)
        .zip(first_crossing(samples, from + 0.9 * step, sign))
        .map(|(a, b)| b - a);
    let band = 0.02 * step.abs();
    let settling_time = if (last - to).abs() > band {
        None
    } else {
        // the last sample outside the band, and the crossing into it after
        let outside = samples.iter().rposition(|&(_, y)| (y - to).abs() > band);
        Some(match outside {
            None => 0.0,
            Some(k) => {
                let ((ta, ya), (tb, yb)) = (samples[k], samples[k + 1]);
                let edge = to + band * (ya - to).signum();
                ta + (tb - ta) * (edge - ya) / (yb - ya) - t0
            }
        })
    };
    let peak = samples
        .iter()
        .map(|&(_, y)| sign * (y - to))
        .fold(0.0, f64::max);
    Some(StepFigures {
        t: t0,
        from,
        to,
        rise_time: rise,
        settling_time,
        overshoot_percent: 100.0 * peak / step.abs(),
        steady_state_error: to - last,
    })
}

/// MATLAB's `stepinfo` figures: relative to the last sample's value (the "final value"), not
/// to a set-point. A window that ends before the response converges moves them.
pub fn stepinfo(samples: &[(f64, f64)]) -> Option<StepFigures> {
    let &(_, last) = samples.last()?;
    step_figures(samples, last)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = 1 − e^{−t/τ}: rise time τ ln 9, 2 % settling τ ln 50, no overshoot.
    #[test]
    fn first_order_step_has_the_analytic_figures() {
        let tau = 0.7;
        let samples: Vec<(f64, f64)> = (0..=20000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                (t, 1.0 - (-t / tau).exp())
            })
            .collect();
        let f = step_figures(&samples, 1.0).expect("a step");
        assert!((f.rise_time.unwrap_or(0.0) - tau * 9f64.ln()).abs() < 1e-6);
        assert!((f.settling_time.unwrap_or(0.0) - tau * 50f64.ln()).abs() < 1e-6);
        assert_eq!(f.overshoot_percent, 0.0);
        assert!(f.steady_state_error.abs() < 1e-9);
    }

    /// y = 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t): overshoot e^{−πζ/√(1−ζ²)}.
    #[test]
    fn second_order_overshoot_is_the_analytic_one() {
        let (zeta, w) = (0.3f64, 2.0f64);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let samples: Vec<(f64, f64)> = (0..=40000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let e = (-zeta * w * t).exp();
                let y =
                    1.0 - e * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
                (t, -2.0 + 3.0 * y)
            })
            .collect();
        let f = step_figures(&samples, 1.0).expect("a step");
        let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (f.overshoot_percent - expected).abs() < 1e-3,
            "{} vs {expected}",
            f.overshoot_percent
        );
        // a step down is measured the same way
        let down: Vec<(f64, f64)> = samples.iter().map(|&(t, y)| (t, -y)).collect();
        let g = step_figures(&down, -1.0).expect("a step");
        assert!((g.overshoot_percent - f.overshoot_percent).abs() < 1e-9);
        assert_eq!(g.settling_time, f.settling_time);
    }

    #[test]
    fn a_response_that_never_arrives_has_no_rise_or_settling_time() {
        let samples: Vec<(f64, f64)> = (0..100)
            .map(|k| (k as f64, 0.5 * (k as f64 / 99.0)))
            .collect();
        let f = step_figures(&samples, 1.0).expect("a step");
        assert_eq!((f.rise_time, f.settling_time), (None, None));
        assert!((f.steady_state_error - 0.5).abs() < 1e-12);
        assert!(step_figures(&samples, 0.0).is_none());
    }
}
