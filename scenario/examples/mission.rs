//! An autopilot mission through the scenario runner: REMUS 100 flies the lawn-mower of
//! `assets/scenarios/remus_mission.ron` (four legs under LOS guidance, depth and speed held by
//! the autopilot), stepped with `simulation::Simulation`; the example prints each waypoint as the
//! guidance switches to it (past the last one the mission is done), then the summary's cross-track error.
//!
//! ```text
//! cargo run -p hydro_scenario --example mission
//! ```

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::scenario;
use hydro_scenario::simulation::Simulation;

/// The mission's target waypoint among the autopilot's columns (`mission.target`, the last of
/// `telemetry::AUTOPILOT_COLUMNS`).
const TARGET: usize = 6;

fn main() -> ExitCode {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_mission.ron");
    let loaded = match scenario::load(&path, &[]) {
        Ok(loaded) => loaded,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let total = loaded.scenario.steps();
    let mut sim = Simulation::new(loaded);
    let mut target = f64::NAN;
    while sim.step < total {
        if let Some(report) = sim.step() {
            eprintln!("error: {report:?}");
            return ExitCode::from(3);
        }
        let row = sim.row();
        let now = row.autopilot[TARGET];
        if now != target {
            println!(
                "t = {:6.1} s: LOS target {now} (0 is the start), at north {:6.1} m, east {:6.1} m, depth {:5.2} m",
                row.t, row.eta[0], row.eta[1], row.eta[2]
            );
            target = now;
        }
    }
    // the same run through the runner's summary (what `hydro-headless run` prints and writes)
    let Ok(loaded) = scenario::load(&path, &[]) else {
        return ExitCode::FAILURE;
    };
    match hydro_scenario::run::run_with(loaded, |_| Ok(())) {
        Ok(summary) => {
            if let Some(ct) = summary.cross_track {
                println!(
                    "cross-track error: rms {:.3} m, max {:.3} m",
                    ct.rms, ct.max
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
