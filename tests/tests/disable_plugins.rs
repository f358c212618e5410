//! Leaving one effect plugin out (`HydroPlugins::default().build().disable::<P>()`) removes
//! exactly that term: after one step through Bevy and Rapier, each body's ν̇ is the model's
//! with every effect but that one, bit for bit, and differs from the model's with all of them.
//! A kind left out adds no mass either: its tank's water or its shifted mass is neither weight
//! nor mass.

mod common;

use std::sync::Arc;

use bevy::app::PluginGroup;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_hydrodynamics::model::dynamics::Actuation;
use bevy_hydrodynamics::model::dynamics::VehicleState;
use bevy_hydrodynamics::model::effects::{
    ActuatorForces, AddedMassCoriolis, CoefficientModel, Damping, Lift, Restoring,
};
use bevy_hydrodynamics::model::integrator;
use bevy_hydrodynamics::model::{ActuatorState, Dynamics, Effect, Environment};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::{Vector3, Vector6};

const DT: f64 = 0.01;

/// The headless app of `hydro_scenario::app` with one plugin group edited.
fn app_with(plugins: bevy::app::PluginGroupBuilder) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, bevy::transform::TransformPlugin))
        .add_plugins(RapierPhysicsPlugin::<NoUserData>::default().in_fixed_schedule())
        .add_plugins(plugins)
        .insert_resource(TimestepMode::Fixed {
            dt: DT as f32,
            substeps: 1,
        })
        .insert_resource(Time::<Fixed>::from_seconds(DT))
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    app
}

/// ν̇ of one step of each body (REMUS's coefficient model, REMUS from its geometry, the
/// physical sphere), all moving and turning with fins and propeller on (ideal actuators: the
/// command acts over the whole step), and the model's ν̇ at
/// the same state with `effects`.
fn one_step(
    plugins: bevy::app::PluginGroupBuilder,
    effects: &[&dyn Effect],
) -> Vec<(Vector6<f64>, Vector6<f64>)> {
    let mut app = app_with(plugins);
    let commands = |model: &VehicleModel| {
        let mut c = Controls::for_model(model);
        for (name, value) in [("rudder", 0.1), ("stern_plane", -0.05), ("propeller", 25.0)] {
            // the sphere has no actuators
            let _ = c.set(name, value);
        }
        c
    };
    let nu = Vector6::new(1.4, 0.1, -0.08, 0.1, 0.05, -0.12);
    let bodies: Vec<Entity> = ["remus100.ron", "remus100_geometry.ron", "sphere.ron"]
        .iter()
        .enumerate()
        .map(|(k, file)| {
            let model = Arc::new(common::vehicle(file, &[]));
            let start = InitialState {
                position: Vector3::new(10.0 * k as f64, 0.0, 30.0),
                attitude: bevy_hydrodynamics::model::math::rzyx(0.2, -0.1, 0.3),
                nu,
            };
            let controls = commands(&model);
            app.world_mut()
                .spawn(hydro_body_bundle(model, &start))
                .insert(controls)
                .id()
        })
        .collect();
    app.update(); // start-up, no step
    let env = Environment::default();
    let before: Vec<_> = bodies
        .iter()
        .map(|e| {
            let w = app.world();
            let body = w.get::<HydroBody>(*e).expect("body").model.clone();
            let state = w.get::<EarthPose>(*e).expect("pose").state;
            (body, state.expect("an exact initial state"))
        })
        .collect();
    app.update();
    bodies
        .iter()
        .zip(before)
        .map(|(e, (model, state))| {
            // the actuators of the kinds left in, moved over the step as the plugin does
            let mut actuators = model.actuators.initial_state();
            let dt = DT as f32 as f64;
            let values = commands(&model).values;
            integrator::actuate(
                &model,
                effects,
                &mut actuators,
                &values,
                &state.body(),
                &env,
                dt,
            );
            let dynamics = Dynamics {
                vehicle: &model,
                effects,
                actuation: Actuation::new(&model, &actuators.acting, &env),
                environment: &env,
                tau_external: Vector6::zeros(),
            };
            let expected = dynamics.midpoint_step(&state, DT as f32 as f64).1.nu_dot;
            (
                app.world().get::<HydroState>(*e).expect("state").nu_dot,
                expected,
            )
        })
        .collect()
}

macro_rules! without {
    ($name:ident, $plugin:ty, $effect:expr) => {
        #[test]
        fn $name() {
            let kinds = ["thruster", "control surface", "ballast", "moving mass"]
                .map(|kind| ActuatorForces { kind });
            let all: [&dyn Effect; 9] = [
                &Restoring,
                &CoefficientModel,
                &AddedMassCoriolis,
                &Damping,
                &Lift,
                &kinds[0],
                &kinds[1],
                &kinds[2],
                &kinds[3],
            ];
            let left: Vec<&dyn Effect> = all
                .iter()
                .copied()
                .filter(|e| e.name() != $effect.name())
                .collect();
            let with_it = one_step(HydroPlugins::default().build(), &all);
            let without = one_step(HydroPlugins::default().build().disable::<$plugin>(), &left);
            let mut differs = false;
            for (k, ((got, expected), (full, _))) in without.iter().zip(&with_it).enumerate() {
                assert_eq!(
                    got,
                    expected,
                    "body {k} without {}: Bevy ν̇ {got} vs the model's {expected}",
                    $effect.name()
                );
                differs |= (got - full).norm() > 1e-9 * full.norm();
            }
            for (got, expected) in &with_it {
                assert_eq!(got, expected, "all effects");
            }
            assert!(differs, "leaving {} out changed nothing", $effect.name());
        }
    };
}

without!(without_restoring, RestoringPlugin, Restoring);
without!(
    without_the_coefficient_model,
    CoefficientModelPlugin,
    CoefficientModel
);
without!(
    without_added_mass_coriolis,
    AddedMassCoriolisPlugin,
    AddedMassCoriolis
);
without!(without_damping, DampingPlugin, Damping);
without!(without_lift, LiftPlugin, Lift);
without!(
    without_thrusters,
    ThrusterPlugin,
    ActuatorForces { kind: "thruster" }
);
without!(
    without_fin_servos,
    ControlSurfacePlugin,
    ActuatorForces {
        kind: "control surface"
    }
);

/// ν̇ of one step of the hybrid AUV through Bevy and Rapier, its tank full (0.8 L against the
/// 0.4 L of reference) and its battery slid 0.2 m forward, with `plugins`.
fn hybrid_step(
    plugins: bevy::app::PluginGroupBuilder,
) -> (Vector6<f64>, VehicleState, ActuatorState) {
    let mut app = app_with(plugins);
    let model = Arc::new(common::vehicle("hybrid_auv.ron", &[]));
    let mut actuators = model.actuators.initial_state();
    for (name, value) in [("ballast", 0.0008), ("moving_mass", 0.2)] {
        let k = model
            .actuators
            .state_names()
            .iter()
            .position(|n| n.starts_with(name))
            .expect(name);
        actuators.state[k] = value;
    }
    let start = InitialState {
        position: Vector3::new(0.0, 0.0, 30.0),
        attitude: bevy_hydrodynamics::model::math::rzyx(0.1, -0.2, 0.3),
        nu: Vector6::new(0.8, 0.05, -0.04, 0.05, 0.03, -0.06),
    };
    let mut controls = Controls::for_model(&model);
    for (name, value) in [("ballast", 0.0008), ("moving_mass", 0.2)] {
        controls.set(name, value).expect(name);
    }
    let e = app
        .world_mut()
        .spawn(hydro_body_bundle(model, &start))
        .insert((controls, ActuatorStates(actuators.clone())))
        .id();
    app.update();
    let state = app
        .world()
        .get::<EarthPose>(e)
        .expect("pose")
        .state
        .expect("exact start");
    app.update();
    let nu_dot = app.world().get::<HydroState>(e).expect("state").nu_dot;
    (nu_dot, state, actuators)
}

#[test]
fn a_disabled_kind_adds_no_mass_weight_or_moment() {
    let model = common::vehicle("hybrid_auv.ron", &[]);
    let env = Environment::default();
    let kinds = ["thruster", "control surface", "ballast", "moving mass"]
        .map(|kind| ActuatorForces { kind });
    let base: [&dyn Effect; 5] = [
        &Restoring,
        &CoefficientModel,
        &AddedMassCoriolis,
        &Damping,
        &Lift,
    ];
    for (left_out, plugins) in [
        (
            "ballast",
            HydroPlugins::default().build().disable::<BallastPlugin>(),
        ),
        (
            "moving mass",
            HydroPlugins::default()
                .build()
                .disable::<MovingMassPlugin>(),
        ),
    ] {
        let (got, state, actuators) = hybrid_step(plugins);
        let mut effects: Vec<&dyn Effect> = base.to_vec();
        effects.extend(
            kinds
                .iter()
                .filter(|k| k.kind != left_out)
                .map(|k| k as &dyn Effect),
        );
        let enabled: Vec<&'static str> = kinds
            .iter()
            .map(|k| k.kind)
            .filter(|k| *k != left_out)
            .collect();
        // the kinds left in hold their state over the step (ideal enough: the commands are the states)
        let step = |actuation: Actuation| {
            let dynamics = Dynamics {
                vehicle: &model,
                effects: &effects,
                actuation,
                environment: &env,
                tau_external: Vector6::zeros(),
            };
            dynamics.midpoint_step(&state, DT as f32 as f64).1.nu_dot
        };
        let without_its_mass = step(Actuation::with_kinds(
            &model,
            &actuators.state,
            &env,
            Some(&enabled),
        ));
        let with_its_mass = step(Actuation::new(&model, &actuators.state, &env));
        assert!(
            (got - without_its_mass).norm() <= 1e-9 * without_its_mass.norm(),
            "{left_out} left out: Bevy ν̇ {got} vs the model's without its mass {without_its_mass}"
        );
        assert!(
            (with_its_mass - without_its_mass).norm() > 1e-6 * without_its_mass.norm(),
            "{left_out}: its mass changes ν̇"
        );
    }
}
