//! The command line of bevy_hydrodynamics, `hydro-headless`: `run`, `sweep` and `plot` call the
//! scenario crate ([`hydro_scenario`], the format and the one runner); `coefficients` derives a
//! vehicle's coefficients from its geometry. This library holds what only the command line
//! needs: the figures drawn from telemetry ([`plot`]) and the coefficient report
//! ([`coefficients`]).
#![warn(missing_docs)]
// Units are written in brackets in the docs, `[m]`, `[rad/s]`, which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod coefficients;
pub mod plot;
