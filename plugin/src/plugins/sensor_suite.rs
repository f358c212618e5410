//! A vehicle's sensor suite as a scenario (or an app) describes it, and the door a user's
//! sensor comes through.
//!
//! Every sensor of a suite, built in or a user's, is a [`Sensor`]: it is checked, put on the
//! body (its component, seeded from the suite's seed) and read into telemetry through that
//! trait alone ([`insert_sensors`], [`SensorsSpec::validate`], [`SensorsSpec::columns`],
//! [`SensorsSpec::readings`], all by [`SensorsSpec::for_each_sensor`]). The built-in sensors
//! have fields of their own in the file (`depth: (std_dev: 0.01)`); a user's comes in
//! `others: [Name(…)]`, read through the
//! registry of [`SensorKind`]s ([`register_sensor_kind`], or
//! [`HydroAppExt::add_sensor_kind`](crate::HydroAppExt::add_sensor_kind) in an app). The
//! sensor's system, which measures in [`crate::HydroSystems::Sense`], is the user's plugin's.

use std::fmt;

use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use nalgebra::Vector6;

use super::control::Measurements;
use super::sensors::{Compass, DepthSensor, Dvl, Gps, Imu};
use crate::model::kind_registry::{KindClash, Kinds, named_spec_of_kinds};
use crate::model::sensors::noise::{NoiseSpec, SplitMix64};
use crate::model::sensors::{DvlSpec, GpsSpec, ImuSpec};
use crate::model::{Environment, VehicleState};

/// A sensor a suite can carry: how it is checked, put on a body and read into telemetry.
pub trait Sensor: Send + Sync + fmt::Debug {
    /// Checks it: (field, message), the field relative to the sensor (`gyro.std_dev`).
    fn validate(&self) -> Result<(), (String, String)> {
        Ok(())
    }
    /// Gives the body `entity` the sensor's component, its noise drawn from `seed` (its own
    /// stream of the suite's seed).
    fn insert(&self, entity: &mut EntityCommands, seed: u64);
    /// Names of its telemetry columns (`imu.ax`); units in the sensor's docs.
    fn columns(&self) -> Vec<String>;
    /// Its last reading on `body`, one value per column appended to `out`; `NaN`s while it has
    /// none (before the first step, a DVL without bottom lock).
    fn read(&self, body: EntityRef, out: &mut Vec<f64>);
}

/// A sensor a scenario names, `others: [NAME(…)]`: a [`Sensor`] whose spec a file holds.
///
/// `plugin/examples/custom_actuator.rs` adds one (an altimeter) and flies it from a scenario.
pub trait SensorKind:
    Sensor + Serialize + DeserializeOwned + Clone + PartialEq + Send + Sync + 'static
{
    /// The name a scenario writes it under: `Altimeter` in `others: [Altimeter(…)]`.
    const NAME: &'static str;
}

named_spec_of_kinds!(
    /// A user's sensor as a scenario writes it, of any registered [`SensorKind`].
    SensorSpec(AnySensor: Sensor),
    SensorKind,
    KINDS
);

/// The user's sensor kinds (the built-in sensors have fields of their own).
static KINDS: Kinds<dyn AnySensor> = Kinds::new("sensor", "SensorSpec", Vec::new);

/// Registers the sensor kind `K`, so that a scenario can carry it (`others: [K::NAME(…)]`).
/// Registering it again is harmless; another type under its name is refused.
pub fn register_sensor_kind<K: SensorKind>() -> Result<(), KindClash> {
    KINDS.register(entry::<K>())
}

/// The vehicle's sensors, each optional, with their noise. Controllers read them instead of
/// the truth ([`crate::plugins::control::measured_state`]).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Seed of the noise generators.
    #[serde(default)]
    pub seed: u64,
    /// A pressure depth sensor: noise and bias \[m\].
    #[serde(default)]
    pub depth: Option<NoiseSpec>,
    /// A compass: noise and bias \[rad\].
    #[serde(default)]
    pub compass: Option<NoiseSpec>,
    /// An IMU: accelerometer, gyro (with bias drift), roll and pitch.
    #[serde(default)]
    pub imu: Option<ImuSpec>,
    /// A DVL: velocity over ground with bottom lock.
    #[serde(default)]
    pub dvl: Option<DvlSpec>,
    /// A GPS receiver: north and east with the antenna above the surface.
    #[serde(default)]
    pub gps: Option<GpsSpec>,
    /// Sensors of the kinds a crate registered ([`SensorKind`]), in the order written; each
    /// draws from stream 5 + its index.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub others: Vec<SensorSpec>,
}

/// The stream index of each built-in sensor in [`SensorsSpec::seed_of`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorStream {
    /// The depth sensor.
    Depth = 0,
    /// The compass.
    Compass = 1,
    /// The IMU.
    Imu = 2,
    /// The DVL.
    Dvl = 3,
    /// The GPS receiver.
    Gps = 4,
}

/// The first stream of the user's sensors (`others[i]` draws from `OTHERS + i`).
const OTHERS: u64 = 5;

impl SensorsSpec {
    /// The seed of a built-in sensor's stream ([`Self::seed_of_stream`]).
    pub fn seed_of(&self, stream: SensorStream) -> u64 {
        self.seed_of_stream(stream as u64)
    }

    /// The seed of stream `k` (SplitMix64 of seed + k: independent streams).
    pub fn seed_of_stream(&self, k: u64) -> u64 {
        SplitMix64::new(self.seed.wrapping_add(k)).next_u64()
    }

    /// Visits every sensor of the suite with its field and stream: the built-in ones in the
    /// order of their fields, then `others` (nothing is allocated for the visit).
    pub fn for_each_sensor(&self, mut visit: impl FnMut(SensorField, u64, &dyn Sensor)) {
        use SensorStream as S;
        let field = SensorField::BuiltIn;
        if let Some(n) = self.depth {
            visit(field("depth"), S::Depth as u64, &DepthKind(n));
        }
        if let Some(n) = self.compass {
            visit(field("compass"), S::Compass as u64, &CompassKind(n));
        }
        if let Some(s) = &self.imu {
            visit(field("imu"), S::Imu as u64, s);
        }
        if let Some(s) = &self.dvl {
            visit(field("dvl"), S::Dvl as u64, s);
        }
        if let Some(s) = &self.gps {
            visit(field("gps"), S::Gps as u64, s);
        }
        for (i, s) in self.others.iter().enumerate() {
            let other = SensorField::Other(i, s.name());
            visit(other, OTHERS + i as u64, s.0.as_ref());
        }
    }

    /// Checks every sensor; the error is (field, message), the field relative to the suite
    /// (`imu.gyro.std_dev`).
    pub fn validate(&self) -> Result<(), (String, String)> {
        let mut result = Ok(());
        self.for_each_sensor(|field, _, sensor| {
            if result.is_ok() {
                result = sensor
                    .validate()
                    .map_err(|(f, m)| (format!("{field}.{f}"), m));
            }
        });
        result
    }

    /// The telemetry columns of every sensor, in [`Self::for_each_sensor`] order: depth \[m\],
    /// heading \[rad\]; IMU specific force \[m/s²\], rates \[rad/s\], roll and pitch \[rad\];
    /// DVL velocity \[m/s\] and altitude \[m\]; GPS north, east \[m\]; then the user's
    /// sensors'.
    pub fn columns(&self) -> Vec<String> {
        let mut columns = Vec::new();
        self.for_each_sensor(|_, _, s| columns.extend(s.columns()));
        columns
    }

    /// Every sensor's last reading on `body`, in [`Self::columns`] order.
    pub fn readings(&self, body: EntityRef) -> Vec<f64> {
        let mut out = Vec::new();
        self.for_each_sensor(|_, _, sensor| sensor.read(body, &mut out));
        out
    }
}

/// Where a sensor sits in its suite: a built-in sensor's field (`imu`), or `others[i].Name`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorField {
    /// A built-in sensor's field.
    BuiltIn(&'static str),
    /// A user's sensor: its index in `others` and its kind's name.
    Other(usize, &'static str),
}

impl fmt::Display for SensorField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SensorField::BuiltIn(name) => f.write_str(name),
            SensorField::Other(i, name) => write!(f, "others[{i}].{name}"),
        }
    }
}

/// Gives the entity the sensors of `suite`, each with its stream of the suite's seed.
pub fn insert_sensors(entity: &mut EntityCommands, suite: &SensorsSpec) {
    suite.for_each_sensor(|_, stream, sensor| sensor.insert(entity, suite.seed_of_stream(stream)));
}

/// Appends `reading`'s values, or `n` NaNs without one.
fn put_reading(out: &mut Vec<f64>, n: usize, reading: Option<impl IntoIterator<Item = f64>>) {
    match reading {
        Some(values) => out.extend(values),
        None => out.extend(std::iter::repeat_n(f64::NAN, n)),
    }
}

/// The depth sensor, as a suite holds it: its noise.
#[derive(Debug)]
struct DepthKind(NoiseSpec);

/// The compass, as a suite holds it: its noise.
#[derive(Debug)]
struct CompassKind(NoiseSpec);

impl Sensor for DepthKind {
    fn validate(&self) -> Result<(), (String, String)> {
        self.0.validate()
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(DepthSensor::new(self.0, seed));
    }
    fn columns(&self) -> Vec<String> {
        vec!["sensor.depth".into()]
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        put_reading(
            out,
            1,
            body.get::<DepthSensor>().and_then(DepthSensor::values),
        );
    }
}

impl Sensor for CompassKind {
    fn validate(&self) -> Result<(), (String, String)> {
        self.0.validate()
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(Compass::new(self.0, seed));
    }
    fn columns(&self) -> Vec<String> {
        vec!["sensor.heading".into()]
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        put_reading(out, 1, body.get::<Compass>().and_then(Compass::values));
    }
}

impl Sensor for ImuSpec {
    fn validate(&self) -> Result<(), (String, String)> {
        ImuSpec::validate(self)
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(Imu::new(*self, seed));
    }
    fn columns(&self) -> Vec<String> {
        ["ax", "ay", "az", "p", "q", "r", "roll", "pitch"]
            .map(|c| format!("imu.{c}"))
            .to_vec()
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        put_reading(out, 8, body.get::<Imu>().and_then(Imu::values));
    }
}

impl Sensor for DvlSpec {
    fn validate(&self) -> Result<(), (String, String)> {
        DvlSpec::validate(self)
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(Dvl::new(*self, seed));
    }
    fn columns(&self) -> Vec<String> {
        ["u", "v", "w", "altitude"]
            .map(|c| format!("dvl.{c}"))
            .to_vec()
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        put_reading(out, 4, body.get::<Dvl>().and_then(Dvl::values));
    }
}

impl Sensor for GpsSpec {
    fn validate(&self) -> Result<(), (String, String)> {
        GpsSpec::validate(self)
    }
    fn insert(&self, entity: &mut EntityCommands, seed: u64) {
        entity.insert(Gps::new(*self, seed));
    }
    fn columns(&self) -> Vec<String> {
        vec!["gps.x".into(), "gps.y".into()]
    }
    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        put_reading(out, 2, body.get::<Gps>().and_then(Gps::values));
    }
}

/// A suite's built-in sensors held together, outside any world: what the arena core
/// (`hydro_scenario::arena`) carries per vehicle. Each is the component Bevy puts on the body,
/// seeded from the same stream of the suite's seed, measured by the same methods in the same
/// order as the Sense systems, and read in [`SensorsSpec::columns`] order.
#[derive(Clone, Debug, Default)]
pub struct SensorSet {
    /// The depth sensor.
    pub depth: Option<DepthSensor>,
    /// The compass.
    pub compass: Option<Compass>,
    /// The IMU.
    pub imu: Option<Imu>,
    /// The DVL.
    pub dvl: Option<Dvl>,
    /// The GPS receiver.
    pub gps: Option<Gps>,
}

impl SensorSet {
    /// The sensors of `suite`, each seeded as [`insert_sensors`] seeds its component; refused
    /// for a user's sensor (`others`), whose system lives in a Bevy app: the field and why.
    pub fn of_suite(suite: &SensorsSpec) -> Result<Self, (String, String)> {
        if let Some(s) = suite.others.first() {
            return Err((
                format!("sensors.others[0].{}", s.name()),
                "a user's sensor kind is measured by its own Bevy system".into(),
            ));
        }
        use SensorStream as S;
        Ok(Self {
            depth: suite
                .depth
                .map(|n| DepthSensor::new(n, suite.seed_of(S::Depth))),
            compass: suite
                .compass
                .map(|n| Compass::new(n, suite.seed_of(S::Compass))),
            imu: suite.imu.map(|s| Imu::new(s, suite.seed_of(S::Imu))),
            dvl: suite.dvl.map(|s| Dvl::new(s, suite.seed_of(S::Dvl))),
            gps: suite.gps.map(|s| Gps::new(s, suite.seed_of(S::Gps))),
        })
    }

    /// Measures every sensor of the set from the body's state at the start of a step, as the
    /// Sense systems do: `model_nu_dot` the model's ν̇ of the last step [m/s², rad/s²], `dt`
    /// the step integrated \[s\], `altitude` what the DVL's beam met \[m\] (`None`:
    /// nothing in its reach).
    pub fn sense(
        &mut self,
        state: &VehicleState,
        model_nu_dot: &Vector6<f64>,
        environment: &Environment,
        dt: f64,
        altitude: Option<f64>,
    ) {
        let eta = state.eta();
        if let Some(s) = &mut self.depth {
            s.sense(&eta);
        }
        if let Some(s) = &mut self.compass {
            s.sense(&eta);
        }
        let (attitude, g) = (&state.attitude, environment.gravity);
        if let Some(s) = &mut self.imu {
            s.sense(attitude, &state.nu, model_nu_dot, g, dt);
        }
        if let Some(s) = &mut self.dvl {
            s.sense(&state.nu, altitude);
        }
        if let Some(s) = &mut self.gps {
            s.sense(&eta, attitude, environment.surface);
        }
    }

    /// The sensors as the autopilot reads them ([`crate::plugins::control::measured_state`]).
    pub fn measurements(&self) -> Measurements<'_> {
        (
            self.depth.as_ref(),
            self.compass.as_ref(),
            self.imu.as_ref(),
            self.dvl.as_ref(),
            self.gps.as_ref(),
        )
    }

    /// How many values [`Self::read`] writes.
    pub fn width(&self) -> usize {
        let w = |present: bool, n: usize| if present { n } else { 0 };
        w(self.depth.is_some(), 1)
            + w(self.compass.is_some(), 1)
            + w(self.imu.is_some(), 8)
            + w(self.dvl.is_some(), 4)
            + w(self.gps.is_some(), 2)
    }

    /// The last readings into `out` ([`Self::width`] values), in the suite's column order;
    /// NaN where a sensor has none.
    pub fn read(&self, out: &mut [f64]) {
        let mut at = 0;
        let mut put = |values: Option<&[f64]>, n: usize| {
            match values {
                Some(v) => out[at..at + n].copy_from_slice(v),
                None => out[at..at + n].fill(f64::NAN),
            }
            at += n;
        };
        if let Some(s) = &self.depth {
            put(s.values().as_ref().map(|v| &v[..]), 1);
        }
        if let Some(s) = &self.compass {
            put(s.values().as_ref().map(|v| &v[..]), 1);
        }
        if let Some(s) = &self.imu {
            put(s.values().as_ref().map(|v| &v[..]), 8);
        }
        if let Some(s) = &self.dvl {
            put(s.values().as_ref().map(|v| &v[..]), 4);
        }
        if let Some(s) = &self.gps {
            put(s.values().as_ref().map(|v| &v[..]), 2);
        }
    }
}
