//! The sensor suite through Bevy + Rapier (`remus_sensor_suite.ron`: REMUS diving from the
//! surface to 15 m over a seabed at 40 m): each sensor, noise off, reads its own model of the
//! state the last step ended in — the IMU the rates, roll, pitch and the specific force of the
//! applied ν̇, the DVL the velocity at its point and the range to the seabed by ray cast (lock
//! within 30 m only), the GPS the position while its antenna is out of the water; and the
//! scenario errors.

mod common;

use bevy::prelude::Transform;
use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3};
use bevy_hydrodynamics::{ContactForces, Imu};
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
/// the specific force (Fossen 2011 eq. 14.92) of the acceleration the body had over the step
/// before, the finite difference of ν (contacts included: the tests below).
#[test]
fn the_imu_reads_the_rates_attitude_and_specific_force_of_the_last_state() {
    let (_, rows, get) = run(EXACT);
    let dt = 0.01_f32 as f64; // the step the plugin integrates, Rapier's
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
    // the same difference, rounded twice (2e-14 here; in this flight, which touches nothing,
    // the free step's ν̇ that the IMU read before differs from it by up to 4e-9)
    assert!(worst_f < 1e-10, "{worst_f}");
}

/// An IMU on `file`'s vehicle, noise off, over `steps` steps (the simulation changed by `setup`
/// first): for each step its reading (taken at the step's start), the state at the step's
/// start, and what the contacts did in the step.
fn imu_flight(
    file: &str,
    steps: u64,
    setup: impl FnOnce(&mut hydro_scenario::simulation::Simulation),
) -> Vec<(Vector3<f64>, Row, ContactForces)> {
    let loaded = common::scenario(file, &["sensors={\"imu\": {}}"]);
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    setup(&mut sim);
    let mut out = Vec::new();
    while sim.step < steps {
        let before = sim.row();
        assert!(sim.step().is_none(), "diverged");
        let world = sim.app.world();
        let imu = world.get::<Imu>(sim.vehicle()).expect("an IMU");
        let contacts = *world.get::<ContactForces>(sim.vehicle()).expect("contacts");
        out.push((imu.reading.expect("a reading").accel, before, contacts));
    }
    out
}

/// REMUS 99 N heavy at rest on the seabed (`remus_on_seabed.ron`): its accelerometer reads the
/// reaction of the seabed, (0, 0, −g) in body axes, as an IMU at rest on a table does. (Fed the
/// free step's ν̇, in which the seabed does not push, it read f_z ≈ −8.3 m/s²: the body falling
/// with its net weight over its mass and added mass.)
#[test]
fn the_imu_at_rest_on_the_seabed_reads_minus_g() {
    let readings = imu_flight("remus_on_seabed.ron", 3000, |_| {});
    let mut worst: f64 = 0.0;
    for (f, row, _) in &readings[2000..] {
        let g_body = attitude(row).inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        worst = worst.max((f + g_body).norm());
        assert!(
            (f - Vector3::new(0.0, 0.0, -9.81)).norm() < 1e-3,
            "t = {}: {f}",
            row.t
        );
    }
    println!("at rest: |f + g_body| ≤ {worst:.2e} m/s²");
}

/// REMUS at 1.5 m/s into a fixed wall 2 m ahead: in the step after the contact the
/// accelerometer shows the impact, f_x = Δu/dt + (ω × v)_x − g_x, where Δu is the contact
/// impulse over the surge mass m − X_u̇ (the contacts act on the full M); the free step's ν̇,
/// which the IMU read before, shows only the propeller against the drag.
#[test]
fn the_imu_shows_a_wall_impact() {
    let loaded = common::scenario("remus_straight_neutral.ron", &[]);
    let nose = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin();
    let depth = loaded.scenario.initial.position[2] as f32;
    let surge_mass = loaded.vehicle.m_rb[(0, 0)] + loaded.vehicle.m_a[(0, 0)].abs();
    let mut impact = None;
    let readings = imu_flight("remus_straight_neutral.ron", 400, |sim| {
        // a 10 m × 10 m × 1 m slab across the track (Bevy: north is −Z, down is −Y)
        sim.app.world_mut().spawn((
            bevy_rapier3d::prelude::RigidBody::Fixed,
            bevy_rapier3d::prelude::Collider::cuboid(5.0, 5.0, 0.5),
            Transform::from_xyz(0.0, -depth, -(nose + 2.0 + 0.5) as f32),
        ));
    });
    // the step whose start shows the largest change of u from the step before
    for k in 1..readings.len() {
        let du = readings[k].1.nu[0] - readings[k - 1].1.nu[0];
        if impact.is_none_or(|(_, d): (usize, f64)| du < d) {
            impact = Some((k, du));
        }
    }
    let (k, du) = impact.expect("steps");
    let (f, row, _) = &readings[k];
    let dt = 0.01_f32 as f64; // the step the plugin integrates, Rapier's
    println!("t = {}: Δu = {du:.4} m/s, f_x = {:.2} m/s²", row.t, f.x);
    assert!(du < -0.5, "the wall stops the vehicle: Δu = {du}");
    let (v, w) = (row.nu.fixed_rows::<3>(0), row.nu.fixed_rows::<3>(3));
    let g_body = attitude(row).inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
    let want = du / dt + w.cross(&v)[0] - g_body.x;
    assert!(
        (f.x - want).abs() < 1e-9 * want.abs(),
        "{} against {want}",
        f.x
    );
    assert!(f.x < -50.0, "a spike of {} m/s², more than 5 g", f.x);
    // the spike is the impulse over the surge mass: u fell by J/(m − X_u̇) in the step before
    // (heading north: the contact's earth north is body x), and little else acted in it
    let impulse = -readings[k - 1].2.force.x * dt;
    let by_impulse = -impulse / surge_mass;
    println!("J = {impulse:.3} N·s, −J/(m − X_u̇) = {by_impulse:.4} m/s");
    assert!(
        (du - by_impulse).abs() < 0.005 * du.abs(),
        "Δu {du} against {by_impulse}"
    );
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
