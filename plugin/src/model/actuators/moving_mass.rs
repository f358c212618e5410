//! A moving mass (seed 002's x_G = ∓0.02 m in glider mode): an internal mass m_p sliding along
//! a body axis a between limits at a limited speed ([`Response::rate_limit`], m/s). At
//! position s it sits at r_0 + s·a, where r_0 is where the file's rigid body has it; so the
//! vehicle gains m_p at r_0 + s·a and loses it at r_0: r_G moves by m_p s a / m, the inertia by
//! the parallel-axis terms (Fossen 2011 eq. 3.37), and its weight's moment by
//! `(s a) × m_p g down`. In the static case the vehicle trims to
//! `θ = −atan(m_p Δx / (m z_G))` for a shift Δx along x (forward, Δx > 0: nose down, θ < 0,
//! with the centre of gravity below the centre of buoyancy, z_G > 0). The mass's own motion
//! relative to the hull acts on it too ([`part_motion`](Actuator::part_motion), with
//! [`super::internal_motion`]): `−m_p [δa; r × δa]` with `δa = s̈ a + 2 ω × ṡ a`, so a
//! neutral hull at rest recoils by `Δx = −m_p Δs / (m + m_A)` when its battery slides Δs
//! forward, and total momentum (hull, battery, entrained water) is kept.

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::ActuatorKind;
use super::response::Response;
use super::{
    Actuator, ActuatorContext, ChannelSpec, PartMotion, PointMass, VehicleScale, check_range,
    position_within, spec_error, unit_vector,
};
use crate::model::math::stack;
use crate::model::spec_error::SpecError;

/// A moving mass as its file describes it: `MovingMass(name: "trim_mass", mass: 2.0, ...)`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MovingMassSpec {
    /// Name; also its command channel (position s \[m\]).
    pub name: String,
    /// The sliding mass m_p \[kg\] (part of the file's rigid body).
    pub mass: f64,
    /// Where the file's rigid body has it (s = 0), body axes about the origin \[m\].
    pub position: [f64; 3],
    /// The axis it slides along, body axes (normalised when loaded).
    pub axis: [f64; 3],
    /// Range of its position (low, high) along the axis \[m\].
    pub range: (f64, f64),
    /// Position at the start of a run \[m\].
    #[serde(default)]
    pub initial_position: f64,
    /// How it follows its command: its speed as `rate_limit` \[m/s\].
    #[serde(default)]
    pub response: Response,
}

/// A sliding internal mass, written `MovingMass(…)` in a vehicle file.
impl ActuatorKind for MovingMassSpec {
    const NAME: &'static str = "MovingMass";
    const KIND: &'static str = "moving mass";
    fn build(
        &self,
        field: &str,
        scale: &super::VehicleScale,
    ) -> Result<std::sync::Arc<dyn Actuator>, SpecError> {
        Ok(std::sync::Arc::new(MovingMass::new(self, field, scale)?))
    }
}

/// A checked moving mass.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingMass {
    /// What the file said.
    pub spec: MovingMassSpec,
    /// r_0 \[m\].
    pub position: Vector3<f64>,
    /// Unit axis a.
    pub axis: Vector3<f64>,
}

impl MovingMass {
    /// Checks a spec; `field` is its place in the file.
    pub fn new(
        spec: &MovingMassSpec,
        field: &str,
        scale: &VehicleScale,
    ) -> Result<Self, SpecError> {
        if !(spec.mass.is_finite() && spec.mass > 0.0) {
            return Err(spec_error(
                format!("{field}.mass"),
                format!("{} kg: must be positive", spec.mass),
            ));
        }
        let half = 0.5 * scale.length;
        let position = position_within(
            &format!("{field}.position"),
            spec.position,
            half,
            "half the vehicle's length",
        )?;
        let axis = unit_vector(&format!("{field}.axis"), spec.axis)?;
        let range_field = format!("{field}.range");
        check_range(&range_field, spec.range, "m")?;
        let (lo, hi) = spec.range;
        for end in [lo, hi] {
            let r = position + end * axis;
            if r.norm() > half {
                return Err(spec_error(
                    range_field.clone(),
                    format!(
                        "at {end} m the mass would be {:.3} m from the origin, outside the hull",
                        r.norm()
                    ),
                ));
            }
        }
        if !(lo..=hi).contains(&spec.initial_position) {
            return Err(spec_error(
                format!("{field}.initial_position"),
                format!(
                    "{} m is outside the range ({lo}, {hi})",
                    spec.initial_position
                ),
            ));
        }
        spec.response.validate(&format!("{field}.response"))?;
        Ok(Self {
            spec: spec.clone(),
            position,
            axis,
        })
    }
}

impl Actuator for MovingMass {
    fn kind(&self) -> &'static str {
        MovingMassSpec::KIND
    }
    fn name(&self) -> &str {
        &self.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        vec![ChannelSpec::new(&self.spec.name, self.spec.range, "m")]
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["position"]
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![self.spec.initial_position]
    }
    fn response(&self, _: usize) -> &Response {
        &self.spec.response
    }
    fn at_rest(&self, commands: &[f64], x: &[f64]) -> bool {
        super::responses_at_rest(commands, x)
    }
    fn tau(&self, x: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        let s = x[0];
        // the moment of its weight about the origin moves by (s a) × m_p g down (Fossen 2011
        // eq. 4.5, the weight's part, taken at the new position minus the old)
        let down = ctx.attitude.inverse_transform_vector(&Vector3::z());
        let weight = self.spec.mass * ctx.environment.gravity * down;
        stack(&Vector3::zeros(), &(s * self.axis).cross(&weight))
    }
    fn changes_mass(&self) -> bool {
        true
    }
    fn part_motion(&self, start: &[f64], end: &[f64], dt: f64) -> Option<PartMotion> {
        // at the step's middle, moving at the step's mean speed ṡ along a
        let s = 0.5 * (start[0] + end[0]);
        Some(PartMotion {
            mass: self.spec.mass,
            position: self.position + s * self.axis,
            velocity: (end[0] - start[0]) / dt * self.axis,
            intake: 0.0,
        })
    }
    fn point_masses(&self, x: &[f64], _density: f64) -> Vec<PointMass> {
        let s = x[0];
        if s == 0.0 {
            return Vec::new();
        }
        vec![
            PointMass {
                mass: self.spec.mass,
                position: self.position + s * self.axis,
            },
            PointMass {
                mass: -self.spec.mass,
                position: self.position,
            },
        ]
    }
}
