//! Benchmarks of many vehicles in one world: N REMUS 100 in a grid 20 m apart (the fleet of
//! `remus_fleet.ron`, its grid resized and its pair left out: they all turn the same circle,
//! 16.7 m across, so they never touch), one fixed step of all of them through Bevy + Rapier.
//! divan's `items/s` is vehicle-steps per second. Run with
//! `cargo bench -p hydro_headless --bench fleet`.

use std::path::Path;

use divan::Bencher;
use divan::counter::ItemsCount;
use hydro_headless::fleet::{self, FleetSimulation, Loaded};

fn main() {
    divan::main();
}

/// `rows` × `columns` REMUS in one world, start-up run.
pub fn grid(rows: u32, columns: u32) -> FleetSimulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_fleet.ron");
    let overrides = [
        "fleet.vehicles=[]".to_string(),
        format!("fleet.grids[0].count=[{rows},{columns}]"),
        "fleet.grids[0].spacing=[20.0,20.0]".to_string(),
        "duration=100000".to_string(),
    ];
    match fleet::load_any(&path, &overrides) {
        Ok(Loaded::Fleet(f)) => FleetSimulation::new(*f),
        Ok(Loaded::One(_)) => panic!("remus_fleet.ron holds a fleet"),
        Err(e) => panic!("{e}"),
    }
}

/// One fixed step of N REMUS in one world (inputs set, hydrodynamics, Rapier).
#[divan::bench(args = [1, 100, 1000])]
fn remus_fleet_step(bencher: Bencher, n: usize) {
    let (rows, columns) = match n {
        1 => (1, 1),
        100 => (10, 10),
        _ => (25, 40),
    };
    let mut sim = grid(rows, columns);
    assert_eq!(sim.members.len(), n);
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| sim.step());
}
