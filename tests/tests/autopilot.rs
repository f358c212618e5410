//! The autopilot through Bevy + Rapier on the nonlinear REMUS (Prestero's coefficient model):
//! seed 001 ch. 4's depth/pitch cascade holding depth after 1 m and 10 m steps, with the
//! measured buoyancy (B = 306 N) and neutral (B = W = 299 N); and the scenario errors.

mod common;

use common::run;
use hydro_scenario::record::Row;

/// The last time |z − z_d| was 5 cm or more \[s\], and the largest |ψ| after it \[rad\].
fn held_from(rows: &[Row], z_d: f64) -> (f64, f64) {
    let last_out = rows
        .iter()
        .rposition(|r| (r.eta[2] - z_d).abs() >= 0.05)
        .unwrap_or(0);
    let psi = rows[last_out..]
        .iter()
        .map(|r| r.eta[5].abs())
        .fold(0.0, f64::max);
    (rows[last_out].t, psi)
}

/// The depth step: settles (2 %), and from some time on stays within 5 cm of the set-point
/// for at least the last 20 s of the run, heading held.
fn depth_step(file: &str, z_d: f64, buoyancy: &[&str]) {
    let (summary, rows) = run(file, buoyancy);
    let step = summary
        .setpoint_changes
        .iter()
        .find(|c| c.signal == "depth" && c.figures.t > 1.0)
        .expect("the depth step");
    let f = &step.figures;
    let settling = f.settling_time.expect("the depth settles within 2 %");
    let (t_hold, dpsi) = held_from(&rows, z_d);
    let end = rows.last().map_or(0.0, |r| r.t);
    println!(
        "{file} {buoyancy:?}: from {:.3} m, rise {:?} s, settling (2 %) {settling:.2} s, overshoot {:.2} %, error at the end {:.4} m; within 5 cm from t = {t_hold:.2} s ({:.2} s after the step) to the end ({end} s), |ψ| ≤ {dpsi:.4} rad",
        f.from,
        f.rise_time,
        f.overshoot_percent,
        f.steady_state_error,
        t_hold - f.t
    );
    assert!(
        t_hold < end - 20.0,
        "{file} {buoyancy:?}: not within 5 cm until {t_hold} s"
    );
    assert!(
        dpsi < 0.05,
        "{file} {buoyancy:?}: heading off by {dpsi} rad"
    );
}

#[test]
fn remus_holds_a_1_m_depth_step_within_5_cm() {
    depth_step("remus_depth_step_1m.ron", 11.0, &[]);
    depth_step(
        "remus_depth_step_1m.ron",
        11.0,
        &["vehicle.buoyancy.force=299"],
    );
}

#[test]
fn remus_holds_a_10_m_depth_step_within_5_cm() {
    depth_step("remus_depth_step_10m.ron", 20.0, &[]);
    depth_step(
        "remus_depth_step_10m.ron",
        20.0,
        &["vehicle.buoyancy.force=299"],
    );
}

/// The error text of loading a shipped scenario with overrides.
fn load_error(file: &str, overrides: &[&str]) -> String {
    common::load_error_at(&common::assets().join("scenarios").join(file), overrides)
}

#[test]
fn bad_autopilot_input_is_a_clear_error_with_file_field_and_line() {
    let file = "remus_depth_step_1m.ron";
    let e = load_error(
        file,
        &[r#"autopilot.controllers.depth.output={"Channel":"elevator"}"#],
    );
    assert!(
        e.contains("remus_depth_step_1m.ron:")
            && e.contains("autopilot.controllers.depth.output")
            && e.contains(
                "no channel `elevator`; the vehicle's channels are: propeller, rudder, stern_plane"
            ),
        "{e}"
    );
    let e = load_error(file, &["autopilot.setpoints[1].depth=150"]);
    assert!(
        e.contains("autopilot.setpoints[1].depth") && e.contains("outside the limits (0.5, 100)"),
        "{e}"
    );
    // the line of the set-point in the file
    let text =
        std::fs::read_to_string(common::assets().join("scenarios").join(file)).expect("file");
    let line = text
        .lines()
        .position(|l| l.contains("(t: 10.0, depth: 11.0)"))
        .expect("line")
        + 1;
    assert!(e.contains(&format!("{file}:{line}:")), "{e} (line {line})");
    let e = load_error(file, &["autopilot.setpoints[1].speed=1.0"]);
    assert!(e.contains("no `speed` loop"), "{e}");
    let e = load_error(
        file,
        &["autopilot.controllers.heading.output={\"Allocation\":\"Yaw\"}"],
    );
    assert!(e.contains("has no `allocation`"), "{e}");
    let e = load_error(file, &["autopilot.controllers.depth.gains.pitch.n=-1"]);
    assert!(
        e.contains("autopilot.controllers.depth.gains.pitch.n"),
        "{e}"
    );
}

/// With the seed's proportional outer loop (no depth integral) the cascade holds the vehicle
/// where the pitch loop has the pitch the net buoyancy needs: in steady state θ = θ_d =
/// γ (z_d − z), so the depth offset is θ/γ exactly (γ = −0.4 rad/m here). With B − W = 7 N that
/// offset is over 5 cm, which is why the shipped scenarios add an outer integral.
#[test]
fn a_proportional_depth_loop_leaves_the_offset_the_trim_pitch_needs() {
    let gamma = -0.4;
    let (_, rows) = run(
        "remus_depth_step_1m.ron",
        &[
            "autopilot.controllers.depth.gains.depth.ki=0",
            "duration=60",
        ],
    );
    let last = rows.last().expect("rows");
    let offset = 11.0 - last.eta[2];
    let theta = last.eta[4];
    println!(
        "offset {offset:.4} m, θ {theta:.4} rad, θ/γ {:.4} m",
        theta / gamma
    );
    assert!(
        (offset - theta / gamma).abs() < 2e-3,
        "offset {offset} m vs θ/γ {}",
        theta / gamma
    );
    assert!(
        offset > 0.05 && theta < 0.0,
        "holds shallower, nose down: {offset} m, {theta} rad"
    );
}

#[test]
fn an_autopilot_run_is_bit_identical() {
    let (a, rows_a) = run("remus_depth_step_1m.ron", &["duration=20"]);
    let (b, rows_b) = run("remus_depth_step_1m.ron", &["duration=20"]);
    assert_eq!(a, b);
    let lines = |rows: &[Row]| rows.iter().map(Row::csv_line).collect::<Vec<_>>();
    assert!(lines(&rows_a) == lines(&rows_b));
    assert_eq!(
        rows_a[100].autopilot.len(),
        7,
        "set-points, references, mission recorded"
    );
}

/// REMUS flies four legs under LOS guidance with depth, heading and speed loops: it passes
/// within the acceptance radius (5 m) of every waypoint, holds the legs' depths, keeps the
/// cross-track error small and reports it in the summary.
#[test]
fn remus_flies_a_waypoint_mission() {
    let (summary, rows) = run("remus_mission.ron", &[]);
    let waypoints = [(60.0, 0.0), (60.0, 30.0), (0.0, 30.0), (0.0, 60.0)];
    for (i, &(x, y)) in waypoints.iter().enumerate() {
        let closest = rows
            .iter()
            .map(|r| (r.eta[0] - x).hypot(r.eta[1] - y))
            .fold(f64::INFINITY, f64::min);
        println!("waypoint {}: closest approach {closest:.2} m", i + 1);
        assert!(closest < 5.0, "waypoint {}: {closest} m", i + 1);
    }
    let last = rows.last().expect("rows");
    assert_eq!(last.autopilot[6], 5.0, "every waypoint reached");
    // the middle of the third leg (north 40 → 20 m, at 12 m): on the line and at depth
    let leg = rows
        .iter()
        .filter(|r| r.autopilot[6] == 3.0 && (20.0..40.0).contains(&r.eta[0]));
    let (de, dz) = leg.fold((0.0f64, 0.0f64), |(de, dz), r| {
        (
            de.max(r.autopilot[5].abs()),
            dz.max((r.eta[2] - 12.0).abs()),
        )
    });
    let ct = summary.cross_track.expect("cross-track figures");
    println!(
        "cross-track RMS {:.3} m, max {:.3} m; third leg's middle: |e| ≤ {de:.3} m, |z − 12| ≤ {dz:.3} m; u {:.3} m/s",
        ct.rms, ct.max, summary.steady_u
    );
    assert!(
        de < 1.0 && dz < 0.1,
        "third leg: |e| ≤ {de} m, |z − 12| ≤ {dz} m"
    );
    assert!(ct.rms < 2.0 && ct.max < 6.0, "{ct:?}");
    assert!(
        (summary.steady_u - 1.3).abs() < 0.05,
        "speed {}",
        summary.steady_u
    );
}

#[test]
fn bad_missions_are_clear_errors() {
    let file = "remus_mission.ron";
    let e = load_error(file, &["autopilot.mission.waypoints=[]"]);
    assert!(
        e.contains("autopilot.mission.waypoints") && e.contains("empty"),
        "{e}"
    );
    let e = load_error(file, &["autopilot.mission.waypoints[2]=[0, 30, 120]"]);
    assert!(
        e.contains("autopilot.mission.waypoints[2]") && e.contains("outside"),
        "{e}"
    );
    let e = load_error(file, &["autopilot.mission.guidance=null"]);
    assert!(
        e.contains("autopilot.mission") && e.contains("need a `guidance`"),
        "{e}"
    );
    let e = load_error(file, &["autopilot.mission.guidance.lookahead=-1"]);
    assert!(e.contains("lookahead") && e.contains("must be > 0"), "{e}");
    let e = load_error(file, &["autopilot.setpoints[0].speed=3"]);
    assert!(
        e.contains("autopilot.setpoints[0].speed") && e.contains("outside the limits"),
        "{e}"
    );
}

/// Seed 001 §5.3's Simulink run (u0 = 1.5 m/s, ψ0 = 68.5°) under the autopilot, which reads a
/// noisy depth sensor (σ = 1 cm) and compass (σ = 0.2°): depth held at 10 m and heading at
/// 68.5° once the start-up is over: the vehicle rises 10 cm while the
/// pitch loop finds the trim against B − W = 7 N, and the slow outer integral brings it back
/// within 5 cm by 40 s.
#[test]
fn remus_holds_depth_and_heading_from_the_seed_simulink_start() {
    let (_, rows) = run("remus_seed_simulink.ron", &[]);
    let psi_d = 68.5f64.to_radians();
    let late = rows.iter().filter(|r| r.t >= 40.0);
    let (dz, dpsi) = late.fold((0.0f64, 0.0f64), |(dz, dpsi), r| {
        (
            dz.max((r.eta[2] - 10.0).abs()),
            dpsi.max((r.eta[5] - psi_d).abs()),
        )
    });
    println!(
        "from 40 s: |z − 10 m| ≤ {dz:.4} m, |ψ − 68.5°| ≤ {:.3}°",
        dpsi.to_degrees()
    );
    assert!(dz < 0.05 && dpsi < 1f64.to_radians(), "{dz} m, {dpsi} rad");
    // the readings in the telemetry scatter about the truth with the sensors' σ
    let n = rows.len() as f64;
    let sd = |k: usize, truth: fn(&Row) -> f64| {
        let d: Vec<f64> = rows[1..]
            .iter()
            .map(|r| r.autopilot[k] - truth(r))
            .collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        (
            mean,
            (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt(),
        )
    };
    let (mz, sz) = sd(7, |r| r.eta[2]);
    let (mp, sp) = sd(8, |r| r.eta[5]);
    println!(
        "depth sensor: mean {mz:.5} m, σ {sz:.5} m; compass: mean {mp:.6} rad, σ {sp:.6} rad ({n} rows)"
    );
    assert!(
        (sz - 0.01).abs() < 0.001 && mz.abs() < 0.001,
        "depth: {mz}, {sz}"
    );
    assert!(
        (sp - 0.0035).abs() < 0.00035 && mp.abs() < 0.00035,
        "compass: {mp}, {sp}"
    );
}

#[test]
fn a_negative_sensor_noise_is_an_error_with_its_line() {
    let file = "remus_seed_simulink.ron";
    let e = load_error(file, &["sensors.depth.std_dev=-0.01"]);
    let text =
        std::fs::read_to_string(common::assets().join("scenarios").join(file)).expect("file");
    let line = text
        .lines()
        .position(|l| l.contains("depth: (std_dev: 0.01"))
        .expect("line")
        + 1;
    assert!(
        e.contains(&format!("{file}:{line}:"))
            && e.contains("sensors.depth.std_dev")
            && e.contains("≥ 0"),
        "{e} (line {line})"
    );
}

/// Heading control through the thrust allocation (differential thrust): the X4-AUV turns on
/// the spot from north to east at no more than the commanded 0.3 rad/s and settles there.
#[test]
fn x4_turns_to_a_heading_through_its_allocation() {
    let (summary, rows) = run("x4_sphere_heading.ron", &[]);
    let step = summary
        .setpoint_changes
        .iter()
        .find(|c| c.signal == "heading" && c.figures.t > 1.0)
        .expect("the heading step");
    let f = &step.figures;
    let fastest = rows.iter().map(|r| r.nu[5].abs()).fold(0.0, f64::max);
    println!(
        "X4 heading 0 → 90°: rise {:?} s, settling {:?} s, overshoot {:.2} %, error {:.4} rad, fastest {fastest:.3} rad/s",
        f.rise_time, f.settling_time, f.overshoot_percent, f.steady_state_error
    );
    assert!(f.settling_time.is_some_and(|s| s < 15.0), "{f:?}");
    assert!(
        f.steady_state_error.abs() < 0.01 && f.overshoot_percent < 5.0,
        "{f:?}"
    );
    assert!(
        fastest < 1.1 * 0.3,
        "yaw rate {fastest} rad/s over the 0.3 rad/s limit"
    );
    // the reference ramps 90° at 0.3 rad/s: 5.2 s; the 10–90 % rise is no shorter than 80 % of it
    assert!(f.rise_time.is_some_and(|r| r > 0.8 * 0.8 * 5.236), "{f:?}");
}

/// The autopilot reads the sensor, not the truth: a depth sensor reading 0.5 m too deep makes
/// the vehicle hold 0.5 m above the set-point, and a compass reading 5° too far east 5° west
/// of it (the biased reading is a 0.5 m step at the start: held within 5 cm from 60 s on).
#[test]
fn the_autopilot_holds_what_its_biased_sensors_read() {
    let bias = ["sensors.depth.bias=0.5", "sensors.compass.bias=0.087266"];
    let (_, rows) = run("remus_seed_simulink.ron", &bias);
    let psi_d = 68.5f64.to_radians() - 0.087266;
    let late = rows.iter().filter(|r| r.t >= 60.0);
    let (dz, dpsi) = late.fold((0.0f64, 0.0f64), |(dz, dpsi), r| {
        (
            dz.max((r.eta[2] - 9.5).abs()),
            dpsi.max((r.eta[5] - psi_d).abs()),
        )
    });
    println!(
        "biased sensors, from 60 s: |z − 9.5 m| ≤ {dz:.4} m, |ψ − 63.5°| ≤ {:.3}°",
        dpsi.to_degrees()
    );
    assert!(dz < 0.05 && dpsi < 1f64.to_radians(), "{dz} m, {dpsi} rad");
}

/// The hybrid AUV's glider yo-yo as a closed loop: the pump switches when the depth crosses
/// 110 m (to climb) and 90 m (to dive), so the vehicle turns just beyond each edge (the pump
/// takes 40 s to swing the tank; measured 1.4–1.6 m beyond) and keeps cycling.
#[test]
fn the_glider_yo_yos_between_its_depths() {
    let (_, rows) = run("hybrid_glider_yo_yo.ron", &[]);
    // the turning depths: local extremes of z, after the first turn
    let z: Vec<(f64, f64)> = rows.iter().map(|r| (r.t, r.eta[2])).collect();
    let turns: Vec<(f64, f64)> = z
        .windows(3)
        .filter(|w| (w[1].1 - w[0].1) * (w[2].1 - w[1].1) < 0.0)
        .map(|w| w[1])
        .collect();
    println!("turns (t s, z m): {turns:.2?}");
    assert!(turns.len() >= 4, "cycles: {turns:?}");
    for &(t, depth) in &turns {
        let beyond = if depth > 100.0 {
            depth - 110.0
        } else {
            90.0 - depth
        };
        assert!((0.0..3.0).contains(&beyond), "turn at {depth} m at {t} s");
    }
}

/// The RRC ROV keeps station 20 m deep in a 0.3 m/s current through its allocation (surge,
/// heave, yaw), facing into the current; the summary reports the position error.
#[test]
fn the_rov_keeps_station_in_a_current() {
    let (summary, rows) = run("rov_station_keeping.ron", &[]);
    let e = summary.station_error.expect("station figures");
    let last = rows.last().expect("rows");
    println!(
        "station: RMS {:.3} m, max {:.3} m, max over the second half {:.3} m, depth {:.3} m; ψ at the end {:.2}°",
        e.rms,
        e.max,
        e.max_second_half,
        e.depth_max_second_half,
        last.eta[5].to_degrees()
    );
    assert!(
        e.max_second_half < 0.1 && e.depth_max_second_half < 0.05,
        "{e:?}"
    );
    assert!(
        last.eta[5].abs() < 2f64.to_radians(),
        "faces the current: {}",
        last.eta[5]
    );
}

#[test]
fn a_station_loop_on_a_dof_the_allocation_lacks_is_an_error() {
    let e = load_error(
        "rov_station_keeping.ron",
        &[r#"autopilot.controllers.station.surge={"Allocation":"Sway"}"#],
    );
    assert!(
        e.contains("autopilot.controllers.station.surge") && e.contains("not Sway"),
        "{e}"
    );
}

/// The hybrid AUV in thrust mode holds depth and heading with its stern planes and rudders
/// (the propeller open loop): 50 m, then a 5 m step at 20 s; north, then 45° at 100 s. Once
/// settled it stays within 5 cm of the depth and 0.5° of the heading, and the heading change
/// does not take the depth out of that band.
#[test]
fn the_hybrid_auv_holds_depth_and_heading_in_thrust_mode() {
    let (summary, rows) = run("hybrid_depth_heading_hold.ron", &[]);
    let figures = |signal: &str| {
        summary
            .setpoint_changes
            .iter()
            .find(|c| c.signal == signal && c.figures.t > 1.0)
            .map(|c| c.figures)
            .expect("the step")
    };
    let (depth, heading) = (figures("depth"), figures("heading"));
    let psi_d = 45f64.to_radians();
    let worst = |from: f64, to: f64, f: &dyn Fn(&Row) -> f64| {
        rows.iter()
            .filter(|r| r.t >= from && r.t < to)
            .map(f)
            .fold(0.0, f64::max)
    };
    let dz_before_turn = worst(60.0, 100.0, &|r| (r.eta[2] - 55.0).abs());
    let dz_turning = worst(100.0, 200.1, &|r| (r.eta[2] - 55.0).abs());
    let dpsi = worst(140.0, 200.1, &|r| (r.eta[5] - psi_d).abs());
    println!(
        "hybrid: depth step 50 → 55 m rise {:?} s, settling {:?} s, overshoot {:.2} %; heading 0 → 45° rise {:?} s, settling {:?} s, overshoot {:.1} %; |z − 55| ≤ {dz_before_turn:.4} m over 60–100 s, ≤ {dz_turning:.4} m from 100 s; |ψ − 45°| ≤ {:.3}° from 140 s; u {:.3} m/s",
        depth.rise_time,
        depth.settling_time,
        depth.overshoot_percent,
        heading.rise_time,
        heading.settling_time,
        heading.overshoot_percent,
        dpsi.to_degrees(),
        summary.steady_u
    );
    assert!(depth.settling_time.is_some_and(|s| s < 40.0), "{depth:?}");
    assert!(
        dz_before_turn < 0.05 && dz_turning < 0.05,
        "{dz_before_turn} m, {dz_turning} m"
    );
    assert!(
        heading.settling_time.is_some_and(|s| s < 40.0),
        "{heading:?}"
    );
    assert!(dpsi < 0.5f64.to_radians(), "{dpsi} rad");
}

/// Every row of `remus_depth_step_1m.ron` (REMUS at 10 m) with its set-points replaced by
/// `setpoints` (JSON) and the recording at every step.
fn engaged(setpoints: &str, duration: f64) -> Vec<Row> {
    let set = format!("autopilot.setpoints={setpoints}");
    let duration = format!("duration={duration}");
    let overrides = [set.as_str(), duration.as_str(), "record.every=1"];
    run("remus_depth_step_1m.ron", &overrides).1
}

/// Engaging with a set-point away from the state is a step to fly: the depth loop engaged at
/// t = 0 with z_d = 11 m while REMUS is at 10 m flies the same 1 m step as the loop engaged
/// at 10 m and given 11 m one step later, one step earlier (to 1 mm over 30 s). (The old
/// take-over, bumpless against the whole initial error, flew 0.27 m away from that step here;
/// with seed 001's case-4 gains at 50 m it had come 0.85 m of a 1 m step after 60 s.)
#[test]
fn a_set_point_given_at_engagement_is_a_step_to_fly() {
    let at_once = engaged(r#"[{"t": 0.0, "depth": 11.0, "heading": 0.0}]"#, 30.0);
    let later = engaged(
        r#"[{"t": 0.0, "depth": 10.0, "heading": 0.0}, {"t": 0.01, "depth": 11.0}]"#,
        30.01,
    );
    let mut worst: f64 = 0.0;
    for (k, row) in at_once.iter().enumerate() {
        worst = worst.max((row.eta[2] - later[k + 1].eta[2]).abs());
    }
    let z_at = |t: f64| at_once[(t / 0.01).round() as usize].eta[2];
    println!(
        "engaged at 11 m: z(10 s) = {:.3} m, z(30 s) = {:.3} m; against the later step ≤ {worst:.2e} m",
        z_at(10.0),
        z_at(30.0)
    );
    assert!(
        worst < 1e-3,
        "{worst} m from the step given one step after engagement"
    );
    assert!(
        z_at(30.0) > 10.9,
        "it flies the step: z(30 s) = {}",
        z_at(30.0)
    );
}

/// Engaging at the state is bumpless: engaged at 0.5 s with z_d the depth then, the loop's
/// first command is the one in force (the stern planes at 0.1 rad from the input schedule),
/// and it flies on from there.
#[test]
fn engaging_at_the_state_keeps_the_command_in_force() {
    let inputs = r#"inputs=[{"t": 0.0, "commands": {"propeller": 25.0, "stern_plane": 0.1, "rudder": 0.0}}]"#;
    let fly = |setpoints: &str| {
        let set = format!("autopilot.setpoints={setpoints}");
        run(
            "remus_depth_step_1m.ron",
            &[&set, inputs, "duration=2", "record.every=1"],
        )
        .1
    };
    // where the planes have taken it by 0.5 s, flown open-loop
    let open = fly(r#"[{"t": 1.0e3, "depth": 10.0}]"#);
    let (z, psi) = (open[50].eta[2], open[50].eta[5]);
    let rows = fly(&format!(
        r#"[{{"t": 0.5, "depth": {z:?}, "heading": {psi:?}}}]"#
    ));
    // the stern planes' command, the vehicle's channel 2 (propeller, rudder, stern_plane)
    let at = |t: f64| rows[(t / 0.01).round() as usize].commands[2];
    assert_eq!(at(0.5), 0.1, "the schedule's until the loop engages");
    assert_eq!(rows[50].eta, open[50].eta, "the same flight until then");
    // engaged in the step from 0.5 s at the state: its first output is the command in force
    assert_eq!(at(0.51), 0.1, "first output");
    assert!((at(2.0) - 0.1).abs() > 1e-3, "then it flies: {}", at(2.0));
}
