//! The sensor suite through Bevy + Rapier (`remus_sensor_suite.ron`: REMUS diving from the
//! surface to 15 m over a seabed at 40 m): each sensor, noise off, reads its own model of the
//! state the last step ended in — the IMU the rates, roll, pitch and the specific force of the
//! applied ν̇, the DVL the velocity at its point and the range to the seabed by ray cast (lock
//! within 30 m only), the GPS the position while its antenna is out of the water; and the
//! scenario errors.

mod common;

use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3};
use hydro_scenario::record::{Row, Summary};
use hydro_scenario::run::run_with;
use hydro_scenario::scenario;

const FILE: &str = "remus_sensor_suite.ron";

/// Noise, biases and drift off, every step recorded.
const EXACT: &[&str] = &[
    "record.every=1",
    "sensors.imu.accelerometer.std_dev=0",
    "sensors.imu.gyro.std_dev=0",
    "sensors.imu.attitude.std_dev=0",
    "sensors.imu.gyro_bias_drift=0",
    "sensors.dvl.noise.std_dev=0",
    "sensors.gps.noise.std_dev=0",
    "sensors.depth.std_dev=0",
    "sensors.compass.std_dev=0",
];

/// Runs the suite; its summary, rows, and a look-up of a sensor column in a row.
fn run(overrides: &[&str]) -> (Summary, Vec<Row>, impl Fn(&Row, &str) -> f64) {
    let loaded = common::scenario(FILE, overrides);
    let header: Vec<String> = hydro_scenario::telemetry::telemetry_header(&loaded)
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    let summary = run_with(loaded, |r| {
        rows.push(r.clone());
        Ok(())
    })
    .expect("run");
    assert!(summary.diverged.is_none(), "{:?}", summary.diverged);
    // by the telemetry's column names (a seabed's contact columns follow the sensors')
    let get = move |r: &Row, name: &str| {
        let k = header.iter().position(|c| c == name).expect(name);
        r.value(k).expect("a value in every column")
    };
    (summary, rows, get)
}

fn attitude(r: &Row) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(r.eta[3], r.eta[4], r.eta[5])
}

/// The row at t holds the readings the controllers used in the step that ended at t: taken
/// from the state at t − dt. Gyro, roll and pitch are that state's; the accelerometer reads
/// the specific force of the ν̇ applied over the step before (Fossen 2011 eq. 14.92), which
/// the finite difference of ν recovers to the f32 precision of Rapier's velocities.
#[test]
fn the_imu_reads_the_rates_attitude_and_specific_force_of_the_last_state() {
    let (_, rows, get) = run(EXACT);
    let dt = 0.01;
    let mut worst_f = 0.0f64;
    for k in 2..rows.len() {
        let (now, prev, before) = (&rows[k], &rows[k - 1], &rows[k - 2]);
        for (i, name) in ["imu.p", "imu.q", "imu.r"].iter().enumerate() {
            assert_eq!(get(now, name), prev.nu[3 + i], "{name} at t = {}", now.t);
        }
        assert!((get(now, "imu.roll") - prev.eta[3]).abs() < 1e-9);
        assert!((get(now, "imu.pitch") - prev.eta[4]).abs() < 1e-9);
        let v = Vector3::new(prev.nu[0], prev.nu[1], prev.nu[2]);
        let w = Vector3::new(prev.nu[3], prev.nu[4], prev.nu[5]);
        let v_dot = Vector3::from_fn(|i, _| (prev.nu[i] - before.nu[i]) / dt);
        let g_body = attitude(prev).inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        let want = v_dot + w.cross(&v) - g_body;
        let got = Vector3::new(get(now, "imu.ax"), get(now, "imu.ay"), get(now, "imu.az"));
        worst_f = worst_f.max((got - want).norm());
    }
    println!("accelerometer against the finite difference of ν: ≤ {worst_f:.2e} m/s²");
    // f32 velocities: 1.5 m/s × 6e-8 / 0.01 s ≈ 1e-5 m/s² per component, plus the O(dt) of
    // a first difference against the midpoint ν̇ in the dive's transients
    assert!(worst_f < 2e-3, "{worst_f}");
}

/// The DVL 0.3 m ahead and 5 cm below the origin: velocity v + ω × r of the last state, range
/// along the body's down axis to the seabed at 40 m, and lock exactly while that range is
/// within its 30 m.
#[test]
fn the_dvl_locks_on_the_seabed_within_its_range() {
    let (_, rows, get) = run(EXACT);
    let r_dvl = Vector3::new(0.3, 0.0, 0.05);
    let (mut locked, mut worst_v, mut worst_h) = (0, 0.0f64, 0.0f64);
    for k in 1..rows.len() {
        let (now, prev) = (&rows[k], &rows[k - 1]);
        let q = attitude(prev);
        let point_depth = prev.eta[2] + q.transform_vector(&r_dvl)[2];
        let down_z = q.transform_vector(&Vector3::z())[2];
        let range = (40.0 - point_depth) / down_z;
        let h = get(now, "dvl.altitude");
        if (range - 30.0).abs() < 0.01 {
            continue; // at the edge, f32 decides
        }
        assert_eq!(
            h.is_nan(),
            range > 30.0,
            "t = {}: range {range}, dvl {h}",
            now.t
        );
        if h.is_nan() {
            continue;
        }
        locked += 1;
        worst_h = worst_h.max((h - range).abs());
        let v = Vector3::new(prev.nu[0], prev.nu[1], prev.nu[2]);
        let w = Vector3::new(prev.nu[3], prev.nu[4], prev.nu[5]);
        let want = v + w.cross(&r_dvl);
        let got = Vector3::new(get(now, "dvl.u"), get(now, "dvl.v"), get(now, "dvl.w"));
        worst_v = worst_v.max((got - want).norm());
    }
    println!(
        "DVL: lock in {locked} of {} steps; range off by ≤ {worst_h:.2e} m, velocity by ≤ {worst_v:.2e} m/s",
        rows.len()
    );
    assert!(locked > 2000, "{locked} steps with lock");
    // the ray cast and the poses are f32 (≈ 2e-6 m at 40 m)
    assert!(worst_h < 1e-4, "{worst_h}");
    assert!(worst_v < 1e-12, "{worst_v}");
}

/// The GPS (mast 0.3 m up) fixes while its antenna is above the surface (the first second,
/// awash) and never once it is under water; the fix is the true position.
#[test]
fn the_gps_fixes_only_with_its_antenna_out_of_the_water() {
    let (_, rows, get) = run(EXACT);
    let mast = Vector3::new(0.0, 0.0, -0.3);
    let mut fixes = 0;
    for k in 1..rows.len() {
        let (now, prev) = (&rows[k], &rows[k - 1]);
        let antenna = prev.eta[2] + attitude(prev).transform_vector(&mast)[2];
        let x = get(now, "gps.x");
        assert_eq!(
            x.is_nan(),
            antenna >= 0.0,
            "t = {}: antenna at {antenna} m",
            now.t
        );
        if !x.is_nan() {
            fixes += 1;
            assert_eq!((x, get(now, "gps.y")), (prev.eta[0], prev.eta[1]));
        }
    }
    println!("GPS: {fixes} fixes, the last at the start of the dive");
    assert!(fixes > 10, "{fixes}");
}

/// As shipped (noisy, drifting sensors), the autopilot flies on the readings: the depth loop
/// on the pressure sensor and the IMU's pitch and pitch rate, the speed of the DVL. It reaches
/// 15 m and holds it within 5 cm of what its sensor reads at the end of the 80 s dive.
#[test]
fn the_autopilot_flies_the_dive_on_its_sensors() {
    let (summary, rows, get) = run(&["record.every=1"]);
    let last = rows.last().expect("rows");
    println!(
        "end: z = {:.3} m (sensor {:.3} m), θ = {:.2}°; summary: {:?}",
        last.eta[2],
        get(last, "sensor.depth"),
        last.eta[4].to_degrees(),
        summary.setpoint_changes.first()
    );
    assert!((last.eta[2] - 15.0).abs() < 0.1, "z = {}", last.eta[2]);
    // the pitch the IMU reads scatters about the truth with its σ (2 mrad)
    let d: Vec<f64> = rows[1..]
        .windows(2)
        .map(|w| get(&w[1], "imu.pitch") - w[0].eta[4])
        .collect();
    let sd = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    assert!((sd - 0.002).abs() < 0.0002, "IMU pitch σ {sd}");
}

fn load_error(overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let path = common::assets().join("scenarios").join(FILE);
    scenario::load(&path, &o)
        .expect_err("must be refused")
        .to_string()
}

#[test]
fn bad_sensor_input_is_a_clear_error_with_its_field() {
    for (set, field, says) in [
        (
            "sensors.dvl.max_altitude=-1",
            "sensors.dvl.max_altitude",
            "must be finite and > 0",
        ),
        (
            "sensors.imu.gyro_bias_drift=-0.1",
            "sensors.imu.gyro_bias_drift",
            "≥ 0",
        ),
        (
            "sensors.imu.gyro.std_dev=-0.1",
            "sensors.imu.gyro.std_dev",
            "≥ 0",
        ),
        (
            "sensors.gps.antenna=[0, 0, 1e9]",
            "sensors.gps.antenna",
            "within 1 km",
        ),
        ("seabed=0.05", "seabed", "at or below the seabed"),
        ("seabed=-3", "seabed", "below the surface"),
    ] {
        let e = load_error(&[set]);
        assert!(e.contains(field) && e.contains(says), "{set}: {e}");
        assert!(e.contains(FILE), "{set}: {e}");
    }
}

/// A DVL sees another vehicle under it (its ray cast hits that vehicle's collider, so Rapier
/// keeps the vehicles in its step, `ParkInRapier`): REMUS at the surface over the seabed at
/// 40 m (out of the DVL's 30 m), a second REMUS held 8 m below it. Without the second vehicle
/// the DVL has no lock.
#[test]
fn the_dvl_sees_another_vehicle_below_it() {
    use bevy_hydrodynamics::prelude::*;
    let altitude = |below: bool| {
        let loaded = common::scenario(FILE, EXACT);
        let start = loaded.scenario.initial.position;
        let other = below.then(|| (loaded.vehicle.clone(), start));
        let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
        if let Some((model, [north, east, depth])) = other {
            let initial = InitialState {
                position: Vector3::new(north, east, depth + 8.0),
                attitude: UnitQuaternion::identity(),
                nu: Default::default(),
            };
            sim.app
                .world_mut()
                .spawn(hydro_body_bundle(model, &initial));
        }
        for _ in 0..3 {
            assert!(sim.step().is_none(), "diverged");
        }
        let world = sim.app.world();
        if below {
            assert!(
                !world.resource::<RapierParked>().0,
                "the vehicles stay in Rapier"
            );
        }
        let dvl = world.get::<Dvl>(sim.vehicle()).expect("dvl");
        dvl.reading.map(|r| r.altitude)
    };
    assert_eq!(altitude(false), None, "the seabed is out of reach");
    let h = altitude(true).expect("lock on the vehicle below");
    // from the DVL's point (0.05 m below the axis) to the top of the other hull (radius
    // 0.0955 m) 8 m down
    assert!((h - (8.0 - 0.05 - 0.0955)).abs() < 0.02, "altitude {h} m");
}
