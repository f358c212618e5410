//! The headless runner of bevy_hydrodynamics: load a scenario, step a windowless Bevy app
//! deterministically, record a CSV time series and a JSON summary.
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = hydro_headless::scenario::load(Path::new("assets/scenarios/remus_turn_10.ron"), &[]).unwrap();
//! let outcome = hydro_headless::run::run_to_dir(loaded, Path::new("out")).unwrap();
//! println!("turning diameter {:?} m", outcome.summary.turning_diameter);
//! ```
#![warn(missing_docs)]
// Units are written in brackets in the docs, `[m]`, `[rad/s]`, which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod app;
pub mod coefficients;
pub mod fleet;
pub mod plot;
pub mod record;
pub mod run;
pub mod scenario;
pub mod sensor_telemetry;
pub mod sweep;
