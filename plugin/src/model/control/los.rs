//! Line-of-sight waypoint guidance (Fossen 2011 §10.3.2, lookahead-based steering) in the
//! horizontal plane, with a depth profile along the path.
//!
//! For the segment from waypoint k to k+1 (north x, east y):
//!
//! ```text
//! α_k = atan2(y_{k+1} − y_k, x_{k+1} − x_k)                 path-tangential angle
//! s   =  (x − x_k) cos α_k + (y − y_k) sin α_k               along-track distance
//! e   = −(x − x_k) sin α_k + (y − y_k) cos α_k               cross-track error (+ starboard
//!                                                              of the path)
//! χ_d = α_k + atan(−e / Δ)                                   Δ: lookahead distance
//! z_d = z_k + (z_{k+1} − z_k) · clamp(s / L_k, 0, 1)          depth profile, L_k: length
//! ```
//!
//! The next segment starts when the vehicle is inside the acceptance circle of waypoint k+1,
//! (x_{k+1} − x)² + (y_{k+1} − y)² ≤ R², or has passed it along the track (s ≥ L_k). The desired
//! course χ_d is given to the heading autopilot as its heading (no drift compensation).

use serde::{Deserialize, Serialize};

use super::heading::wrap_angle;

/// A waypoint: north, east \[m\] and depth \[m\] (+ down).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Waypoint(pub f64, pub f64, pub f64);

/// The guidance's design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LosGains {
    /// Lookahead distance Δ \[m\] (> 0; Fossen suggests 1.5–2.5 vehicle lengths).
    pub lookahead: f64,
    /// Acceptance radius R \[m\] (> 0).
    pub acceptance_radius: f64,
}

/// What the guidance asks for in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LosCommand {
    /// Desired course χ_d \[rad\].
    pub heading: f64,
    /// Desired depth z_d \[m\].
    pub depth: f64,
    /// Cross-track error e \[m\] to the active segment.
    pub cross_track: f64,
    /// Index of the waypoint being steered to.
    pub target: usize,
    /// Whether the last waypoint has been reached (the course then holds the last segment's).
    pub finished: bool,
}

/// LOS guidance along a list of waypoints (at least two; see [`LosGuidance::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LosGuidance {
    /// The waypoints.
    pub waypoints: Vec<Waypoint>,
    /// Lookahead and acceptance radius.
    pub gains: LosGains,
    /// Index of the active segment's end waypoint (1 ..= len − 1), len when finished.
    pub target: usize,
}

impl LosGuidance {
    /// Guidance from the first waypoint to the last; `None` with fewer than two waypoints.
    pub fn new(waypoints: Vec<Waypoint>, gains: LosGains) -> Option<Self> {
        (waypoints.len() >= 2).then_some(Self {
            waypoints,
            gains,
            target: 1,
        })
    }

    /// Whether every waypoint has been reached.
    pub fn finished(&self) -> bool {
        self.target >= self.waypoints.len()
    }

    /// Along-track distance s, cross-track error e \[m\], α \[rad\] and segment length L \[m\] of
    /// (x, y) to the segment ending at waypoint `k`.
    fn segment(&self, k: usize, x: f64, y: f64) -> (f64, f64, f64, f64) {
        let (Waypoint(x0, y0, _), Waypoint(x1, y1, _)) = (self.waypoints[k - 1], self.waypoints[k]);
        let alpha = (y1 - y0).atan2(x1 - x0);
        let (sa, ca) = alpha.sin_cos();
        let s = (x - x0) * ca + (y - y0) * sa;
        let e = -(x - x0) * sa + (y - y0) * ca;
        (s, e, alpha, (x1 - x0).hypot(y1 - y0))
    }

    /// One step at the position (x north, y east) \[m\].
    pub fn update(&mut self, x: f64, y: f64) -> LosCommand {
        let n = self.waypoints.len();
        while self.target < n {
            let Waypoint(xt, yt, _) = self.waypoints[self.target];
            let (s, _, _, len) = self.segment(self.target, x, y);
            let inside = (xt - x).hypot(yt - y) <= self.gains.acceptance_radius;
            if inside || s >= len {
                self.target += 1;
            } else {
                break;
            }
        }
        let k = self.target.min(n - 1);
        let (s, e, alpha, len) = self.segment(k, x, y);
        let (z0, z1) = (self.waypoints[k - 1].2, self.waypoints[k].2);
        let fraction = if len > 0.0 {
            (s / len).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let finished = self.finished();
        LosCommand {
            heading: if finished {
                alpha
            } else {
                wrap_angle(alpha + (-e / self.gains.lookahead).atan())
            },
            depth: if finished {
                z1
            } else {
                z0 + (z1 - z0) * fraction
            },
            cross_track: e,
            target: self.target,
            finished,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> LosGains {
        LosGains {
            lookahead: 5.0,
            acceptance_radius: 2.0,
        }
    }

    #[test]
    fn cross_track_error_has_the_sign_and_size_of_the_offset() {
        let mut los = LosGuidance::new(
            vec![Waypoint(0.0, 0.0, 5.0), Waypoint(100.0, 0.0, 15.0)],
            gains(),
        )
        .expect("two waypoints");
        // 3 m east of a northbound path: starboard, steer back to port by atan(3/5)
        let c = los.update(50.0, 3.0);
        assert!((c.cross_track - 3.0).abs() < 1e-12);
        assert!((c.heading + (3.0f64 / 5.0).atan()).abs() < 1e-12);
        // half-way along: half-way down the depth profile
        assert!((c.depth - 10.0).abs() < 1e-12);
        assert!(LosGuidance::new(vec![Waypoint(0.0, 0.0, 0.0)], gains()).is_none());
    }

    /// A vehicle whose course is the commanded one (ẋ = U cos χ_d, ẏ = U sin χ_d) has
    /// ė = U sin(χ_d − α) = −U e / √(Δ² + e²): the cross-track error decays monotonically and
    /// follows that ODE (RK4 of it as the reference).
    #[test]
    fn an_ideal_follower_converges_as_the_los_law_predicts() {
        let mut los = LosGuidance::new(
            vec![Waypoint(0.0, 0.0, 0.0), Waypoint(1000.0, 1000.0, 0.0)],
            gains(),
        )
        .expect("two waypoints");
        let (u, h, delta) = (1.5, 0.01, 5.0);
        // start 20 m to port of the path (e = −20)
        let a = std::f64::consts::FRAC_PI_4;
        let (mut x, mut y) = (20.0 * a.sin(), -20.0 * a.cos());
        let f = |e: f64| -u * e / (delta * delta + e * e).sqrt();
        let mut e_ref: f64 = -20.0;
        let mut last = f64::INFINITY;
        for _ in 0..4000 {
            let c = los.update(x, y);
            assert!(c.cross_track.abs() <= last + 1e-12, "monotone");
            last = c.cross_track.abs();
            assert!(
                (c.cross_track - e_ref).abs() < 1e-3,
                "{} vs {e_ref}",
                c.cross_track
            );
            // RK4 of the position under the held command and of the reference ODE
            let step = |x: f64, y: f64, los: &LosGuidance| {
                let mut g = los.clone();
                let chi = g.update(x, y).heading;
                (u * chi.cos(), u * chi.sin())
            };
            let k1 = step(x, y, &los);
            let k2 = step(x + 0.5 * h * k1.0, y + 0.5 * h * k1.1, &los);
            let k3 = step(x + 0.5 * h * k2.0, y + 0.5 * h * k2.1, &los);
            let k4 = step(x + h * k3.0, y + h * k3.1, &los);
            x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            y += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            let (r1, r2) = (f(e_ref), f(e_ref + 0.5 * h * f(e_ref)));
            let r3 = f(e_ref + 0.5 * h * r2);
            let r4 = f(e_ref + h * r3);
            e_ref += h / 6.0 * (r1 + 2.0 * r2 + 2.0 * r3 + r4);
        }
        assert!(last < 0.05, "e = {last} m after 40 s");
    }

    #[test]
    fn waypoints_switch_inside_the_acceptance_circle_or_once_passed() {
        let wps = vec![
            Waypoint(0.0, 0.0, 0.0),
            Waypoint(10.0, 0.0, 0.0),
            Waypoint(10.0, 10.0, 0.0),
        ];
        let mut los = LosGuidance::new(wps, gains()).expect("waypoints");
        assert_eq!(los.update(7.0, 0.0).target, 1);
        // 1.9 m from waypoint 1: inside R = 2 m
        assert_eq!(los.update(8.1, 0.0).target, 2);
        // the second leg heads east
        let c = los.update(10.0, 1.0);
        assert!((c.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // passed the last waypoint along the track, though 5 m off it
        let c = los.update(15.0, 10.5);
        assert!(c.finished && los.finished());
    }
}
