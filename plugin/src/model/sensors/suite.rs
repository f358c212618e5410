//! A vehicle's sensor suite as a scenario (or an app) describes it: each sensor optional, one
//! seed for all, each sensor drawing from its own stream of it.

use serde::{Deserialize, Serialize};

use super::noise::{NoiseSpec, SplitMix64};
use super::{DvlSpec, GpsSpec, ImuSpec};

/// The vehicle's sensors, each optional, with their noise. Controllers read them instead of
/// the truth ([`crate::plugins::control::measured_state`]).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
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
}

/// The stream index of each sensor in [`SensorsSpec::seed_of`].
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

impl SensorsSpec {
    /// The seed of a sensor's stream (SplitMix64 of seed + its index: independent streams).
    pub fn seed_of(&self, stream: SensorStream) -> u64 {
        SplitMix64::new(self.seed.wrapping_add(stream as u64)).next_u64()
    }

    /// Checks every sensor; the error is (field, message), the field relative to the suite
    /// (`imu.gyro.std_dev`).
    pub fn validate(&self) -> Result<(), (String, String)> {
        fn within(name: &'static str) -> impl Fn((String, String)) -> (String, String) {
            move |(f, m)| (format!("{name}.{f}"), m)
        }
        for (name, spec) in [("depth", self.depth), ("compass", self.compass)] {
            if let Some(n) = spec {
                n.validate().map_err(within(name))?;
            }
        }
        if let Some(s) = &self.imu {
            s.validate().map_err(within("imu"))?;
        }
        if let Some(s) = &self.dvl {
            s.validate().map_err(within("dvl"))?;
        }
        if let Some(s) = &self.gps {
            s.validate().map_err(within("gps"))?;
        }
        Ok(())
    }
}
