//! Steps N REMUS 100 in one world K times: the fleet bench's grid (`benches/fleet.rs`: 20 m
//! apart, 1 × 1, 10 × 10 or 25 × 40), as a plain program, for instruction counts that do not
//! depend on how busy the machine is:
//!
//! ```text
//! cargo build --release -p hydro_scenario --example fleet_steps
//! taskset -c 0 valgrind --tool=callgrind target/release/examples/fleet_steps 1000 10
//! taskset -c 0 valgrind --tool=callgrind target/release/examples/fleet_steps 1000 60
//! ```
//!
//! The difference of the two totals over 50 is one step's instructions. (`taskset -c 0` gives
//! the compute pool one thread, so the per-body steps run inline; the bits are the same.)
//! A third argument names the scenario's integrator (`SemiImplicitEuler`; default the
//! scenario's, `Midpoint`). Prints the first vehicle's final pose, so that two builds can be
//! compared.

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::fleet::{self, Loaded};
use hydro_scenario::simulation::Simulation;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: u64| args.get(i).map_or(Ok(default), |a| a.parse::<u64>());
    let (Ok(n), Ok(steps)) = (number(0, 1000), number(1, 100)) else {
        eprintln!("usage: fleet_steps [VEHICLES: 1, 100 or 1000] [STEPS] [INTEGRATOR]");
        return ExitCode::from(2);
    };
    let (rows, columns) = fleet::bench_grid_shape(n as usize);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_fleet.ron");
    let mut overrides = fleet::bench_grid_overrides(rows, columns);
    overrides.extend(args.get(2).map(|i| format!("integrator={i}")));
    let fleet = match fleet::load_any(&path, &overrides) {
        Ok(Loaded::Fleet(f)) => *f,
        Ok(Loaded::One(_)) => {
            eprintln!("{}: no fleet", path.display());
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut sim = Simulation::fleet(fleet);
    for _ in 0..steps {
        sim.step();
    }
    let row = sim.row_of(0);
    println!(
        "{} after {} steps: eta = {:?}",
        sim.members[0].name,
        sim.step,
        row.eta.as_slice()
    );
    ExitCode::SUCCESS
}
