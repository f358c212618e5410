//! `hydro-headless test`: finds the scenarios with expectations among files and folders, runs
//! them on every core and reports their checks as a table ([`hydro_scenario::check::Table`])
//! and as JUnit XML ([`junit`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use bevy_hydrodynamics::files::FileError;
use hydro_scenario::check::{Prepared, ScenarioReport, expectations, prepare, run_checks};
use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
use rayon::prelude::*;

/// Whether the RON text is a scenario: its first token (after `//` comments) is `Scenario(`.
/// (A folder also holds vehicle and sweep files, which start `Vehicle(` and `Sweep(`.)
pub fn is_scenario_text(text: &str) -> bool {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or("").trim())
        .find(|l| !l.is_empty())
        .is_some_and(|l| {
            l.starts_with("Scenario") && l["Scenario".len()..].trim_start().starts_with('(')
        })
}

/// The scenario files among `paths`: a file as given; a folder's `.ron` files that are
/// scenarios ([`is_scenario_text`]), searched recursively, in sorted order.
pub fn collect(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            walk(path, &mut found).map_err(|e| format!("{}: {e}", path.display()))?;
            found.sort();
            out.extend(found);
        } else if path.is_file() {
            out.push(path.clone());
        } else {
            return Err(format!("{}: no such file or folder", path.display()));
        }
    }
    Ok(out)
}

/// Adds the scenario files under `dir` to `out`.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "ron")
            && std::fs::read_to_string(&path).is_ok_and(|t| is_scenario_text(&t))
        {
            out.push(path);
        }
    }
    Ok(())
}

/// What loading the files found.
#[derive(Default)]
pub struct Plan {
    /// The scenarios with expectations (that `filter` selects), in the files' order.
    pub scenarios: Vec<Prepared>,
    /// The scenarios without expectations.
    pub without: Vec<PathBuf>,
    /// The files that could not be loaded.
    pub errors: Vec<FileError>,
}

/// Loads every file; a scenario is kept when `filter` is in its path or in one of its checks'
/// `scenario :: check` (as [`run`] filters the checks; a fleet's check for every vehicle is
/// matched by its name, those checks then by their `[vehicle]` label).
pub fn plan(files: &[PathBuf], filter: Option<&str>) -> Plan {
    let mut plan = Plan::default();
    for path in files {
        match prepare(path, &[]) {
            Err(e) => plan.errors.push(e),
            Ok(p) if expectations(&p.loaded).is_empty() => plan.without.push(path.clone()),
            Ok(p) => {
                // the rule `run` applies to each check: `scenario :: check [vehicle]`
                let label = path.display().to_string();
                let selected = filter.is_none_or(|f| {
                    label.contains(f)
                        || expectations(&p.loaded).iter().any(|e| {
                            let vehicle = e.vehicle.as_ref().map(|v| format!(" [{v}]"));
                            format!("{label} :: {}{}", e.name, vehicle.unwrap_or_default())
                                .contains(f)
                        })
                });
                if selected {
                    plan.scenarios.push(p);
                }
            }
        }
    }
    plan
}

/// Runs the planned scenarios on `threads` threads (0: every core), calling `done` as each
/// ends; the reports come in the plan's order whatever the thread count. With `filter`, a
/// report keeps the checks whose `scenario :: check` contains it, and any failed
/// `runs to its end`.
pub fn run(
    plan: Vec<Prepared>,
    threads: usize,
    filter: Option<&str>,
    stop: &AtomicBool,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<ScenarioReport>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let reports: Result<Vec<ScenarioReport>, String> = pool.install(|| {
        plan.into_par_iter()
            .map(|p| {
                let report = run_checks(p, stop).map_err(|e| e.to_string());
                done();
                report
            })
            .collect()
    });
    let mut reports = reports?;
    if let Some(f) = filter {
        for r in &mut reports {
            let scenario = r.scenario.clone();
            r.results.retain(|c| {
                format!("{scenario} :: {}", c.label()).contains(f)
                    || (c.name == "runs to its end" && !c.passed)
            });
        }
    }
    Ok(reports)
}

/// The JUnit XML report of `reports`: one `testsuite` per scenario (named by its file), one
/// `testcase` per check (its `classname` the scenario's file stem), a failed check's
/// `failure` message giving the measured and expected values; its kind and source in the
/// case's `system-out`. No times are written, so that the same runs give the same bytes.
pub fn junit(reports: &[ScenarioReport]) -> Result<String, String> {
    let mut report = Report::new("hydro-headless test");
    for s in reports {
        let mut suite = TestSuite::new(s.scenario.as_str());
        let classname = Path::new(&s.scenario)
            .file_stem()
            .map_or_else(|| s.scenario.clone(), |f| f.to_string_lossy().into_owned());
        for r in &s.results {
            let status = if r.passed {
                TestCaseStatus::success()
            } else {
                let mut status = TestCaseStatus::non_success(NonSuccessKind::Failure);
                status.set_message(format!(
                    "{} :: {}: measured {}, expected {}",
                    s.scenario,
                    r.label(),
                    r.measured_text,
                    r.expected
                ));
                status.set_type(r.kind);
                status
            };
            let mut case = TestCase::new(r.label(), status);
            case.set_classname(classname.as_str());
            let source = r.source.as_deref().unwrap_or("none");
            case.set_system_out(format!(
                "kind: {}\nsource: {source}\nmeasured: {}\nexpected: {}",
                r.kind, r.measured_text, r.expected
            ));
            suite.add_test_case(case);
        }
        report.add_test_suite(suite);
    }
    report.to_string().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_files_are_told_from_vehicles_and_sweeps() {
        assert!(is_scenario_text("// a turn\n\nScenario(\n vehicle: \"a\")"));
        assert!(is_scenario_text("Scenario (vehicle: \"a\")"));
        assert!(!is_scenario_text("// Scenario(\nVehicle(\n name: \"x\")"));
        assert!(!is_scenario_text("Sweep(base: \"a\")"));
        assert!(!is_scenario_text("ScenarioSet("));
        assert!(!is_scenario_text(""));
    }
}
