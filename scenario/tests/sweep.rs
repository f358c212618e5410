//! Sweeps: the same results table whatever the thread count, resumed runs skipped, a failed
//! or diverged run a row with its reason, and bad sweep files refused before any run.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use hydro_scenario::fleet::{Loaded, load_any};
use hydro_scenario::run::run_fleet_with;
use hydro_scenario::sweep::{RunResult, Sweep, SweepOutcome, run_sweep};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Writes `dir/sweep.ron`: a sweep over the scenario `assets/scenarios/{scenario}`, every run
/// with the overrides `set` (RON strings, as written), these axes, and `telemetry` kept or not.
fn write_sweep(dir: &Path, scenario: &str, set: &str, axes: &str, telemetry: bool) -> PathBuf {
    let scenario = assets().join("scenarios").join(scenario);
    let text = format!(
        "Sweep(\n    scenario: {:?},\n    set: [{set}],\n    axes: [\n{axes}\n    ],\n    telemetry: {telemetry},\n)\n",
        scenario.to_string_lossy()
    );
    let path = dir.join("sweep.ron");
    std::fs::write(&path, text).expect("write sweep");
    path
}

/// Writes a sweep over `remus_turn_depth_held.ron` (10 s runs) with these axes.
fn sweep_file(dir: &Path, axes: &str) -> PathBuf {
    write_sweep(
        dir,
        "remus_turn_depth_held.ron",
        "\"duration=10\"",
        axes,
        false,
    )
}

/// Runs `sweep` into `dir/one` on one thread and into `dir/two` on two; both outcomes and the
/// table, checked to be the same bytes both ways.
fn on_one_thread_and_two(sweep: &Sweep, dir: &Path) -> (SweepOutcome, SweepOutcome, String) {
    let (one, two) = (dir.join("one"), dir.join("two"));
    let a = run_sweep(sweep, &one, 1, &|| {}).expect("1 thread");
    let b = run_sweep(sweep, &two, 2, &|| {}).expect("2 threads");
    let table = std::fs::read_to_string(one.join("results.csv")).expect("table");
    assert_eq!(
        table,
        std::fs::read_to_string(two.join("results.csv")).expect("table")
    );
    (a, b, table)
}

const RUDDER_AND_BUOYANCY: &str = r#"        (path: "inputs[0].commands.rudder", values: List([0.1, 0.3])),
        (path: "vehicle.buoyancy.force", values: Range(from: 299.0, to: 306.0, count: 2)),"#;

#[test]
fn the_table_is_the_same_on_one_thread_or_two_and_a_rerun_resumes() {
    let dir = temp_dir("threads");
    let sweep = Sweep::load(&sweep_file(&dir, RUDDER_AND_BUOYANCY)).expect("sweep");
    assert_eq!(sweep.runs.len(), 4);
    let (a, b, table) = on_one_thread_and_two(&sweep, &dir);
    let one = dir.join("one");
    assert_eq!((a.ok, b.ok, a.skipped), (4, 4, 0));
    let table = table.into_bytes();
    let text = String::from_utf8_lossy(&table);
    let header = text.lines().next().unwrap_or_default();
    assert!(
        header.starts_with("run,inputs[0].commands.rudder,vehicle.buoyancy.force,status,reason,"),
        "{header}"
    );
    // the more rudder, the tighter the turn; every run ran 1000 steps
    assert!(text.lines().skip(1).all(|l| l.contains(",ok,")), "{text}");
    // one run's result lost (as if killed before it was written): only it runs again
    std::fs::remove_file(one.join("runs/000002/result.json")).expect("remove");
    let again = run_sweep(&sweep, &one, 2, &|| {}).expect("resume");
    assert_eq!((again.skipped, again.ok), (3, 4));
    assert_eq!(
        table,
        std::fs::read(one.join("results.csv")).expect("table")
    );
}

/// A buoyancy of −5 N is bad input (loaded per run, after the first value checked the path)
/// and a speed limit of 0.5 m/s stops a run at 1.5 m/s as diverged: both are rows with their
/// reason, the sweep goes on.
#[test]
fn failed_and_diverged_runs_are_rows_with_their_reason() {
    let dir = temp_dir("failed");
    let axes = r#"        (path: "vehicle.buoyancy.force", values: Text(["306", "-5"])),
        (path: "divergence.max_speed", values: List([50, 0.5])),"#;
    let sweep = Sweep::load(&sweep_file(&dir, axes)).expect("sweep");
    let out = dir.join("out");
    let o = run_sweep(&sweep, &out, 2, &|| {}).expect("sweep runs");
    assert_eq!((o.runs, o.ok), (4, 1));
    let text = std::fs::read_to_string(out.join("results.csv")).expect("table");
    let status: Vec<String> = text
        .lines()
        .skip(1)
        .map(|l| csv_fields(l).swap_remove(3))
        .collect();
    println!("{text}");
    assert_eq!(status, ["ok", "diverged", "bad input", "bad input"]);
    assert!(text.contains("exceeds the limit 0.5 m/s"), "{text}");
    assert!(text.contains("buoyancy"), "{text}");
}

#[test]
fn bad_sweep_files_are_refused_naming_the_field() {
    let dir = temp_dir("bad");
    for (axes, says) in [
        (
            r#"        (path: "inputs[0].commands.rudderr", values: List([0.1])),"#,
            "axes[0].path",
        ),
        (
            r#"        (path: "vehicle.no_such_field", values: List([0.1])),"#,
            "no_such_field",
        ),
        (
            r#"        (path: "dt", values: List([])),"#,
            "axes[0].values",
        ),
        ("", "at least one axis"),
        (r#"        (path: "dt", value: List([0.01])),"#, "line"),
    ] {
        let e = Sweep::load(&sweep_file(&dir, axes))
            .expect_err("must be refused")
            .to_string();
        assert!(e.contains(says) && e.contains("sweep.ron"), "{axes}: {e}");
    }
}

/// Writes a sweep over `remus_fleet.ron` (5 s, a 1 × 2 grid beside `red` and `blue`, which
/// meet nose to nose after about 3 s) with these axes; `telemetry` says whether each run keeps
/// its telemetry.
fn fleet_sweep_file(dir: &Path, axes: &str, telemetry: bool) -> PathBuf {
    let set = "\"duration=5\", \"fleet.grids[0].count=[1,2]\"";
    write_sweep(dir, "remus_fleet.ron", set, axes, telemetry)
}

/// The fields of one CSV line (RFC 4180 quotes; no line breaks inside a field here).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// Each line's `run`, `status` and `vehicle` fields (the table's header names them).
fn run_status_vehicle(table: &str) -> Vec<(String, String, String)> {
    let mut lines = table.lines();
    let header = csv_fields(lines.next().unwrap_or_default());
    let at = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (run, status, vehicle) = (at("run"), at("status"), at("vehicle"));
    lines
        .map(|l| {
            let f = csv_fields(l);
            (f[run].clone(), f[status].clone(), f[vehicle].clone())
        })
        .collect()
}

/// A sweep over a fleet scenario runs the whole fleet in one world per run: one line per
/// vehicle of each run, in the fleet's order, each vehicle's summary exactly that of the same
/// fleet run on its own (`run_fleet_with`), the same bytes on one thread or two.
#[test]
fn a_fleet_sweep_has_a_line_per_vehicle_each_its_fleet_runs_summary() {
    let dir = temp_dir("fleet");
    let axes = r#"        (path: "inputs[0].commands.rudder", values: List([0.0, 0.2])),"#;
    let sweep = Sweep::load(&fleet_sweep_file(&dir, axes, false)).expect("sweep");
    let (a, b, table) = on_one_thread_and_two(&sweep, &dir);
    let one = dir.join("one");
    assert_eq!((a.runs, a.ok, b.ok), (2, 2, 2));
    let names = ["red", "blue", "grid_0_0", "grid_0_1"];
    let expected: Vec<(String, String, String)> = (0..2)
        .flat_map(|k| names.map(|n| (k.to_string(), "ok".to_string(), n.to_string())))
        .collect();
    assert_eq!(run_status_vehicle(&table), expected, "{table}");
    for k in 0..2 {
        let result: RunResult = serde_json::from_str(
            &std::fs::read_to_string(one.join(format!("runs/{k:06}/result.json"))).expect("json"),
        )
        .expect("result");
        let Ok(Loaded::Fleet(fleet)) = load_any(&sweep.scenario, &sweep.overrides(k)) else {
            panic!("a fleet");
        };
        let alone = run_fleet_with(*fleet, &AtomicBool::new(false)).expect("fleet run");
        // it wrote no files, and its report names none
        assert!(
            alone
                .report
                .vehicles
                .iter()
                .all(|v| v.telemetry.is_none() && v.summary.is_none()),
            "{:?}",
            alone.report.vehicles
        );
        let vehicles = result.vehicles.expect("a fleet run's vehicles");
        assert_eq!(vehicles.len(), alone.summaries.len());
        for (v, s) in vehicles.iter().zip(&alone.summaries) {
            assert_eq!(
                v.summary,
                serde_json::to_value(s).ok(),
                "run {k}, {}",
                v.name
            );
        }
    }
}

/// A vehicle of a fleet run that diverges (`red` starting at 60 m/s, past the 50 m/s limit)
/// is its own line with its reason; the others of that run are `ok` and the run counts as
/// diverged, naming it.
#[test]
fn a_diverged_vehicle_of_a_fleet_run_is_its_own_line() {
    let dir = temp_dir("fleet-diverged");
    let axes =
        r#"        (path: "fleet.vehicles[0].initial.velocity[0]", values: List([1.5, 60])),"#;
    let sweep = Sweep::load(&fleet_sweep_file(&dir, axes, true)).expect("sweep");
    let out = dir.join("out");
    let o = run_sweep(&sweep, &out, 2, &|| {}).expect("sweep runs");
    assert_eq!((o.runs, o.ok), (2, 1));
    let table = std::fs::read_to_string(out.join("results.csv")).expect("table");
    let lines = run_status_vehicle(&table);
    let diverged: Vec<_> = lines.iter().filter(|l| l.1 != "ok").collect();
    assert_eq!(
        diverged,
        [&("1".to_string(), "diverged".to_string(), "red".to_string())],
        "{table}"
    );
    assert!(table.contains("exceeds the limit 50 m/s"), "{table}");
    let result: RunResult = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs/000001/result.json")).expect("json"),
    )
    .expect("result");
    assert_eq!(result.status, "diverged");
    assert_eq!(
        result.reason.as_deref(),
        Some("1 of 4 vehicles diverged: red")
    );
    // with telemetry, each run's folder holds what `hydro-headless run` writes for the fleet
    let fleet_json = std::fs::read_to_string(out.join("runs/000001/fleet.json")).expect("fleet");
    assert!(fleet_json.contains("\"diverged\": true"), "{fleet_json}");
    for name in ["red", "blue", "grid_0_0", "grid_0_1"] {
        let folder = out.join(format!("runs/000001/vehicles/{name}"));
        assert!(folder.join("telemetry.csv").is_file() && folder.join("summary.json").is_file());
    }
}
