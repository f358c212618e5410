//! The scenario format of bevy_hydrodynamics and its one runner.
//!
//! A scenario file (RON) names a vehicle file, its start, its inputs (schedules, set-points,
//! missions), sensors and a duration; a fleet scenario names many. This crate loads one with
//! overrides ([`scenario::load`], [`fleet::load_any`]), validates it (errors name the file, the
//! field and the line), steps it in a windowless Bevy app deterministically ([`run`],
//! [`fleet`]), records a CSV time series and a JSON summary ([`record`]), and sweeps parameters
//! over many runs ([`sweep`]). The command line (`hydro_headless`), the demo and the Python
//! wheel call it; none carries a copy of it.
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = hydro_scenario::scenario::load(Path::new("assets/scenarios/remus_turn_10.ron"), &[]).unwrap();
//! let outcome = hydro_scenario::run::run_to_dir(loaded, Path::new("out")).unwrap();
//! println!("turning diameter {:?} m", outcome.summary.turning_diameter);
//! ```
#![warn(missing_docs)]
// A link that does not resolve fails the docs build (CI); units are written escaped, `\[m\]`.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod app;
pub mod arena;
pub mod atomic;
pub mod check;
pub mod controllers;
pub mod expect;
pub mod fleet;
pub mod policy;
pub mod record;
pub mod run;
pub mod scenario;
pub mod sensor_telemetry;
pub mod simulation;
pub mod sweep;
pub mod tasks;
pub mod telemetry;
