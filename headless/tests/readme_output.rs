//! The README's quick start prints what the command prints: its `text` block after "The run
//! prints:" is the output of `hydro-headless run assets/scenarios/remus_turn_10.ron --out
//! out/turn10`, line for line, so that the README never states a figure the code no longer
//! produces (the seeds' figures are in docs/validation.md, which CI regenerates).

use std::path::Path;
use std::process::Command;

#[test]
fn the_readme_shows_what_the_quick_start_command_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let after = readme
        .split_once("The run prints:")
        .expect("the README's quick start says what the run prints")
        .1;
    let block = after
        .split_once("```text\n")
        .and_then(|(_, rest)| rest.split_once("```"))
        .expect("a ```text block after it")
        .0;
    let out = std::env::temp_dir().join(format!("hydro-readme-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
        .current_dir(&root)
        .args(["run", "assets/scenarios/remus_turn_10.ron", "--out"])
        .arg(&out)
        .output()
        .expect("run hydro-headless");
    assert!(run.status.success());
    let printed =
        String::from_utf8_lossy(&run.stdout).replace(&out.display().to_string(), "out/turn10");
    assert_eq!(
        block, printed,
        "update README.md's quick start to what the run prints"
    );
}
