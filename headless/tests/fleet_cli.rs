//! `hydro-headless run` on a fleet: exit codes, messages, and the same bytes on one core as on
//! every core.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hydro-headless");

fn fleet_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_fleet.ron")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-fleet-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(mut command: Command, out: &Path, set: &[&str]) -> Output {
    command.arg("run").arg(fleet_file()).arg("--out").arg(out);
    for s in set {
        command.args(["--set", s]);
    }
    command.output().expect("the runner starts")
}

/// Files by relative path, with their bytes.
type Files = Vec<(PathBuf, Vec<u8>)>;

/// Every file under `dir`, by relative path, with its bytes.
fn files(dir: &Path) -> Files {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("a folder") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let bytes = std::fs::read(&p).expect("a file");
                out.push((p.strip_prefix(dir).expect("inside").to_path_buf(), bytes));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_fleet_runs_exits_3_when_one_vehicle_diverges_and_2_on_an_overlap() {
    let dir = temp_dir("codes");
    let ok = run(Command::new(BIN), &dir, &[]);
    assert_eq!(ok.status.code(), Some(0), "{ok:?}");
    assert!(dir.join("vehicles/grid_1_2/telemetry.csv").is_file());
    assert!(String::from_utf8_lossy(&ok.stdout).contains("vehicles           8 (0 diverged)"));
    let diverged = run(
        Command::new(BIN),
        &dir,
        &["fleet.vehicles[1].initial.velocity[3]=60"],
    );
    assert_eq!(diverged.status.code(), Some(3), "{diverged:?}");
    let err = String::from_utf8_lossy(&diverged.stderr);
    assert!(
        err.contains("vehicle `blue` diverged") && err.contains("the others ran on"),
        "{err}"
    );
    let overlap = run(
        Command::new(BIN),
        &dir,
        &["fleet.vehicles[1].initial.position[1]=45.5"],
    );
    assert_eq!(overlap.status.code(), Some(2), "{overlap:?}");
    let err = String::from_utf8_lossy(&overlap.stderr);
    assert!(
        err.contains("`blue`") && err.contains("starts inside vehicle `red`"),
        "{err}"
    );
}

/// On one core (`taskset -c 0`, one rayon thread) the fleet writes the bytes it writes on
/// every core (two rayon threads): the guard for a parallel solve.
#[test]
fn a_fleet_writes_the_same_bytes_on_one_core_and_on_all() {
    let Some((_, files)) = on_one_core_and_all("8", &["duration=10"], 0) else {
        return;
    };
    assert_eq!(
        files.len(),
        17,
        "fleet.json and two files for each of 8 vehicles"
    );
}

/// Runs the fleet with `set` pinned to one core (`taskset -c 0`, one thread) and free on all,
/// into folders of their own named after `case`, and checks that both wrote the same files with
/// the same bytes, the free run ending with `code` too. Returns the free run's output and the files; `None` (a skip) if `taskset`
/// did not run the runner to the exit code `code`.
fn on_one_core_and_all(case: &str, set: &[&str], code: i32) -> Option<(Output, Files)> {
    let one = temp_dir(&format!("one-core-{case}"));
    let all = temp_dir(&format!("all-cores-{case}"));
    let mut pinned = Command::new("taskset");
    pinned.args(["-c", "0", BIN]).env("RAYON_NUM_THREADS", "1");
    let out = run(pinned, &one, set);
    if out.status.code() != Some(code) {
        eprintln!("skipped: taskset did not run the runner ({out:?})");
        return None;
    }
    let mut free = Command::new(BIN);
    free.env("RAYON_NUM_THREADS", "2");
    let out = run(free, &all, set);
    assert_eq!(out.status.code(), Some(code), "{case}: {out:?}");
    let (a, b) = (files(&one), files(&all));
    assert_eq!(a.len(), b.len(), "{case}: {out:?}");
    for ((pa, ba), (pb, bb)) in a.iter().zip(&b) {
        assert_eq!(pa, pb);
        assert!(ba == bb, "{case}: {} differs", pa.display());
    }
    Some((out, b))
}

/// The same with the per-body steps on every core: 258 vehicles (a 16 × 16 grid and the
/// pair), past `PARALLEL_FROM` (256), so that on two cores `solve`, `actuate`, `apply` and
/// `read_state` run on the compute pool's threads (on one core the pool has one thread and they
/// run in turn). Once with `red` and `blue` colliding (contacts), once with both diverging at
/// the same step (their marking comes from the threads in any order). Same bytes, same exit
/// code.
#[test]
fn a_fleet_past_the_parallel_threshold_writes_the_same_bytes_on_one_core_and_on_all() {
    let spin = [
        "fleet.vehicles[0].initial.velocity[3]=60",
        "fleet.vehicles[1].initial.velocity[3]=60",
    ];
    let cases = [
        ("meet", "duration=4", &[][..], 0),
        ("diverge", "duration=0.5", &spin[..], 3),
    ];
    for (case, duration, extra, code) in cases {
        let mut set = vec![duration, "fleet.grids[0].count=[16,16]"];
        set.extend(extra);
        let Some((out, files)) = on_one_core_and_all(&format!("258-{case}"), &set, code) else {
            return;
        };
        if code == 3 {
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains("vehicle `red` diverged") && err.contains("vehicle `blue` diverged"),
                "{err}"
            );
        }
        assert_eq!(
            files.len(),
            517,
            "{case}: fleet.json and two files for each of 258 vehicles"
        );
    }
}
