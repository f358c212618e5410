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
    assert!(o.stdout.contains("turning diameter"), "{}", o.stdout);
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
    for key in [
        "steady_u",
        "steady_yaw_rate",
        "turning_diameter",
        "final_depth_change",
        "max_abs_pitch",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert!(
        summary["steady_yaw_rate"].as_f64().expect("number") < 0.0,
        "+δr turns to port"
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
