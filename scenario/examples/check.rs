//! A scenario's checks (its `expect` section), run as a game project's own test runs them:
//! `hydro_scenario::check::check(path)`, whose error prints the table `hydro-headless test`
//! prints.
//!
//! ```text
//! cargo run -p hydro_scenario --example check [-- SCENARIO.ron]
//! ```

use std::process::ExitCode;

use hydro_scenario::check::{Table, check};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/scenarios/remus_turn_10.ron".into());
    match check(&path) {
        Ok(report) => {
            println!("{}", Table(std::slice::from_ref(&report)));
            ExitCode::SUCCESS
        }
        // a failed check (the table), a malformed file (file, field, line), no expectations
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
