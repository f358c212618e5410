//! A windowless Bevy app in which one `app.update()` is exactly one fixed physics step.

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;

/// Adds Rapier in the fixed schedule at step `dt` [s] (one substep), Rapier's gravity for
/// non-hydrodynamic bodies (hydro bodies take theirs from the model), and the hydrodynamic
/// plugins with `environment`.
pub fn add_physics(app: &mut App, dt: f64, environment: Environment) {
    add_physics_with(app, dt, environment, HydroPlugins::default().build());
}

/// [`add_physics`] with a chosen set of hydrodynamic plugins
/// (`HydroPlugins::default().build().disable::<ThrusterPlugin>()`).
pub fn add_physics_with(
    app: &mut App,
    dt: f64,
    environment: Environment,
    plugins: bevy::app::PluginGroupBuilder,
) {
    let rapier_configuration = RapierConfiguration {
        gravity: Vec3::new(0.0, -environment.gravity as f32, 0.0),
        ..RapierConfiguration::new(1.0)
    };
    let init = RapierContextInitialization::InitializeDefaultRapierContext {
        integration_parameters: bevy_rapier3d::rapier::dynamics::IntegrationParameters::default(),
        rapier_configuration,
    };
    app.add_plugins(
        RapierPhysicsPlugin::<NoUserData>::default()
            .in_fixed_schedule()
            .with_custom_initialization(init),
    )
    .add_plugins(plugins)
    .insert_resource(TimestepMode::Fixed {
        dt: dt as f32,
        substeps: 1,
    })
    .insert_resource(Time::<Fixed>::from_seconds(dt))
    .insert_resource(WaterEnvironment(environment));
}

/// Runs exactly one fixed step (`FixedMain`, with Rapier and the hydrodynamics inside) without
/// the rest of the frame: virtual time advances by one step and Bevy's own fixed-loop runner
/// expends it, so the fixed systems see the same `Time` as under `app.update()`. Saves the
/// frame's other schedules (≈ 8 µs); nothing the runner reads lives there (Rapier's
/// `sync_removals` runs in `PostUpdate`: call [`after_removals`] after despawning a body).
/// Call one `app.update()` first, for start-up.
pub fn step_fixed(app: &mut App) {
    let world = app.world_mut();
    let dt = world.resource::<Time<Fixed>>().timestep();
    world.resource_mut::<Time<Virtual>>().advance_by(dt);
    bevy::time::run_fixed_main_schedule(world);
    world.clear_trackers();
}

/// Runs `PostUpdate` (Rapier's `sync_removals`, transform propagation) after bodies were
/// despawned between [`step_fixed`] calls, so that Rapier drops them before the next step.
pub fn after_removals(app: &mut App) {
    app.world_mut().run_schedule(PostUpdate);
}

/// A headless app: `MinimalPlugins`, transforms, Rapier and the hydrodynamics, with time
/// advanced by exactly one fixed step per `update()`. The first `update()` runs start-up and
/// no fixed step.
pub fn headless_app(dt: f64, environment: Environment) -> App {
    headless_app_with(dt, environment, HydroPlugins::default().build())
}

/// [`headless_app`] with a chosen set of hydrodynamic plugins.
pub fn headless_app_with(
    dt: f64,
    environment: Environment,
    plugins: bevy::app::PluginGroupBuilder,
) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, bevy::transform::TransformPlugin));
    add_physics_with(&mut app, dt, environment, plugins);
    app.insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    app
}
