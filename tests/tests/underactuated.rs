//! The X4-AUV underactuated in sway through Bevy + Rapier: seed 003 §V's tracking law following
//! a circle, and the go-to-point with a final heading (seed 003 VII), both writing only the
//! surge force and the yaw moment of its thrust allocation; and their bad input.

mod common;

use bevy_hydrodynamics::model::control::{PlanarModel, wrap_angle};
use common::{load_error_at as load_error, run};
use hydro_scenario::record::Row;

/// The last time \[s\] the vehicle was 5 cm or more off the circle of radius 3 m about the
/// origin (0 if never).
fn last_off_the_circle(rows: &[Row]) -> f64 {
    let radial = |r: &Row| r.eta[0].hypot(r.eta[1]) - 3.0;
    rows.iter()
        .rposition(|r| radial(r).abs() >= 0.05)
        .map_or(0.0, |k| rows[k].t)
}

/// From 1 m outside the circle (R = 3 m, 0.3 m/s) and 30° off, the X4-AUV closes on the circle
/// and stays on it; its steady sideslip and yaw rate are the reference's (v_r = −0.176 m/s
/// from the sway balance m11 u r = −d22(v) v, r_r = U/R = 0.1 rad/s).
#[test]
fn the_x4_follows_a_circle_with_surge_and_yaw_only() {
    let (summary, rows) = run("x4_circle_tracking.ron", &[]);
    let e = summary.circle_error.expect("circle figures");
    let last_out = last_off_the_circle(&rows);
    println!(
        "circle R = 3 m: radial error RMS {:.4} m, max {:.3} m; second half RMS {:.4} m, max {:.4} m; within 5 cm from {last_out:.1} s; steady u {:.4}, v {:.4} m/s, r {:.5} rad/s",
        e.rms,
        e.max,
        e.rms_second_half,
        e.max_second_half,
        summary.steady_u,
        summary.steady_v,
        summary.steady_yaw_rate
    );
    assert!(
        e.rms_second_half < 0.02 && e.max_second_half < 0.05,
        "{e:?}"
    );
    assert!(last_out < 100.0, "within 5 cm only from {last_out} s");
    assert!(
        (summary.steady_v + 0.176).abs() < 0.01 && (summary.steady_yaw_rate - 0.1).abs() < 1e-3,
        "sideslip {} m/s, yaw rate {} rad/s",
        summary.steady_v,
        summary.steady_yaw_rate
    );
}

/// The same law on the X4's ellipsoidal hull, where m11 ≠ m22 (its sway added mass is larger than
/// its surge's), so that the law's Coriolis compensation, −(m11 − m22)(u v − u_r v_r) in τ_r
/// (seed 003 eq 63), is at work: from the same start it closes on the circle and stays on it.
/// With that term's sign flipped the yaw loop fights a moment it should cancel: the radial
/// error is four times as large and the vehicle reaches the circle twice as late (the sphere,
/// m11 = m22, cannot tell).
#[test]
fn the_x4_ellipsoid_follows_the_circle_with_its_unequal_masses_compensated() {
    let x4 = common::vehicle("x4_auv_ellipsoid.ron", &[]);
    let p = PlanarModel::of_vehicle(&x4).expect("physical");
    println!(
        "ellipsoid: m11 {:.3} kg, m22 {:.3} kg",
        p.mass[0], p.mass[1]
    );
    assert!((p.mass[1] - p.mass[0]).abs() > 0.1 * p.mass[0], "{p:?}");
    let (summary, rows) = run(
        "x4_circle_tracking.ron",
        &["vehicle=../vehicles/x4_auv_ellipsoid.ron"],
    );
    let e = summary.circle_error.expect("circle figures");
    let last_out = last_off_the_circle(&rows);
    println!(
        "ellipsoid on R = 3 m: second half RMS {:.2e} m, max {:.2e} m; within 5 cm from {last_out:.1} s; yaw rate {:.5} rad/s",
        e.rms_second_half, e.max_second_half, summary.steady_yaw_rate
    );
    // measured: RMS 4.0 mm, max 12.4 mm, within 5 cm from 48 s (the flipped sign: 18.4 mm,
    // 51.2 mm, 100.5 s); the hull's heave and pitch, which the planar law does not see, keep
    // it from the sphere's micrometres
    assert!(
        e.rms_second_half < 0.01 && e.max_second_half < 0.025,
        "{e:?}"
    );
    assert!(last_out < 80.0, "within 5 cm only from {last_out} s");
    assert!(
        (summary.steady_yaw_rate - 0.1).abs() < 1e-4,
        "{}",
        summary.steady_yaw_rate
    );
}

/// In a 0.05 m/s current (a sixth of the speed) the law, which has no integral action, leaves
/// a radial error that comes round with the lap but does not grow: the drag the current adds or
/// takes away (≈ 0.45 N at the front and back of the lap) against the along-track gain k5 =
/// 1 N/m, which seed 003's condition k5 < d22 k6 / m11 keeps small on this lightly damped hull.
#[test]
fn in_a_current_the_circle_error_stays_bounded() {
    let (summary, _) = run(
        "x4_circle_tracking.ron",
        &["environment.current=[0.05, 0, 0]", "duration=400"],
    );
    let e = summary.circle_error.expect("circle figures");
    println!(
        "current 0.05 m/s north: radial error RMS {:.3} m, max {:.3} m; second half RMS {:.3} m, max {:.3} m",
        e.rms, e.max, e.rms_second_half, e.max_second_half
    );
    assert!(
        e.max_second_half <= e.max && e.max_second_half < 0.5 * 3.0,
        "{e:?}"
    );
}

/// The law's model comes from the vehicle file: M = M_RB + M_A diagonal, the damping's terms.
#[test]
fn the_tracking_model_is_the_vehicles() {
    let x4 = common::vehicle("x4_auv_sphere.ron", &[]);
    let p = PlanarModel::of_vehicle(&x4).expect("physical");
    let m = 14.561281949388688 + 7.280640974694344;
    assert!((p.mass[0] - m).abs() < 1e-12 && (p.mass[1] - m).abs() < 1e-12);
    assert!((p.mass[2] - 0.1310515375444982).abs() < 1e-12, "{p:?}");
    assert_eq!(p.linear, [0.0, 0.0, 0.05]);
    assert_eq!(p.quadratic, [17.10950629053171, 17.10950629053171, 0.13]);
    let remus = common::vehicle("remus100.ron", &[]);
    let e = PlanarModel::of_vehicle(&remus).expect_err("a coefficient model");
    assert!(e.contains("`Physical` hydrodynamics"), "{e}");
}

#[test]
fn a_tracking_run_is_bit_identical() {
    let lines = |rows: &[Row]| rows.iter().map(Row::csv_line).collect::<Vec<_>>();
    let (a, rows_a) = run("x4_circle_tracking.ron", &["duration=30"]);
    let (b, rows_b) = run("x4_circle_tracking.ron", &["duration=30"]);
    assert_eq!(a, b);
    assert!(lines(&rows_a) == lines(&rows_b));
}

/// To 10 m north, 5 m east, facing west: the X4-AUV gets there (within the 0.1 m arrival radius,
/// then the sway it coasts with after its last turn; it steers again beyond 0.2 m) and ends at
/// the heading, at rest.
#[test]
fn the_x4_goes_to_a_point_and_ends_at_its_heading() {
    let (summary, rows) = run("x4_go_to_point.ron", &[]);
    let g = summary.goto.expect("goto figures");
    let from = g.within_half_a_metre_from.expect("arrived");
    let distance = |r: &Row| (r.eta[0] - 10.0).hypot(r.eta[1] - 5.0);
    let arrived = rows
        .iter()
        .position(|r| distance(r) < 0.1)
        .expect("within 0.1 m");
    let worst = rows[arrived..].iter().map(distance).fold(0.0, f64::max);
    println!(
        "goto (10, 5, −90°): within 0.5 m from {from:.1} s, within 0.1 m at {:.1} s and at most {worst:.3} m away after, final distance {:.3} m, heading error {:.2e} rad, speed {:.4} m/s",
        rows[arrived].t, g.final_distance, g.final_heading_error, g.final_speed
    );
    assert!(
        g.final_distance < 0.2 && worst < 0.25,
        "{g:?}, worst {worst}"
    );
    assert!(g.final_heading_error.abs() < 0.01, "{g:?}");
    assert!(from < 40.0 && g.final_speed < 0.01, "{g:?}");
    let last = rows.last().expect("rows");
    assert!(wrap_angle(last.eta[5] + std::f64::consts::FRAC_PI_2).abs() < 0.01);
}

fn shipped(file: &str) -> std::path::PathBuf {
    common::assets().join("scenarios").join(file)
}

/// A shipped scenario's text with `from` replaced by `to`, written next to the shipped ones
/// (so the vehicle's relative path holds) under a name of its own.
fn edited(file: &str, from: &str, to: &str, name: &str) -> (std::path::PathBuf, String) {
    let text = std::fs::read_to_string(shipped(file)).expect("file");
    assert!(text.contains(from), "{from}");
    let text = text.replace(from, to);
    let dir = std::env::temp_dir().join(format!("hydro_underactuated_{name}"));
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).expect("dir");
    let vehicles = dir.join("vehicles");
    std::fs::create_dir_all(&vehicles).expect("dir");
    std::fs::copy(
        common::assets().join("vehicles/x4_auv_sphere.ron"),
        vehicles.join("x4_auv_sphere.ron"),
    )
    .expect("vehicle");
    let path = scenarios.join(file);
    std::fs::write(&path, &text).expect("write");
    (path, text)
}

/// Loading `file` with `from` edited to `to` (a NaN: overrides go through JSON, which has
/// none) fails naming the file, the edited line, `field` and `message`.
fn assert_edit_fails(file: &str, (from, to): (&str, &str), field: &str, message: &str) {
    let (path, text) = edited(file, from, to, &field.replace('.', "_"));
    let e = load_error(&path, &[]);
    assert!(
        e.contains(&format!("{file}:{}:", line_of(&text, to)))
            && e.contains(field)
            && e.contains(message),
        "{e}"
    );
}

/// The 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect("line") + 1
}

/// Loading the shipped `file` with `setting` fails with every one of `needles` in the error;
/// returns it.
fn assert_fails(file: &str, setting: &str, needles: &[&str]) -> String {
    let e = load_error(&shipped(file), &[setting]);
    for n in needles {
        assert!(e.contains(n), "{setting}: `{n}` not in: {e}");
    }
    e
}

#[test]
fn bad_circles_are_clear_errors_with_file_field_and_line() {
    let file = "x4_circle_tracking.ron";
    let text = std::fs::read_to_string(shipped(file)).expect("file");
    let at = format!("{file}:{}:", line_of(&text, "circle: (north"));
    for radius in ["0", "-3"] {
        assert_fails(
            file,
            &format!("autopilot.mission.circle.radius={radius}"),
            &[
                &at,
                "autopilot.mission.circle.radius",
                "must be finite and > 0",
            ],
        );
    }
    assert_edit_fails(
        file,
        ("radius: 3.0", "radius: NaN"),
        "autopilot.mission.circle.radius",
        "NaN m",
    );
    assert_fails(
        file,
        "autopilot.mission.circle.speed=0",
        &["autopilot.mission.circle.speed"],
    );
    // a circle and waypoints at once
    assert_fails(
        file,
        "autopilot.mission.waypoints=[[0, 0, 10]]",
        &["autopilot.mission", "one of"],
    );
    // a circle for an autopilot without the loop
    assert_fails(
        "x4_sphere_heading.ron",
        r#"autopilot.setpoints[1].circle={"north":0,"east":0,"radius":3,"speed":0.3,"clockwise":true}"#,
        &["autopilot.setpoints[1].circle", "no `tracking` loop"],
    );
}

#[test]
fn bad_tracking_loops_are_clear_errors() {
    let file = "x4_circle_tracking.ron";
    let text = std::fs::read_to_string(shipped(file)).expect("file");
    // a DOF the X4's allocation (surge, pitch, yaw) does not command, a channel it lacks
    assert_fails(
        file,
        r#"autopilot.controllers.tracking.surge={"Allocation":"Sway"}"#,
        &[
            &format!("{file}:{}:", line_of(&text, "surge: Allocation")),
            "autopilot.controllers.tracking.surge",
            "not Sway",
        ],
    );
    assert_fails(
        file,
        r#"autopilot.controllers.tracking.yaw={"Channel":"rudder"}"#,
        &["autopilot.controllers.tracking.yaw", "no channel `rudder`"],
    );
    // the seed's conditions: k2, k5, k6 > 0
    for k in ["k2", "k5", "k6"] {
        assert_fails(
            file,
            &format!("autopilot.controllers.tracking.gains.{k}=-1"),
            &[
                &format!("autopilot.controllers.tracking.gains.{k}"),
                &format!("{k} > 0"),
            ],
        );
    }
    // k5 above d22 k6 / m11 = 2.76 N/m on this circle; k3 not above d22 − d11
    assert_fails(
        file,
        "autopilot.controllers.tracking.gains.k5=3",
        &["autopilot.mission.circle", "gains.k5", "d22 k6 / m11"],
    );
    assert_fails(
        file,
        "autopilot.controllers.tracking.gains.k3=-2",
        &["gains.k3", "d22 − d11"],
    );
    // a vehicle with a coefficient model has no diagonal damping for the law
    assert_fails(
        "remus_depth_step_1m.ron",
        r#"autopilot.controllers.tracking={"surge":{"Channel":"propeller"},"yaw":{"Channel":"rudder"},"gains":{"k1":1,"k2":1,"k3":1,"k5":1,"k6":1}}"#,
        &["autopilot.controllers.tracking", "`Physical` hydrodynamics"],
    );
}

#[test]
fn bad_goto_input_is_a_clear_error() {
    let file = "x4_go_to_point.ron";
    assert_edit_fails(
        file,
        ("north: 10.0", "north: NaN"),
        "autopilot.mission.goto.north",
        "not a finite number",
    );
    assert_fails(
        file,
        "autopilot.controllers.goto.gains.k=-0.6",
        &["autopilot.controllers.goto.gains.k", "> 0"],
    );
    assert_fails(
        file,
        r#"autopilot.controllers.goto.yaw={"Allocation":"Roll"}"#,
        &["autopilot.controllers.goto.yaw", "not Roll"],
    );
}
