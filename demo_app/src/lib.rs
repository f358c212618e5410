//! `hydro_demo`: the vehicles of `bevy_hydrodynamics` in an underwater scene, flown from the
//! keyboard.
//!
//! The physics is exactly the headless runner's ([`hydro_scenario::app::add_physics`]): the
//! demo adds a scene, meshes built from the vehicle files, a camera, keys and a HUD around it.
//! [`headless_demo_app`] is the demo's simulation without a window (what the replay test runs);
//! [`windowed_app`] is the whole demo.
#![warn(missing_docs)]
// A link that does not resolve fails the docs build (CI); units are written escaped, `\[m\]`.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod actuator_readout;
pub mod autopilot;
pub mod camera;
pub mod fin_visuals;
pub mod flight_keys;
pub mod hud;
pub mod inputs;
pub mod key_bindings;
pub mod keyboard;
pub mod options;
pub mod policy;
pub mod scene;
pub mod screenshot;
pub mod simulation;
pub mod thruster_visuals;
pub mod tubes;
pub mod vehicle_files;
pub mod vehicle_mesh;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy::window::{PresentMode, WindowResolution};

pub use options::{DemoOptions, StartError, StartPlan};

fn asset_plugin() -> AssetPlugin {
    AssetPlugin {
        file_path: options::assets_dir().to_string_lossy().into_owned(),
        watch_for_changes_override: Some(true),
        ..default()
    }
}

/// Everything that moves the vehicle, shared by the window and the tests: the vehicle files
/// (with hot reload), the physics, the commands and the telemetry.
fn add_simulation(app: &mut App, plan: StartPlan) {
    app.insert_resource(plan)
        .add_plugins((
            vehicle_files::VehicleFilesPlugin,
            simulation::SimulationPlugin,
            autopilot::DemoAutopilotPlugin,
            policy::DemoPolicyPlugin,
        ))
        .add_plugins(scene::SceneCollidersPlugin);
}

/// The demo's simulation with no window and no renderer: one `update()` is one fixed step
/// (the first runs start-up). The vehicle file arrives through the asset system as in the demo.
pub fn headless_demo_app(plan: StartPlan) -> App {
    let mut app = App::new();
    vehicle_files::register_vehicle_source(&mut app, &plan);
    app.add_plugins((
        MinimalPlugins,
        asset_plugin(),
        bevy::transform::TransformPlugin,
    ));
    add_simulation(&mut app, plan);
    app.insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    app
}

/// Updates a [`headless_demo_app`] until its vehicle file has loaded and the vehicle is spawned
/// (the asset system reads it on another thread); panics after 10 s, naming `what`.
pub fn wait_for_vehicle(app: &mut App, what: &str) {
    for _ in 0..10_000 {
        let world = app.world_mut();
        if world
            .query::<&simulation::DemoVehicle>()
            .iter(world)
            .next()
            .is_some()
        {
            return;
        }
        app.update();
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    panic!("{what}: the vehicle file never loaded");
}

/// The whole demo: window, scene, vehicle meshes, camera, keys, HUD, and the screenshot mode.
pub fn windowed_app(options: &DemoOptions, plan: StartPlan) -> App {
    let mut app = App::new();
    vehicle_files::register_vehicle_source(&mut app, &plan);
    let (width, height) = options.size;
    let window = Window {
        title: "bevy_hydrodynamics demo".into(),
        resolution: WindowResolution::new(width, height),
        present_mode: PresentMode::AutoVsync,
        ..default()
    };
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: Some(window),
                ..default()
            })
            .set(asset_plugin()),
    )
    .add_plugins(bevy_egui::EguiPlugin::default());
    add_simulation(&mut app, plan);
    app.add_plugins((
        scene::ScenePlugin,
        vehicle_mesh::VehicleVisualsPlugin,
        camera::CameraPlugin,
        keyboard::KeyboardPlugin,
        hud::HudPlugin,
    ));
    if let Some(path) = &options.screenshot {
        app.add_plugins(screenshot::ScreenshotPlugin {
            path: path.clone(),
            frames: options.frames,
        });
    }
    app
}
