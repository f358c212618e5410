//! The hand-over to Rapier in every way it can step a body: `TimestepMode::Fixed { substeps: k }`
//! (k pipeline steps, the world inertia refreshed between them) and `AdditionalSolverIterations`
//! (more solver substeps): the Bevy path against the model integrated alone the way Rapier
//! steps, and against the model's own angular acceleration.

mod common;

use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::bevy_to_ned;
use bevy_hydrodynamics::model::integrator::{self, RigidState};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::stepping::RapierStepping;
use bevy_hydrodynamics::model::{ActuatorState, Effect, Environment, all_effects};
use bevy_hydrodynamics::plugins::systems::timestep_support;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{AdditionalSolverIterations, TimestepMode, Velocity};
use hydro_headless::app::headless_app;
use nalgebra::{Vector3, Vector6};

const DT: f64 = 0.01;

/// The coupled test body (CG offset, products of inertia, I_yy/I_xx ≈ 9, full M_A), spinning,
/// in an app stepping as `stepping` says; the body's entity.
fn spinning_body(stepping: &RapierStepping) -> (App, Entity, RigidState) {
    let model = Arc::new(common::coupled());
    let (attitude, origin) = (rzyx(0.3, -0.2, 0.8), Vector3::new(1.0, 2.0, 30.0));
    let nu = Vector6::new(1.2, -0.3, 0.25, 0.4, -0.35, 0.5);
    let mut app = headless_app(DT, Environment::default());
    app.insert_resource(TimestepMode::Fixed {
        dt: DT as f32,
        substeps: stepping.pipeline_steps,
    });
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
    let state = RigidState::from_origin(&model, origin, attitude, &nu);
    (app, e, state)
}

fn velocities(app: &App, e: Entity) -> (Vector3<f64>, Vector3<f64>) {
    let vel = app.world().get::<Velocity>(e).expect("velocity");
    (bevy_to_ned(vel.linear), bevy_to_ned(vel.angular))
}

const MODES: [(usize, usize); 3] = [(2, 4), (1, 7), (3, 6)];

/// 50 steps of the spinning body: Rapier's velocities match the model integrated alone with
/// Rapier's pipeline steps and substeps, to 10⁻⁵ (f32).
#[test]
fn substeps_and_extra_iterations_match_the_model_alone() {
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
            integrator::step_as_rapier(
                &model,
                &list,
                &mut state,
                &mut ActuatorState::default(),
                &[],
                &Environment::default(),
                &stepping,
            );
            let (v, w) = velocities(&app, e);
            let (dv, dw) = ((v - state.v_com).norm(), (w - state.omega).norm());
            assert!(
                dv < 1e-5 * (1.0 + state.v_com.norm()) && dw < 1e-5 * (1.0 + state.omega.norm()),
                "{stepping:?}, step {step}: Δv = {dv:e}, Δω = {dw:e}"
            );
        }
        assert!(state.omega.norm() > 0.1, "the body really rotates");
    }
}

/// One step: the angular velocity Rapier's body gains is the model's α·dt, whatever the
/// pipeline steps; the reference is the model integrated with its α held (no Rapier inertia
/// refresh), so it does not share the plugin's torque formula.
#[test]
fn one_step_gains_the_models_angular_acceleration() {
    let model = common::coupled();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    for (pipeline_steps, solver_substeps) in MODES {
        let stepping = RapierStepping {
            dt: DT as f32 as f64,
            pipeline_steps,
            solver_substeps,
        };
        let (mut app, e, state) = spinning_body(&stepping);
        let (_, w0) = velocities(&app, e);
        app.update();
        let (_, w1) = velocities(&app, e);
        // the model's α held over all k·n substeps
        let mut ideal = state;
        let flat = RapierStepping::single(stepping.dt, stepping.total_substeps());
        integrator::step_as_rapier(
            &model,
            &list,
            &mut ideal,
            &mut ActuatorState::default(),
            &[],
            &Environment::default(),
            &flat,
        );
        let (gained, expected) = (w1 - w0, ideal.omega - state.omega);
        let err = (gained - expected).norm() / expected.norm();
        println!(
            "{stepping:?}: Δω = {gained:.6e}, model α dt = {expected:.6e}, relative error {err:e}"
        );
        assert!(
            err < 1e-4,
            "{stepping:?}: Rapier gained {gained}, the model's α dt is {expected} ({err:e})"
        );
    }
}

/// REMUS turning for 60 s, one pipeline step and 4 substeps (the default), two pipeline steps,
/// and two extra solver iterations, against the model alone stepped the same way: the same
/// bound as `model_vs_bevy.rs` (10⁻³ of the distance run) on the position, 10⁻³ rad on roll
/// (REMUS's I_yy/I_xx ≈ 20 would leak pitch torque into roll). A long-run check, not a sharp
/// one: REMUS turns slowly, and the torque handed over for the first of two pipeline steps only
/// moved the track by 6.6 mm against 3.7 mm of f32 noise; the spinning body above shows it.
#[test]
fn remus_turn_with_substeps_matches_the_model_alone() {
    for (pipeline_steps, solver_substeps) in [(1, 4), (2, 4), (1, 6)] {
        let loaded = common::scenario("remus_turn_10.ron", &["duration=60"]);
        let dt = loaded.scenario.dt;
        let stepping = RapierStepping {
            dt: dt as f32 as f64,
            pipeline_steps,
            solver_substeps,
        };
        let c = common::bevy_against_model_stepped(loaded, &stepping, |sim| {
            sim.app.insert_resource(TimestepMode::Fixed {
                dt: dt as f32,
                substeps: pipeline_steps,
            });
            sim.app
                .world_mut()
                .entity_mut(sim.vehicle)
                .insert(AdditionalSolverIterations(solver_substeps - 4));
        });
        let (worst, worst_roll, distance) = (c.worst, c.worst_roll, c.distance);
        println!(
            "{stepping:?}: over {distance:.1} m, largest position difference {worst:e} m, roll {worst_roll:e} rad"
        );
        assert!(
            worst < 1e-3 * distance && worst_roll < 1e-3,
            "{stepping:?}: {worst} m, {worst_roll} rad"
        );
    }
}

/// `Interpolated` is refused with a message that says what to use; the others are served.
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
