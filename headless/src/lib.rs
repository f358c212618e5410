//! The command line of bevy_hydrodynamics, `hydro-headless`: `run`, `sweep` and `plot` call the
//! scenario crate ([`hydro_scenario`], the format and the one runner); `coefficients` derives a
//! vehicle's coefficients from its geometry. This library holds what only the command line
//! needs: the figures drawn from telemetry ([`plot`]) and the coefficient report
//! ([`coefficients`]).
#![warn(missing_docs)]
// A link that does not resolve fails the docs build (CI); units are written escaped, `\[m\]`.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod coefficients;
pub mod plot;
pub mod scenario_tests;
