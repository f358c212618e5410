//! The three kinds this example adds from outside the plugin crate, each through its typed door:
//!
//! - an actuator kind, [`VectoredThrusterSpec`]: a propeller whose nozzle swivels about the
//!   body z axis, so that it steers as well as pushes (a vehicle file writes
//!   `VectoredThruster(…)` among its `actuators`);
//! - a sensor kind, [`AltimeterSpec`]: the height above whatever lies straight below the body,
//!   found by a ray cast in Rapier (a scenario writes `Altimeter(…)` among its sensors'
//!   `others`);
//! - a controller kind, [`SpeedHoldSpec`]: a PI loop holding the surge speed with one channel
//!   (a scenario writes `SpeedHold(…)` among its `controllers`).
//!
//! [`CustomKindsPlugin`] registers them with an app and adds the altimeter's and the speed
//! hold's systems; a program that reads files before it builds its app registers them first
//! ([`register_kinds`]).

use std::sync::Arc;

use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::model::SpecError;
use bevy_hydrodynamics::model::actuators::{
    Actuator, ActuatorContext, ActuatorKind, ChannelSpec, Response, Thruster, ThrusterSpec,
    VehicleScale, register_actuator_kind,
};
use bevy_hydrodynamics::model::math::{ang, lin, stack};
use bevy_hydrodynamics::model::sensors::{NoiseSpec, NoisyChannel};
use bevy_hydrodynamics::nalgebra::{Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{QueryFilter, ReadRapierContext};
use serde::{Deserialize, Serialize};

/// A vectored thruster as a vehicle file writes it: a built-in thruster (its shaft, thrust and
/// torque laws, reused as they are) whose direction swivels by δ about the body z axis.
///
/// ```text
/// VectoredThruster(
///     thruster: (name: "propeller", position: (-0.72, 0.0, 0.0), direction: (1.0, 0.0, 0.0), …),
///     max_angle: 0.35,          // |δ| ≤ 0.35 rad
///     swivel: (rate_limit: 0.5) // how δ follows its command (rad/s)
/// )
/// ```
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VectoredThrusterSpec {
    /// The thruster at δ = 0.
    pub thruster: ThrusterSpec,
    /// The largest swivel either way \[rad\], at most π/2.
    pub max_angle: f64,
    /// How δ follows its command (a servo's lag and rate limit).
    #[serde(default)]
    pub swivel: Response,
}

impl ActuatorKind for VectoredThrusterSpec {
    const NAME: &'static str = "VectoredThruster";
    const KIND: &'static str = "vectored thruster";

    fn build(&self, field: &str, scale: &VehicleScale) -> Result<Arc<dyn Actuator>, SpecError> {
        let thruster = Thruster::new(&self.thruster, &format!("{field}.thruster"), scale)?;
        let a = self.max_angle;
        if !(a.is_finite() && a > 0.0 && a <= std::f64::consts::FRAC_PI_2) {
            return Err(SpecError {
                field: format!("{field}.max_angle"),
                message: format!("{a} rad: the swivel must be in (0, π/2]"),
            });
        }
        self.swivel.validate(&format!("{field}.swivel"))?;
        let angle = format!("{}_angle", thruster.spec.name);
        Ok(Arc::new(VectoredThruster {
            thruster,
            angle,
            max_angle: a,
            swivel: self.swivel,
        }))
    }
}

/// A checked vectored thruster. Channels: the shaft speed n \[rev/s\] (named after the
/// thruster) and `<name>_angle`, the swivel δ \[rad\] (+ swings the jet to starboard, which
/// pushes the stern to starboard: the bow turns to port). State: n, δ.
#[derive(Debug)]
pub struct VectoredThruster {
    thruster: Thruster,
    angle: String,
    max_angle: f64,
    swivel: Response,
}

impl VectoredThruster {
    /// The thrust direction at swivel δ \[rad\]: d₀ turned by δ about the body z axis.
    pub fn direction(&self, delta: f64) -> Vector3<f64> {
        let d = self.thruster.direction;
        let (s, c) = delta.sin_cos();
        Vector3::new(c * d.x - s * d.y, s * d.x + c * d.y, d.z)
    }
}

impl Actuator for VectoredThruster {
    fn kind(&self) -> &'static str {
        VectoredThrusterSpec::KIND
    }
    fn name(&self) -> &str {
        &self.thruster.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        let a = self.max_angle;
        let mut channels = self.thruster.channels();
        channels.push(ChannelSpec::new(&self.angle, (-a, a), "rad"));
        channels
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["n", "angle"]
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![self.thruster.spec.initial_speed, 0.0]
    }
    fn response(&self, i: usize) -> &Response {
        if i == 0 {
            self.thruster.response(0)
        } else {
            &self.swivel
        }
    }
    fn tau(&self, x: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        let (n, delta) = (x[0], x[1]);
        let (r, d) = (self.thruster.position, self.direction(delta));
        let rho = ctx.environment.density;
        // the inflow along the swivelled axis, V_a = (1 − w) d·(v_r + ω × r), as the thruster's
        let v = lin(ctx.nu_r) + ang(ctx.nu_r).cross(&r);
        let inflow = (1.0 - self.thruster.spec.wake_fraction) * d.dot(&v);
        let thrust = self.thruster.thrust(n, inflow, rho);
        let q = self.thruster.torque(n, rho);
        // Fossen 2011 eq. 12.3 with the swivelled direction: τ = [T d; r × T d] + [0; Q d]
        ctx.submerged * (thrust * stack(&d, &r.cross(&d)) + stack(&Vector3::zeros(), &(q * d)))
    }
}

/// An altimeter as a scenario writes it: `Altimeter(max_range: 30.0, noise: (std_dev: 0.05))`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AltimeterSpec {
    /// The farthest it sees \[m\]; beyond, it has no reading.
    pub max_range: f64,
    /// Its noise and bias \[m\].
    #[serde(default)]
    pub noise: NoiseSpec,
}

impl Sensor for AltimeterSpec {
    fn validate(&self) -> Result<(), (String, String)> {
        if !(self.max_range.is_finite() && self.max_range > 0.0) {
            let message = format!(
                "{} m: the range must be finite and positive",
                self.max_range
            );
            return Err(("max_range".into(), message));
        }
        self.noise
            .validate()
            .map_err(|(f, m)| (format!("noise.{f}"), m))
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(Altimeter {
            max_range: self.max_range,
            channel: NoisyChannel::new(self.noise, seed),
            reading: None,
        });
    }
    fn columns(&self) -> Vec<String> {
        vec!["altimeter.altitude".into()]
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        let reading = body.get::<Altimeter>().and_then(|a| a.reading);
        out.push(reading.unwrap_or(f64::NAN));
    }
}

impl SensorKind for AltimeterSpec {
    const NAME: &'static str = "Altimeter";
}

/// An altimeter on a body, and its last reading \[m\].
#[derive(Component, Debug)]
pub struct Altimeter {
    /// The farthest it sees \[m\].
    pub max_range: f64,
    /// Its noise, drawn from its own stream of the suite's seed.
    pub channel: NoisyChannel,
    /// Height above what lies straight below the body origin \[m\]; `None` out of range.
    pub reading: Option<f64>,
}

/// Sense: each altimeter casts a ray straight down (earth z) from its body's origin, the body's
/// own colliders excluded.
pub fn measure_altitude(
    context: ReadRapierContext,
    mut bodies: Query<(Entity, &Transform, &mut Altimeter), Without<Diverged>>,
) {
    let context = context.single().ok();
    let down = ned_to_bevy(&Vector3::z());
    for (entity, transform, mut altimeter) in &mut bodies {
        let filter = QueryFilter::default().exclude_rigid_body(entity);
        let range = altimeter.max_range as f32;
        let hit = context.as_ref().and_then(|c| {
            c.cast_ray(transform.translation, down, range, true, filter)
                .map(|(_, toi)| f64::from(toi))
        });
        altimeter.reading = hit.map(|h| altimeter.channel.measure(h));
    }
}

/// A speed hold as a scenario writes it: `SpeedHold(channel: "propeller", speed: 1.5, kp: 30.0,
/// ki: 3.0)`. Command = trim + kp e + ki ∫e dt with e = speed − u (PI, the integral clamped
/// so that the command stays in the channel's range: no wind-up).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedHoldSpec {
    /// The channel it drives (a propeller's shaft speed, in the channel's unit).
    pub channel: String,
    /// The surge speed it holds, u through the water's frame of the body \[m/s\].
    pub speed: f64,
    /// The command at zero error (in the channel's unit).
    #[serde(default)]
    pub trim: f64,
    /// Proportional gain (channel unit per m/s).
    pub kp: f64,
    /// Integral gain (channel unit per m).
    #[serde(default)]
    pub ki: f64,
}

impl Controller for SpeedHoldSpec {
    fn validate(&self, vehicle: &VehicleModel) -> Result<(), (String, String)> {
        if vehicle.actuators.channel(&self.channel).is_none() {
            let valid = vehicle.actuators.channel_names().join(", ");
            let message = format!("no channel `{}`; the vehicle's are {valid}", self.channel);
            return Err(("channel".into(), message));
        }
        for (field, v) in [
            ("speed", self.speed),
            ("trim", self.trim),
            ("kp", self.kp),
            ("ki", self.ki),
        ] {
            if !v.is_finite() {
                return Err((field.into(), format!("{v} is not a finite number")));
            }
        }
        Ok(())
    }
    fn insert(&self, entity: &mut EntityCommands, vehicle: &VehicleModel) {
        let channel = vehicle.actuators.channel(&self.channel).unwrap_or_default();
        let c = &vehicle.actuators.channels[channel];
        entity.insert(SpeedHold {
            spec: self.clone(),
            channel,
            range: (c.min, c.max),
            integral: 0.0,
            error: f64::NAN,
        });
    }
    fn columns(&self) -> Vec<String> {
        vec!["speed_hold.error".into()]
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        out.push(body.get::<SpeedHold>().map_or(f64::NAN, |s| s.error));
    }
}

impl ControllerKind for SpeedHoldSpec {
    const NAME: &'static str = "SpeedHold";
}

/// A speed hold on a body: its spec, its channel and its state.
#[derive(Component, Debug)]
pub struct SpeedHold {
    /// What the scenario asked for.
    pub spec: SpeedHoldSpec,
    /// Index of its channel among the vehicle's.
    pub channel: usize,
    /// The channel's (lower, upper) range.
    pub range: (f64, f64),
    /// ∫e dt \[m\].
    pub integral: f64,
    /// The last error speed − u \[m/s\] (NaN before the first step).
    pub error: f64,
}

/// Control: each speed hold's PI command into its channel (after the scenario's schedule was
/// written, so that it overrides the scheduled command), from the body's ν relative to the
/// water.
pub fn hold_speed(
    time: Res<Time>,
    mut bodies: Query<(&HydroState, &mut SpeedHold, &mut Controls), Without<Diverged>>,
) {
    let dt = time.delta_secs_f64();
    for (state, mut hold, mut controls) in &mut bodies {
        let SpeedHoldSpec {
            speed,
            trim,
            kp,
            ki,
            ..
        } = hold.spec;
        let e = speed - state.nu_r[0];
        let (lo, hi) = hold.range;
        let integral = hold.integral + e * dt;
        // no wind-up: the integral moves only while the command is inside the range
        if (lo..=hi).contains(&(trim + kp * e + ki * integral)) {
            hold.integral = integral;
        }
        controls.values[hold.channel] = (trim + kp * e + ki * hold.integral).clamp(lo, hi);
        hold.error = e;
    }
}

/// Registers the three kinds, so that files naming them can be read (before any app exists).
pub fn register_kinds() {
    register_actuator_kind::<VectoredThrusterSpec>().expect("VectoredThruster is ours");
    register_sensor_kind::<AltimeterSpec>().expect("Altimeter is ours");
    register_controller_kind::<SpeedHoldSpec>().expect("SpeedHold is ours");
}

/// The three kinds in an app: the vectored thruster's forces, the altimeter and its system,
/// the speed hold and its system (after the autopilot's).
pub struct CustomKindsPlugin;

impl Plugin for CustomKindsPlugin {
    fn build(&self, app: &mut App) {
        app.add_actuator_kind::<VectoredThrusterSpec>()
            .add_sensor_kind::<AltimeterSpec>()
            .add_controller_kind::<SpeedHoldSpec>()
            .add_systems(FixedUpdate, measure_altitude.in_set(HydroSystems::Sense))
            .add_systems(
                FixedUpdate,
                hold_speed
                    .in_set(HydroSystems::Control)
                    .after(bevy_hydrodynamics::plugins::control::run_autopilots),
            );
    }
}
