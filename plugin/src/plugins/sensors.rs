//! Sensors in Bevy: each a component holding the pure sensor and its last reading, and a plugin
//! whose system measures in [`crate::HydroSystems::Sense`] from the state
//! just read. The [`crate::Autopilot`] reads a sensor's reading instead of the truth when the
//! vehicle carries it.

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;
use bevy_rapier3d::prelude::{QueryFilter, ReadRapierContext, TimestepMode};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

use crate::components::{Diverged, EarthPose, HydroState, WaterEnvironment};
use crate::frames::ned_to_bevy;
use crate::model::sensors;
use crate::plugins::HydroSystems;
use crate::rapier::timestep::step_length;

/// A pressure depth sensor on the body and its last reading \[m\].
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct DepthSensor {
    /// The sensor.
    pub sensor: sensors::DepthSensor,
    /// The last measured depth \[m\]; `None` before the first step.
    pub reading: Option<f64>,
}

/// A compass on the body and its last reading \[rad\].
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct Compass {
    /// The sensor.
    pub sensor: sensors::Compass,
    /// The last measured heading \[rad\]; `None` before the first step.
    pub reading: Option<f64>,
}

/// An IMU on the body and its last reading.
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct Imu {
    /// The sensor.
    pub sensor: sensors::Imu,
    /// The last reading; `None` before the first step.
    pub reading: Option<sensors::ImuReading>,
    /// ν at the last reading [m/s, rad/s], from which the next one takes the acceleration the
    /// body had over the step, contacts included.
    pub last_nu: Option<nalgebra::Vector6<f64>>,
}

/// A DVL on the body and its last reading.
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct Dvl {
    /// The sensor.
    pub sensor: sensors::Dvl,
    /// The last reading; `None` before the first step and without bottom lock.
    pub reading: Option<sensors::DvlReading>,
}

/// A GPS receiver on the body and its last fix (north, east) \[m\].
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct Gps {
    /// The sensor.
    pub sensor: sensors::Gps,
    /// The last fix; `None` before the first step and while the antenna is under water.
    pub reading: Option<[f64; 2]>,
}

impl Imu {
    /// An IMU from its spec and seed.
    pub fn new(spec: sensors::ImuSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::Imu::new(spec, seed),
            reading: None,
            last_nu: None,
        }
    }
}

impl Dvl {
    /// A DVL from its spec and seed.
    pub fn new(spec: sensors::DvlSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::Dvl::new(spec, seed),
            reading: None,
        }
    }
}

impl Gps {
    /// A GPS receiver from its spec and seed.
    pub fn new(spec: sensors::GpsSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::Gps::new(spec, seed),
            reading: None,
        }
    }
}

impl DepthSensor {
    /// A depth sensor with this noise \[m\] and seed.
    pub fn new(noise: sensors::NoiseSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::DepthSensor::new(noise, seed),
            reading: None,
        }
    }
}

impl Compass {
    /// A compass with this noise \[rad\] and seed.
    pub fn new(noise: sensors::NoiseSpec, seed: u64) -> Self {
        Self {
            sensor: sensors::Compass::new(noise, seed),
            reading: None,
        }
    }
}

/// Defines a sensor plugin running its system in `HydroSystems::Sense`.
macro_rules! sensor_plugin {
    ($(#[doc = $doc:literal])* $plugin:ident => $system:ident, $component:ty) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone)]
        pub struct $plugin {
            /// The schedule the hydrodynamics run in.
            pub schedule: Interned<dyn ScheduleLabel>,
        }

        impl Default for $plugin {
            fn default() -> Self {
                Self {
                    schedule: FixedUpdate.intern(),
                }
            }
        }

        impl Plugin for $plugin {
            fn build(&self, app: &mut App) {
                app.register_type::<$component>()
                    .add_systems(self.schedule, $system.in_set(HydroSystems::Sense));
            }
        }
    };
}

sensor_plugin! {
    /// Measures every [`DepthSensor`]. Part of [`crate::HydroPlugins`].
    DepthSensorPlugin => measure_depth, DepthSensor
}
sensor_plugin! {
    /// Measures every [`Compass`]. Part of [`crate::HydroPlugins`].
    CompassPlugin => measure_heading, Compass
}

sensor_plugin! {
    /// Measures every [`Imu`]. Part of [`crate::HydroPlugins`].
    ImuPlugin => measure_imu, Imu
}
sensor_plugin! {
    /// Measures every [`Dvl`], casting its beam in the body's Rapier context. Part of
    /// [`crate::HydroPlugins`].
    DvlPlugin => measure_dvl, Dvl
}
sensor_plugin! {
    /// Measures every [`Gps`]. Part of [`crate::HydroPlugins`].
    GpsPlugin => measure_gps, Gps
}

/// Sense: depth sensors read the body origin's depth.
pub fn measure_depth(mut bodies: Query<(&HydroState, &mut DepthSensor), Without<Diverged>>) {
    for (state, mut s) in &mut bodies {
        s.sense(&state.eta);
    }
}

/// Sense: compasses read the heading.
pub fn measure_heading(mut bodies: Query<(&HydroState, &mut Compass), Without<Diverged>>) {
    for (state, mut s) in &mut bodies {
        s.sense(&state.eta);
    }
}

/// Sense: IMUs read the rates, roll and pitch, and the specific force of the acceleration the
/// body had over the last step ([`Imu::sense`]), the step the plugin integrated (Rapier's
/// timestep mode's).
pub fn measure_imu(
    time: Res<Time>,
    mode: Option<Res<TimestepMode>>,
    env: Res<WaterEnvironment>,
    mut bodies: Query<(&HydroState, &EarthPose, &mut Imu), Without<Diverged>>,
) {
    let dt = step_length(mode.as_deref(), &time);
    for (state, pose, mut s) in &mut bodies {
        let Some(attitude) = pose.state.map(|p| p.attitude) else {
            continue;
        };
        s.sense(&attitude, &state.nu, &state.nu_dot, env.gravity, dt);
    }
}

/// Sense: DVLs cast their beam down the body's z axis from their point (the body's own
/// colliders excluded) and read with bottom lock.
pub fn measure_dvl(
    context: ReadRapierContext,
    mut bodies: Query<(Entity, &HydroState, &Transform, &mut Dvl), Without<Diverged>>,
) {
    let context = context.single().ok();
    for (entity, state, transform, mut s) in &mut bodies {
        let (origin, down, reach) = dvl_beam(transform, &s.sensor.spec);
        let altitude = context.as_ref().and_then(|c| {
            let filter = QueryFilter::default().exclude_rigid_body(entity);
            c.cast_ray(origin, down, reach, true, filter)
                .map(|(_, toi)| toi as f64)
        });
        s.sense(&state.nu, altitude);
    }
}

/// A DVL's beam from a body at `transform` (Bevy axes, Rapier's world): where it starts (the
/// sensor's point), its direction (the body's z axis, unit) and its reach (the largest
/// altitude it reads) \[m\].
pub fn dvl_beam(transform: &Transform, spec: &sensors::DvlSpec) -> (Vec3, Vec3, f32) {
    let r = Vector3::from(spec.position);
    let origin = transform.translation + transform.rotation * ned_to_bevy(&r);
    let down = transform.rotation * ned_to_bevy(&Vector3::z());
    (origin, down, spec.max_altitude as f32)
}

/// Sense: GPS receivers fix while their antenna is above the free surface.
pub fn measure_gps(
    env: Res<WaterEnvironment>,
    mut bodies: Query<(&HydroState, &EarthPose, &mut Gps), Without<Diverged>>,
) {
    for (state, pose, mut s) in &mut bodies {
        let Some(attitude) = pose.state.map(|p| p.attitude) else {
            continue;
        };
        s.sense(&state.eta, &attitude, env.surface);
    }
}

impl DepthSensor {
    /// The last reading as its telemetry column: depth \[m\].
    pub fn values(&self) -> Option<[f64; 1]> {
        self.reading.map(|z| [z])
    }

    /// Reads the body origin's depth from η (NED) \[m\].
    pub fn sense(&mut self, eta: &Vector6<f64>) {
        self.reading = Some(self.sensor.measure(eta[2]));
    }
}

impl Compass {
    /// The last reading as its telemetry column: heading \[rad\].
    pub fn values(&self) -> Option<[f64; 1]> {
        self.reading.map(|psi| [psi])
    }

    /// Reads the heading ψ from η \[rad\].
    pub fn sense(&mut self, eta: &Vector6<f64>) {
        self.reading = Some(self.sensor.measure(eta[5]));
    }
}

impl Imu {
    /// The last reading as its telemetry columns: specific force (3) \[m/s²\], rates (3)
    /// \[rad/s\], roll and pitch \[rad\].
    pub fn values(&self) -> Option<[f64; 8]> {
        self.reading.map(|r| {
            let [ax, ay, az] = r.accel.into();
            let [p, q, rr] = r.gyro.into();
            [ax, ay, az, p, q, rr, r.roll, r.pitch]
        })
    }

    /// Reads the rates, roll and pitch, and the specific force of the acceleration the body had
    /// over the step of `dt` \[s\] it just ended, (ν − ν_prev)/dt: what contacts did
    /// included, where the model's own ν̇ (`model_nu_dot`, the free step's) knows no contact.
    /// The first reading, with no step behind it, takes `model_nu_dot`. A velocity written by
    /// a user between steps (a teleport) reads as the acceleration that change would take over
    /// the step, as a real IMU would feel an impulse.
    pub fn sense(
        &mut self,
        attitude: &UnitQuaternion<f64>,
        nu: &Vector6<f64>,
        model_nu_dot: &Vector6<f64>,
        gravity: f64,
        dt: f64,
    ) {
        let nu_dot = match self.last_nu {
            // the body's actual change of ν over the step it just ended
            Some(before) if dt > 0.0 => (nu - before) / dt,
            _ => *model_nu_dot,
        };
        let motion = sensors::Motion {
            attitude,
            nu,
            nu_dot: &nu_dot,
            gravity,
        };
        self.reading = Some(self.sensor.measure(&motion, dt));
        self.last_nu = Some(*nu);
    }
}

impl Dvl {
    /// The last reading as its telemetry columns: u, v, w \[m/s\] and altitude \[m\].
    pub fn values(&self) -> Option<[f64; 4]> {
        self.reading.map(|r| {
            let [u, v, w] = r.velocity.into();
            [u, v, w, r.altitude]
        })
    }

    /// Reads the velocity at its point from ν, with bottom lock where the beam met the bottom
    /// at `altitude` \[m\] (`None`: nothing in its reach).
    pub fn sense(&mut self, nu: &Vector6<f64>, altitude: Option<f64>) {
        self.reading = self.sensor.measure(nu, altitude);
    }
}

impl Gps {
    /// The last fix as its telemetry columns: north, east \[m\].
    pub fn values(&self) -> Option<[f64; 2]> {
        self.reading
    }

    /// Fixes north and east from η while the antenna is above the free surface at depth
    /// `surface` \[m\].
    pub fn sense(&mut self, eta: &Vector6<f64>, attitude: &UnitQuaternion<f64>, surface: f64) {
        self.reading = self.sensor.measure(eta, attitude, surface);
    }
}
