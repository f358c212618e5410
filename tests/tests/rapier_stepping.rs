//! The hand-over to Rapier in every way it can step a body: `TimestepMode::Fixed { substeps: k }`
//! (k pipeline steps, the world inertia refreshed between them) and `AdditionalSolverIterations`
//! (more solver substeps). The plugin integrates the state itself, so the body follows the model
//! integrated alone to the bit whatever Rapier's stepping; and the force and torque it hands
//! Rapier make Rapier's own body reach the same velocity at the end of its step (to f32).

mod common;

use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::bevy_to_ned;
use bevy_hydrodynamics::model::integrator;
use bevy_hydrodynamics::model::kinematics::world_velocity;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{ActuatorState, Effect, Environment, VehicleState, all_effects};
use bevy_hydrodynamics::prelude::*;
use bevy_hydrodynamics::rapier::stepping::RapierStepping;
use bevy_hydrodynamics::rapier::timestep::timestep_support;
use bevy_rapier3d::prelude::{AdditionalSolverIterations, PhysicsSet, TimestepMode, Velocity};
use hydro_scenario::app::headless_app;
use nalgebra::{Vector3, Vector6};

const DT: f64 = 0.01;

/// Rapier's own velocity of the body at the end of its step, before the plugin hands its state
/// back (linear at the centre of mass, angular; NED).
#[derive(Resource, Default)]
struct RapierEnd(Vec<(Vector3<f64>, Vector3<f64>)>);

fn record_rapier_end(bodies: Query<&Velocity, With<HydroBody>>, mut end: ResMut<RapierEnd>) {
    for v in &bodies {
        end.0.push((bevy_to_ned(v.linear), bevy_to_ned(v.angular)));
    }
}

/// The coupled test body (CG offset, products of inertia, I_yy/I_xx ≈ 9, full M_A), spinning,
/// in an app stepping as `stepping` says; the body's entity.
fn spinning_body(stepping: &RapierStepping) -> (App, Entity, VehicleState) {
    let model = Arc::new(common::coupled());
    let (attitude, origin) = (rzyx(0.3, -0.2, 0.8), Vector3::new(1.0, 2.0, 30.0));
    let nu = Vector6::new(1.2, -0.3, 0.25, 0.4, -0.35, 0.5);
    let mut app = headless_app(DT, Environment::default());
    // Rapier integrates the body every step (else, with nothing for it to resolve, the plugin
    // leaves the body out of Rapier's step and there is no end of Rapier's to compare)
    app.insert_resource(ParkInRapier(false));
    app.insert_resource(TimestepMode::Fixed {
        dt: DT as f32,
        substeps: stepping.pipeline_steps,
    });
    app.init_resource::<RapierEnd>().add_systems(
        FixedUpdate,
        record_rapier_end
            .after(PhysicsSet::Writeback)
            .before(HydroSystems::Contacts),
    );
    let extra = stepping.solver_substeps - 4;
    let e = app
        .world_mut()
        .spawn((
            hydro_body_bundle(
                model.clone(),
                &InitialState {
                    position: origin,
                    attitude,
                    nu,
                },
            ),
            AdditionalSolverIterations(extra),
        ))
        .id();
    app.update();
    (app, e, VehicleState::new(origin, attitude, nu))
}

const MODES: [(usize, usize); 4] = [(1, 4), (2, 4), (1, 7), (3, 6)];

/// 50 steps of the spinning body in every stepping mode: the plugin's state is the model's
/// integrated alone, bit for bit; Rapier's own velocity at the end of each of its steps is the
/// same to f32 (10⁻⁵ relative).
#[test]
fn every_stepping_mode_follows_the_model_and_rapier_reaches_its_velocity() {
    let model = common::coupled();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    for (pipeline_steps, solver_substeps) in MODES {
        let stepping = RapierStepping {
            dt: DT as f32 as f64,
            pipeline_steps,
            solver_substeps,
        };
        let (mut app, e, mut state) = spinning_body(&stepping);
        for step in 1..=50 {
            app.update();
            integrator::step(
                &model,
                &list,
                &mut state,
                &mut ActuatorState::default(),
                &[],
                &Environment::default(),
                stepping.dt,
            );
            let pose = app.world().get::<EarthPose>(e).expect("pose").state;
            assert_eq!(pose, Some(state), "{stepping:?}, step {step}");
            let (v, w) = app.world().resource::<RapierEnd>().0[step - 1];
            let (v_m, w_m) = world_velocity(&state.attitude, &model.r_g, &state.nu);
            let (dv, dw) = ((v - v_m).norm(), (w - w_m).norm());
            assert!(
                dv < 1e-5 * (1.0 + v_m.norm()) && dw < 1e-5 * (1.0 + w_m.norm()),
                "{stepping:?}, step {step}: Rapier's Δv = {dv:e}, Δω = {dw:e}"
            );
        }
        assert!(ang_speed(&state) > 0.1, "the body really rotates");
    }
}

fn ang_speed(s: &VehicleState) -> f64 {
    Vector3::new(s.nu[3], s.nu[4], s.nu[5]).norm()
}

#[test]
fn interpolated_timestep_mode_is_refused() {
    let err = timestep_support(&TimestepMode::Interpolated {
        dt: 0.01,
        time_scale: 1.0,
        substeps: 1,
    })
    .expect_err("refused");
    assert!(err.contains("TimestepMode::Fixed"), "{err}");
    assert!(
        timestep_support(&TimestepMode::Fixed {
            dt: 0.01,
            substeps: 3
        })
        .is_ok()
    );
    assert!(
        timestep_support(&TimestepMode::Variable {
            max_dt: 0.02,
            time_scale: 1.0,
            substeps: 2
        })
        .is_ok()
    );
}
