//! A glider's yo-yo between a top and a bottom depth by switching its buoyancy engine (seed
//! 002's glider zig-zag as a closed loop): a relay with hysteresis on the depth,
//!
//! ```text
//! diving and z ≥ z_bottom  → climb (pump out: `climb` command)
//! climbing and z ≤ z_top   → dive  (pump in: `dive` command)
//! ```
//!
//! starting in the direction of the nearer turning depth's far side (diving when above the
//! band's middle). The set-point is the band (z_top, z_bottom) \[m\].

use serde::{Deserialize, Serialize};

/// The commands of the two phases, in the buoyancy engine's channel unit (\[m³\]).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct YoYoGains {
    /// Command while diving (the tank full, or the bladder empty) [channel unit].
    pub dive: f64,
    /// Command while climbing [channel unit].
    pub climb: f64,
}

/// The relay with its phase.
#[derive(Clone, Debug, PartialEq)]
pub struct YoYo {
    /// Its commands.
    pub gains: YoYoGains,
    /// Whether it is diving; `None` before the first step.
    pub diving: Option<bool>,
}

impl YoYo {
    /// A relay that has not started.
    pub fn new(gains: YoYoGains) -> Self {
        Self {
            gains,
            diving: None,
        }
    }

    /// One step: the buoyancy command for the band (`top`, `bottom`) \[m\] at depth `z` \[m\].
    pub fn update(&mut self, (top, bottom): (f64, f64), z: f64) -> f64 {
        let mut diving = self.diving.unwrap_or(z < 0.5 * (top + bottom));
        if diving && z >= bottom {
            diving = false;
        } else if !diving && z <= top {
            diving = true;
        }
        self.diving = Some(diving);
        if diving {
            self.gains.dive
        } else {
            self.gains.climb
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vertical glider whose depth rate is +w while the command is `dive` and −w otherwise
    /// turns at exactly the band's edges (to a step): a triangle wave of period
    /// 2 (bottom − top)/w.
    #[test]
    fn an_ideal_glider_yo_yos_between_the_band_edges() {
        let mut relay = YoYo::new(YoYoGains {
            dive: 0.0008,
            climb: 0.0,
        });
        let (w, h, band) = (0.2, 0.01, (90.0, 110.0));
        let mut z = 100.0;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut turns = vec![];
        let mut last = None;
        for k in 0..60_000 {
            let cmd = relay.update(band, z);
            if last.is_some_and(|l| l != cmd) {
                turns.push(k as f64 * h);
            }
            last = Some(cmd);
            z += if cmd == 0.0008 { w } else { -w } * h;
            if k > 10_000 {
                lo = lo.min(z);
                hi = hi.max(z);
            }
        }
        assert!(
            (lo - 90.0).abs() <= w * h + 1e-9 && (hi - 110.0).abs() <= w * h + 1e-9,
            "{lo} .. {hi}"
        );
        // the first turn at the bottom after 10 m of dive, then one every 20 m / 0.2 m/s = 100 s
        // (each turn at the first step at or past its edge: within a step or two)
        assert!((turns[0] - 50.0).abs() < 3.0 * h, "first turn {}", turns[0]);
        for p in turns.windows(2) {
            assert!(
                (p[1] - p[0] - 100.0).abs() < 3.0 * h,
                "half period {}",
                p[1] - p[0]
            );
        }
    }
}
