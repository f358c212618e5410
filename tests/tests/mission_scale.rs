//! Fidelity at mission scale: the state is integrated in f64 wherever the vehicle is (the same
//! track 0, 10 and 100 km from the origin, contacts there too), slow motions are not lost to
//! f32, and the step is second order on the whole state (the midpoint rule, η and ν together).

mod common;

use bevy_hydrodynamics::prelude::*;
use hydro_scenario::record::Row;

/// REMUS's straight, neutral run started `north`, `east` \[m\] from the origin: the track
/// relative to the start (north, east, depth) of every step.
fn relative_track(file: &str, north: f64, east: f64, extra: &[&str]) -> Vec<[f64; 3]> {
    let position = format!("initial.position=[{north:.1}, {east:.1}, 50.0]");
    let mut overrides = vec![position.as_str()];
    overrides.extend_from_slice(extra);
    let (_, rows) = common::run(file, &overrides);
    rows.iter()
        .map(|r: &Row| [r.eta[0] - north, r.eta[1] - east, r.eta[2]])
        .collect()
}

/// The largest difference between two tracks \[m\].
fn largest_difference(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0f64, f64::max))
        .fold(0.0, f64::max)
}

#[test]
fn the_same_run_10_and_100_km_from_the_origin_gives_the_same_track() {
    let file = "remus_straight_neutral.ron";
    let home = relative_track(file, 0.0, 0.0, &[]);
    let run: f64 = home
        .windows(2)
        .map(|w| ((0..3).map(|k| (w[1][k] - w[0][k]).powi(2)).sum::<f64>()).sqrt())
        .sum();
    assert!(run > 80.0, "REMUS ran {run} m");
    for (north, east) in [(10_000.0, 0.0), (0.0, -10_000.0), (100_000.0, 70_000.0)] {
        let far = relative_track(file, north, east, &[]);
        let distance = f64::hypot(north, east);
        let worst = largest_difference(&home, &far);
        println!("{north} m N, {east} m E: largest track difference {worst:e} m");
        // f64 rounding of the absolute position: an ulp of 100 km is 1.5e-11 m
        assert!(
            worst <= 1e-9 * distance,
            "{north} N {east} E: the track moved by {worst} m"
        );
    }
}

#[test]
fn a_vehicle_resting_on_the_seabed_100_km_out_rests_as_it_does_at_home() {
    // over the last of 10 s: the mean vertical contact force, the depth, the drift
    let rest = |north: f64| {
        let loaded = common::scenario(
            "remus_on_seabed.ron",
            &[&format!("initial.position=[{north:.1}, 0.0, 59.5]")],
        );
        let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
        let mut push = 0.0;
        while sim.step < 1000 {
            assert!(sim.step().is_none(), "diverged");
            if sim.step > 900 {
                let forces = sim
                    .app
                    .world()
                    .get::<ContactForces>(sim.vehicle())
                    .expect("forces");
                push -= forces.force.z / 100.0;
            }
        }
        let row = sim.row();
        (push, row.eta[2], row.eta[0] - north)
    };
    let (home, far) = (rest(0.0), rest(100_000.0));
    println!("at home {home:?}, 100 km north {far:?}");
    assert!(
        home.0 > 40.0,
        "the seabed carries the vehicle: {} N",
        home.0
    );
    assert!((home.1 - 59.905).abs() < 2e-3, "rests at {} m", home.1);
    assert!((far.0 - home.0).abs() < 2.0, "{far:?} against {home:?}");
    assert!(
        (far.1 - home.1).abs() < 1e-3,
        "depth {} against {}",
        far.1,
        home.1
    );
    assert!(
        (far.2 - home.2).abs() < 1e-2,
        "drift {} against {}",
        far.2,
        home.2
    );
}

#[test]
fn a_vehicle_sinking_at_ten_micrometres_a_second_sinks() {
    // neutral REMUS, G above B removed, propeller stopped, started sinking at w = 1e-5 m/s:
    // only damping acts on it, and |Z_w|w|| w² is ≈ 1e-8 N
    let v = common::vehicle(
        "remus100.ron",
        &["buoyancy.force=299.0", "rigid_body.r_g=[0,0,0]"],
    );
    let stop = [("rudder", 0.0), ("stern_plane", 0.0), ("propeller", 0.0)];
    let loaded = common::custom(
        v,
        common::at([0.0, 0.0, 50.0], [0.0, 0.0, 1e-5, 0.0, 0.0, 0.0]),
        vec![common::commands(0.0, &stop)],
        60.0,
        0.01,
    );
    let mut rows = Vec::new();
    hydro_scenario::run::run_with(loaded, |r| {
        rows.push(r.clone());
        Ok(())
    })
    .expect("run");
    let dt = 0.01;
    let integral: f64 = rows
        .windows(2)
        .map(|w| 0.5 * (w[0].nu[2] + w[1].nu[2]) * dt)
        .sum();
    let sunk = rows.last().expect("rows").eta[2] - rows[0].eta[2];
    println!("sank {sunk:e} m, ∫w dt = {integral:e} m");
    assert!(sunk > 5e-4, "sank {sunk} m in 60 s");
    assert!(
        (sunk - integral).abs() < 1e-5 * integral,
        "sank {sunk} m, ∫w dt = {integral} m"
    );
}

/// Position (north, east, depth) of `remus_turn_10.ron` at 40 s, run with step `dt` \[s\].
fn turn_at_40_s(dt: f64) -> [f64; 3] {
    let (_, rows) = common::run("remus_turn_10.ron", &[&format!("dt={dt}"), "duration=40"]);
    let last = rows.last().expect("rows");
    assert!((last.t - 40.0).abs() < 1e-9, "ends at {}", last.t);
    [last.eta[0], last.eta[1], last.eta[2]]
}

#[test]
fn the_turn_converges_at_second_order_in_dt() {
    let dts = [0.04, 0.02, 0.01, 0.005];
    let errors: Vec<f64> = dts
        .iter()
        .map(|&dt| {
            let coarse = turn_at_40_s(dt);
            let fine = turn_at_40_s(dt / 4.0);
            largest_difference(&[coarse], &[fine])
        })
        .collect();
    for (dt, e) in dts.iter().zip(&errors) {
        println!("dt = {dt} s: |x(dt) − x(dt/4)| = {e:e} m");
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!("observed order {order:.3}");
        // the error's dt³ part still shows at the coarsest steps (2.45, 2.31, 2.14 measured)
        assert!(
            (1.8..2.6).contains(&order),
            "halving dt divided the error by {} (order {order})",
            w[0] / w[1]
        );
    }
}
