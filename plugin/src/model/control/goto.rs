//! Go to a point with a final heading in the horizontal plane, for a vehicle that thrusts in
//! surge and yaw only (seed 003 §VII: the X4-AUV steered "to a final target point, with a
//! desired orientation"; the seed gives no law). The guidance is Aicardi, Casalino, Bicchi &
//! Balestrino's closed-loop steering of a unicycle ("Closed loop steering of unicycle-like
//! vehicles via Lyapunov techniques", IEEE RAM 2(1), 1995), which converges to the pose from
//! anywhere; a speed and a yaw-rate loop on the vehicle's own mass and damping turn its (u_d,
//! r_d) into forces.
//!
//! With e the distance to the target, b the bearing of the target (0 north, + towards east),
//! α = b − ψ and θ = b − ψ_g (both wrapped), the kinematics are ė = −u cos α,
//! α̇ = u sin α / e − r, θ̇ = u sin α / e, and
//!
//! ```text
//! u_d = γ e cos α
//! r_d = k α + γ (sin α cos α / α)(α + h θ)
//! V   = ½ (e² + α² + h θ²),   V̇ = −γ e² cos² α − k α² ≤ 0     (γ, k, h > 0)
//! ```
//!
//! so e, α, θ → 0: at the target, facing ψ = b = ψ_g. γ is lowered to u_max / e far from the
//! target (the speed limit; V̇ stays ≤ 0 for any positive γ(t)). Within the arrival radius the
//! vehicle stops thrusting ahead (u_d = 0) and turns to ψ_g (r_d = k (ψ_g − ψ)): α and θ are
//! undefined at e = 0. It steers again if it drifts beyond twice the radius (a vehicle that
//! coasts in sway after its last turn: the sway cannot be thrust away). Holding the
//! along-heading offset in that mode as well was tried on the X4-AUV and made it hunt.
//!
//! Dynamics (surge and yaw decoupled, sway left free as in seed 003 eq 34; drag feedforward from
//! the vehicle's linear and quadratic damping):
//!
//! ```text
//! τ_u = m11 k_u (u_d − u) + (d_u + d_u|u| |u_d|) u_d
//! τ_r = m33 k_r (r_d − r) + (d_r + d_r|r| |r_d|) r_d
//! ```

use serde::{Deserialize, Serialize};

use super::heading::wrap_angle;
use super::tracking::PlanarModel;

/// Where to go and which way to face there.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GotoTarget {
    /// North \[m\].
    pub north: f64,
    /// East \[m\].
    pub east: f64,
    /// Final heading ψ_g \[rad\] (0 north, + towards east).
    pub heading: f64,
}

impl GotoTarget {
    /// Checks the numbers; (field, message) relative to the target.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [
            ("north", self.north),
            ("east", self.east),
            ("heading", self.heading),
        ] {
            if !v.is_finite() {
                return Err((name.into(), format!("{v} is not a finite number")));
            }
        }
        Ok(())
    }
}

/// The go-to-point design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GotoGains {
    /// Speed gain γ \[1/s\] (> 0): u_d = γ e cos α.
    pub gamma: f64,
    /// Bearing gain k \[1/s\] (> 0).
    pub k: f64,
    /// Weight h of the final-heading error θ (> 0).
    pub h: f64,
    /// Largest surge speed u_max \[m/s\] (> 0).
    pub max_speed: f64,
    /// Within this distance the vehicle only turns to the final heading \[m\] (> 0).
    pub arrival_radius: f64,
    /// Surge-speed loop bandwidth k_u \[1/s\] (> 0).
    pub speed_gain: f64,
    /// Yaw-rate loop bandwidth k_r \[1/s\] (> 0).
    pub yaw_rate_gain: f64,
}

impl GotoGains {
    /// Checks that every gain is finite and > 0; (field, message).
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [
            ("gamma", self.gamma),
            ("k", self.k),
            ("h", self.h),
            ("max_speed", self.max_speed),
            ("arrival_radius", self.arrival_radius),
            ("speed_gain", self.speed_gain),
            ("yaw_rate_gain", self.yaw_rate_gain),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    name.into(),
                    format!("{v}: must be finite and > 0 (Aicardi's V̇ ≤ 0 needs γ, k, h > 0)"),
                ));
            }
        }
        Ok(())
    }
}

/// What the go-to-point law asks for in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GotoCommand {
    /// Surge force τ_u \[N\].
    pub tau_u: f64,
    /// Yaw moment τ_r \[N·m\].
    pub tau_r: f64,
    /// Desired surge speed u_d \[m/s\].
    pub u_d: f64,
    /// Desired yaw rate r_d \[rad/s\].
    pub r_d: f64,
    /// Distance to the target e \[m\].
    pub distance: f64,
}

/// The go-to-point controller.
#[derive(Clone, Debug, PartialEq)]
pub struct GotoController {
    /// Its design.
    pub gains: GotoGains,
    /// The vehicle's surge/yaw mass and damping.
    pub model: PlanarModel,
    /// Within the arrival radius (turning to the final heading only).
    pub arrived: bool,
}

impl GotoController {
    /// A controller on `model`, not arrived.
    pub fn new(gains: GotoGains, model: PlanarModel) -> Self {
        Self {
            gains,
            model,
            arrived: false,
        }
    }

    /// (u_d, r_d) of Aicardi's law, or of the final turn within the arrival radius.
    fn desired(&mut self, target: &GotoTarget, (x, y, psi): (f64, f64, f64)) -> (f64, f64, f64) {
        let g = &self.gains;
        let (dx, dy) = (target.north - x, target.east - y);
        let e = dx.hypot(dy);
        if e < g.arrival_radius {
            self.arrived = true;
        } else if e > 2.0 * g.arrival_radius {
            self.arrived = false;
        }
        if self.arrived {
            return (0.0, g.k * wrap_angle(target.heading - psi), e);
        }
        let bearing = dy.atan2(dx);
        let alpha = wrap_angle(bearing - psi);
        let theta = wrap_angle(bearing - target.heading);
        let gamma = g.gamma.min(g.max_speed / e);
        let sinc = if alpha.abs() < 1e-9 {
            1.0
        } else {
            alpha.sin() / alpha
        };
        let u_d = gamma * e * alpha.cos(); // Aicardi et al. 1995
        let r_d = g.k * alpha + gamma * sinc * alpha.cos() * (alpha + g.h * theta);
        (u_d, r_d, e)
    }

    /// One step from η = (x, y, ψ) [m, rad] and the surge speed u \[m/s\] and yaw rate r \[rad/s\].
    pub fn update(
        &mut self,
        target: &GotoTarget,
        eta: (f64, f64, f64),
        (u, r): (f64, f64),
    ) -> GotoCommand {
        let (u_d, r_d, distance) = self.desired(target, eta);
        let (g, m) = (&self.gains, &self.model);
        let drag = |k: usize, x: f64| (m.linear[k] + m.quadratic[k] * x.abs()) * x;
        GotoCommand {
            tau_u: m.mass[0] * g.speed_gain * (u_d - u) + drag(0, u_d),
            tau_r: m.mass[2] * g.yaw_rate_gain * (r_d - r) + drag(2, r_d),
            u_d,
            r_d,
            distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> GotoGains {
        GotoGains {
            gamma: 0.2,
            k: 0.6,
            h: 1.0,
            max_speed: 0.4,
            arrival_radius: 0.1,
            speed_gain: 2.0,
            yaw_rate_gain: 5.0,
        }
    }

    /// A unicycle following (u_d, r_d) exactly reaches every target pose tried, from behind,
    /// abeam and ahead, within the arrival radius and at the heading.
    #[test]
    fn the_kinematic_law_reaches_the_pose_from_every_side() {
        let model = PlanarModel {
            mass: [1.0, 1.0, 1.0],
            linear: [0.0; 3],
            quadratic: [0.0; 3],
        };
        for (tx, ty, th) in [
            (10.0, 5.0, -1.5),
            (-6.0, 0.0, 0.0),
            (0.0, 8.0, 3.0),
            (3.0, -3.0, 2.0),
        ] {
            let target = GotoTarget {
                north: tx,
                east: ty,
                heading: th,
            };
            let mut c = GotoController::new(gains(), model);
            let (mut x, mut y, mut psi) = (0.0f64, 0.0f64, 0.0f64);
            let h = 0.01;
            for _ in 0..20_000 {
                let (u, r, _) = c.desired(&target, (x, y, psi));
                x += h * u * psi.cos();
                y += h * u * psi.sin();
                psi += h * r;
            }
            let (d, dpsi) = ((x - tx).hypot(y - ty), wrap_angle(psi - th));
            println!("to ({tx}, {ty}, {th}): {d:.4} m, {dpsi:.2e} rad");
            assert!(
                d < 0.1 && dpsi.abs() < 1e-3,
                "({tx}, {ty}, {th}): {d} m, {dpsi} rad"
            );
        }
    }

    #[test]
    fn the_speed_is_limited_and_a_target_behind_is_reversed_to() {
        let model = PlanarModel {
            mass: [1.0, 1.0, 1.0],
            linear: [0.0; 3],
            quadratic: [0.0; 3],
        };
        let mut c = GotoController::new(gains(), model);
        let far = GotoTarget {
            north: 100.0,
            east: 0.0,
            heading: 0.0,
        };
        let (u, r, e) = c.desired(&far, (0.0, 0.0, 0.0));
        assert!((u - 0.4).abs() < 1e-12 && r.abs() < 1e-12 && (e - 100.0).abs() < 1e-12);
        let behind = GotoTarget {
            north: -1.0,
            east: 0.0,
            heading: 0.0,
        };
        let (u, _, _) = c.desired(&behind, (0.0, 0.0, 0.0));
        assert!(u < 0.0, "backs up to a target behind: {u}");
    }

    #[test]
    fn bad_gains_and_targets_name_their_field() {
        let mut g = gains();
        g.k = -1.0;
        assert_eq!(g.validate().expect_err("k < 0").0, "k");
        let t = GotoTarget {
            north: f64::NAN,
            east: 0.0,
            heading: 0.0,
        };
        assert_eq!(t.validate().expect_err("NaN").0, "north");
    }
}
