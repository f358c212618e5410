//! A propeller or thruster driven by its shaft speed (Fossen 2011 ch. 9.1):
//!
//! - thrust `T = ρ D⁴ K_T(J) |n| n` with `K_T(J) = K_T0 + α J`, `J = V_a / (n D)`, which is
//!   `T = ρ D⁴ K_T0 |n| n + α ρ D³ V_a |n|` (Fossen 2011 eq. 9.6–9.7; smooth through n = 0);
//!   `K_T0` has separate values for n > 0 and n < 0 (an ROV thruster pushes less astern);
//!   `V_a = (1 − w) V` is the inflow along the thrust axis at the thruster, V from ν_r and the
//!   rotation, w the wake fraction; α = 0 (the default) gives the bollard-pull law;
//! - reaction torque on the vehicle `Q = ρ D⁵ K_Q |n| n` about the thrust axis (K_Q carries its
//!   sign: a right-handed propeller turning forward rolls the hull the other way);
//! - `τ = [T d; r × T d + Q d]` at position r with thrust direction d (the configuration
//!   matrix column `[d; r × d]` of seed 003 eq. 25–27 and Fossen 2011 eq. 12.3, times T);
//! - the shaft speed follows its command through the [`Response`] (motor lag, slew rate) and
//!   saturates at the channel's range.

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::ActuatorKind;
use super::response::Response;
use super::{
    Actuator, ActuatorContext, ChannelSpec, VehicleScale, check_range, position_within, spec_error,
    unit_vector,
};
use crate::model::math::{ang, lin, stack};
use crate::model::spec_error::SpecError;

/// A thruster as its file describes it: `Thruster(name: "propeller", ...)`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSpec {
    /// Name; also its command channel (shaft speed n \[rev/s\]).
    pub name: String,
    /// Where it acts, body axes about the origin \[m\].
    pub position: [f64; 3],
    /// Direction of its thrust for n > 0, body axes (normalised when loaded).
    pub direction: [f64; 3],
    /// Propeller diameter D \[m\].
    pub diameter: f64,
    /// Thrust coefficient K_T0 for n > 0 \[-\].
    pub thrust_coefficient: f64,
    /// Thrust coefficient for n < 0 \[-\] (positive; thrust is then along −d); default: as
    /// forward.
    #[serde(default)]
    pub reverse_thrust_coefficient: Option<f64>,
    /// Torque coefficient K_Q \[-\] of the reaction torque on the vehicle about d for n > 0.
    #[serde(default)]
    pub torque_coefficient: f64,
    /// The same for n < 0 \[-\]; default: as forward.
    #[serde(default)]
    pub reverse_torque_coefficient: Option<f64>,
    /// Slope α of a linear K_T(J) = K_T0 + α J \[-\] (≤ 0; 0 = thrust independent of the inflow).
    #[serde(default)]
    pub advance_coefficient: f64,
    /// Wake fraction w, V_a = (1 − w) V \[-\], in [0, 1).
    #[serde(default)]
    pub wake_fraction: f64,
    /// Range of the shaft-speed command (low, high) \[rev/s\]; low ≥ 0 means it cannot reverse.
    pub speed_range: (f64, f64),
    /// Shaft speed at the start of a run \[rev/s\].
    #[serde(default)]
    pub initial_speed: f64,
    /// How the shaft speed follows its command: lag T \[s\] and slew rate \[rev/s²\].
    #[serde(default)]
    pub response: Response,
}

/// A propeller or thruster, written `Thruster(…)` in a vehicle file.
impl ActuatorKind for ThrusterSpec {
    const NAME: &'static str = "Thruster";
    const KIND: &'static str = "thruster";
    fn build(
        &self,
        field: &str,
        scale: &super::VehicleScale,
    ) -> Result<std::sync::Arc<dyn Actuator>, SpecError> {
        Ok(std::sync::Arc::new(Thruster::new(self, field, scale)?))
    }
}

/// A checked thruster.
#[derive(Clone, Debug, PartialEq)]
pub struct Thruster {
    /// What the file said.
    pub spec: ThrusterSpec,
    /// Position r \[m\].
    pub position: Vector3<f64>,
    /// Unit thrust direction d.
    pub direction: Vector3<f64>,
}

fn check_coefficient(field: &str, v: f64, strictly: bool) -> Result<(), SpecError> {
    if !v.is_finite() || v < 0.0 || (strictly && v == 0.0) {
        return Err(spec_error(
            field,
            format!(
                "{v}: must be finite and {} (the sign is given by the shaft's direction)",
                if strictly { "positive" } else { "≥ 0" }
            ),
        ));
    }
    Ok(())
}

impl Thruster {
    /// Checks a spec; `field` is its place in the file.
    pub fn new(spec: &ThrusterSpec, field: &str, scale: &VehicleScale) -> Result<Self, SpecError> {
        let position = position_within(
            &format!("{field}.position"),
            spec.position,
            2.0 * scale.length,
            "twice the vehicle's length",
        )?;
        let direction = unit_vector(&format!("{field}.direction"), spec.direction)?;
        let d = spec.diameter;
        if !(d.is_finite() && d > 0.0 && d <= scale.length) {
            return Err(spec_error(
                format!("{field}.diameter"),
                format!(
                    "{d} m: must be positive and no larger than the vehicle ({} m)",
                    scale.length
                ),
            ));
        }
        check_coefficient(
            &format!("{field}.thrust_coefficient"),
            spec.thrust_coefficient,
            true,
        )?;
        if let Some(k) = spec.reverse_thrust_coefficient {
            check_coefficient(&format!("{field}.reverse_thrust_coefficient"), k, false)?;
        }
        for (name, v) in [
            ("torque_coefficient", Some(spec.torque_coefficient)),
            (
                "reverse_torque_coefficient",
                spec.reverse_torque_coefficient,
            ),
            ("advance_coefficient", Some(spec.advance_coefficient)),
        ] {
            if let Some(v) = v
                && !v.is_finite()
            {
                return Err(spec_error(
                    format!("{field}.{name}"),
                    format!("{v} is not a finite number"),
                ));
            }
        }
        if spec.advance_coefficient > 0.0 {
            return Err(spec_error(
                format!("{field}.advance_coefficient"),
                format!(
                    "{}: K_T falls with the advance ratio, so the slope must be ≤ 0",
                    spec.advance_coefficient
                ),
            ));
        }
        if !(spec.wake_fraction.is_finite() && (0.0..1.0).contains(&spec.wake_fraction)) {
            return Err(spec_error(
                format!("{field}.wake_fraction"),
                format!("{}: must be in [0, 1)", spec.wake_fraction),
            ));
        }
        check_range(&format!("{field}.speed_range"), spec.speed_range, "rev/s")?;
        let (lo, hi) = spec.speed_range;
        if !(lo..=hi).contains(&spec.initial_speed) {
            return Err(spec_error(
                format!("{field}.initial_speed"),
                format!(
                    "{} rev/s is outside the speed range ({lo}, {hi})",
                    spec.initial_speed
                ),
            ));
        }
        spec.response.validate(&format!("{field}.response"))?;
        Ok(Self {
            spec: spec.clone(),
            position,
            direction,
        })
    }

    /// K_T0 for shaft speed n \[-\].
    fn k_t(&self, n: f64) -> f64 {
        match self.spec.reverse_thrust_coefficient {
            Some(k) if n < 0.0 => k,
            _ => self.spec.thrust_coefficient,
        }
    }

    /// K_Q for shaft speed n \[-\].
    fn k_q(&self, n: f64) -> f64 {
        match self.spec.reverse_torque_coefficient {
            Some(k) if n < 0.0 => k,
            _ => self.spec.torque_coefficient,
        }
    }

    /// Inflow speed along the thrust axis at the thruster, `V_a = (1 − w) d·(v_r + ω × r)`
    /// \[m/s\].
    pub fn advance_speed(&self, nu_r: &Vector6<f64>) -> f64 {
        let v = lin(nu_r) + ang(nu_r).cross(&self.position);
        (1.0 - self.spec.wake_fraction) * self.direction.dot(&v)
    }

    /// Thrust T \[N\] along d at shaft speed n \[rev/s\], inflow V_a \[m/s\], density ρ \[kg/m³\].
    pub fn thrust(&self, n: f64, advance_speed: f64, density: f64) -> f64 {
        let d = self.spec.diameter;
        density * d.powi(4) * self.k_t(n) * n.abs() * n
            + self.spec.advance_coefficient * density * d.powi(3) * advance_speed * n.abs()
    }

    /// Reaction torque Q \[N·m\] on the vehicle about d at shaft speed n \[rev/s\].
    pub fn torque(&self, n: f64, density: f64) -> f64 {
        density * self.spec.diameter.powi(5) * self.k_q(n) * n.abs() * n
    }

    /// The bollard thrust range (at its speed limits, no inflow) \[N\].
    pub fn thrust_range(&self, density: f64) -> (f64, f64) {
        self.thrust_range_at(0.0, density)
    }

    /// The thrust range (least, most) at its speed limits with inflow V_a \[m/s\] \[N\] (the
    /// K_T(J) slope takes some thrust away under way; a strong inflow can make full speed ahead
    /// push less than stopped, so the two ends are ordered).
    pub fn thrust_range_at(&self, advance_speed: f64, density: f64) -> (f64, f64) {
        let (lo, hi) = self.spec.speed_range;
        let (a, b) = (
            self.thrust(lo, advance_speed, density),
            self.thrust(hi, advance_speed, density),
        );
        (a.min(b), a.max(b))
    }

    /// The shaft speed \[rev/s\] that gives thrust T \[N\] without inflow (the inverse of the
    /// bollard law; 0 where the direction has no thrust).
    pub fn speed_for_thrust(&self, thrust: f64, density: f64) -> f64 {
        self.speed_for_thrust_at(thrust, 0.0, density)
    }

    /// The shaft speed \[rev/s\] that gives thrust T \[N\] with inflow V_a \[m/s\]: the inverse
    /// of `T = ρ D⁴ K_T0 |n| n + α ρ D³ V_a |n|` (Fossen 2011 eq. 9.6–9.7), ahead (n ≥ 0) for
    /// T ≥ 0 and astern for T < 0, the root of `a n² + b n − T = 0` with a = ρD⁴K_T0, b = αρD³V_a
    /// (astern: n = −m, `a m² − b m + T = 0`); without inflow `√(T/a)`. 0 where the direction
    /// has no thrust.
    pub fn speed_for_thrust_at(&self, thrust: f64, advance_speed: f64, density: f64) -> f64 {
        let d = self.spec.diameter;
        let a = self.k_t(thrust) * density * d.powi(4);
        let b = self.spec.advance_coefficient * density * d.powi(3) * advance_speed;
        if a == 0.0 {
            // T = b |n|: any speed of the magnitude T/b, where that has b's sign
            return if b != 0.0 && thrust / b > 0.0 {
                thrust.signum() * thrust / b
            } else {
                0.0
            };
        }
        if b == 0.0 {
            return thrust.signum() * (thrust.abs() / a).sqrt();
        }
        // a n² + s b n = |T| with n ≥ 0 the speed's magnitude and s = ±1 its direction
        let s = if thrust < 0.0 { -1.0 } else { 1.0 };
        let root = (-s * b + (b * b + 4.0 * a * thrust.abs()).sqrt()) / (2.0 * a);
        s * root.max(0.0)
    }

    /// The column of the configuration matrix, `[d; r × d]` (seed 003 eq. 25).
    pub fn column(&self) -> Vector6<f64> {
        stack(&self.direction, &self.position.cross(&self.direction))
    }
}

impl Actuator for Thruster {
    fn kind(&self) -> &'static str {
        ThrusterSpec::KIND
    }
    fn name(&self) -> &str {
        &self.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        vec![ChannelSpec::new(
            &self.spec.name,
            self.spec.speed_range,
            "rev/s",
        )]
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["n"]
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![self.spec.initial_speed]
    }
    fn response(&self, _: usize) -> &Response {
        &self.spec.response
    }
    fn at_rest(&self, commands: &[f64], x: &[f64]) -> bool {
        super::responses_at_rest(commands, x)
    }
    fn tau(&self, x: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        let n = x[0];
        let rho = ctx.environment.density;
        let thrust = self.thrust(n, self.advance_speed(ctx.nu_r), rho);
        let q = self.torque(n, rho);
        // Fossen 2011 eq. 12.3: τ = [T d; r × T d] plus the reaction torque about d
        ctx.submerged * (thrust * self.column() + stack(&Vector3::zeros(), &(q * self.direction)))
    }
    fn output_names(&self) -> &'static [&'static str] {
        &["thrust", "torque"]
    }
    fn outputs(&self, x: &[f64], ctx: &ActuatorContext, out: &mut Vec<f64>) {
        let n = x[0];
        let rho = ctx.environment.density;
        out.extend([
            ctx.submerged * self.thrust(n, self.advance_speed(ctx.nu_r), rho),
            ctx.submerged * self.torque(n, rho),
        ]);
    }
    fn as_thruster(&self) -> Option<&Thruster> {
        Some(self)
    }
}
