//! `Effect::acts_on` and `effects::acting_effects`: an effect left out for a vehicle gives
//! exactly zero at every state, and the acting effects' sum has the bits of the whole list's
//! (so the arena and the Solve step may evaluate only them).

use std::path::Path;

use bevy_hydrodynamics::files::load_vehicle;
use bevy_hydrodynamics::model::dynamics::{Actuation, Dynamics};
use bevy_hydrodynamics::model::effects::acting_effects;
use bevy_hydrodynamics::model::{Effect, Environment, VehicleModel, VehicleState, all_effects};
use nalgebra::{UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;

const VEHICLES: [&str; 9] = [
    "remus100.ron",
    "remus100_seed.ron",
    "remus100_geometry.ron",
    "hybrid_auv.ron",
    "cyberseal.ron",
    "rrc_rov.ron",
    "sphere.ron",
    "x4_auv_sphere.ron",
    "x4_auv_ellipsoid.ron",
];

fn vehicle(file: &str) -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/vehicles")
        .join(file);
    load_vehicle(&path, &[]).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn each_vehicle_kind_leaves_out_what_it_does_not_have() {
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let names = |v: &VehicleModel| -> Vec<&str> {
        acting_effects(&list, v).iter().map(|e| e.name()).collect()
    };
    // a coefficient table with a propeller and fins: its restoring, its table, its thruster
    assert_eq!(
        names(&vehicle("remus100.ron")),
        ["restoring", "coefficient model", "thruster"]
    );
    // a physical model with thrusters: restoring, C_A, damping, the thrusters
    assert_eq!(
        names(&vehicle("rrc_rov.ron")),
        ["restoring", "added-mass Coriolis", "damping", "thruster"]
    );
    // no effect is left out of a geometry vehicle with ballast and a moving mass
    let hybrid = names(&vehicle("hybrid_auv.ron"));
    for kind in ["lift", "damping", "added-mass Coriolis"] {
        assert!(hybrid.contains(&kind), "{hybrid:?}");
    }
}

/// A random state of motion and pose, and actuator states within ±1 of their start.
fn states() -> impl Strategy<Value = ([f64; 6], [f64; 3], f64, Vec<f64>)> {
    (
        prop::array::uniform6(-2.0..2.0f64),
        prop::array::uniform3(-1.0..1.0f64),
        -1.0..30.0f64,
        prop::collection::vec(-1.0..1.0f64, 16),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn what_is_left_out_is_zero_and_the_sum_keeps_its_bits(
        (nu, angles, depth, shift) in states(),
        which in 0..VEHICLES.len(),
    ) {
        let v = vehicle(VEHICLES[which]);
        let env = Environment::default();
        let effects = all_effects();
        let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
        let acting = acting_effects(&list, &v);
        let start = v.actuators.initial_state();
        let moved: Vec<f64> = start.acting.iter().zip(&shift).map(|(a, s)| a + s).collect();
        let attitude = UnitQuaternion::from_euler_angles(angles[0], angles[1], angles[2]);
        let state = VehicleState::new(Vector3::new(0.0, 0.0, depth), attitude, Vector6::from(nu));
        let dynamics = |effects| Dynamics {
            vehicle: &v,
            effects,
            actuation: Actuation::new(&v, &moved, &env),
            environment: &env,
            tau_external: Vector6::zeros(),
        };
        let (all, some) = (dynamics(&list), dynamics(&acting));
        let body = state.body();
        let nu_c = Vector6::zeros();
        let (sub, nu_r) = (v.slices.submersion(&attitude, depth, env.surface), body.nu - nu_c);
        let ctx = all.context(&body, &nu_r, &sub);
        for e in &list {
            if !e.acts_on(&v) {
                prop_assert_eq!(e.tau(&ctx), Vector6::zeros(), "{}: {}", VEHICLES[which], e.name());
            }
        }
        let bits = |x: Vector6<f64>| x.map(f64::to_bits);
        prop_assert_eq!(bits(all.acceleration(&body)), bits(some.acceleration(&body)));
    }
}
