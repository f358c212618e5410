//! A buoyancy engine (seeds 002/004's ballast pump): a volume of water V between limits at a
//! position, pumped towards its command at a limited rate ([`Response::rate_limit`], m³/s).
//! Both designs a user meets:
//!
//! - **internal tank** (`InternalTank`): sea water is let in; the vehicle's mass grows by
//!   `ρ ΔV` at the tank (its M_RB, r_G and inertia follow) and its weight by `ρ g ΔV`, acting
//!   at the tank; the displaced volume stays;
//! - **external bladder** (`ExternalBladder`): oil is pumped from inside into a bladder
//!   outside; the mass stays, the displaced volume grows by ΔV at the bladder, so B grows by
//!   `f_b ρ g ΔV` acting there (r_B moves), where f_b is the bladder's own immersion: the
//!   fraction under the free surface of a sphere of the bladder's largest volume centred at
//!   its position (a spherical cap, `f = s²(3a − s)/(4a³)` with s the depth of its lowest
//!   point below the surface, between 0 and 2a). Its `net_buoyancy` output is the same
//!   `f_b ρ g ΔV`, the force that acts. Only ΔV follows the bladder's immersion: the
//!   reference volume's buoyancy is the hull's, which follows the hull's submersion (an
//!   approximation at the surface for a bladder emptied below its reference, ΔV < 0).
//!
//! ΔV = V − V_ref, where V_ref is the volume at which the file's rigid body and buoyancy hold.
//! The water an internal tank takes in is brought from the water around to the hull's velocity
//! at the tank: the hull feels `−ρ V̇ [v_r + ω × r; r × (v_r + ω × r)]` while the tank fills
//! ([`part_motion`](Actuator::part_motion), [`super::internal_motion`]), so the momentum of
//! hull and tank water together is kept as the mass grows; water let out leaves at the
//! hull's velocity and exchanges none. At rest in still water pumping moves nothing. The
//! pump's jet relative to the hull is left out, and so is the bladder's: its oil stays in the
//! vehicle, and the water it pushes aside as it swells goes out on every side.

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use super::ActuatorKind;
use super::response::Response;
use super::{
    Actuator, ActuatorContext, ChannelSpec, PartMotion, PointMass, VehicleScale, check_range,
    position_within, spec_error,
};
use crate::model::restoring::restoring_force;
use crate::model::spec_error::SpecError;
use nalgebra::Vector3;

/// Which kind of buoyancy engine.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BallastDesign {
    /// Sea water in an internal tank: mass, r_G and inertia change.
    InternalTank,
    /// Oil in an external bladder: displaced volume, B and r_B change.
    ExternalBladder,
}

/// A buoyancy engine as its file describes it: `Ballast(name: "ballast", design: InternalTank, ...)`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BallastSpec {
    /// Name; also its command channel (volume \[m³\]).
    pub name: String,
    /// Internal tank or external bladder.
    pub design: BallastDesign,
    /// Centre of the tank or bladder, body axes about the origin \[m\].
    pub position: [f64; 3],
    /// Range of the volume (low, high) \[m³\], low ≥ 0.
    pub volume_range: (f64, f64),
    /// Volume at which the file's rigid body and buoyancy hold \[m³\].
    #[serde(default)]
    pub reference_volume: f64,
    /// Volume at the start of a run \[m³\]; default the reference volume.
    #[serde(default)]
    pub initial_volume: Option<f64>,
    /// How the volume follows its command: the pump rate as `rate_limit` [m³/s].
    #[serde(default)]
    pub response: Response,
}

/// A buoyancy engine, written `Ballast(…)` in a vehicle file.
impl ActuatorKind for BallastSpec {
    const NAME: &'static str = "Ballast";
    const KIND: &'static str = "ballast";
    fn build(
        &self,
        field: &str,
        scale: &super::VehicleScale,
    ) -> Result<std::sync::Arc<dyn Actuator>, SpecError> {
        Ok(std::sync::Arc::new(Ballast::new(self, field, scale)?))
    }
}

/// A checked buoyancy engine.
#[derive(Clone, Debug, PartialEq)]
pub struct Ballast {
    /// What the file said.
    pub spec: BallastSpec,
    /// Its position \[m\].
    pub position: Vector3<f64>,
}

impl Ballast {
    /// Checks a spec; `field` is its place in the file.
    pub fn new(spec: &BallastSpec, field: &str, scale: &VehicleScale) -> Result<Self, SpecError> {
        let position = position_within(
            &format!("{field}.position"),
            spec.position,
            0.5 * scale.length,
            "half the vehicle's length",
        )?;
        let range_field = format!("{field}.volume_range");
        check_range(&range_field, spec.volume_range, "m³")?;
        let (lo, hi) = spec.volume_range;
        if lo < 0.0 {
            return Err(spec_error(
                range_field,
                format!("{lo} m³: a volume cannot be negative"),
            ));
        }
        if hi > scale.volume {
            return Err(spec_error(
                range_field,
                format!("{hi} m³ is larger than the hull ({:.5} m³)", scale.volume),
            ));
        }
        for (name, v) in [
            ("reference_volume", Some(spec.reference_volume)),
            ("initial_volume", spec.initial_volume),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && (lo..=hi).contains(&v))
            {
                return Err(spec_error(
                    format!("{field}.{name}"),
                    format!("{v} m³ is outside the volume range ({lo}, {hi})"),
                ));
            }
        }
        spec.response.validate(&format!("{field}.response"))?;
        Ok(Self {
            spec: spec.clone(),
            position,
        })
    }

    /// Change of the vehicle's net buoyancy B − W at volume V \[m³\] \[N\] (+ = lighter), the
    /// bladder fully immersed.
    pub fn net_buoyancy(&self, volume: f64, density: f64, gravity: f64) -> f64 {
        let dv = volume - self.spec.reference_volume;
        match self.spec.design {
            BallastDesign::InternalTank => -density * gravity * dv,
            BallastDesign::ExternalBladder => density * gravity * dv,
        }
    }

    /// The fraction of the bladder under water \[-\]: a sphere of its largest volume centred at
    /// its position, cut by the flat free surface (1 for an internal tank, whose water is
    /// inside the hull).
    pub fn immersion(&self, ctx: &ActuatorContext) -> f64 {
        if self.spec.design == BallastDesign::InternalTank {
            return 1.0;
        }
        let radius = (3.0 * self.spec.volume_range.1 / (4.0 * std::f64::consts::PI)).cbrt();
        let centre = ctx.depth + (ctx.attitude * self.position).z - ctx.environment.surface;
        sphere_immersion(centre, radius)
    }
}

/// The fraction of a sphere of radius `a` \[m\] whose centre is `depth` \[m\] below a flat
/// surface that lies under it: the spherical cap of height s = depth + a, `s²(3a − s)/(4a³)`.
pub fn sphere_immersion(depth: f64, a: f64) -> f64 {
    if a <= 0.0 {
        return if depth >= 0.0 { 1.0 } else { 0.0 };
    }
    let s = (depth + a).clamp(0.0, 2.0 * a);
    s * s * (3.0 * a - s) / (4.0 * a * a * a)
}

impl Actuator for Ballast {
    fn kind(&self) -> &'static str {
        BallastSpec::KIND
    }
    fn name(&self) -> &str {
        &self.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        vec![ChannelSpec::new(
            &self.spec.name,
            self.spec.volume_range,
            "m³",
        )]
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["volume"]
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![
            self.spec
                .initial_volume
                .unwrap_or(self.spec.reference_volume),
        ]
    }
    fn response(&self, _: usize) -> &Response {
        &self.spec.response
    }
    fn at_rest(&self, commands: &[f64], x: &[f64]) -> bool {
        super::responses_at_rest(commands, x)
    }
    fn tau(&self, x: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        let volume = x[0];
        let env = ctx.environment;
        let dv = volume - self.spec.reference_volume;
        let r = &self.position;
        match self.spec.design {
            // the extra water's weight at the tank (Fossen 2011 eq. 4.5 with W = ρ g ΔV)
            BallastDesign::InternalTank => {
                restoring_force(ctx.attitude, env.density * env.gravity * dv, 0.0, r, r)
            }
            // the extra displaced volume's buoyancy at the bladder, as far as it is under water
            BallastDesign::ExternalBladder => restoring_force(
                ctx.attitude,
                0.0,
                self.immersion(ctx) * env.density * env.gravity * dv,
                r,
                r,
            ),
        }
    }
    fn output_names(&self) -> &'static [&'static str] {
        &["net_buoyancy"]
    }
    fn outputs(&self, x: &[f64], ctx: &ActuatorContext, out: &mut Vec<f64>) {
        let env = ctx.environment;
        out.push(self.immersion(ctx) * self.net_buoyancy(x[0], env.density, env.gravity));
    }
    fn changes_mass(&self) -> bool {
        self.spec.design == BallastDesign::InternalTank
    }
    fn part_motion(&self, start: &[f64], end: &[f64], dt: f64) -> Option<PartMotion> {
        // the tank's water is at rest in the hull; what comes in is taken from the water around
        (self.spec.design == BallastDesign::InternalTank).then(|| PartMotion {
            position: self.position,
            intake: (end[0] - start[0]) / dt,
            ..PartMotion::default()
        })
    }
    fn point_masses(&self, x: &[f64], density: f64) -> Vec<PointMass> {
        let volume = x[0];
        match self.spec.design {
            BallastDesign::InternalTank if volume != self.spec.reference_volume => {
                vec![PointMass {
                    mass: density * (volume - self.spec.reference_volume),
                    position: self.position,
                }]
            }
            BallastDesign::InternalTank => Vec::new(),
            BallastDesign::ExternalBladder => Vec::new(),
        }
    }
}
