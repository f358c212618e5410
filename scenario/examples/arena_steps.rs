//! Steps an arena of N REMUS 100 (`remus_turn_10.ron`'s vehicle and start, each with its own
//! rudder) K times, as a plain program, for instruction counts that do not depend on how busy
//! the machine is:
//!
//! ```text
//! cargo build --release -p hydro_scenario --example arena_steps
//! RAYON_NUM_THREADS=1 taskset -c 0 valgrind --tool=callgrind target/release/examples/arena_steps 1000 10
//! RAYON_NUM_THREADS=1 taskset -c 0 valgrind --tool=callgrind target/release/examples/arena_steps 1000 60
//! ```
//!
//! The difference of the two totals over 50 × N is one vehicle-step's instructions. A third
//! argument names the integrator (`SemiImplicitEuler`, `Rk4`; default `Midpoint`). Prints the
//! first vehicle's final pose, so that two builds can be compared.

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::arena::Arena;
use hydro_scenario::scenario;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: usize| args.get(i).map_or(Ok(default), |a| a.parse::<usize>());
    let (Ok(n), Ok(steps)) = (number(0, 1000), number(1, 100)) else {
        eprintln!("usage: arena_steps [VEHICLES] [STEPS] [Midpoint|SemiImplicitEuler|Rk4]");
        return ExitCode::from(2);
    };
    let integrator = match args.get(2).map(String::as_str) {
        None | Some("Midpoint") => "Midpoint",
        Some("SemiImplicitEuler") => "SemiImplicitEuler",
        Some("Rk4") => "Rk4",
        Some(other) => {
            eprintln!("unknown integrator `{other}`: Midpoint, SemiImplicitEuler or Rk4");
            return ExitCode::from(2);
        }
    };
    let mut arena = match remus_arena(n, integrator) {
        Ok(arena) => arena,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    for _ in 0..steps {
        arena.step();
    }
    if let Some(first) = arena.states().first() {
        println!("{:?}", first.eta());
    }
    ExitCode::SUCCESS
}

/// `n` REMUS at `remus_turn_10.ron`'s start stepped by `integrator`, rudders spread over
/// ±0.2 rad so that no two fly alike.
pub fn remus_arena(n: usize, integrator: &str) -> Result<Arena, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_turn_10.ron");
    let loaded =
        scenario::load(&path, &[format!("integrator={integrator}")]).map_err(|e| e.to_string())?;
    let mut arena = Arena::from_scenario(&loaded, n).map_err(|e| e.to_string())?;
    let rudder = loaded
        .vehicle
        .actuators
        .channel("rudder")
        .ok_or("no rudder")?;
    for i in 0..n {
        // the rudder is the caller's; the scenario's schedule gives the rest
        arena.control(i, &[rudder]);
        arena.commands_mut(i)[rudder] = -0.2 + 0.4 * i as f64 / n.max(2) as f64;
    }
    Ok(arena)
}
