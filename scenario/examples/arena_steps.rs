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
//! argument names the integrator (`SemiImplicitEuler`, `Rk4`; default `Midpoint`); a fourth,
//! `sweep`, gives every rudder a new command each step (a policy's action every step: the fins
//! never rest at their commands; by default, `hold`, each rudder holds its own), or `seabed`
//! lays every REMUS on a seabed of its own (`remus_on_seabed.ron`, at rest on it from the start:
//! every step goes through the contacts). Prints the first vehicle's final pose, so that two
//! builds can be compared.

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::arena::Arena;
use hydro_scenario::scenario;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: usize| args.get(i).map_or(Ok(default), |a| a.parse::<usize>());
    let (Ok(n), Ok(steps)) = (number(0, 1000), number(1, 100)) else {
        eprintln!(
            "usage: arena_steps [VEHICLES] [STEPS] [Midpoint|SemiImplicitEuler|Rk4] [hold|sweep]"
        );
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
    let (sweep, place) = match args.get(3).map(String::as_str) {
        None | Some("hold") => (false, Place::Free),
        Some("sweep") => (true, Place::Free),
        Some("seabed") => (false, Place::Seabed),
        Some(other) => {
            eprintln!("unknown mode `{other}`: hold, sweep or seabed");
            return ExitCode::from(2);
        }
    };
    let mut arena = match remus_arena_at(n, integrator, place) {
        Ok(arena) => arena,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let rudder = RUDDER;
    for step in 0..steps {
        if sweep {
            for i in 0..arena.len() {
                let phase = ((i + step) % 97) as f64 / 97.0;
                arena.commands_mut(i)[rudder] = -0.2 + 0.4 * phase;
            }
        }
        arena.step();
    }
    if let Some(first) = arena.states().first() {
        println!("{:?}", first.eta());
    }
    ExitCode::SUCCESS
}

/// REMUS's rudder channel (`propeller`, `rudder`, `stern_plane`), which [`remus_arena`] checks.
pub const RUDDER: usize = 1;

/// Where [`remus_arena_at`]'s REMUS are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// Free flight at `remus_turn_10.ron`'s start.
    Free,
    /// At rest on `remus_on_seabed.ron`'s seabed, each on its own.
    Seabed,
}

/// `n` REMUS at `remus_turn_10.ron`'s start stepped by `integrator`, rudders spread over
/// ±0.2 rad so that no two fly alike.
pub fn remus_arena(n: usize, integrator: &str) -> Result<Arena, String> {
    remus_arena_at(n, integrator, Place::Free)
}

/// [`remus_arena`] in free flight or on the seabed.
pub fn remus_arena_at(n: usize, integrator: &str, place: Place) -> Result<Arena, String> {
    let (file, extra): (&str, &[&str]) = match place {
        Place::Free => ("remus_turn_10.ron", &[]),
        // the hull's axis a hull radius (0.0955 m) above the seabed at 60 m
        Place::Seabed => (
            "remus_on_seabed.ron",
            &["initial.position=[0.0,0.0,59.9045]"],
        ),
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/scenarios")
        .join(file);
    let mut overrides = vec![format!("integrator={integrator}")];
    overrides.extend(extra.iter().map(|o| o.to_string()));
    let loaded = scenario::load(&path, &overrides).map_err(|e| e.to_string())?;
    let mut arena = Arena::from_scenario(&loaded, n).map_err(|e| e.to_string())?;
    let rudder = loaded
        .vehicle
        .actuators
        .channel("rudder")
        .filter(|&k| k == RUDDER)
        .ok_or("REMUS's rudder is not its channel 1")?;
    for i in 0..n {
        // the rudder is the caller's; the scenario's schedule gives the rest
        arena.control(i, &[rudder]);
        arena.commands_mut(i)[rudder] = -0.2 + 0.4 * i as f64 / n.max(2) as f64;
    }
    Ok(arena)
}
