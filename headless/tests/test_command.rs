//! `hydro-headless test`: the table, the exit codes, `--filter`, and the JUnit report read back
//! with an XML parser and checked against the JUnit schema's structure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydro-headless"))
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-test-cmd-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Copies the shipped scenario `name` into `dir` (its vehicle file with it), with `change`
/// applied to its text.
fn copy(dir: &Path, name: &str, change: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(assets().join("scenarios").join(name))
        .expect("std::fs::read_to_string(assets().join('scenarios').join(n...");
    let vehicles = assets().join("vehicles");
    let text = text.replace("\"../vehicles/", &format!("\"{}/", vehicles.display()));
    let path = dir.join(name);
    std::fs::write(&path, change(text)).expect("std::fs::write(&path, change(text))");
    path
}

fn run(args: &[&str]) -> (Output, String) {
    let out = bin()
        .arg("test")
        .args(args)
        .output()
        .expect("run hydro-headless");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    (out, stdout)
}

#[test]
fn passing_checks_exit_0_with_a_table() {
    let dir = temp_dir("pass");
    copy(&dir, "rov_surge.ron", |t| t);
    copy(&dir, "x4_sphere_straight.ron", |t| t);
    let (out, stdout) = run(&[dir.to_str().expect("run(&[dir.to_str()")]);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("running 2 scenario(s)"), "{stdout}");
    let header = stdout
        .lines()
        .find(|l| l.starts_with("scenario"))
        .expect("stdout.lines().find(|l| l.starts_with('scenario'))");
    for column in ["check", "measured", "expected", "kind", "result"] {
        assert!(header.contains(column), "{header}");
    }
    assert!(stdout.contains("terminal surge speed"));
    assert!(
        stdout
            .trim_end()
            .ends_with("test result: ok. 3 passed; 0 failed; 2 scenarios"),
        "{stdout}"
    );
}

#[test]
fn a_failing_check_exits_1_naming_scenario_check_and_values() {
    let dir = temp_dir("fail");
    let path = copy(&dir, "rov_surge.ron", |t| {
        t.replace("Near(value: 0.418218,", "Near(value: 0.5,")
    });
    let (out, stdout) = run(&[path.to_str().expect("run(&[path.to_str()")]);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let failure = format!(
        "{} :: terminal surge speed: measured 0.418217 m/s, expected 0.5 m/s ± 0.1 % [analytic",
        path.display()
    );
    assert!(stdout.contains(&failure), "{stdout}");
    assert!(
        stdout.contains("test result: FAILED. 0 passed; 1 failed"),
        "{stdout}"
    );
}

#[test]
fn a_bad_expectation_exits_2_with_file_field_and_line() {
    let dir = temp_dir("bad");
    let path = copy(&dir, "rov_surge.ron", |t| {
        t.replace("column: \"u\"", "column: \"speed\"")
    });
    let (out, _) = run(&[path.to_str().expect("run(&[path.to_str()")]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let text = std::fs::read_to_string(&path).expect("std::fs::read_to_string(&path)");
    let line = text
        .lines()
        .position(|l| l.contains("\"speed\""))
        .expect("text.lines().position(|l| l.contains(''speed''))")
        + 1;
    let expected = format!(
        "{}:{line}: field `expect[0].of`: `speed` is not a telemetry column",
        path.display()
    );
    assert!(stderr.contains(&expected), "{stderr}");
}

#[test]
fn a_folder_without_expectations_exits_2() {
    let dir = temp_dir("none");
    std::fs::copy(
        assets().join("vehicles/rrc_rov.ron"),
        dir.join("rrc_rov.ron"),
    )
    .expect("copy the vehicle file");
    let (out, _) = run(&[dir.to_str().expect("run(&[dir.to_str()")]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no scenario with expectations"), "{stderr}");
}

#[test]
fn the_filter_keeps_the_matching_checks() {
    let dir = temp_dir("filter");
    copy(&dir, "rov_surge.ron", |t| t);
    copy(&dir, "rov_yaw.ron", |t| t);
    let (out, stdout) = run(&[
        dir.to_str().expect("run(&[dir.to_str()"),
        "--filter",
        "on the spot",
    ]);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("turns on the spot"));
    assert!(
        !stdout.contains("steady yaw rate") && !stdout.contains("rov_surge"),
        "{stdout}"
    );
    assert!(stdout.contains("test result: ok. 1 passed"), "{stdout}");
    // `scenario :: check`, as the table's failures name it, selects the same check
    let (out, again) = run(&[
        dir.to_str().expect("a UTF-8 path"),
        "--filter",
        "rov_yaw.ron :: turns on",
    ]);
    assert!(out.status.success(), "{again}");
    assert!(again.contains("test result: ok. 1 passed"), "{again}");
}

/// The attribute `name` of `node` as a count.
fn count(node: roxmltree::Node, name: &str) -> usize {
    node.attribute(name)
        .unwrap_or_else(|| panic!("<{}> has no `{name}`", node.tag_name().name()))
        .parse()
        .unwrap_or_else(|_| panic!("`{name}` of <{}> is not a count", node.tag_name().name()))
}

/// Checks `xml` against the JUnit schema's structure (Jenkins' junit-10.xsd, which GitLab and
/// GitHub's reporters read): `testsuites` of `testsuite`s of `testcase`s, each with its required
/// attributes, a failure's `message`, and counts that add up. Returns (cases, failures).
fn check_junit(xml: &str) -> (usize, usize) {
    let doc = roxmltree::Document::parse(xml).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    let (mut cases, mut failures) = (0, 0);
    for suite in root.children().filter(|n| n.is_element()) {
        assert_eq!(suite.tag_name().name(), "testsuite");
        assert!(suite.attribute("name").is_some_and(|n| n.ends_with(".ron")));
        let (mut suite_cases, mut suite_failures) = (0, 0);
        for case in suite.children().filter(|n| n.is_element()) {
            assert_eq!(case.tag_name().name(), "testcase");
            assert!(case.attribute("name").is_some_and(|n| !n.is_empty()));
            assert!(case.attribute("classname").is_some());
            suite_cases += 1;
            for child in case.children().filter(|n| n.is_element()) {
                match child.tag_name().name() {
                    "failure" => {
                        suite_failures += 1;
                        assert!(
                            child
                                .attribute("message")
                                .is_some_and(|m| m.contains("measured"))
                        );
                    }
                    "system-out" => assert!(child.text().is_some_and(|t| t.contains("kind: "))),
                    other => panic!("unexpected <{other}> in a testcase"),
                }
            }
        }
        assert_eq!(count(suite, "tests"), suite_cases);
        assert_eq!(count(suite, "failures"), suite_failures);
        assert_eq!(count(suite, "errors"), 0);
        cases += suite_cases;
        failures += suite_failures;
    }
    assert_eq!(count(root, "tests"), cases);
    assert_eq!(count(root, "failures"), failures);
    (cases, failures)
}

#[test]
fn the_junit_report_is_valid_and_the_same_whatever_the_thread_count() {
    let dir = temp_dir("junit");
    copy(&dir, "rov_surge.ron", |t| t);
    copy(&dir, "rov_yaw.ron", |t| {
        t.replace("expected: AtMost(0.05)", "expected: AtMost(0.001)")
    });
    copy(&dir, "x4_sphere_turn_on_the_spot.ron", |t| t);
    let reports: Vec<String> = ["1", "3"]
        .iter()
        .map(|jobs| {
            let xml = dir.join(format!("report-{jobs}.xml"));
            let (out, stdout) = run(&[
                dir.to_str().expect("dir.to_str()"),
                "--jobs",
                jobs,
                "--junit",
                xml.to_str().expect("xml.to_str()"),
            ]);
            assert_eq!(out.status.code(), Some(1), "{stdout}");
            std::fs::read_to_string(xml).expect("std::fs::read_to_string(xml)")
        })
        .collect();
    assert_eq!(reports[0], reports[1]);
    assert_eq!(check_junit(&reports[0]), (5, 1));
    assert!(
        reports[0]
            .contains("rov_yaw.ron :: turns on the spot: measured 0.0280809 m, expected ≤ 0.001 m")
    );
}
