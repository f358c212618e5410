//! The command line of bevy_hydrodynamics, `hydro-headless`: `run`, `sweep`, `test` and `plot`
//! call the scenario crate ([`hydro_scenario`], the format, the one runner and the checks);
//! `coefficients` derives a vehicle's coefficients from its geometry; `validate` writes the
//! validation report. This library holds what only the command line needs: the figures drawn
//! from telemetry ([`plot`]), the coefficient report ([`coefficients`]), finding and reporting
//! scenario tests ([`scenario_tests`], JUnit included) and the report ([`validation_report`]).
#![warn(missing_docs)]
// A link that does not resolve fails the docs build (CI); units are written escaped, `\[m\]`.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod coefficients;
pub mod plot;
pub mod scenario_tests;
pub mod validation_report;
