//! The runner gives no silent wrong answer: bad input exits 2 naming the file, the field and
//! the line; a step that runs away exits 3 naming the vehicle, the step and the term.

use std::path::{Path, PathBuf};
use std::process::Command;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Runs `remus_straight.ron` (or `scenario`) with `args` into a fresh folder; exit code,
/// stdout, stderr.
fn run_in(name: &str, scenario: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
        .arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(temp_dir(name))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn straight() -> PathBuf {
    assets().join("scenarios/remus_straight.ron")
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle")]
        .matches('\n')
        .count()
        + 1
}

#[test]
fn absurd_runs_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(straight()).expect("scenario");
    let path = straight();
    let file = path.display().to_string();
    for (args, field, needle, says) in [
        (
            vec!["--dt", "1", "--duration", "0.6"],
            "duration",
            "duration:",
            "not a whole number of steps",
        ),
        (vec!["--dt", "1e-10"], "dt", "dt:", "the step must be in"),
        (
            vec!["--duration", "1e308"],
            "duration",
            "duration:",
            "more than the 1e9",
        ),
        (
            vec!["--set", "initial.position[0]=1e308"],
            "initial.position[0]",
            "position:",
            "beyond",
        ),
        (
            vec!["--set", "environment.density=1e308"],
            "environment.density",
            "environment:",
            "kg/m³",
        ),
    ] {
        let (code, _, err) = run_in("absurd", &path, &args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        let at = format!("{file}:{}: field `{field}`", line_of(&text, needle));
        assert!(err.contains(&at) && err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn absurd_vehicle_numbers_are_bad_input_not_divergence() {
    for set in [
        "vehicle.hull.length=1e308",
        "vehicle.hull.origin_from_nose=NaN",
        "vehicle.rigid_body.inertia[1]=1e308",
        "vehicle.buoyancy.force=1e308",
        "vehicle.rigid_body.mass=1e-44",
    ] {
        let (code, _, err) = run_in("vehicle", &straight(), &["--set", set]);
        assert_eq!(code, Some(2), "{set}: {err}");
        let field = set["vehicle.".len()..set.find('=').expect("=")].replace("[1]", "");
        assert!(
            err.contains("remus100.ron:") && err.contains(&format!("field `{field}")),
            "{set}: {err}"
        );
    }
}

#[test]
fn an_overflowing_thrust_exits_3_naming_the_propeller() {
    for k in ["1e17", "1e100"] {
        let set = format!("vehicle.actuators[0].Thruster.thrust_coefficient={k}");
        let (code, _, err) = run_in("thrust", &straight(), &["--duration", "1", "--set", &set]);
        assert_eq!(code, Some(3), "{k}: {err}");
        assert!(
            err.contains("vehicle `REMUS 100` diverged at step 1")
                && err.contains("`propeller thruster`"),
            "{k}: {err}"
        );
    }
    // one step, ending at 69 m/s, past the 50 m/s limit: the last step is checked
    let set = "vehicle.actuators[0].Thruster.thrust_coefficient=1e6";
    let (code, _, err) = run_in("last", &straight(), &["--duration", "0.01", "--set", set]);
    assert_eq!(code, Some(3), "{err}");
}

#[test]
fn a_missing_vehicle_file_names_the_scenario_field_line_and_path() {
    let dir = temp_dir("missing");
    let text = std::fs::read_to_string(straight())
        .expect("scenario")
        .replace("../vehicles/remus100.ron", "no_such_vehicle.ron");
    let path = dir.join("s.ron");
    std::fs::write(&path, &text).expect("write");
    let (code, _, err) = run_in("missing-out", &path, &[]);
    assert_eq!(code, Some(2), "{err}");
    let at = format!(
        "{}:{}: field `vehicle`",
        path.display(),
        line_of(&text, "vehicle:")
    );
    let tried = dir.join("no_such_vehicle.ron").display().to_string();
    assert!(err.contains(&at) && err.contains(&tried), "{err}");
}

#[test]
fn a_vehicle_name_cannot_fake_an_error_line() {
    let (code, out, err) = run_in(
        "name",
        &straight(),
        &["--duration", "0.02", "--set", "vehicle.name=x\nerror: fake"],
    );
    assert_eq!(code, Some(0), "{err}");
    for line in out.lines().chain(err.lines()) {
        assert!(!line.starts_with("error: fake"), "{out}{err}");
    }
    assert!(out.contains("x\\nerror: fake"), "{out}");
}

#[test]
fn a_nan_in_the_scenario_is_blamed_on_its_line_not_on_an_override() {
    let vehicle = assets().join("vehicles/remus100.ron");
    let text = std::fs::read_to_string(straight())
        .expect("scenario")
        .replace("../vehicles/remus100.ron", &vehicle.display().to_string())
        .replace("\"rudder\": 0.0,", "\"rudder\": NaN,");
    let path = temp_dir("nan").join("s.ron");
    std::fs::write(&path, &text).expect("write");
    let (code, _, err) = run_in("nan-out", &path, &["--set", "duration=1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("{}:{}", path.display(), line_of(&text, "NaN")))
            && err.contains("inputs[0].commands.rudder")
            && !err.contains("override"),
        "{err}"
    );
}

#[test]
fn a_vehicle_name_cannot_break_the_coefficient_file_comment() {
    let out = Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
        .args(["coefficients", "--format", "ron", "--set", "name=a\nb"])
        .arg(assets().join("vehicles/remus100_geometry.ron"))
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0));
    let first = text.lines().next().expect("a line");
    assert!(
        first.starts_with("// Coefficient table of `a\\nb`"),
        "{text}"
    );
    assert!(
        text.lines().nth(1).expect("line").starts_with("// Units"),
        "{text}"
    );
}

#[test]
fn a_corrupt_or_unfitting_policy_exits_2_naming_the_scenario_field_line_and_file() {
    let scenario = assets().join("scenarios/remus_depth_policy.ron");
    let text = std::fs::read_to_string(&scenario).expect("scenario");
    let line = line_of(&text, "    policy: (");
    let dir = temp_dir("policy-files");
    let corrupt = dir.join("corrupt.onnx");
    std::fs::write(&corrupt, b"\x08\x07 not a model").expect("written");
    let set = format!("policy.file={}", corrupt.display());
    let (code, _, err) = run_in("corrupt-policy", &scenario, &["--set", &set]);
    assert_eq!(code, Some(2), "{err}");
    for s in [
        format!("{}:{line}: field `policy.file`", scenario.display()),
        corrupt.display().to_string(),
        "not an ONNX model".to_string(),
    ] {
        assert!(err.contains(&s), "`{s}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    // the depth policy on a scenario without the depth sensor its observation reads
    let (code, _, err) = run_in("no-sensor", &scenario, &["--set", "sensors=null"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("field `sensors.depth`") && err.contains("remus_depth.onnx"),
        "{err}"
    );
}
