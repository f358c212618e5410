//! Expectations in scenario files, evaluated by `hydro_scenario::check`: passing and failing
//! checks, the failure message, bad expectations (file, field, line), fleets, divergence, and
//! the summary's figures that a check may name.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use bevy_hydrodynamics::files::FileError;
use hydro_scenario::check::{CheckError, check, check_with};
use hydro_scenario::expect::FIGURES;

/// The repository's folder.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A shipped scenario.
fn shipped(name: &str) -> PathBuf {
    root().join("assets/scenarios").join(name)
}

/// A scenario file in a fresh folder: the X4 sphere, 10 m deep, all four thrusters ahead,
/// `duration` s, with `expect` (RON, the list's items) and `extra` fields.
fn scenario(tag: &str, duration: f64, extra: &str, expect: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro_expect_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("std::fs::create_dir_all(&dir)");
    let vehicle = root().join("assets/vehicles/x4_auv_sphere.ron");
    let text = format!(
        r#"Scenario(
    vehicle: "{}",
    initial: (
        position: (0.0, 0.0, 10.0),
        attitude: (0.0, 0.0, 0.0),
        velocity: (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    ),
    inputs: [
        (t: 0.0, commands: {{"thruster_port": 30.0, "thruster_starboard": 30.0, "thruster_top": 30.0, "thruster_bottom": 30.0}}),
    ],
    duration: {duration:?},
    dt: 0.01,
    record: (every: 10),
    {extra}
    expect: [
{expect}
    ],
)
"#,
        vehicle.display()
    );
    let path = dir.join("x4.ron");
    std::fs::write(&path, text).expect("std::fs::write(&path, text)");
    path
}

#[test]
fn a_shipped_scenario_passes_its_checks_of_each_kind() {
    let report =
        check(shipped("x4_circle_tracking.ron")).expect("check(shipped('x4_circle_tracking.ron'))");
    assert!(report.passed());
    let kinds: BTreeSet<&str> = report.results.iter().map(|r| r.kind).collect();
    assert_eq!(
        kinds,
        BTreeSet::from(["analytic", "regression", "validation"])
    );
    let tracks = report
        .results
        .iter()
        .find(|r| r.name == "tracks the circle")
        .expect("a check named so");
    assert!(
        tracks
            .source
            .as_deref()
            .expect("tracks.source.as_deref()")
            .contains("seed 003")
    );
    assert!(tracks.measured.expect("tracks.measured") < 0.02);
}

#[test]
fn a_failing_check_names_the_scenario_the_check_and_both_values() {
    let path = scenario(
        "failing",
        5.0,
        "",
        r#"        (name: "too fast", of: Series(column: "u", stat: Max), expected: AtMost(0.1)),
        (name: "moves", of: Series(column: "x", stat: Last), expected: AtLeast(0.5)),"#,
    );
    let err = check(&path).expect_err("check(&path) fails");
    let CheckError::Failed(report) = &err else {
        panic!("expected a failed check, got {err}");
    };
    let failed: Vec<&str> = report.failures().map(|r| r.name.as_str()).collect();
    assert_eq!(failed, ["too fast"]);
    let measured = report.results[0]
        .measured
        .expect("report.results[0].measured");
    assert!(measured > 0.5, "u reaches {measured} m/s in 5 s");
    // what `unwrap()` in a user's test prints: the table's line and the failure in full
    let message = format!("{err:?}");
    let line = format!(
        "{} :: too fast: measured {} m/s, expected ≤ 0.1 m/s",
        path.display(),
        hydro_scenario::check::significant(measured, 6)
    );
    assert!(message.contains(&line), "{message}");
    assert!(
        message.contains("FAILED") && message.contains("test result: FAILED. 1 passed; 1 failed")
    );
}

/// The `FileError::Invalid` of loading a scenario whose expectations are `expect`.
fn invalid(tag: &str, expect: &str) -> (String, Option<usize>, String) {
    let path = scenario(tag, 5.0, "", expect);
    match check_with(&path, &[]) {
        Err(CheckError::File(FileError::Invalid {
            field,
            line,
            message,
            ..
        })) => (field, line, message),
        other => panic!("expected an invalid file, got {other:?}"),
    }
}

#[test]
fn bad_expectations_name_the_field_and_the_line() {
    // the scenario's text has `expect: [` on line 15, the first check on line 16
    let (field, line, message) = invalid(
        "figure",
        r#"        (name: "a", of: Figure("turning_radius"), expected: AtMost(1.0)),"#,
    );
    assert_eq!((field.as_str(), line), ("expect[0].of", Some(16)));
    assert!(
        message.contains("`turning_radius` is not a figure")
            && message.contains("turning_diameter")
    );

    let (field, line, message) = invalid(
        "column",
        r#"        (name: "a", of: Figure("steady_u"), expected: AtMost(1.0)),
        (name: "b", of: Series(column: "depth", stat: Max), expected: AtMost(1.0)),"#,
    );
    assert_eq!((field.as_str(), line), ("expect[1].of", Some(17)));
    assert!(
        message.contains("`depth` is not a telemetry column"),
        "{message}"
    );

    // the other mistakes: (tag, the checks, the field blamed, what the message says)
    let cases = [
        (
            "window",
            r#"        (name: "a", of: Series(column: "z", stat: Max, from: 3.01, to: 3.05), expected: AtMost(1.0)),"#,
            "expect[0].of",
            "holds no recorded row",
        ),
        (
            "late",
            r#"        (name: "a", of: Series(column: "z", stat: Max, from: 6.0), expected: AtMost(1.0)),"#,
            "expect[0].of",
            "after the run's end (5 s)",
        ),
        (
            "tolerance",
            r#"        (name: "a", of: Figure("steady_u"), expected: Near(value: 1.0, tolerance: Abs(-0.1))),"#,
            "expect[0].expected",
            "negative",
        ),
        (
            "source",
            r#"        (name: "a", of: Figure("steady_u"), expected: AtMost(2.0), kind: Validation),"#,
            "expect[0].source",
            "cites",
        ),
        (
            "vehicle",
            r#"        (name: "a", of: Figure("steady_u"), expected: AtMost(2.0), vehicle: "red"),"#,
            "expect[0].vehicle",
            "not a fleet",
        ),
        (
            "other",
            r#"        (name: "a", of: Figure("steady_u"), expected: LessThanIn("missing.ron")),"#,
            "expect[0].expected",
            "cannot load `missing.ron`",
        ),
        (
            "twice",
            r#"        (name: "a", of: Figure("steady_u"), expected: AtMost(2.0)),
        (name: "a", of: Figure("steady_v"), expected: AtMost(2.0)),"#,
            "expect[1].name",
            "two checks",
        ),
    ];
    for (tag, expect, blamed, says) in cases {
        let (field, _, message) = invalid(tag, expect);
        assert_eq!(field, blamed, "{tag}: {message}");
        assert!(message.contains(says), "{tag}: {message}");
    }
}

#[test]
fn a_malformed_expectation_is_a_parse_error_at_its_line() {
    let path = scenario(
        "parse",
        5.0,
        "",
        r#"        (name: "a", of: Figure("steady_u"), expected: Roughly(1.0)),"#,
    );
    match check(&path) {
        Err(CheckError::File(FileError::Parse { line, .. })) => assert_eq!(line, 16),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn an_unexpected_divergence_fails_and_an_expected_one_passes() {
    let limits = "divergence: (max_speed: 0.2, max_angular_speed: 10.0),";
    let path = scenario(
        "diverges",
        5.0,
        limits,
        r#"        (name: "u", of: Figure("steady_u"), expected: AtLeast(0.0)),"#,
    );
    let Err(CheckError::Failed(report)) = check(&path) else {
        panic!("a run that diverges fails");
    };
    let end = report
        .results
        .iter()
        .find(|r| r.name == "runs to its end")
        .expect("a check named so");
    assert!(!end.passed);
    assert!(
        end.measured_text.starts_with("diverged at step"),
        "{}",
        end.measured_text
    );
    assert_eq!(end.expected, "runs to 5 s");

    let path = scenario(
        "diverges_as_expected",
        5.0,
        limits,
        r#"        (name: "stops past 0.2 m/s", of: Event(Diverges), expected: Is(true)),"#,
    );
    let report = check(&path).expect("check(&path)");
    assert_eq!(report.results.len(), 1);
    assert_eq!(report.results[0].measured_text, "yes");
}

#[test]
fn a_scenario_without_expectations_has_nothing_to_check() {
    let dir = std::env::temp_dir().join(format!("hydro_expect_none_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("std::fs::create_dir_all(&dir)");
    let text = std::fs::read_to_string(shipped("x4_sphere_straight.ron"))
        .expect("std::fs::read_to_string(shipped('x4_sphere_straight.ron'))");
    let start = text
        .find("    // What a run of it must show")
        .expect("text.find('    // What a run of it must show')");
    let bare = format!("{})\n", &text[..start]).replace(
        "\"../vehicles/",
        &format!("\"{}/assets/vehicles/", root().display()),
    );
    let path = dir.join("bare.ron");
    std::fs::write(&path, bare).expect("std::fs::write(&path, bare)");
    match check(&path) {
        Err(CheckError::NoExpectations(p)) => assert_eq!(p, path),
        other => panic!("expected no expectations, got {other:?}"),
    }
}

#[test]
fn a_fleet_check_without_a_vehicle_checks_every_vehicle() {
    let report = check(shipped("remus_fleet.ron")).expect("check(shipped('remus_fleet.ron'))");
    let sound: Vec<String> = report
        .results
        .iter()
        .filter(|r| r.name == "runs without diverging")
        .map(|r| r.label())
        .collect();
    assert_eq!(sound.len(), 8, "{sound:?}");
    assert!(sound.contains(&"runs without diverging [red]".to_string()));
    let red = report
        .results
        .iter()
        .filter(|r| r.vehicle.as_deref() == Some("red"));
    assert_eq!(red.count(), 2, "its own check and the one for all");
}

#[test]
fn the_same_scenario_gives_the_same_report() {
    let a = check(shipped("hybrid_turn_20.ron")).expect("check(shipped('hybrid_turn_20.ron'))");
    let b = check(shipped("hybrid_turn_20.ron")).expect("check(shipped('hybrid_turn_20.ron'))");
    assert_eq!(
        serde_json::to_string(&a).expect("serde_json::to_string(&a)"),
        serde_json::to_string(&b).expect("serde_json::to_string(&b)")
    );
    // a comparison with another scenario runs that one too
    let tighter = a
        .results
        .iter()
        .find(|r| r.name == "tighter than at 10°")
        .expect("a check named so");
    assert!(
        tighter.expected.ends_with("m (hybrid_turn_10.ron)"),
        "{}",
        tighter.expected
    );
}

/// The numeric leaves of a summary's JSON, indices written `[N]`.
fn leaves(value: &serde_json::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(v, &path, out);
            }
        }
        serde_json::Value::Array(items) => {
            for v in items {
                leaves(v, &format!("{prefix}[N]"), out);
            }
        }
        serde_json::Value::Number(_) | serde_json::Value::Null => {
            out.insert(prefix.to_string());
        }
        _ => {}
    }
}

#[test]
fn every_figure_of_the_summary_can_be_named_and_no_other() {
    let mut found = BTreeSet::new();
    for name in [
        "x4_go_to_point.ron",
        "rov_station_keeping.ron",
        "x4_circle_tracking.ron",
        "remus_mission.ron",
    ] {
        let loaded = hydro_scenario::scenario::load(&shipped(name), &[])
            .expect("hydro_scenario::scenario::load(&shipped(name), &[])");
        let summary = hydro_scenario::run::run_with(loaded, |_| Ok(()))
            .expect("hydro_scenario::run::run_with(loaded, |_| Ok(()))");
        leaves(
            &serde_json::to_value(&summary).expect("leaves(&serde_json::to_value(&summary)"),
            "",
            &mut found,
        );
    }
    // what is not a figure: the divergence report (null in these runs); the clamp counts are
    // a map by channel
    found.remove("diverged");
    let listed: BTreeSet<String> = FIGURES.iter().map(|f| f.0.to_string()).collect();
    assert_eq!(found, listed);
}
