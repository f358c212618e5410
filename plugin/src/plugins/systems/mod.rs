//! The systems of the chained steps, one file a concern: [`read_state`](fn@read_state),
//! [`actuate`](fn@actuate), [`solve`](fn@solve) and the divergence check ([`divergence`]); how
//! the state is handed to Rapier and back is the Rapier adapter's ([`crate::rapier`]), the
//! contacts after Rapier's step [`super::contacts`]. What every per-body step shares is here:
//! `each_body` (in turn or on every core) and [`count_step`].

pub mod actuate;
pub mod divergence;
pub mod read_state;
pub mod solve;

pub use actuate::actuate;
pub use read_state::read_state;
pub use solve::solve;

use bevy::ecs::batching::BatchingStrategy;
use bevy::ecs::query::{IterQueryData, QueryFilter, QueryItem};
use bevy::prelude::*;

use crate::components::*;
use crate::model::Effect;

/// From how many bodies a per-body step runs on Bevy's compute task pool
/// ([`Query::par_iter_mut`]) rather than in one loop on the schedule's thread. Measured on two
/// cores (`scenario/benches/fleet.rs`, `docs/performance.md`): each parallel step costs ≈ 15–20 µs of
/// task hand-off, and the two cores together do the work only ≈ 1.5 times as fast as one, so
/// 100 REMUS ran 18 % slower in parallel and 1000 7–10 % faster; the break-even is near 250.
pub const PARALLEL_FROM: usize = 256;

/// Batches of bodies per thread of the pool in a parallel step: several, so that a thread that
/// wakes late, or whose core is busy with another process, holds up the step by one small batch
/// while the others take the rest, not by half the bodies.
const BATCHES_PER_THREAD: usize = 8;

/// Runs `f` on every body of `bodies`: in parallel on the compute task pool from
/// [`PARALLEL_FROM`] bodies (with bevy_ecs's `multi_threaded` feature and more than one
/// thread in the pool; else in turn). `f` reads and writes only its own body's components and
/// shared read-only data, so each body's result, bit for bit, is the same whatever the thread
/// count or the order the bodies are taken in; what needs an order (divergences) goes through
/// [`Found`].
pub(crate) fn each_body<'a, 's, D: IterQueryData, F: QueryFilter>(
    bodies: &'a mut Query<'_, 's, D, F>,
    f: impl Fn(QueryItem<'a, 's, D>) + Send + Sync + Clone,
) {
    let n = bodies.iter().size_hint().1.unwrap_or(usize::MAX);
    if n < PARALLEL_FROM {
        bodies.iter_mut().for_each(f);
    } else {
        bodies
            .par_iter_mut()
            .batching_strategy(BatchingStrategy::new().batches_per_thread(BATCHES_PER_THREAD))
            .for_each(f);
    }
}

/// Counts fixed steps (first system of [`crate::HydroSystems::ReadState`]).
pub fn count_step(mut count: ResMut<HydroStepCount>) {
    count.0 += 1;
}

/// The effects as a list of references.
pub(crate) fn effect_list(effects: &HydroEffects) -> Vec<&dyn Effect> {
    effects.0.iter().map(|e| e.as_ref()).collect()
}
