//! Outputs never mislead: a folder never mixes two runs, a signal leaves a flushed CSV and a
//! summary saying where the run stopped, and a failed summary write leaves no partial file.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hydro_scenario::atomic::write_atomically;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-out-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A long run (an hour of REMUS) into `dir`, which holds an older run's summary.
fn start_long_run(dir: &Path) -> Child {
    std::fs::write(dir.join("summary.json"), "{\"old\": true}\n").expect("old summary");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_straight.ron");
    Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
        .arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(dir)
        .args(["--duration", "3600"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts")
}

/// Waits until the run has written some rows.
fn wait_for_rows(dir: &Path) {
    let start = Instant::now();
    while std::fs::metadata(dir.join("telemetry.csv")).map_or(0, |m| m.len()) < 100_000 {
        assert!(start.elapsed() < Duration::from_secs(60), "no telemetry");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(ok.success());
}

#[test]
fn sigterm_flushes_the_csv_and_writes_an_interrupted_summary() {
    for (name, sig) in [("term", "-TERM"), ("int", "-INT")] {
        let dir = temp_dir(name);
        let child = start_long_run(&dir);
        wait_for_rows(&dir);
        // the older run's summary went when this run started
        assert!(!dir.join("summary.json").exists());
        signal(&child, sig);
        let out = child.wait_with_output().expect("ends");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "{stderr}");
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json")).expect("summary"),
        )
        .expect("valid JSON");
        let step = summary["interrupted"]["step"]
            .as_u64()
            .expect("interrupted step");
        let csv = std::fs::read_to_string(dir.join("telemetry.csv")).expect("csv");
        assert!(csv.ends_with('\n'), "whole lines");
        // header, the start, then one row a step
        assert_eq!(csv.lines().count() as u64, step + 2, "{stderr}");
        assert_eq!(summary["steps"].as_u64(), Some(step));
        assert!(
            stderr.contains(&format!("interrupted after step {step}")),
            "{stderr}"
        );
    }
}

#[test]
fn a_killed_run_leaves_no_summary_of_another_run() {
    let dir = temp_dir("kill");
    let mut child = start_long_run(&dir);
    wait_for_rows(&dir);
    child.kill().expect("SIGKILL");
    child.wait().expect("ends");
    assert!(dir.join("telemetry.csv").exists());
    assert!(
        !dir.join("summary.json").exists(),
        "the old summary is gone"
    );
}

#[test]
fn a_failed_summary_write_leaves_the_old_file_or_none() {
    let dir = temp_dir("atomic");
    let path = dir.join("summary.json");
    let full = |f: &mut std::fs::File| {
        use std::io::Write;
        f.write_all(b"{\"half\": ")?;
        Err(std::io::Error::new(
            std::io::ErrorKind::StorageFull,
            "disk full",
        ))
    };
    write_atomically(&path, full).expect_err("the disk is full");
    assert!(!path.exists());
    std::fs::write(&path, "old").expect("old");
    write_atomically(&path, full).expect_err("the disk is full");
    assert_eq!(std::fs::read_to_string(&path).expect("old"), "old");
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert_eq!(left.len(), 1, "no temporary file left: {left:?}");
    write_atomically(&path, |f| std::io::Write::write_all(f, b"new")).expect("writes");
    assert_eq!(std::fs::read_to_string(&path).expect("new"), "new");
}
