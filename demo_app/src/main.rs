//! `hydro_demo`: see `hydro_demo --help`.

use std::process::ExitCode;

use clap::Parser;
use hydro_demo::{DemoOptions, StartPlan};

fn main() -> ExitCode {
    let options = DemoOptions::parse();
    let plan = match StartPlan::from_options(&options) {
        Ok(plan) => plan,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let exit = hydro_demo::windowed_app(&options, plan).run();
    if exit.is_success() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
