//! Many vehicles in one world: `assets/scenarios/remus_fleet.ron` (a grid of six REMUS and two,
//! `red` and `blue`, meeting nose to nose), stepped together with `simulation::Simulation::fleet`. The
//! contact between `red` and `blue` is solved with both vehicles' full mass matrices (added
//! mass included); the example prints their distance and speeds through the collision.
//!
//! ```text
//! cargo run -p hydro_scenario --example fleet
//! ```

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::fleet::{self, Loaded};
use hydro_scenario::simulation::Simulation;

fn main() -> ExitCode {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_fleet.ron");
    let fleet = match fleet::load_any(&path, &[]) {
        Ok(Loaded::Fleet(f)) => *f,
        Ok(Loaded::One(_)) => {
            eprintln!("error: {} holds no fleet", path.display());
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let names: Vec<String> = fleet.members.iter().map(|m| m.name.clone()).collect();
    let index = |name: &str| names.iter().position(|n| n == name);
    let (Some(red), Some(blue)) = (index("red"), index("blue")) else {
        eprintln!("error: the fleet has no `red` and `blue`");
        return ExitCode::FAILURE;
    };
    println!("{} vehicles: {}", names.len(), names.join(", "));
    let mut sim = Simulation::fleet(fleet);
    for step in 1..=800u64 {
        sim.step();
        if step % 50 == 0 {
            let (a, b) = (sim.row_of(red), sim.row_of(blue));
            let gap = ((a.eta[0] - b.eta[0]).powi(2) + (a.eta[1] - b.eta[1]).powi(2)).sqrt();
            println!(
                "t = {:4.1} s: red and blue {gap:6.3} m apart, speeds {:.3} and {:.3} m/s",
                a.t, a.nu[0], b.nu[0]
            );
        }
    }
    ExitCode::SUCCESS
}
