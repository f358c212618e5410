//! An actuator kind, a sensor and a controller from outside the plugin crate, flown from RON
//! files.
//!
//! `kinds.rs` adds a vectored thruster (an [`ActuatorKind`]: its spec, its channels, its
//! forces), an altimeter (a [`SensorKind`]: its spec, its component, its system, its
//! telemetry column) and a speed hold (a [`ControllerKind`]: its spec, checked against the
//! vehicle, its component, its system writing the propeller's command, its column). `vectored_remus.ron` is REMUS 100 with its propeller on a swivelling
//! nozzle and no rudder; `vectored_turn.ron` flies it at 50 m over a seabed at 70 m and turns
//! it east by the built-in autopilot, whose heading loop drives the nozzle. The example
//! registers the kinds (a file naming a kind can be read only once it is registered), loads
//! the scenario, adds the kinds' plugin to the hydrodynamic plugins and steps the run,
//! printing the speed, the heading, the nozzle, the depth sensor and the altimeter every 10 s.
//!
//! ```text
//! cargo run -p hydro_scenario --example custom_actuator
//! ```
//!
//! [`ActuatorKind`]: bevy_hydrodynamics::model::actuators::ActuatorKind
//! [`SensorKind`]: bevy_hydrodynamics::SensorKind
//! [`ControllerKind`]: bevy_hydrodynamics::ControllerKind

mod kinds;

use std::path::Path;
use std::process::ExitCode;

use bevy::prelude::PluginGroup;
use bevy_hydrodynamics::prelude::*;
use hydro_scenario::scenario;
use hydro_scenario::simulation::Simulation;

fn main() -> ExitCode {
    kinds::register_kinds();
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/custom_actuator/vectored_turn.ron");
    let loaded = match scenario::load(&path, &[]) {
        Ok(loaded) => loaded,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let total = loaded.scenario.steps();
    let plugins = HydroPlugins::default()
        .build()
        .add(kinds::CustomKindsPlugin);
    let mut sim = Simulation::with_plugins(loaded, plugins);
    while sim.step < total {
        if let Some(report) = sim.step() {
            eprintln!("error: {report:?}");
            return ExitCode::from(3);
        }
        if sim.step.is_multiple_of(1000) {
            let row = sim.row();
            let world = sim.app.world();
            let depth = world
                .get::<DepthSensor>(sim.vehicle())
                .and_then(|s| s.reading);
            let altimeter = world.get::<kinds::Altimeter>(sim.vehicle());
            let altitude = altimeter.and_then(|a| a.reading);
            // the nozzle's swivel, its second state variable (`propeller.angle`)
            let swivel = row.actuators[1];
            println!(
                "t = {:5.1} s: speed {:4.2} m/s, heading {:6.1}°, nozzle {:6.3} rad, depth sensor {:6.2} m, altimeter {:6.2} m",
                row.t,
                row.nu[0],
                row.eta[5].to_degrees(),
                swivel,
                depth.unwrap_or(f64::NAN),
                altitude.unwrap_or(f64::NAN),
            );
        }
    }
    ExitCode::SUCCESS
}
