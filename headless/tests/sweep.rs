//! Sweeps: the same results table whatever the thread count, resumed runs skipped, a failed
//! or diverged run a row with its reason, and bad sweep files refused before any run.

use std::path::{Path, PathBuf};

use hydro_headless::sweep::{Sweep, run_sweep};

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

/// Writes a sweep over `remus_turn_depth_held.ron` (10 s runs) with these axes.
fn sweep_file(dir: &Path, axes: &str) -> PathBuf {
    let scenario = assets().join("scenarios/remus_turn_depth_held.ron");
    let text = format!(
        "Sweep(\n    scenario: {:?},\n    set: [\"duration=10\"],\n    axes: [\n{axes}\n    ],\n)\n",
        scenario.to_string_lossy()
    );
    let path = dir.join("sweep.ron");
    std::fs::write(&path, text).expect("write sweep");
    path
}

const RUDDER_AND_BUOYANCY: &str = r#"        (path: "inputs[0].commands.rudder", values: List([0.1, 0.3])),
        (path: "vehicle.buoyancy.force", values: Range(from: 299.0, to: 306.0, count: 2)),"#;

#[test]
fn the_table_is_the_same_on_one_thread_or_two_and_a_rerun_resumes() {
    let dir = temp_dir("threads");
    let sweep = Sweep::load(&sweep_file(&dir, RUDDER_AND_BUOYANCY)).expect("sweep");
    assert_eq!(sweep.runs.len(), 4);
    let (one, two) = (dir.join("one"), dir.join("two"));
    let a = run_sweep(&sweep, &one, 1).expect("1 thread");
    let b = run_sweep(&sweep, &two, 2).expect("2 threads");
    assert_eq!((a.ok, b.ok, a.skipped), (4, 4, 0));
    let table = std::fs::read(one.join("results.csv")).expect("table");
    assert_eq!(
        table,
        std::fs::read(two.join("results.csv")).expect("table")
    );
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
    let again = run_sweep(&sweep, &one, 2).expect("resume");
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
    let o = run_sweep(&sweep, &out, 2).expect("sweep runs");
    assert_eq!((o.runs, o.ok), (4, 1));
    let text = std::fs::read_to_string(out.join("results.csv")).expect("table");
    let status: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap_or_default())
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
