//! Benchmarks of many vehicles in one world: N REMUS 100 in a grid 20 m apart (the fleet of
//! `remus_fleet.ron`, its grid resized and its pair left out: they all turn the same circle,
//! 16.7 m across, so they never touch), one fixed step of all of them through Bevy + Rapier.
//! divan's `items/s` is vehicle-steps per second. Beside it, what Rapier's part costs: the same
//! bodies, stepped the same way, with their hydrodynamics taken off, so that Rapier integrates
//! them (the vehicles themselves are left out of Rapier's step, `ParkInRapier`).
//! Run with `cargo bench -p hydro_scenario --bench fleet`.

use std::path::Path;

use bevy_hydrodynamics::prelude::HydroBody;
use divan::Bencher;
use divan::counter::ItemsCount;
use hydro_scenario::fleet::{self, Loaded};
use hydro_scenario::simulation::Simulation;

fn main() {
    divan::main();
}

/// `rows` × `columns` REMUS in one world with the scenario's `overrides` besides, start-up run.
pub fn grid(rows: u32, columns: u32, overrides: &[&str]) -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_fleet.ron");
    let mut all = fleet::bench_grid_overrides(rows, columns);
    all.extend(overrides.iter().map(|o| o.to_string()));
    match fleet::load_any(&path, &all) {
        Ok(Loaded::Fleet(f)) => Simulation::fleet(*f),
        Ok(Loaded::One(_)) => panic!("remus_fleet.ron holds a fleet"),
        Err(e) => panic!("{e}"),
    }
}

/// N REMUS in the grid of [`grid`]: 1, 100 (10 × 10) or 1000 (25 × 40).
fn fleet_of(n: usize) -> Simulation {
    fleet_with(n, &[])
}

/// [`fleet_of`] with the scenario's `overrides`.
fn fleet_with(n: usize, overrides: &[&str]) -> Simulation {
    let (rows, columns) = fleet::bench_grid_shape(n);
    let sim = grid(rows, columns, overrides);
    assert_eq!(sim.members.len(), n);
    sim
}

/// One fixed step of N REMUS in one world (inputs set, hydrodynamics, Rapier).
#[divan::bench(args = [1, 100, 1000])]
fn remus_fleet_step(bencher: Bencher, n: usize) {
    let mut sim = fleet_of(n);
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| sim.step());
}

/// [`remus_fleet_step`] with one evaluation of the model per step instead of two (the
/// scenario's `integrator: SemiImplicitEuler`): what an arena gains by that integrator.
#[divan::bench(args = [1, 100, 1000])]
fn remus_fleet_step_semi_implicit_euler(bencher: Bencher, n: usize) {
    let mut sim = fleet_with(n, &["integrator=SemiImplicitEuler"]);
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| sim.step());
}

/// Rapier stepping the bodies of [`remus_fleet_step`]: the same N bodies (collider, contact
/// mass, velocity) in the same app, stepped the same way, with `HydroBody` removed, so that
/// Rapier integrates them, its broad phase and solver take them, and the hydrodynamic systems
/// find no body. The vehicles of `remus_fleet_step` skip that (`ParkInRapier`); this also says
/// how fast the machine runs at the moment.
#[divan::bench(args = [1, 100, 1000])]
fn rapier_floor_step(bencher: Bencher, n: usize) {
    let mut sim = fleet_of(n);
    let world = sim.app.world_mut();
    for m in &sim.members {
        world.entity_mut(m.entity).remove::<HydroBody>();
    }
    sim.app.update();
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| hydro_scenario::app::step_fixed(&mut sim.app));
}
