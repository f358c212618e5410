//! A windowless Bevy app in which one `app.update()` is exactly one fixed physics step.

use bevy::app::{TaskPoolOptions, TaskPoolThreadAssignmentPolicy};
use bevy::ecs::schedule::SingleThreadedExecutor;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;

/// Adds Rapier in the fixed schedule at step `dt` \[s\] (one substep), Rapier's gravity for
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
    // a scenario's policy pilot (crate::policy)
    #[cfg(feature = "policy")]
    app.add_plugins(crate::policy::PolicyPlugin::default());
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
/// no fixed step. The per-body steps of many bodies run on every core ([`task_pools`]); the
/// systems themselves run one after another in one fixed order ([`serial_schedules`]).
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
    app.add_plugins((
        MinimalPlugins.set(TaskPoolPlugin {
            task_pool_options: task_pools(),
        }),
        bevy::transform::TransformPlugin,
    ));
    add_physics_with(&mut app, dt, environment, plugins);
    app.insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    serial_schedules(&mut app);
    app
}

/// Bevy's task pools with a compute pool of one thread per core the process may use
/// (`available_parallelism`, which honours `taskset`), besides one I/O and one async thread.
/// Bevy's default gives the compute pool what the other two leave: on two cores none, so one
/// thread, and `par_iter_mut` then runs serially. The hydrodynamics' per-body steps
/// (`bevy_hydrodynamics::plugins::systems::PARALLEL_FROM`) run on this pool; their results do
/// not depend on its size. The pools are global: the first app of a process sets them.
pub fn task_pools() -> TaskPoolOptions {
    let cores = bevy::tasks::available_parallelism();
    TaskPoolOptions {
        compute: TaskPoolThreadAssignmentPolicy {
            min_threads: cores,
            max_threads: cores,
            percent: 1.0,
            on_thread_spawn: None,
            on_thread_destroy: None,
        },
        ..TaskPoolOptions::default()
    }
}

/// Every schedule of `app` run by Bevy's single-threaded executor: with bevy_ecs's
/// `multi_threaded` feature (on for `par_iter_mut`), the default executor would run systems
/// side by side, and two systems that touch the same data with no order between them could then
/// run in either order, step by step; and for one vehicle it costs more than the systems do.
/// The single-threaded executor runs them in the schedule's one topological order, as before
/// the feature was on.
pub fn serial_schedules(app: &mut App) {
    let mut schedules = app.world_mut().resource_mut::<Schedules>();
    for (_, schedule) in schedules.iter_mut() {
        schedule.set_executor(SingleThreadedExecutor::new());
    }
}
