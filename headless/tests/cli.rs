//! The `hydro-headless` command line: outputs, exit codes and error messages.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Writes a scenario that uses `vehicle_text` as its vehicle; returns the scenario path.
fn write_case(dir: &Path, vehicle_text: &str) -> PathBuf {
    std::fs::write(dir.join("vehicle.ron"), vehicle_text).expect("write vehicle");
    let scenario = std::fs::read_to_string(assets().join("scenarios/remus_turn_10.ron"))
        .expect("scenario")
        .replace("../vehicles/remus100.ron", "vehicle.ron");
    let path = dir.join("scenario.ron");
    std::fs::write(&path, scenario).expect("write scenario");
    path
}

/// 1-based line of the REMUS file's mass.
fn mass_line() -> usize {
    remus()
        .lines()
        .position(|l| l.contains("mass: 30.479"))
        .expect("mass line")
        + 1
}

fn remus() -> String {
    std::fs::read_to_string(assets().join("vehicles/remus100.ron")).expect("vehicle")
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
    stdout: String,
}

fn run(args: &[&str]) -> Outcome {
    let out = bin().args(args).output().expect("runs");
    Outcome {
        code: out.status.code(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
    }
}

fn run_case(name: &str, vehicle_text: &str) -> (Outcome, PathBuf) {
    let dir = temp_dir(name);
    let scenario = write_case(&dir, vehicle_text);
    let out = dir.join("out");
    let o = run(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--duration",
        "1",
    ]);
    (o, dir)
}

#[test]
fn a_run_writes_csv_and_summary_and_exits_0() {
    let dir = temp_dir("ok");
    let scenario = assets().join("scenarios/remus_turn_10.ron");
    let o = run(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
        "--duration",
        "20",
        "--set",
        "record.every=10",
    ]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let csv = std::fs::read_to_string(dir.join("telemetry.csv")).expect("csv");
    assert!(
        csv.starts_with("t,x,y,z,phi,theta,psi,u,v,w,p,q,r,"),
        "{}",
        &csv[..80]
    );
    assert_eq!(
        csv.lines().count(),
        1 + 1 + 200,
        "header, t = 0, then every 10th of 2000 steps"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("json"))
            .expect("valid json");
    assert!(
        summary["steady_yaw_rate"].as_f64().expect("number") < 0.0,
        "+δr turns to port"
    );
    // what stdout prints is the summary's figure
    let diameter = summary["turning_diameter"]
        .as_f64()
        .expect("a number while turning");
    assert!(
        o.stdout
            .contains(&format!("turning diameter   {diameter:.3} m")),
        "{}",
        o.stdout
    );
}

/// Telemetry rows as numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().expect("a number")).collect())
        .collect()
}

fn run_to(dir: &Path, scenario: &str, extra: &[&str]) -> (Outcome, String, serde_json::Value) {
    let mut args = vec!["run", scenario, "--out", dir.to_str().expect("utf-8")];
    args.extend(extra);
    let o = run(&args);
    let csv = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap_or_default();
    let summary = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(serde_json::Value::Null);
    (o, csv, summary)
}

/// Every summary figure recomputed from the telemetry (every step recorded): means over the
/// last half of the states, the depth change, the largest |θ|, and the turning diameter against
/// the track's kinematics, D = 2 × distance / heading change (a second method, not the fit).
#[test]
fn the_summary_agrees_with_the_telemetry() {
    let dir = temp_dir("summary");
    let scenario = assets().join("scenarios/remus_turn_10_neutral.ron");
    let (o, csv, summary) = run_to(
        &dir,
        scenario.to_str().expect("utf-8"),
        &["--duration", "60"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let rows = rows(&csv);
    assert_eq!(rows.len(), 6001, "t = 0 and every step");
    let half = &rows[rows.len() / 2..];
    let mean =
        |f: &dyn Fn(&[f64]) -> f64| half.iter().map(|r| f(r)).sum::<f64>() / half.len() as f64;
    let number = |key: &str| {
        summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} is not a number: {}", summary[key]))
    };
    let close = |key: &str, expected: f64, tol: f64| {
        let got = number(key);
        assert!(
            (got - expected).abs() <= tol * expected.abs().max(1e-12),
            "{key}: summary {got}, telemetry {expected}"
        );
    };
    close("steady_u", mean(&|r| r[7]), 1e-12);
    close(
        "steady_speed",
        mean(&|r| (r[7] * r[7] + r[8] * r[8] + r[9] * r[9]).sqrt()),
        1e-12,
    );
    close("steady_yaw_rate", mean(&|r| r[12]), 1e-12);
    close(
        "final_depth_change",
        rows[rows.len() - 1][3] - rows[0][3],
        1e-12,
    );
    close(
        "max_abs_pitch",
        rows.iter().map(|r| r[5].abs()).fold(0.0, f64::max),
        0.0,
    );
    close("duration", 60.0, 1e-12);
    assert_eq!(summary["steps"].as_u64(), Some(6000));
    // the track's own kinematics over the last half: horizontal speed over heading rate
    let (mut track, mut turn) = (0.0, 0.0);
    for w in half.windows(2) {
        track += (w[1][1] - w[0][1]).hypot(w[1][2] - w[0][2]);
        let dpsi = w[1][6] - w[0][6];
        turn += (dpsi + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
    }
    close("turning_diameter", 2.0 * track / turn.abs(), 0.01);
    assert!(summary["diverged"].is_null());
}

/// Going straight (no rudder, 30 s) the vehicle turns through less than 30° over the last half:
/// the turning diameter is `null` in the summary and `-` on stdout.
#[test]
fn no_turning_diameter_below_30_degrees_of_turn() {
    let dir = temp_dir("straight");
    let scenario = assets().join("scenarios/remus_straight_neutral.ron");
    let (o, csv, summary) = run_to(
        &dir,
        scenario.to_str().expect("utf-8"),
        &["--duration", "10"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let rows = rows(&csv);
    let turned = (rows[rows.len() - 1][6] - rows[rows.len() / 2][6]).abs();
    assert!(turned < 30f64.to_radians(), "turned {turned} rad");
    assert!(
        summary["turning_diameter"].is_null(),
        "{}",
        summary["turning_diameter"]
    );
    assert!(
        o.stdout.contains("turning diameter   - (not turning)"),
        "{}",
        o.stdout
    );
}

/// Two processes, same scenario: byte-identical telemetry and summary.
#[test]
fn two_processes_write_identical_bytes() {
    let scenario = assets().join("scenarios/remus_turn_20.ron");
    let s = scenario.to_str().expect("utf-8");
    let (a, b) = (temp_dir("det-a"), temp_dir("det-b"));
    let (oa, csv_a, _) = run_to(&a, s, &["--duration", "20"]);
    let (ob, csv_b, _) = run_to(&b, s, &["--duration", "20"]);
    assert_eq!((oa.code, ob.code), (Some(0), Some(0)));
    assert_eq!(csv_a.lines().count(), 2002);
    assert!(csv_a == csv_b, "telemetry differs between processes");
    let read = |d: &Path| std::fs::read(d.join("summary.json")).expect("summary");
    assert_eq!(read(&a), read(&b), "summary.json differs between processes");
}

/// An error in the scenario file itself names the scenario file and the line of the field.
#[test]
fn a_bad_scenario_file_names_its_line() {
    let dir = temp_dir("scenario-line");
    let text = std::fs::read_to_string(assets().join("scenarios/remus_turn_10.ron"))
        .expect("scenario")
        .replace(
            "../vehicles/remus100.ron",
            &assets().join("vehicles/remus100.ron").display().to_string(),
        );
    let line = |t: &str, what: &str| t.lines().position(|l| l.contains(what)).expect("line") + 1;
    for (from, to, field) in [
        ("dt: 0.01", "dt: -0.01", "field `dt`"),
        ("duration: 120.0", "duration: 0.0", "field `duration`"),
    ] {
        let bad = text.replace(from, to);
        let path = dir.join("bad.ron");
        std::fs::write(&path, &bad).expect("write");
        let o = run(&[
            "run",
            path.to_str().expect("utf-8"),
            "--out",
            dir.join("out").to_str().expect("utf-8"),
        ]);
        assert_eq!(o.code, Some(2), "{}", o.stderr);
        let expected = format!("bad.ron:{}: {field}", line(&bad, to));
        assert!(
            o.stderr.contains(&expected),
            "wanted `{expected}` in {}",
            o.stderr
        );
    }
    let broken = text.replace("dt: 0.01,", "dt: 0.01 0.02,");
    let path = dir.join("broken.ron");
    std::fs::write(&path, &broken).expect("write");
    let o = run(&[
        "run",
        path.to_str().expect("utf-8"),
        "--out",
        dir.join("out").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    let expected = format!("broken.ron:{}:", line(&broken, "dt: 0.01 0.02"));
    assert!(
        o.stderr.contains(&expected),
        "wanted `{expected}` in {}",
        o.stderr
    );
}

#[test]
fn malformed_ron_exits_2_naming_file_and_line() {
    let (o, _) = run_case(
        "malformed",
        &remus().replace("mass: 30.479102956167175,", "mass: 30.4 x,"),
    );
    assert_eq!(o.code, Some(2));
    let line = mass_line();
    assert!(
        o.stderr.contains(&format!("vehicle.ron:{line}:")),
        "{}",
        o.stderr
    );
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
}

#[test]
fn a_missing_field_exits_2_naming_it() {
    let (o, _) = run_case(
        "missing",
        &remus().replace("buoyancy: (force: 306.0, r_b: (0.0, 0.0, 0.0)),", ""),
    );
    assert_eq!(o.code, Some(2));
    assert!(
        o.stderr.contains("vehicle.ron") && o.stderr.contains("buoyancy"),
        "{}",
        o.stderr
    );
}

#[test]
fn a_negative_mass_exits_2_naming_field_and_line() {
    let (o, _) = run_case(
        "negative",
        &remus().replace("mass: 30.479102956167175", "mass: -1.0"),
    );
    assert_eq!(o.code, Some(2));
    let line = mass_line();
    assert!(
        o.stderr
            .contains(&format!("vehicle.ron:{line}: field `rigid_body.mass`")),
        "{}",
        o.stderr
    );
}

#[test]
fn a_nan_coefficient_exits_2_naming_it() {
    let (o, _) = run_case("nan", &remus().replace("Mww: 3.18", "Mww: NaN"));
    assert_eq!(o.code, Some(2));
    assert!(
        o.stderr.contains("hydrodynamics.Coefficients.Mww")
            && o.stderr.contains("not a finite number"),
        "{}",
        o.stderr
    );
}

#[test]
fn a_non_positive_definite_mass_matrix_exits_2() {
    // X_u̇ = +40 kg > m makes the surge entry m − X_u̇ of M negative
    let (o, _) = run_case("not-pd", &remus().replace("Xud: -0.93", "Xud: 40.0"));
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("not positive definite"), "{}", o.stderr);
}

#[test]
fn a_non_symmetric_added_mass_exits_2() {
    let sphere = std::fs::read_to_string(assets().join("vehicles/sphere.ron")).expect("sphere");
    let start = sphere.find("added_mass: [").expect("added_mass");
    let row = sphere[start..]
        .lines()
        .nth(2)
        .expect("row 1")
        .trim()
        .trim_end_matches(',')
        .to_string();
    let lopsided = format!("{}1.5)", row.trim_end_matches("0.0)"));
    let sphere = sphere.replacen(&row, &lopsided, 1);
    let (o, _) = run_case("asymmetric", &sphere);
    assert_eq!(o.code, Some(2));
    assert!(
        o.stderr.contains("added_mass[1][5]") && o.stderr.contains("symmetric"),
        "{}",
        o.stderr
    );
}

#[test]
fn bad_scenario_values_and_overrides_exit_2() {
    let scenario = assets().join("scenarios/remus_turn_10.ron");
    let s = scenario.to_str().expect("utf-8");
    let dir = temp_dir("bad-scenario");
    let out = dir.to_str().expect("utf-8");
    for (args, expect) in [
        (vec!["--dt", "-0.01"], "field `dt`"),
        (
            vec!["--set", "inputs[3].commands.rudder=0.1"],
            "out of range",
        ),
        (vec!["--set", "vehicle.hull.length=0"], "hull.length"),
        (vec!["--set", "nonsense"], "PATH=VALUE"),
    ] {
        let mut all = vec!["run", s, "--out", out];
        all.extend(args.iter());
        let o = run(&all);
        assert_eq!(o.code, Some(2), "{args:?}: {}", o.stderr);
        assert!(o.stderr.contains(expect), "{args:?}: {}", o.stderr);
    }
    let o = run(&["run", "no/such/scenario.ron", "--out", out]);
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("no/such/scenario.ron"), "{}", o.stderr);
}

#[test]
fn an_unknown_channel_exits_2_listing_the_vehicles_channels() {
    let scenario = assets().join("scenarios/remus_turn_10.ron");
    let s = scenario.to_str().expect("utf-8");
    let dir = temp_dir("bad-channel");
    let out = dir.to_str().expect("utf-8");
    let o = run(&[
        "run",
        s,
        "--out",
        out,
        "--set",
        "inputs[0].commands.elevator=0.1",
    ]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    for needle in [
        "inputs[0].commands.elevator",
        "no channel `elevator`",
        "propeller, rudder, stern_plane",
    ] {
        assert!(o.stderr.contains(needle), "{needle}: {}", o.stderr);
    }
    // and with the line where the scenario's inputs are
    assert!(o.stderr.contains("remus_turn_10.ron:"), "{}", o.stderr);
}

#[test]
fn a_clamped_command_is_recorded_as_it_acted_and_reported() {
    let scenario = assets().join("scenarios/remus_turn_10.ron");
    let dir = temp_dir("clamped");
    let (o, csv, summary) = run_to(
        &dir,
        scenario.to_str().expect("utf-8"),
        &[
            "--set",
            "duration=1",
            "--set",
            "inputs[0].commands.rudder=5",
        ],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(
        o.stderr.contains("`rudder` was commanded beyond its range"),
        "{}",
        o.stderr
    );
    assert_eq!(summary["clamped"]["rudder"], serde_json::json!(100));
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let k = header
        .iter()
        .position(|c| *c == "rudder")
        .expect("rudder column");
    let d = header
        .iter()
        .position(|c| *c == "rudder.delta")
        .expect("rudder state");
    // remus100.ron's rudder range, ±0.5236 rad
    let limit: f64 = "0.5236".parse().expect("a number");
    for row in &rows(&csv)[1..] {
        assert_eq!(
            (row[k], row[d]),
            (limit, limit),
            "what acted, not the 5 rad asked for"
        );
    }
}

#[test]
fn a_diverging_run_exits_3_naming_vehicle_and_step_and_keeps_rows() {
    let dir = temp_dir("diverge");
    let scenario = assets().join("scenarios/remus_straight.ron");
    // positive axial drag: u̇ = k(U² + u²) runs away in finite time
    let o = run(&[
        "run",
        scenario.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
        "--set",
        "vehicle.hydrodynamics.Coefficients.Xuu=50",
    ]);
    assert_eq!(o.code, Some(3), "{}", o.stderr);
    assert!(
        o.stderr.contains("`REMUS 100` diverged at step"),
        "{}",
        o.stderr
    );
    let step: u64 = o
        .stderr
        .split("at step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .expect("step number");
    let csv = std::fs::read_to_string(dir.join("telemetry.csv")).expect("csv kept");
    assert_eq!(
        csv.lines().count() as u64,
        1 + step,
        "header, t = 0 and every step before the divergence"
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary kept");
    assert!(summary.contains("\"diverged\": {"), "{summary}");
}

#[test]
fn coefficients_of_a_geometry_vehicle_print_and_round_trip_as_ron() {
    let vehicle = assets().join("vehicles/remus100_geometry.ron");
    let v = vehicle.to_str().expect("utf-8");
    let text = run(&["coefficients", v]);
    assert_eq!(text.code, Some(0), "{}", text.stderr);
    assert!(
        text.stdout.contains("fin lift slope C_Lα") && text.stdout.contains("Yvv"),
        "{}",
        text.stdout
    );
    let ron = run(&["coefficients", v, "--format", "ron"]);
    assert_eq!(ron.code, Some(0), "{}", ron.stderr);
    let dir = temp_dir("coefficients");
    let written = dir.join("remus_table.ron");
    std::fs::write(&written, &ron.stdout).expect("write");
    // the written file loads and prints the same table (without the geometry figures)
    let again = run(&["coefficients", written.to_str().expect("utf-8")]);
    assert_eq!(again.code, Some(0), "{}", again.stderr);
    let table = |s: &str| {
        s.split("coefficients\n")
            .nth(1)
            .map(str::to_string)
            .expect("table")
    };
    assert_eq!(table(&text.stdout), table(&again.stdout));
}

#[test]
fn coefficients_of_a_physical_vehicle_is_an_error() {
    let o = run(&[
        "coefficients",
        assets()
            .join("vehicles/sphere.ron")
            .to_str()
            .expect("utf-8"),
    ]);
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("no coefficient table"), "{}", o.stderr);
}

#[test]
fn plot_draws_a_png_from_telemetry_and_names_a_missing_column() {
    let dir = temp_dir("plot");
    let scenario = assets().join("scenarios/cyberseal_case1.ron");
    let run_dir = dir.join("case1");
    let (o, csv, _) = run_to(
        &run_dir,
        scenario.to_str().expect("utf-8"),
        &["--duration", "5"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(!csv.is_empty());
    let telemetry = run_dir.join("telemetry.csv");
    for figure in ["track", "depth"] {
        let bytes = plotted(figure, &telemetry, &dir.join(format!("{figure}.png")), &[]);
        assert!(bytes.len() > 5_000, "{figure}: something drawn");
    }
    // a file that is not telemetry: exit 2 naming the file and the column
    let bad = dir.join("not_telemetry.csv");
    std::fs::write(&bad, "a,b\n1,2\n").expect("write");
    let o = run(&[
        "plot",
        "track",
        bad.to_str().expect("utf-8"),
        "--out",
        dir.join("bad.png").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.code, Some(2));
    assert!(
        o.stderr.contains("not_telemetry.csv") && o.stderr.contains("`x`"),
        "{}",
        o.stderr
    );
}

/// Draws `figure` of `telemetry` into `png` with `extra` arguments; the PNG's bytes.
fn plotted(
    figure: &str,
    telemetry: &std::path::Path,
    png: &std::path::Path,
    extra: &[&str],
) -> Vec<u8> {
    let mut args = vec![
        "plot",
        figure,
        telemetry.to_str().expect("utf-8"),
        "--out",
        png.to_str().expect("utf-8"),
    ];
    args.extend(extra);
    let o = run(&args);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let bytes = std::fs::read(png).expect("png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{figure}: a PNG");
    bytes
}

/// The depth figure draws the depth set-point (and the commanded pitch) when the telemetry has
/// them: the same run with those columns renamed draws a different picture. The track figure
/// draws a scenario's circle under `--scenario`; a scenario that does not load is exit 2.
#[test]
fn plots_draw_the_set_points_and_the_scenario_path() {
    let dir = temp_dir("plot_setpoints");
    let run_dir = dir.join("step");
    let scenario = assets().join("scenarios/remus_depth_step_1m.ron");
    let (o, csv, _) = run_to(
        &run_dir,
        scenario.to_str().expect("utf-8"),
        &["--duration", "15"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(
        csv.lines()
            .next()
            .is_some_and(|h| h.contains("setpoint.depth"))
    );
    let telemetry = run_dir.join("telemetry.csv");
    let with = plotted("depth", &telemetry, &dir.join("with.png"), &[]);
    // the same rows without those columns, in a folder of the same name (the legend's label)
    let without_path = dir.join("renamed/step/telemetry.csv");
    std::fs::create_dir_all(without_path.parent().expect("folder")).expect("dir");
    let text = csv.replacen("setpoint.depth", "other.depth", 1).replacen(
        "autopilot.pitch_command",
        "other.pitch",
        1,
    );
    std::fs::write(&without_path, text).expect("write");
    let without = plotted("depth", &without_path, &dir.join("without.png"), &[]);
    assert_ne!(with, without, "the set-point lines change the picture");

    let circle = assets().join("scenarios/x4_circle_tracking.ron");
    let circle_dir = dir.join("circle");
    let (o, _, _) = run_to(
        &circle_dir,
        circle.to_str().expect("utf-8"),
        &["--duration", "5"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let track = circle_dir.join("telemetry.csv");
    let bare = plotted("track", &track, &dir.join("bare.png"), &[]);
    let with_path = plotted(
        "track",
        &track,
        &dir.join("path.png"),
        &["--scenario", circle.to_str().expect("utf-8")],
    );
    assert_ne!(bare, with_path, "the circle is drawn");
    let o = run(&[
        "plot",
        "track",
        track.to_str().expect("utf-8"),
        "--out",
        dir.join("x.png").to_str().expect("utf-8"),
        "--scenario",
        dir.join("missing.ron").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("missing.ron"), "{}", o.stderr);
}
