//! The oscillating fins of a fish-like vehicle as drawn from its file: each a thin blade from
//! its pivot back against its thrust, `blade_length` long and `blade_span` wide across the
//! inclination axis. A blade turns about that axis by the fin's actual inclination δ and
//! flaps about it at the fin's actual frequency, in the phase of its thrust:
//! `δ + on · FLAP_AMPLITUDE · sin(φ + φ0)` ([`ActuatorStates`]).

use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::model::actuators::OscillatingFin;
use bevy_hydrodynamics::prelude::*;

use crate::simulation::DemoVehicle;

/// The drawn flap's half-amplitude \[rad\] (the model has no stroke angle: its thrust comes
/// from the table).
pub const FLAP_AMPLITUDE: f64 = 0.35;

/// One oscillating fin as drawn: its pivot, turned and flapped each frame.
#[derive(Component, Clone, Debug)]
pub struct FinBlade {
    /// Index of the fin's first state variable (δ, then f, on, φ).
    pub state: usize,
    /// The fin's phase offset φ0 \[rad\].
    pub phase_offset: f64,
    /// The inclination axis in Bevy's axes.
    pub axis: Vec3,
}

/// Every oscillating fin of `model`: its index and the fin.
pub fn fins(model: &VehicleModel) -> Vec<(usize, &OscillatingFin)> {
    model.actuators.of_type::<OscillatingFin>().collect()
}

/// The blade's rotation at zero angle: its long side (local X) against the thrust, its
/// span (local Y) along the inclination axis.
pub fn blade_basis(fin: &OscillatingFin) -> Quat {
    let along = ned_to_bevy(&(-fin.direction)).normalize();
    let span = ned_to_bevy(&fin.axis).normalize();
    Quat::from_mat3(&Mat3::from_cols(along, span, along.cross(span)))
}

/// The angle \[rad\] a fin's blade shows at state `x` (δ, f, on, φ).
pub fn blade_angle(x: &[f64], phase_offset: f64) -> f64 {
    x[0] + x[2] * FLAP_AMPLITUDE * (x[3] + phase_offset).sin()
}

/// Spawns every oscillating fin of `model` as children of `vehicle`.
pub fn spawn_oscillating_fins(
    commands: &mut Commands,
    vehicle: Entity,
    model: &VehicleModel,
    meshes: &mut Assets<Mesh>,
    material: &Handle<StandardMaterial>,
) {
    for (i, fin) in fins(model) {
        let (length, span) = (fin.spec.blade_length as f32, fin.spec.blade_span as f32);
        let pivot = commands
            .spawn((
                Name::new(format!("{} fin", fin.spec.name)),
                FinBlade {
                    state: model.actuators.state_range(i).start,
                    phase_offset: fin.spec.phase_offset,
                    axis: ned_to_bevy(&fin.axis).normalize(),
                },
                Transform::from_translation(ned_to_bevy(&fin.position)),
                Visibility::default(),
                ChildOf(vehicle),
            ))
            .id();
        let basis = blade_basis(fin);
        commands.spawn((
            Mesh3d(meshes.add(Cuboid::new(length, span, 0.08 * span.min(length)))),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(basis * Vec3::new(0.5 * length, 0.0, 0.0))
                .with_rotation(basis),
            ChildOf(pivot),
        ));
    }
}

/// Turns and flaps every blade by its fin's actual state.
pub fn flap_fins(
    vehicles: Query<&ActuatorStates, With<DemoVehicle>>,
    mut blades: Query<(&ChildOf, &FinBlade, &mut Transform)>,
) {
    for (parent, blade, mut transform) in &mut blades {
        let Ok(states) = vehicles.get(parent.parent()) else {
            continue;
        };
        let Some(x) = states.state.get(blade.state..blade.state + 4) else {
            continue;
        };
        let angle = blade_angle(x, blade.phase_offset) as f32;
        transform.rotation = Quat::from_axis_angle(blade.axis, angle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use bevy_hydrodynamics::frames::bevy_to_ned;

    use crate::options::shipped_vehicle as vehicle;

    #[test]
    fn the_cyberseal_has_four_blades_trailing_their_pivots() {
        let model = vehicle("cyberseal.ron");
        let fins = fins(&model);
        assert_eq!(fins.len(), 4);
        for (_, fin) in fins {
            let basis = blade_basis(fin);
            // the blade runs back against the thrust, its span along the inclination axis
            let along = bevy_to_ned(basis * Vec3::X);
            let span = bevy_to_ned(basis * Vec3::Y);
            assert!((along + fin.direction).norm() < 1e-6, "{}", fin.spec.name);
            assert!((span - fin.axis).norm() < 1e-6, "{}", fin.spec.name);
        }
        assert!(super::fins(&vehicle("remus100.ron")).is_empty());
    }

    #[test]
    fn a_blade_turns_with_its_inclination_and_flaps_only_when_on() {
        // δ = 0.3, f = 2 Hz, off, φ = 1: the inclination alone
        assert_eq!(blade_angle(&[0.3, 2.0, 0.0, 1.0], 0.0), 0.3);
        // on: the flap in the thrust's phase
        let a = blade_angle(&[0.3, 2.0, 1.0, 1.0], 0.5);
        assert!((a - (0.3 + FLAP_AMPLITUDE * 1.5f64.sin())).abs() < 1e-12);
    }
}
