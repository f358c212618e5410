//! The sensors' telemetry columns: one group per sensor the scenario gives the vehicle, each
//! value its last reading, `NaN` while it has none (a DVL without bottom lock, a GPS under
//! water).

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;

/// Columns of each sensor, in the order of [`columns`].
const DEPTH: &[&str] = &["sensor.depth"];
const COMPASS: &[&str] = &["sensor.heading"];
const IMU: &[&str] = &[
    "imu.ax",
    "imu.ay",
    "imu.az",
    "imu.p",
    "imu.q",
    "imu.r",
    "imu.roll",
    "imu.pitch",
];
const DVL: &[&str] = &["dvl.u", "dvl.v", "dvl.w", "dvl.altitude"];
const GPS: &[&str] = &["gps.x", "gps.y"];

/// The sensor columns for a suite: depth \[m\], heading \[rad\]; IMU specific force \[m/s²\], rates
/// \[rad/s\], roll and pitch \[rad\]; DVL velocity \[m/s\] and altitude \[m\]; GPS north, east \[m\].
pub fn columns(suite: &SensorsSpec) -> Vec<&'static str> {
    let groups = [
        (suite.depth.is_some(), DEPTH),
        (suite.compass.is_some(), COMPASS),
        (suite.imu.is_some(), IMU),
        (suite.dvl.is_some(), DVL),
        (suite.gps.is_some(), GPS),
    ];
    groups
        .into_iter()
        .filter(|(on, _)| *on)
        .flat_map(|(_, cols)| cols.iter().copied())
        .collect()
}

/// The entity's readings in the order of [`columns`].
pub fn values(suite: &SensorsSpec, world: &World, entity: Entity) -> Vec<f64> {
    let mut out = Vec::new();
    let mut group = |n: usize, reading: Option<Vec<f64>>| {
        out.extend(reading.unwrap_or_else(|| vec![f64::NAN; n]));
    };
    if suite.depth.is_some() {
        let r = world.get::<DepthSensor>(entity).and_then(|s| s.reading);
        group(DEPTH.len(), r.map(|z| vec![z]));
    }
    if suite.compass.is_some() {
        let r = world.get::<Compass>(entity).and_then(|s| s.reading);
        group(COMPASS.len(), r.map(|psi| vec![psi]));
    }
    if suite.imu.is_some() {
        let r = world.get::<Imu>(entity).and_then(|s| s.reading);
        group(
            IMU.len(),
            r.map(|r| {
                let mut v: Vec<f64> = r.accel.iter().chain(r.gyro.iter()).copied().collect();
                v.extend([r.roll, r.pitch]);
                v
            }),
        );
    }
    if suite.dvl.is_some() {
        let r = world.get::<Dvl>(entity).and_then(|s| s.reading);
        group(
            DVL.len(),
            r.map(|r| {
                let mut v: Vec<f64> = r.velocity.iter().copied().collect();
                v.push(r.altitude);
                v
            }),
        );
    }
    if suite.gps.is_some() {
        let r = world.get::<Gps>(entity).and_then(|s| s.reading);
        group(GPS.len(), r.map(|xy| xy.to_vec()));
    }
    out
}
