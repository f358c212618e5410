//! What the examples share: a headless app with Rapier and the hydrodynamics on a fixed step,
//! each `app.update()` one step (the README's minimal app, without a window).

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;

/// A windowless app stepping the hydrodynamics every `dt` \[s\], one fixed step per update.
pub fn headless_app(dt: f64) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, bevy::transform::TransformPlugin))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .add_plugins(HydroPlugins::default())
        .insert_resource(TimestepMode::Fixed {
            dt: dt as f32,
            substeps: 1,
        })
        .insert_resource(Time::<Fixed>::from_seconds(dt))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app.finish();
    app.cleanup();
    app
}

/// Runs `app` for `seconds` of simulated time at `dt` \[s\] a step.
pub fn run_for(app: &mut App, seconds: f64, dt: f64) {
    for _ in 0..(seconds / dt).round() as u64 {
        app.update();
    }
}
