//! The README's minimal app: REMUS 100 with its rudder at 0.17 rad and its propeller at
//! 25 rev/s in a 0.2 m/s current, headless. The lines marked `// example only` are what the
//! README leaves out: each update advances exactly one fixed step (so 20 s of simulation run
//! as fast as the machine can), and after 20 s the app prints where the vehicle went and exits.
//!
//! ```text
//! cargo run -p bevy_hydrodynamics --example minimal
//! ```
// README: begin
use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;

fn main() {
    let remus = Arc::new(
        load_vehicle("assets/vehicles/remus100.ron".as_ref(), &[]).expect("valid vehicle"),
    );
    let dt = 1.0 / 64.0;
    App::new()
        .add_plugins((MinimalPlugins, bevy::transform::TransformPlugin)) // DefaultPlugins in a game
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .add_plugins(HydroPlugins::default()) // .build().disable::<ThrusterPlugin>() to drop one
        .insert_resource(TimestepMode::Fixed {
            dt: dt as f32,
            substeps: 1,
        })
        .insert_resource(Time::<Fixed>::from_seconds(dt))
        .insert_resource(WaterEnvironment(Environment {
            current: [0.2, 0.0, 0.0],
            ..default()
        }))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1)) // example only
        .add_systems(FixedPostUpdate, report_and_exit) // example only
        .add_systems(Startup, move |mut commands: Commands| {
            let start = InitialState {
                position: Vector3::new(0.0, 0.0, 50.0), // north, east, depth [m]
                attitude: UnitQuaternion::identity(),   // level, heading north
                nu: Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0), // u = 1.5 m/s
            };
            let mut controls = Controls::for_model(&remus); // one command per channel
            controls.set("rudder", 0.17).expect("REMUS has a rudder"); // rad, + turns to port
            controls.set("propeller", 25.0).expect("and a propeller"); // shaft speed, rev/s
            commands
                .spawn(hydro_body_bundle(remus.clone(), &start))
                .insert(controls);
        })
        .run();
}
// README: end

/// How long the example runs \[s\] of simulated time.
const SECONDS: f64 = 20.0;

/// Once [`SECONDS`] of fixed steps have run, prints each vehicle's state and asks the app to
/// exit.
fn report_and_exit(
    steps: Res<HydroStepCount>,
    time: Res<Time<Fixed>>,
    vehicles: Query<&HydroState>,
    mut exit: MessageWriter<AppExit>,
) {
    let t = steps.0 as f64 * time.timestep().as_secs_f64();
    if t + 1e-9 < SECONDS {
        return;
    }
    for state in &vehicles {
        let (eta, nu) = (&state.eta, &state.nu);
        println!(
            "t = {t:.1} s: north {:.2} m, east {:.2} m, depth {:.2} m, heading {:.1}°, u {:.3} m/s",
            eta[0],
            eta[1],
            eta[2],
            eta[5].to_degrees(),
            nu[0]
        );
    }
    exit.write(AppExit::Success);
}
