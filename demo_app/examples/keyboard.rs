//! A vehicle flown from the keyboard in a window of one's own, with Bevy's `DefaultPlugins`:
//! REMUS 100 as a capsule, a light, a camera that follows it. `W`/`S` shaft speed, `A`/`D`
//! rudder, `Up`/`Down` stern planes (each crosses its range in 1.5 s held), the title bar shows
//! depth, speed and heading. The demo (`cargo run -p hydro_demo`) does the same with meshes
//! from the vehicle file, a scene and a HUD.
//!
//! ```text
//! cargo run --release -p hydro_demo --example keyboard
//! ```

use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;

/// The vehicle the keys fly.
#[derive(Resource, Clone)]
struct Remus(Arc<VehicleModel>);

fn main() {
    let remus = Arc::new(
        load_vehicle("assets/vehicles/remus100.ron".as_ref(), &[]).expect("the shipped file"),
    );
    let dt = 1.0 / 64.0;
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .add_plugins(HydroPlugins::default())
        .insert_resource(TimestepMode::Fixed {
            dt: dt as f32,
            substeps: 1,
        })
        .insert_resource(Time::<Fixed>::from_seconds(dt))
        .insert_resource(ClearColor(Color::srgb(0.02, 0.12, 0.2)))
        .insert_resource(Remus(remus))
        .add_systems(Startup, set_up)
        .add_systems(FixedUpdate, fly.in_set(HydroSystems::Control))
        .add_systems(Update, (follow, show_state))
        .run();
}

fn set_up(
    mut commands: Commands,
    remus: Res<Remus>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let model = &remus.0;
    let start = InitialState {
        position: Vector3::new(0.0, 0.0, 10.0), // north, east, depth [m]
        attitude: UnitQuaternion::identity(),
        nu: Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
    let mut controls = Controls::for_model(model);
    controls
        .set("propeller", 25.0)
        .expect("REMUS has a propeller");
    let (length, diameter) = (model.spec.hull.length, model.spec.hull.diameter);
    commands
        .spawn(hydro_body_bundle(model.clone(), &start))
        .insert((controls, Visibility::default()))
        .with_child((
            // a capsule along body x, which is Bevy's local −Z (`frames`)
            Mesh3d(meshes.add(Capsule3d::new(
                (diameter / 2.0) as f32,
                (length - diameter) as f32,
            ))),
            MeshMaterial3d(materials.add(Color::srgb(0.9, 0.75, 0.1))),
            Transform::from_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ));
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(3.0, 10.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, -8.0, 6.0)));
}

/// The keys move each channel across its range in 1.5 s held.
fn fly(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time<Fixed>>,
    mut vehicles: Query<(&HydroBody, &mut Controls)>,
) {
    let dt = time.timestep().as_secs_f64();
    let keys_of = [
        ("propeller", KeyCode::KeyW, KeyCode::KeyS),
        ("rudder", KeyCode::KeyA, KeyCode::KeyD), // + turns to port
        ("stern_plane", KeyCode::ArrowUp, KeyCode::ArrowDown), // + pitches the nose down
    ];
    for (body, mut controls) in &mut vehicles {
        for channel in &body.model.actuators.channels {
            let Some((_, up, down)) = keys_of.iter().find(|(name, ..)| *name == channel.name)
            else {
                continue;
            };
            let held = f64::from(keys.pressed(*up)) - f64::from(keys.pressed(*down));
            if held == 0.0 {
                continue;
            }
            let rate = (channel.max - channel.min) / 1.5;
            let now = controls.get(&channel.name).unwrap_or(0.0);
            let next = (now + held * rate * dt).clamp(channel.min, channel.max);
            let _ = controls.set(&channel.name, next);
        }
    }
}

/// The camera 6 m behind and 2 m above the vehicle, looking at it.
fn follow(
    vehicles: Query<&Transform, (With<HydroBody>, Without<Camera3d>)>,
    mut cameras: Query<&mut Transform, With<Camera3d>>,
) {
    let (Ok(vehicle), Ok(mut camera)) = (vehicles.single(), cameras.single_mut()) else {
        return;
    };
    let behind = vehicle.rotation * Vec3::new(0.0, 2.0, 6.0);
    *camera = Transform::from_translation(vehicle.translation + behind)
        .looking_at(vehicle.translation, Vec3::Y);
}

/// Depth, speed and heading in the window's title.
fn show_state(vehicles: Query<&HydroState>, mut windows: Query<&mut Window>) {
    let (Ok(state), Ok(mut window)) = (vehicles.single(), windows.single_mut()) else {
        return;
    };
    window.title = format!(
        "REMUS 100 — depth {:.1} m, u {:.2} m/s, heading {:.0}° (W/S throttle, A/D rudder, Up/Down planes)",
        state.eta[2],
        state.nu[0],
        state.eta[5].to_degrees().rem_euclid(360.0)
    );
}
