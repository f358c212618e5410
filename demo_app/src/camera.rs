//! The camera: chase (behind the vehicle, following its heading), orbit (around the vehicle,
//! mouse drag or keys) and free (flown with keys and mouse). Fog that fades with distance is
//! on the camera.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::pbr::{DistanceFog, FogFalloff};
use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;

use crate::key_bindings::{Action, held, pressed};
use crate::scene::WATER_COLOUR;
use crate::simulation::DemoVehicle;

/// How the camera moves.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CameraMode {
    /// Behind and above the vehicle, turning with its heading.
    #[default]
    Chase,
    /// Around the vehicle at a chosen bearing, elevation and distance.
    Orbit,
    /// Anywhere.
    Free,
}

impl CameraMode {
    /// The next mode.
    pub fn next(self) -> Self {
        match self {
            Self::Chase => Self::Orbit,
            Self::Orbit => Self::Free,
            Self::Free => Self::Chase,
        }
    }

    /// Its name in the HUD.
    pub fn name(self) -> &'static str {
        match self {
            Self::Chase => "chase",
            Self::Orbit => "orbit",
            Self::Free => "free",
        }
    }
}

/// The orbit camera's bearing and elevation \[rad\] and distance \[m\]; the free camera's yaw and
/// pitch \[rad\].
#[derive(Resource, Clone, Copy, Debug)]
pub struct CameraRig {
    /// Orbit bearing around the vehicle \[rad\].
    pub bearing: f32,
    /// Orbit elevation \[rad\].
    pub elevation: f32,
    /// Orbit distance in vehicle lengths \[-\].
    pub distance: f32,
    /// Free camera yaw \[rad\].
    pub yaw: f32,
    /// Free camera pitch \[rad\].
    pub pitch: f32,
}

impl Default for CameraRig {
    fn default() -> Self {
        Self {
            bearing: 2.4,
            elevation: 0.3,
            distance: 3.0,
            yaw: 0.0,
            pitch: 0.0,
        }
    }
}

/// Marks the demo's camera.
#[derive(Component, Debug)]
pub struct DemoCamera;

/// Spawns the camera and moves it.
pub struct CameraPlugin;

impl Plugin for CameraPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<CameraMode>()
            .init_resource::<CameraRig>()
            .add_systems(Startup, spawn_camera)
            .add_systems(PostUpdate, move_camera.before(TransformSystems::Propagate))
            .add_systems(Update, switch_mode);
    }
}

fn spawn_camera(mut commands: Commands) {
    commands.spawn((
        DemoCamera,
        Camera3d::default(),
        Transform::from_xyz(0.0, -10.0, 6.0).looking_at(Vec3::new(0.0, -12.0, 0.0), Vec3::Y),
        DistanceFog {
            color: WATER_COLOUR,
            directional_light_color: Color::srgba(0.4, 0.6, 0.7, 0.4),
            directional_light_exponent: 12.0,
            falloff: FogFalloff::from_visibility_colors(70.0, WATER_COLOUR, WATER_COLOUR),
        },
    ));
}

fn switch_mode(
    keys: Res<ButtonInput<KeyCode>>,
    mut mode: ResMut<CameraMode>,
    mut rig: ResMut<CameraRig>,
    camera: Query<&Transform, With<DemoCamera>>,
) {
    if pressed(&keys, Action::Camera) {
        *mode = mode.next();
        if *mode == CameraMode::Free
            && let Ok(t) = camera.single()
        {
            let (yaw, pitch, _) = t.rotation.to_euler(EulerRot::YXZ);
            rig.yaw = yaw;
            rig.pitch = pitch;
        }
    }
}

/// The vehicle's pose and model, for the camera to follow.
type VehiclePose = (&'static Transform, &'static HydroBody);

/// Camera speed in free mode \[m/s\].
const FREE_SPEED: f32 = 4.0;
/// Turn rate of keys in orbit mode \[rad/s\].
const ORBIT_RATE: f32 = 1.2;
/// Radians per pixel of mouse drag.
const DRAG: f32 = 0.005;

/// How much a vehicle seen from behind is wider than a slender hull: its largest breadth
/// (diameter, or an open frame's width or height) beyond a quarter of its length \[m\]; 0 for a
/// torpedo, so the chase camera backs off only for blunt vehicles (an ROV, a sphere).
pub fn bluntness(hull: &bevy_hydrodynamics::model::vehicle::HullSpec) -> f32 {
    let (w, h) = hull.open_frame.unwrap_or((hull.diameter, hull.diameter));
    (w.max(h) - 0.25 * hull.length).max(0.0) as f32
}

#[allow(clippy::too_many_arguments)]
fn move_camera(
    mode: Res<CameraMode>,
    mut rig: ResMut<CameraRig>,
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    time: Res<Time<Real>>,
    vehicle: Query<VehiclePose, (With<DemoVehicle>, Without<DemoCamera>)>,
    mut camera: Query<&mut Transform, With<DemoCamera>>,
) {
    let Ok(mut cam) = camera.single_mut() else {
        return;
    };
    let dt = time.delta_secs();
    let axis = |plus: Action, minus: Action| {
        held(&keys, plus) as i32 as f32 - held(&keys, minus) as i32 as f32
    };
    let drag = if buttons.pressed(MouseButton::Left) || buttons.pressed(MouseButton::Right) {
        motion.delta * DRAG
    } else {
        Vec2::ZERO
    };
    let target = vehicle.single().ok();
    match (*mode, target) {
        (CameraMode::Free, _) | (_, None) => {
            rig.yaw -= drag.x;
            rig.pitch = (rig.pitch - drag.y).clamp(-1.5, 1.5);
            cam.rotation = Quat::from_euler(EulerRot::YXZ, rig.yaw, rig.pitch, 0.0);
            let forward = cam.forward().as_vec3();
            let right = cam.right().as_vec3();
            let boost = if keys.pressed(KeyCode::ShiftLeft) {
                4.0
            } else {
                1.0
            };
            let v = forward * axis(Action::CameraForward, Action::CameraBack)
                + right * axis(Action::CameraRight, Action::CameraLeft)
                + Vec3::Y * axis(Action::CameraUp, Action::CameraDown);
            cam.translation += v * FREE_SPEED * boost * dt;
        }
        (CameraMode::Orbit, Some((t, body))) => {
            let length = body.model.spec.hull.length as f32;
            rig.bearing += ORBIT_RATE * dt * axis(Action::CameraRight, Action::CameraLeft) - drag.x;
            rig.elevation = (rig.elevation
                + ORBIT_RATE * dt * axis(Action::CameraUp, Action::CameraDown)
                + drag.y)
                .clamp(-1.45, 1.45);
            let zoom = (1.0 - 0.1 * scroll.delta.y)
                * (1.0 - dt * axis(Action::CameraForward, Action::CameraBack));
            rig.distance = (rig.distance * zoom).clamp(1.0, 40.0);
            let offset =
                Quat::from_euler(EulerRot::YXZ, rig.bearing, -rig.elevation, 0.0) * Vec3::Z;
            cam.translation = t.translation + offset * rig.distance * length.max(0.3);
            cam.look_at(t.translation, Vec3::Y);
        }
        (CameraMode::Chase, Some((t, body))) => {
            let length = body.model.spec.hull.length as f32;
            // follow the heading, not pitch or roll
            let forward = t.forward().as_vec3();
            let flat = Vec3::new(forward.x, 0.0, forward.z).normalize_or(Vec3::NEG_Z);
            let back = 1.7 * length + 0.5 + 2.5 * bluntness(&body.model.spec.hull);
            let goal = t.translation - flat * back + Vec3::Y * (0.45 * length + 0.2);
            let blend = 1.0 - (-4.0 * dt).exp();
            cam.translation = cam.translation.lerp(goal, blend);
            cam.look_at(t.translation + flat * 0.3 * length, Vec3::Y);
        }
    }
}
