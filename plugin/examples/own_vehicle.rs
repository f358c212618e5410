//! A vehicle file of one's own: load it (with overrides, as `--set vehicle.…` does), see what
//! the plugin made of it, and fly it for 30 s from rest with its commands at zero, in still
//! water of the density its numbers are given at (`reference_density`). A file with
//! a mistake prints the error — the file, the field, the line and what is wrong — and exits 2.
//!
//! ```text
//! cargo run -p bevy_hydrodynamics --example own_vehicle                       # the hybrid AUV
//! cargo run -p bevy_hydrodynamics --example own_vehicle -- my_vehicle.ron
//! cargo run -p bevy_hydrodynamics --example own_vehicle -- assets/vehicles/sphere.ron buoyancy.force=50
//! ```
//! Start from the shipped file nearest to yours in `assets/vehicles/`: every field there has its
//! unit and its source in a comment.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "assets/vehicles/hybrid_auv.ron".into()),
    );
    let overrides: Vec<String> = args.collect();
    let model = match load_vehicle(&path, &overrides) {
        Ok(model) => Arc::new(model),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    describe(&model, &own_water(&model));
    let dt = 0.01;
    let mut app = common::headless_app(dt);
    // the water the file's numbers are given in (REMUS: sea water; the CyberSeal: fresh water)
    let water = own_water(&model);
    app.insert_resource(WaterEnvironment(water));
    let start = InitialState {
        position: Vector3::new(0.0, 0.0, 20.0), // north, east, depth [m]
        attitude: UnitQuaternion::identity(),
        nu: Vector6::zeros(),
    };
    let vehicle = app
        .world_mut()
        .spawn(hydro_body_bundle(model.clone(), &start))
        .insert(Controls::for_model(&model))
        .id();
    common::run_for(&mut app, 30.0, dt);
    let Some(state) = app.world().get::<HydroState>(vehicle) else {
        eprintln!("error: the vehicle has no state");
        return ExitCode::FAILURE;
    };
    if let Some(d) = app.world().get::<Diverged>(vehicle) {
        eprintln!("error: diverged at step {}: {}", d.step, d.reason);
        return ExitCode::from(3);
    }
    let eta = &state.eta;
    println!(
        "after 30 s at rest, commands at zero: moved {:.3} m north, {:.3} m east, {:+.3} m in depth; \
         roll {:.2}°, pitch {:.2}°",
        eta[0],
        eta[1],
        eta[2] - 20.0,
        eta[3].to_degrees(),
        eta[4].to_degrees()
    );
    ExitCode::SUCCESS
}

/// Still water of the density the vehicle's file is given at.
fn own_water(model: &VehicleModel) -> Environment {
    Environment {
        density: model.reference_density,
        ..Environment::default()
    }
}

/// Prints the figures a vehicle file decides: mass, weight against buoyancy in `water`,
/// channels and their ranges.
fn describe(model: &VehicleModel, water: &Environment) {
    let weight = model.mass() * water.gravity;
    let buoyancy = model.buoyancy(water);
    println!("vehicle   {}", model.spec.name);
    println!("mass      {:.3} kg", model.mass());
    println!(
        "weight    {weight:.2} N, buoyancy {buoyancy:.2} N in {} kg/m³: {}",
        water.density,
        match buoyancy - weight {
            x if x.abs() < 1e-6 * weight => "neutral".to_string(),
            x if x > 0.0 => format!("{x:.2} N buoyant (it rises)"),
            x => format!("{:.2} N heavy (it sinks)", -x),
        }
    );
    let channels: Vec<String> = model
        .actuators
        .channels
        .iter()
        .map(|c| format!("{} [{}, {}] {}", c.name, c.min, c.max, c.unit))
        .collect();
    if channels.is_empty() {
        println!("channels  none (no actuators: it moves under its weight and buoyancy alone)");
    } else {
        println!("channels  {}", channels.join(", "));
    }
}
