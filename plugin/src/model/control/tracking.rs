//! Seed 003 §V's tracking law for an underactuated surge/sway/yaw vehicle (thrust in surge and
//! yaw only, sway free), following a circle: τ_r linearises the yaw error dynamics, τ_u
//! stabilises the position error through the surge, which works while the reference turns
//! (r_r persistently exciting). The law is Lefeber, Pettersen & Nijmeijer's ("Tracking control
//! of an underactuated ship", IEEE TCST 11(1), 2003), which the seed reproduces with typos;
//! derived again here and checked by the tests of this file.
//!
//! # The model (seed 003 eqs 30–39, corrected)
//!
//! ```text
//! ẋ = u cos ψ − v sin ψ,   ẏ = u sin ψ + v cos ψ,   ψ̇ = r               (30–32)
//! m11 u̇ =  m22 v r − d11 u + τ_u                                        (33)
//! m22 v̇ = −m11 u r − d22 v                                              (34)
//! m33 ṙ = (m11 − m22) u v − d33 r + τ_r                                  (35)
//! ```
//!
//! # The law
//!
//! Errors in the body frame (eqs 41–46): x_e = cos ψ Δx + sin ψ Δy, y_e = −sin ψ Δx + cos ψ Δy
//! with Δ = (x − x_r, y − y_r); ψ_e = ψ − ψ_r; u_e, v_e, r_e = ν − ν_r.
//!
//! ```text
//! τ_r = τ_r,r − (m11 − m22)(u v − u_r v_r) − k1 r_e − k2 ψ_e,  k1 > −d33, k2 > 0      (63)
//! τ_u = τ_u,r − k3 u_e + k4 r_r v_e − k5 x_e + k6 r_r y_e                              (70)
//! k3 > d22 − d11,  k6 > 0,  0 < k5 < d22 k6 / m11,
//! k4 = k6 m22 (k3 + k6 + d11 − d22) / (d22 k6 − m11 k5)   (> 0)
//! ```
//!
//! With (63) the yaw error obeys m33 ṙ_e = −(d33 + k1) r_e − k2 ψ_e (exponentially stable);
//! once ψ_e = r_e = 0, ξ = (x_e, y_e, u_e, v_e) obeys ξ̇ = (A0 + r_r A1) ξ (eq 69 corrected).
//! V = ½ ξᵀ P ξ with
//!
//! ```text
//! P = [ p_y − k6²/(k4(k4+m22))   0     k6 m11/(k4(k4+m22))    0     ]
//!     [ 0                        p_y   0                      k6/k4 ]
//!     [ k6 m11/(k4(k4+m22))      0     m11²/(m22(k4+m22))     0     ]
//!     [ 0                        k6/k4 0                      1     ],   p_y = d22 k6/(k4 m22)
//! ```
//!
//! makes P A1 + A1ᵀ P = 0 (r_r drops out of V̇ whatever it does) and, with k4 as above (which
//! zeroes the x_e u_e cross term), V̇ = −2k5k6/(k4(k4+m22)) x_e² − c_u u_e² − c_v v_e² ≤ 0,
//! c_u, c_v > 0 under the conditions stated; P > 0 iff d22 k4 > m22 k6, which they imply. V̇ has
//! no y_e² term: y_e decays only while r_r ≠ 0 (the seed's persistent excitation), so the law
//! tracks circles, not straight lines.
//!
//! # The seed's typos, corrected
//!
//! | eq | the seed says | right | why |
//! |---|---|---|---|
//! | 31 | ẏ = u S(ψ) − v C(ψ) | ẏ = u sin ψ + v cos ψ | second row of R(ψ) (eq 38) |
//! | 34 | m22 v̇ = +m11 u r − d22 v | −m11 u r | C(ν)ν of eq 39's C: second entry m11 u r on the left |
//! | 35 | (m11 − m22) u v r − d33 u | (m11 − m22) u v − d33 r | third entry of C(ν)ν; damping acts on r |
//! | 38, 40 | C φ, S φ (roll) | cos ψ, sin ψ; eq 40 with Rᵀ(ψ) | a planar rotation by the heading; eqs 41–42 are Rᵀ |
//! | 47–48 | u_r C(ψ) − v_r S(ψ), u_r S(ψ) − v_r C(ψ) | u_r cos ψ_r − v_r sin ψ_r, u_r sin ψ_r + v_r cos ψ_r | the reference moves with its own heading; sign as eq 31 |
//! | 54 | −v_r C(ψ) … + r_r x_e | −v_r cos ψ_e … − r_r x_e | d/dt of eq 42: ẏ_e = v − v_r cos ψ_e + u_r sin ψ_e − r x_e |
//! | 56 | (τ_u − t_e) | (τ_u − τ_u,r) | the reference's surge force, eq 50 |
//! | 57 | − d22 u_e / m22 | − d22 v_e / m22 | eq 34 minus eq 51 |
//! | 58 | ṙ_r = … − d33 u_e/m33 + τ_r/m33 | ṙ_e = … − d33 r_e/m33 + (τ_r − τ_r,r)/m33 | eq 35 minus eq 52 |
//! | 59 | − d33 r_e + m33 ν | + d33 r_e + m33 ν | to cancel eq 58's −d33 r_e and leave ṙ_e = ν (eq 61) |
//! | 62 | ν = −k1 r_e − k2 ψ̇_e | ν = −k1 r_e − k2 ψ_e | ψ̇_e is r_e again; ψ_e must be fed back |
//! | 63 | … − k1 r_e + k2 ψ̇_e | … − k1 r_e − k2 ψ_e (d33 not cancelled: k1 > −d33) | negative feedback; then eq 64 |
//! | 64 | [[1, 0], [−(d33+k1)/m33, −k2/m33]] | [[0, 1], [−k2/m33, −(d33+k1)/m33]] | ψ̇_e = r_e; m33 ṙ_e = −k2 ψ_e − (d33+k1) r_e |
//! | 68 | − d22 u v_e / m22 | − d22 v_e / m22 | eq 57 corrected |
//! | 69 | rows (0,0,1,0), (r_r,0,0,1), …, (0,0,+m11 r_r/m22, +d22/m22) | (0, r_r, 1, 0), (−r_r, 0, 0, 1), …, (0, 0, −m11 r_r/m22, −d22/m22) | eqs 65–68 |
//! | 70 | k3 > d22 d11 | k3 > d22 − d11 | the Lyapunov derivative's u_e² and v_e² terms |
//! | 70 | k4 = (k6 + k3 + d11 − d22)/(m11/m22)(d22 k6 + m11 k5) | k4 = k6 m22 (k3 + k6 + d11 − d22)/(d22 k6 − m11 k5) | zeroes V̇'s x_e u_e term (derivation above); units kg |
//! | 70 | 0 < k5 < (k3 + d11 − d22) d22/m11 | 0 < k5 < d22 k6/m11 | k4 > 0 (P > 0); with k4 as given P > 0 needs nothing more |
//!
//! Eq 73's PID variant (k7 u̇_e, k8 ∫u_e) is not implemented.
//!
//! # What the tests below measure (the X4-AUV sphere on R = 3 m at 0.3 m/s)
//!
//! On the model of eqs 30–35 (RK4, h = 10 ms; gains k1 = 1.4, k2 = 5, k3 = 20, k5 = 1, k6 = 20),
//! from 1 m outside the circle and 30° off: within 5 cm of the reference from 7.1 s; over
//! 300–400 s |x_e|, |y_e| ≤ 4·10⁻⁶ m. With the controller's m11, m22, m33 off by ±20 % (all
//! eight combinations; the reference a turn the plant can fly): radial error ≤ 9 cm, |ψ_e| ≤
//! 0.079 rad — the wrong m11 − m22 puts (m11 − m22) u v into τ_r, which k2 ψ_e balances (0.4 m11
//! |u_r v_r| / k2 = 0.075 rad; with k2 = 0.5 the heading error reached 1 rad). With d11, d22,
//! d33 off by ±20 %: radial ≤ 4 cm. A 0.05 m/s current: a periodic radial error of 0.74 m that
//! does not grow (the law has no integral action). Noise (σ = 1 cm, 1 mrad, 1 mm/s): radial
//! ≤ 1 mm. The seed finds perturbed damping worse than perturbed mass; here, with a feasible
//! reference, the mass errors matter more, through the Coriolis term of eq 63.
//!
//! # The reference: a circle
//!
//! A virtual vehicle of the controller's own model in a steady turn (eqs 50–52 with u̇_r =
//! v̇_r = ṙ_r = 0): r_r = ±U/R, v_r = −m11 u_r r_r / d22 (eq 51), u_r² + v_r² = U², τ_u,r =
//! d11 u_r − m22 v_r r_r (eq 50), τ_r,r = d33 r_r − (m11 − m22) u_r v_r (eq 52). It sideslips
//! by β = atan2(v_r, u_r), so its heading is its course minus β. The reference must be a turn
//! the vehicle can fly: [`TrackingController::start`] generates it on the controller's own
//! model; one generated elsewhere (the true plant, a planner) can be set in
//! [`TrackingController::reference`]. The feedforward τ_u,r, τ_r,r always comes from the
//! controller's model.
//!
//! # Damping from a vehicle with quadratic damping
//!
//! [`PlanarModel::linearised`] takes d_ii = d_lin,ii + d_quad,ii |ν_r,i|: the secant at the
//! reference's own steady velocities (solved together with eq 51), so the reference's forces are
//! the vehicle's drag there exactly; the errors then see at least this damping (the tangent is
//! d_lin + 2 d_quad |ν|).

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use super::heading::wrap_angle;
use crate::model::VehicleModel;
use crate::model::vehicle::Hydrodynamics;

/// The surge/sway/yaw model's constants (seed 003 eqs 36–37).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct TrackingModel {
    /// m11 = m − X_u̇ \[kg\].
    pub m11: f64,
    /// m22 = m − Y_v̇ \[kg\].
    pub m22: f64,
    /// m33 = I_z − N_ṙ \[kg·m²\].
    pub m33: f64,
    /// Surge damping d11 [N·s/m].
    pub d11: f64,
    /// Sway damping d22 [N·s/m].
    pub d22: f64,
    /// Yaw damping d33 [N·m·s/rad].
    pub d33: f64,
}

impl TrackingModel {
    /// The model with each constant multiplied by its factor (m11, m22, m33, d11, d22, d33).
    pub fn scaled(&self, f: [f64; 6]) -> Self {
        Self {
            m11: self.m11 * f[0],
            m22: self.m22 * f[1],
            m33: self.m33 * f[2],
            d11: self.d11 * f[3],
            d22: self.d22 * f[4],
            d33: self.d33 * f[5],
        }
    }

    /// ν̇ = (u̇, v̇, ṙ) of seed 003 eqs 33–35 (corrected) at ν = (u, v, r) under (τ_u, τ_r).
    pub fn acceleration(&self, (u, v, r): (f64, f64, f64), (tau_u, tau_r): (f64, f64)) -> [f64; 3] {
        [
            (self.m22 * v * r - self.d11 * u + tau_u) / self.m11, // eq 33
            (-self.m11 * u * r - self.d22 * v) / self.m22,        // eq 34 corrected
            ((self.m11 - self.m22) * u * v - self.d33 * r + tau_r) / self.m33, // eq 35 corrected
        ]
    }
}

/// A vehicle's horizontal-plane mass and damping: the diagonal of M = M_RB + M_A and of the
/// linear and quadratic damping, in surge, sway and yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarModel {
    /// M₁₁, M₂₂, M₆₆ [kg, kg, kg·m²].
    pub mass: [f64; 3],
    /// Linear damping in surge, sway, yaw [N·s/m, N·s/m, N·m·s/rad].
    pub linear: [f64; 3],
    /// Quadratic damping in surge, sway, yaw [N·s²/m², N·s²/m², N·m·s²/rad²].
    pub quadratic: [f64; 3],
}

impl PlanarModel {
    /// The vehicle's; an error for a vehicle not described by the `Physical` (Fossen matrix)
    /// model, whose damping is not diagonal terms.
    pub fn of_vehicle(vehicle: &VehicleModel) -> Result<Self, String> {
        let Hydrodynamics::Physical(p) = &vehicle.hydrodynamics else {
            return Err(format!(
                "the tracking law needs a vehicle with `Physical` hydrodynamics (linear and quadratic damping); `{}` has another model",
                vehicle.spec.name
            ));
        };
        let m = vehicle.m_rb + vehicle.m_a;
        Ok(Self {
            mass: [m[(0, 0)], m[(1, 1)], m[(5, 5)]],
            linear: [
                p.linear_damping[0],
                p.linear_damping[1],
                p.linear_damping[5],
            ],
            quadratic: [
                p.quadratic_damping[0],
                p.quadratic_damping[1],
                p.quadratic_damping[5],
            ],
        })
    }

    /// The linear model of the circle's steady turn: d_ii the secant of the damping at the
    /// reference's velocities, v_r solved from eq 51 with it (by bisection on v ∈ [−U, U]).
    pub fn linearised(&self, circle: &Circle) -> TrackingModel {
        let [m11, m22, m33] = self.mass;
        let (u_speed, r) = (circle.speed, circle.yaw_rate());
        let damping = |k: usize, x: f64| self.linear[k] + self.quadratic[k] * x.abs();
        // f(v) = m11 u r + d22(v) v, u = √(U² − v²); f is monotonic in v on the side it changes sign
        let f = |v: f64| m11 * (u_speed * u_speed - v * v).max(0.0).sqrt() * r + damping(1, v) * v;
        let (mut lo, mut hi) = if r > 0.0 {
            (-u_speed, 0.0)
        } else {
            (0.0, u_speed)
        };
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) > 0.0) == (f(hi) > 0.0) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let v = 0.5 * (lo + hi);
        let u = (u_speed * u_speed - v * v).max(0.0).sqrt();
        TrackingModel {
            m11,
            m22,
            m33,
            d11: damping(0, u),
            d22: damping(1, v),
            d33: damping(2, r),
        }
    }
}

/// A circle to follow in the horizontal plane.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Circle {
    /// Centre, north \[m\].
    pub north: f64,
    /// Centre, east \[m\].
    pub east: f64,
    /// Radius R \[m\] (> 0).
    pub radius: f64,
    /// Speed along it U \[m/s\] (> 0).
    pub speed: f64,
    /// Clockwise seen from above (turning to starboard, r > 0); otherwise anticlockwise.
    #[serde(default = "yes")]
    pub clockwise: bool,
}

fn yes() -> bool {
    true
}

impl Circle {
    /// The reference's yaw rate r_r = ±U/R \[rad/s\].
    pub fn yaw_rate(&self) -> f64 {
        let s = if self.clockwise { 1.0 } else { -1.0 };
        s * self.speed / self.radius
    }

    /// Checks radius and speed; (field, message) relative to the circle.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [("north", self.north), ("east", self.east)] {
            if !v.is_finite() {
                return Err((name.into(), format!("{v} is not a finite number")));
            }
        }
        for (name, v, unit) in [("radius", self.radius, "m"), ("speed", self.speed, "m/s")] {
            if !(v.is_finite() && v > 0.0) {
                return Err((name.into(), format!("{v} {unit}: must be finite and > 0")));
            }
        }
        Ok(())
    }
}

/// The tracking law's gains (seed 003 eqs 63, 70).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackingGains {
    /// Yaw-rate error gain k1 [N·m·s/rad] (> −d33).
    pub k1: f64,
    /// Heading error gain k2 [N·m/rad] (> 0).
    pub k2: f64,
    /// Surge-speed error gain k3 [N·s/m] (> d22 − d11).
    pub k3: f64,
    /// Along-track error gain k5 [N/m] (0 < k5 < d22 k6 / m11).
    pub k5: f64,
    /// Cross-track error gain k6 [N·s/m] (> 0), times r_r \[rad/s\].
    pub k6: f64,
}

impl TrackingGains {
    /// Checks what holds whatever the model: finite, k2, k5, k6 > 0; (field, message).
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [("k1", self.k1), ("k3", self.k3)] {
            if !v.is_finite() {
                return Err((name.into(), format!("{v} is not a finite number")));
            }
        }
        for (name, v) in [("k2", self.k2), ("k5", self.k5), ("k6", self.k6)] {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    name.into(),
                    format!("{v}: seed 003's conditions (eqs 63, 70) need {name} > 0"),
                ));
            }
        }
        Ok(())
    }

    /// Checks the conditions that depend on the model (eqs 63, 70 corrected); (field, message).
    pub fn check_against(&self, m: &TrackingModel) -> Result<(), (String, String)> {
        self.validate()?;
        if self.k1 <= -m.d33 {
            return Err((
                "k1".into(),
                format!("{}: must exceed −d33 = {} (eq 63)", self.k1, -m.d33),
            ));
        }
        if self.k3 <= m.d22 - m.d11 {
            return Err((
                "k3".into(),
                format!(
                    "{}: must exceed d22 − d11 = {} N·s/m (eq 70)",
                    self.k3,
                    m.d22 - m.d11
                ),
            ));
        }
        let k5_max = m.d22 * self.k6 / m.m11;
        if self.k5 >= k5_max {
            return Err((
                "k5".into(),
                format!(
                    "{}: must be below d22 k6 / m11 = {k5_max} N/m (eq 70, d22 = {} N·s/m)",
                    self.k5, m.d22
                ),
            ));
        }
        Ok(())
    }

    /// k4 = k6 m22 (k3 + k6 + d11 − d22) / (d22 k6 − m11 k5) \[kg\] (eq 70 corrected).
    pub fn k4(&self, m: &TrackingModel) -> f64 {
        self.k6 * m.m22 * (self.k3 + self.k6 + m.d11 - m.d22) / (m.d22 * self.k6 - m.m11 * self.k5)
    }
}

/// The virtual vehicle on the circle in its steady turn (eqs 47–52).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleReference {
    /// The circle.
    pub circle: Circle,
    /// Its body velocities u_r, v_r \[m/s\], r_r \[rad/s\].
    pub nu: (f64, f64, f64),
    /// Course at t = 0 \[rad\].
    pub course0: f64,
}

impl CircleReference {
    /// The reference for `circle` on the model, starting where the ray from the centre through
    /// (x0, y0) \[m\] meets the circle.
    pub fn new(circle: Circle, m: &TrackingModel, (x0, y0): (f64, f64)) -> Self {
        let r = circle.yaw_rate();
        // eq 51 steady: v_r = −m11 u_r r_r / d22, with u_r² + v_r² = U²
        let slip = -m.m11 * r / m.d22;
        let u = circle.speed / (1.0 + slip * slip).sqrt();
        let v = slip * u;
        let side = if circle.clockwise { 1.0 } else { -1.0 };
        let bearing = (y0 - circle.east).atan2(x0 - circle.north);
        Self {
            circle,
            nu: (u, v, r),
            course0: bearing + side * FRAC_PI_2,
        }
    }

    /// Its pose (x_r, y_r \[m\], ψ_r \[rad\]) at time t \[s\] since it started.
    pub fn pose(&self, t: f64) -> (f64, f64, f64) {
        let c = &self.circle;
        let (u, v, r) = self.nu;
        let side = if c.clockwise { 1.0 } else { -1.0 };
        let course = self.course0 + r * t;
        let around = course - side * FRAC_PI_2;
        (
            c.north + c.radius * around.cos(),
            c.east + c.radius * around.sin(),
            wrap_angle(course - v.atan2(u)),
        )
    }
}

/// What the law asks for and the errors it sees, in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingCommand {
    /// Surge force τ_u \[N\].
    pub tau_u: f64,
    /// Yaw moment τ_r \[N·m\].
    pub tau_r: f64,
    /// Body-frame errors x_e, y_e \[m\], ψ_e \[rad\] (eqs 41–43).
    pub error: (f64, f64, f64),
    /// Distance from the circle, + outside \[m\].
    pub radial_error: f64,
}

/// The tracking law with its reference clock.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingController {
    /// The gains.
    pub gains: TrackingGains,
    /// The model it was designed on.
    pub model: TrackingModel,
    /// The reference, once started.
    pub reference: Option<CircleReference>,
    /// Time since the reference started \[s\].
    pub t: f64,
}

impl TrackingController {
    /// A controller that has not started its reference.
    pub fn new(gains: TrackingGains, model: TrackingModel) -> Self {
        Self {
            gains,
            model,
            reference: None,
            t: 0.0,
        }
    }

    /// Starts (or restarts) the reference on `circle` from position (x, y) \[m\].
    pub fn start(&mut self, circle: Circle, position: (f64, f64)) {
        self.reference = Some(CircleReference::new(circle, &self.model, position));
        self.t = 0.0;
    }

    /// One step of length `dt` \[s\] from η = (x, y, ψ) [m, rad] and ν = (u, v, r) [m/s, rad/s]
    /// (over ground); starts the reference on `circle` if it has none or another circle.
    pub fn update(
        &mut self,
        circle: Circle,
        (x, y, psi): (f64, f64, f64),
        (u, v, r): (f64, f64, f64),
        dt: f64,
    ) -> TrackingCommand {
        if self.reference.is_none_or(|s| s.circle != circle) {
            self.start(circle, (x, y));
        }
        let reference = self.reference.expect("started above");
        let (x_r, y_r, psi_r) = reference.pose(self.t);
        self.t += dt;
        let (sin, cos) = psi.sin_cos();
        let (dx, dy) = (x - x_r, y - y_r);
        let x_e = cos * dx + sin * dy; // eq 41
        let y_e = -sin * dx + cos * dy; // eq 42
        let psi_e = wrap_angle(psi - psi_r); // eq 43
        let (u_r, v_r, r_r) = reference.nu;
        let (u_e, v_e, r_e) = (u - u_r, v - v_r, r - r_r); // eqs 44–46
        let (g, m) = (&self.gains, &self.model);
        let tau_ur = m.d11 * u_r - m.m22 * v_r * r_r; // eq 50 steady
        let tau_rr = m.d33 * r_r - (m.m11 - m.m22) * u_r * v_r; // eq 52 steady
        // eq 63 (corrected)
        let tau_r = tau_rr - (m.m11 - m.m22) * (u * v - u_r * v_r) - g.k1 * r_e - g.k2 * psi_e;
        // eq 70 (k4 corrected)
        let tau_u = tau_ur - g.k3 * u_e + g.k4(m) * r_r * v_e - g.k5 * x_e + g.k6 * r_r * y_e;
        let c = &reference.circle;
        TrackingCommand {
            tau_u,
            tau_r,
            error: (x_e, y_e, psi_e),
            radial_error: (x - c.north).hypot(y - c.east) - c.radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sensors::noise::Gaussian;

    /// The X4-AUV sphere's horizontal model (`assets/vehicles/x4_auv_sphere.ron`: m = 14.56 kg,
    /// X_u̇ = Y_v̇ = −7.28 kg, I_z = 0.131 kg·m², damping quadratic 17.1 N·s²/m², 0.13 N·m·s²
    /// and linear 0.05 N·m·s in yaw).
    fn x4() -> PlanarModel {
        PlanarModel {
            mass: [21.84192292, 21.84192292, 0.1310515375],
            linear: [0.0, 0.0, 0.05],
            quadratic: [17.10950629, 17.10950629, 0.13],
        }
    }

    fn circle() -> Circle {
        Circle {
            north: 0.0,
            east: 0.0,
            radius: 3.0,
            speed: 0.3,
            clockwise: true,
        }
    }

    fn gains() -> TrackingGains {
        TrackingGains {
            k1: 1.4,
            k2: 5.0,
            k3: 20.0,
            k5: 1.0,
            k6: 20.0,
        }
    }

    /// The plant of eqs 30–35 (corrected), in water moving at (V_N, V_E) \[m/s\]: the dynamics
    /// act on the velocity through the water ν_r = ν − Rᵀ(ψ) V (Fossen 2011 §8.3 for an
    /// irrotational constant current), the kinematics on ν over ground.
    struct Plant {
        model: TrackingModel,
        current: (f64, f64),
        eta: [f64; 3],
        nu_r: [f64; 3],
    }

    impl Plant {
        fn ground(&self, eta: &[f64; 3], nu_r: &[f64; 3]) -> (f64, f64, f64) {
            let (s, c) = eta[2].sin_cos();
            let (vn, ve) = self.current;
            (
                nu_r[0] + c * vn + s * ve,
                nu_r[1] - s * vn + c * ve,
                nu_r[2],
            )
        }

        fn derivative(&self, eta: &[f64; 3], nu_r: &[f64; 3], tau: (f64, f64)) -> [f64; 6] {
            let (u, v, r) = self.ground(eta, nu_r);
            let (s, c) = eta[2].sin_cos();
            let a = self.model.acceleration((nu_r[0], nu_r[1], nu_r[2]), tau);
            [u * c - v * s, u * s + v * c, r, a[0], a[1], a[2]]
        }

        /// One RK4 step of `h` \[s\] with τ held.
        fn step(&mut self, tau: (f64, f64), h: f64) {
            let add = |k: &[f64; 6], f: f64| {
                let mut e = self.eta;
                let mut n = self.nu_r;
                for i in 0..3 {
                    e[i] += f * k[i];
                    n[i] += f * k[i + 3];
                }
                (e, n)
            };
            let k1 = self.derivative(&self.eta, &self.nu_r, tau);
            let (e, n) = add(&k1, h / 2.0);
            let k2 = self.derivative(&e, &n, tau);
            let (e, n) = add(&k2, h / 2.0);
            let k3 = self.derivative(&e, &n, tau);
            let (e, n) = add(&k3, h);
            let k4 = self.derivative(&e, &n, tau);
            for i in 0..6 {
                let d = h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                if i < 3 {
                    self.eta[i] += d;
                } else {
                    self.nu_r[i - 3] += d;
                }
            }
        }
    }

    /// The largest |x_e|, |y_e|, |ψ_e| and |radial error| over [t_from, t_end], and the last time
    /// the position error exceeded `tol` \[m\].
    struct Run {
        max: [f64; 4],
        last_out: f64,
    }

    /// Runs the closed loop for `seconds`: the controller on `controller_model`, the plant on
    /// `plant_model`, from 1 m outside the circle and 30° off; noise σ on (x, y) \[m\], ψ \[rad\], ν.
    fn run(
        plant_model: TrackingModel,
        controller_model: TrackingModel,
        current: (f64, f64),
        noise: f64,
        seconds: f64,
        t_from: f64,
        tol: f64,
    ) -> Run {
        let h = 0.01;
        let mut plant = Plant {
            model: plant_model,
            current,
            eta: [0.0, -4.0, 30f64.to_radians()],
            nu_r: [0.0, 0.0, 0.0],
        };
        // the reference: a steady turn the plant can fly; the law on the controller's model
        let mut ctl = TrackingController::new(gains(), controller_model);
        let start = (plant.eta[0], plant.eta[1]);
        ctl.reference = Some(CircleReference::new(circle(), &plant_model, start));
        let mut rng = Gaussian::new(3);
        let mut out = Run {
            max: [0.0; 4],
            last_out: 0.0,
        };
        let n = (seconds / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            let (u, v, r) = plant.ground(&plant.eta, &plant.nu_r);
            let mut noisy = |x: f64, s: f64| x + s * noise * rng.sample();
            let eta = (
                noisy(plant.eta[0], 1.0),
                noisy(plant.eta[1], 1.0),
                noisy(plant.eta[2], 0.1),
            );
            let nu = (noisy(u, 0.1), noisy(v, 0.1), noisy(r, 0.1));
            let cmd = ctl.update(circle(), eta, nu, h);
            // the errors of the truth, against the same reference
            let (x_r, y_r, psi_r) = ctl.reference.expect("started").pose(ctl.t - h);
            let [x, y, psi] = plant.eta;
            let (s, c) = psi.sin_cos();
            let e = [
                c * (x - x_r) + s * (y - y_r),
                -s * (x - x_r) + c * (y - y_r),
                wrap_angle(psi - psi_r),
                x.hypot(y) - circle().radius,
            ];
            if (x - x_r).hypot(y - y_r) > tol {
                out.last_out = t;
            }
            if t >= t_from {
                for (m, e) in out.max.iter_mut().zip(e) {
                    *m = m.max(e.abs());
                }
            }
            plant.step((cmd.tau_u, cmd.tau_r), h);
        }
        out
    }

    #[test]
    fn the_linearised_model_puts_the_reference_in_a_steady_turn_of_the_vehicle() {
        let c = circle();
        let m = x4().linearised(&c);
        let reference = CircleReference::new(c, &m, (0.0, -4.0));
        let (u, v, r) = reference.nu;
        assert!(((u * u + v * v).sqrt() - 0.3).abs() < 1e-12 && (r - 0.1).abs() < 1e-15);
        // the quadratic damping at the reference's sway speed balances the centripetal term
        let sway = -21.84192292 * u * r - 17.10950629 * v.abs() * v;
        assert!(sway.abs() < 1e-9, "sway balance {sway} N");
        // r > 0 turns to starboard, so the centre is to starboard: v < 0 slips to port, outwards
        assert!(v < 0.0, "slips to port, out of the starboard turn: {v}");
        // it starts on the circle, on the ray through the start, heading along it
        let (x, y, psi) = reference.pose(0.0);
        assert!(x.abs() < 1e-12 && (y + 3.0).abs() < 1e-12, "({x}, {y})");
        let course = psi + v.atan2(u);
        assert!(course.abs() < 1e-12, "heading north plus slip: {course}");
        println!("X4 on R = 3 m at 0.3 m/s: {m:?}; u_r {u:.4}, v_r {v:.4} m/s");
    }

    #[test]
    fn the_seed_conditions_hold_for_the_test_gains_and_fail_clearly() {
        let m = x4().linearised(&circle());
        gains().check_against(&m).expect("conditions");
        assert!(gains().k4(&m) > m.m22 * gains().k6 / m.d22, "P > 0");
        let mut g = gains();
        g.k5 = 10.0;
        let (field, msg) = g.check_against(&m).expect_err("k5 too high");
        assert!(field == "k5" && msg.contains("d22 k6 / m11"), "{msg}");
        g = gains();
        g.k6 = -1.0;
        assert_eq!(g.validate().expect_err("k6 < 0").0, "k6");
        g = gains();
        g.k3 = -5.0;
        assert_eq!(g.check_against(&m).expect_err("k3").0, "k3");
    }

    /// With ψ_e = r_e = 0, the closed loop ξ̇ = (A0 + r_r A1) ξ of (x_e, y_e, u_e, v_e) is
    /// Hurwitz for every r_r ≠ 0 tried, and only marginally stable at r_r = 0 (no y_e feedback
    /// on a straight line): the Lyapunov argument of the module docs, checked by the spectrum.
    #[test]
    fn the_position_error_dynamics_need_a_turning_reference() {
        let m = x4().linearised(&circle());
        let g = gains();
        let k4 = g.k4(&m);
        let spectral_abscissa = |r: f64| {
            let a = nalgebra::Matrix4::new(
                0.0,
                r,
                1.0,
                0.0,
                -r,
                0.0,
                0.0,
                1.0,
                -g.k5 / m.m11,
                g.k6 * r / m.m11,
                -(m.d11 + g.k3) / m.m11,
                (m.m22 + k4) * r / m.m11,
                0.0,
                0.0,
                -m.m11 * r / m.m22,
                -m.d22 / m.m22,
            );
            a.complex_eigenvalues()
                .iter()
                .map(|l| l.re)
                .fold(f64::MIN, f64::max)
        };
        for r in [-0.5, -0.1, -0.01, 0.01, 0.1, 0.5] {
            assert!(
                spectral_abscissa(r) < -1e-6,
                "r_r = {r}: {}",
                spectral_abscissa(r)
            );
        }
        assert!(spectral_abscissa(0.0).abs() < 1e-12);
    }

    /// The nominal case: controller and plant on the same linear model; from 1 m outside the
    /// circle and 30° off, (x_e, y_e, ψ_e) → 0.
    #[test]
    fn the_errors_converge_on_the_nominal_model() {
        let m = x4().linearised(&circle());
        let r = run(m, m, (0.0, 0.0), 0.0, 400.0, 300.0, 0.05);
        println!(
            "nominal: from 300 s max |x_e| {:.2e} m, |y_e| {:.2e} m, |ψ_e| {:.2e} rad, radial {:.2e} m; within 5 cm of the reference from {:.1} s",
            r.max[0], r.max[1], r.max[2], r.max[3], r.last_out
        );
        assert!(
            r.max[0] < 1e-4 && r.max[1] < 1e-4 && r.max[2] < 1e-4,
            "{:?}",
            r.max
        );
        assert!(r.last_out < 30.0, "within 5 cm from {} s", r.last_out);
    }

    /// The largest errors over every ±20 % combination of three of the controller's constants
    /// (`first` = 0: m11, m22, m33; 3: d11, d22, d33), the others exact.
    fn worst_of_combinations(plant: TrackingModel, first: usize) -> [f64; 4] {
        let mut worst = [0.0f64; 4];
        for bits in 0..8 {
            let mut f = [1.0; 6];
            for i in 0..3 {
                f[first + i] = if bits >> i & 1 == 1 { 1.2 } else { 0.8 };
            }
            let r = run(plant, plant.scaled(f), (0.0, 0.0), 0.0, 400.0, 300.0, 0.3);
            println!(
                "model × {f:?}: max |x_e|, |y_e|, |ψ_e|, radial from 300 s: {:.3?}",
                r.max
            );
            for (w, m) in worst.iter_mut().zip(r.max) {
                *w = w.max(m);
            }
        }
        worst
    }

    /// The seed's robustness claims, the reference a turn the plant can fly and the law on a
    /// model off by ±20 %: in the masses, the radial error stays under 10 cm and ψ_e within the
    /// bound the m11 − m22 error sets; in the damping, under 10 cm too (the seed: damping
    /// errors "seem to affect the control law"); a current of 0.05 m/s leaves a bounded
    /// periodic error; noise (σ = 1 cm on position, 1 mrad on ψ, 1 mm/s on ν) a small one.
    #[test]
    fn the_errors_stay_small_with_model_errors_current_and_noise() {
        let plant = x4().linearised(&circle());
        let masses = worst_of_combinations(plant, 0);
        println!("masses ±20 %: worst {masses:.3?}");
        // a wrong m11 − m22 (±0.4 m11 at worst) puts a yaw moment (m11 − m22)(u v − u_r v_r) ≈
        // Δ u_r v_r into τ_r that k2 ψ_e must balance: ψ_e ≈ 0.4 m11 |u_r v_r| / k2
        let (u_r, v_r, _) = CircleReference::new(circle(), &plant, (0.0, -4.0)).nu;
        let psi_bound = 0.4 * plant.m11 * (u_r * v_r).abs() / gains().k2;
        println!("ψ_e bound from the m11 − m22 error: {psi_bound:.4} rad");
        assert!(
            masses[3] < 0.1 && masses[2] < 1.1 * psi_bound,
            "masses ±20 %: {masses:?}"
        );
        let damping = worst_of_combinations(plant, 3);
        println!("damping ±20 %: worst {damping:.3?}");
        assert!(damping[3] < 0.1, "damping ±20 %: {damping:?}");
        // a current is a disturbance at the circle's frequency (the water speed the vehicle
        // needs changes round the circle by ±|V|); without integral action (eq 73's k8) it
        // leaves a periodic error, bounded and not growing
        let early = run(plant, plant, (0.05, 0.0), 0.0, 300.0, 200.0, 0.3);
        let r = run(plant, plant, (0.05, 0.0), 0.0, 400.0, 300.0, 0.3);
        println!(
            "current 0.05 m/s north: 200–300 s {:.3?}, 300–400 s {:.3?}",
            early.max, r.max
        );
        assert!(
            r.max[3] < 1.0 && r.max[3] < 1.01 * early.max[3],
            "current: {:?}",
            r.max
        );
        let r = run(plant, plant, (0.0, 0.0), 0.01, 400.0, 300.0, 0.3);
        println!("noise: {:.3?}", r.max);
        assert!(r.max[3] < 0.05 && r.max[2] < 0.05, "noise: {:?}", r.max);
    }
}
