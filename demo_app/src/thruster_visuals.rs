//! The thrusters as drawn from the vehicle file: each at its position, along its thrust
//! direction, a rotor of its diameter (hub and three blades). A propeller on the hull's axis
//! pushing along it (a torpedo's) is drawn open at the tail; any other thruster (an ROV's, the
//! X4-AUV's cross) sits in a duct, held by a strut towards the body origin. Rotors spin with
//! their actuator's actual shaft speed ([`ActuatorStates`]), not the command: a motor with lag
//! visibly spins up.

use std::f32::consts::TAU;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::nalgebra::Vector3;
use bevy_hydrodynamics::prelude::*;

use crate::simulation::DemoVehicle;
use crate::tubes::tube_between;

/// The drawn rotors turn at this fraction of the real shaft speed, so that a few rev/s stay
/// visible as rotation at the frame rates the demo draws (25 rev/s would alias to a random
/// blur) \[-\].
pub const SHOWN_SPIN: f32 = 0.1;

/// One thruster as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrusterLayout {
    /// Index of its actuator.
    pub actuator: usize,
    /// Index of its shaft speed among the vehicle's state variables.
    pub state: usize,
    /// Its name.
    pub name: String,
    /// Where it is, body axes \[m\].
    pub position: Vector3<f64>,
    /// Unit thrust direction, body axes.
    pub direction: Vector3<f64>,
    /// Rotor diameter \[m\].
    pub diameter: f64,
    /// Whether it sits in a duct (off the hull's axis, or on an open frame).
    pub ducted: bool,
}

/// Every thruster of `model`, in file order.
pub fn thruster_layouts(model: &VehicleModel) -> Vec<ThrusterLayout> {
    let frame = model.spec.hull.open_frame.is_some();
    model
        .actuators
        .actuators
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            let t = a.as_thruster()?;
            let off_axis = t.position.y.hypot(t.position.z) > 0.25 * t.spec.diameter;
            let along_axis = t.direction.x.abs() > 0.99;
            Some(ThrusterLayout {
                actuator: i,
                state: model.actuators.state_range(i).start,
                name: a.name().to_string(),
                position: t.position,
                direction: t.direction,
                diameter: t.spec.diameter,
                ducted: frame || off_axis || !along_axis,
            })
        })
        .collect()
}

/// A thruster's rotor, spun by its actual shaft speed.
#[derive(Component, Clone, Debug)]
pub struct RotorVisual {
    /// Index of its shaft speed in the vehicle's state variables.
    pub state: usize,
    /// Its rotation with the blades at angle 0: Bevy-local Z along the thrust direction.
    pub base: Quat,
    /// Blade angle \[rad\].
    pub angle: f32,
}

/// A thruster's duct.
#[derive(Component, Clone, Debug)]
pub struct Duct;

/// The blade angle \[rad\] after `dt` \[s\] at shaft speed `n` \[rev/s\], drawn at [`SHOWN_SPIN`].
pub fn spun(angle: f32, n: f64, dt: f32) -> f32 {
    (angle + TAU * SHOWN_SPIN * n as f32 * dt).rem_euclid(TAU)
}

/// Spawns every thruster of `model` as children of `vehicle`.
pub fn spawn_thrusters(
    commands: &mut Commands,
    vehicle: Entity,
    model: &VehicleModel,
    meshes: &mut Assets<Mesh>,
    material: &Handle<StandardMaterial>,
) {
    for layout in thruster_layouts(model) {
        let base = Quat::from_rotation_arc(Vec3::Z, ned_to_bevy(&layout.direction).normalize());
        let at = ned_to_bevy(&layout.position);
        let d = layout.diameter as f32;
        spawn_rotor(commands, vehicle, &layout, base, meshes, material);
        if !layout.ducted {
            continue;
        }
        let ring = Extrusion::new(Annulus::new(0.55 * d, 0.62 * d), 0.5 * d);
        commands.spawn((
            Name::new(format!("{} duct", layout.name)),
            Duct,
            Mesh3d(meshes.add(ring.mesh())),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(at).with_rotation(base),
            ChildOf(vehicle),
        ));
        if layout.position.norm() > layout.diameter {
            let strut = Cylinder::new((0.06 * d).max(0.004), 1.0)
                .mesh()
                .resolution(8);
            commands.spawn((
                Name::new(format!("{} strut", layout.name)),
                Mesh3d(meshes.add(strut)),
                MeshMaterial3d(material.clone()),
                tube_between(&layout.position, &Vector3::zeros()),
                ChildOf(vehicle),
            ));
        }
    }
}

fn spawn_rotor(
    commands: &mut Commands,
    vehicle: Entity,
    layout: &ThrusterLayout,
    base: Quat,
    meshes: &mut Assets<Mesh>,
    material: &Handle<StandardMaterial>,
) {
    let d = layout.diameter as f32;
    let hub = commands
        .spawn((
            Name::new(format!("{} rotor", layout.name)),
            RotorVisual {
                state: layout.state,
                base,
                angle: 0.0,
            },
            Transform::from_translation(ned_to_bevy(&layout.position)).with_rotation(base),
            Visibility::default(),
            ChildOf(vehicle),
        ))
        .id();
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.14 * d).mesh().uv(12, 8))),
        MeshMaterial3d(material.clone()),
        ChildOf(hub),
    ));
    // three blades in the rotor's plane (local XY), pitched a little
    let blade = meshes.add(Cuboid::new(0.2 * d, 0.4 * d, 0.03 * d));
    for k in 0..3 {
        let around = Quat::from_rotation_z(TAU * k as f32 / 3.0);
        commands.spawn((
            Mesh3d(blade.clone()),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(around * Vec3::new(0.0, 0.27 * d, 0.0))
                .with_rotation(around * Quat::from_rotation_y(0.5)),
            ChildOf(hub),
        ));
    }
}

/// Turns every rotor by its actuator's actual shaft speed over the frame's virtual time.
pub fn spin_rotors(
    time: Res<Time<Virtual>>,
    vehicles: Query<&ActuatorStates, With<DemoVehicle>>,
    mut rotors: Query<(&ChildOf, &mut RotorVisual, &mut Transform)>,
) {
    for (parent, mut rotor, mut transform) in &mut rotors {
        let Ok(states) = vehicles.get(parent.parent()) else {
            continue;
        };
        let n = states.state.get(rotor.state).copied().unwrap_or(0.0);
        rotor.angle = spun(rotor.angle, n, time.delta_secs());
        // forward shaft speed turns the blades clockwise seen from behind (about −thrust)
        transform.rotation = rotor.base * Quat::from_rotation_z(-rotor.angle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::options::shipped_vehicle as vehicle;

    #[test]
    fn one_rotor_per_thruster_ducted_off_the_axis() {
        for (name, count, ducted) in [
            ("remus100.ron", 1, false),
            ("rrc_rov.ron", 4, true),
            ("x4_auv_sphere.ron", 4, true),
            ("x4_auv_ellipsoid.ron", 4, true),
            ("sphere.ron", 0, false),
        ] {
            let model = vehicle(name);
            let layouts = thruster_layouts(&model);
            assert_eq!(layouts.len(), count, "{name}");
            for l in &layouts {
                assert_eq!(l.ducted, ducted, "{name}: {}", l.name);
                let t = model.actuators.actuators[l.actuator]
                    .as_thruster()
                    .expect("a thruster");
                assert_eq!((l.position, l.direction), (t.position, t.direction));
            }
        }
    }

    #[test]
    fn the_rotor_points_along_the_thrust() {
        for layout in thruster_layouts(&vehicle("rrc_rov.ron")) {
            let base = Quat::from_rotation_arc(Vec3::Z, ned_to_bevy(&layout.direction).normalize());
            let axis = bevy_hydrodynamics::frames::bevy_to_ned(base * Vec3::Z);
            assert!(
                (axis - layout.direction).norm() < 1e-6,
                "{}: {axis}",
                layout.name
            );
        }
    }

    #[test]
    fn rotors_turn_with_the_shaft_speed_and_its_sign() {
        let a = spun(0.0, 10.0, 0.1);
        assert!((a - TAU * SHOWN_SPIN).abs() < 1e-5, "{a}");
        assert_eq!(spun(1.0, 0.0, 0.1), 1.0, "a stopped shaft stands still");
        let back = spun(1.0, -10.0, 0.1);
        assert!((back - (1.0 - TAU * SHOWN_SPIN)).abs() < 1e-5, "{back}");
    }
}
