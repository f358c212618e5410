//! Sensors: what controllers read instead of the truth when a vehicle has them. Each is a
//! plain struct with its own seeded noise generator ([`noise`]), so runs stay bit-identical;
//! the Bevy side is [`crate::plugins::sensors`] (one component and plugin each).
//!
//! | sensor | file | measurement |
//! |---|---|---|
//! | pressure depth | [`depth`] | z + b + σ n \[m\] |
//! | compass | [`compass`] | wrap(ψ + b + σ n) \[rad\] |
//! | IMU | [`imu`] | specific force \[m/s²\], rates with drifting bias \[rad/s\], roll, pitch \[rad\] |
//! | DVL | [`dvl`] | velocity over ground at its point \[m/s\], with bottom lock only |
//! | GPS | [`gps`] | north, east \[m\], with the antenna above the surface only |
//! | noise | [`noise`] | SplitMix64, Box–Muller |

pub mod compass;
pub mod depth;
pub mod dvl;
pub mod gps;
pub mod imu;
pub mod noise;

pub use compass::Compass;
pub use depth::DepthSensor;
pub use dvl::{Dvl, DvlReading, DvlSpec};
pub use gps::{Gps, GpsSpec};
pub use imu::{Imu, ImuReading, ImuSpec, Motion};
pub use noise::{Gaussian, NoiseSpec, NoisyChannel, SplitMix64};

/// Checks a sensor's mounting point: finite, within 1 km of the body origin \[m\].
fn check_position(p: &[f64; 3]) -> Result<(), (String, String)> {
    if p.iter().all(|x| x.is_finite() && x.abs() <= 1e3) {
        return Ok(());
    }
    Err((
        "position".into(),
        format!("{p:?}: a sensor's position must be finite and within 1 km of the body origin"),
    ))
}
