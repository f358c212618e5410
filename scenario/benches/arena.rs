//! Benchmarks of the arena core (`hydro_scenario::arena`): N REMUS 100 (`remus_turn_10.ron`'s
//! vehicle and start, rudders spread over ±0.2 rad) stepped once, without a Bevy world, across
//! rayon's pool. divan's `items/s` is vehicle-steps per second.
//! Run with `cargo bench -p hydro_scenario --bench arena`.

use divan::Bencher;
use divan::counter::ItemsCount;

#[path = "../examples/arena_steps.rs"]
#[allow(dead_code)]
mod arena_steps;

fn main() {
    divan::main();
}

/// One step of N REMUS in an arena, the midpoint rule.
#[divan::bench(args = [1, 100, 1000, 10000])]
fn remus_arena_step(bencher: Bencher, n: usize) {
    let mut arena = arena_steps::remus_arena(n, "Midpoint").expect("arena");
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| arena.step());
}

/// [`remus_arena_step`] with every REMUS at rest on a seabed of its own: each step goes through
/// the contacts (points from parry, the full-mass solve).
#[divan::bench(args = [1, 100, 1000])]
fn remus_arena_step_on_the_seabed(bencher: Bencher, n: usize) {
    let place = arena_steps::Place::Seabed;
    let mut arena = arena_steps::remus_arena_at(n, "Midpoint", place).expect("arena");
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| arena.step());
}

/// [`remus_arena_step`] with semi-implicit Euler (one evaluation of the model per step).
#[divan::bench(args = [1, 100, 1000, 10000])]
fn remus_arena_step_semi_implicit_euler(bencher: Bencher, n: usize) {
    let mut arena = arena_steps::remus_arena(n, "SemiImplicitEuler").expect("arena");
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| arena.step());
}
