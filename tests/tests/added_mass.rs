//! The exact added-mass solve through Rapier: a body with added mass under a known force reaches
//! F/(m + m_a) in one step, in every axis, for M_A/m from 0.5 to 10, and stays stable for 10⁵
//! steps (where feeding −M_A ν̇ back from the previous step would blow up for M_A ≳ m); a
//! rotating body with a CG offset and a full M_A matches the model integrated alone.

mod common;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::bevy_to_ned;
use bevy_hydrodynamics::model::integrator;
use bevy_hydrodynamics::model::kinematics;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{ActuatorState, Effect, Environment, VehicleState, all_effects};
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;
use hydro_scenario::app::headless_app;
use nalgebra::{UnitQuaternion, Vector3, Vector6};
use std::sync::Arc;

const RATIOS: [f64; 6] = [0.5, 1.0, 2.0, 3.0, 5.0, 10.0];
const DT: f64 = 0.01;

/// One app with a sphere per ratio, 10 m apart, each pushed by `force` (body axes), starting
/// tilted by `attitude` and spinning at `spin` (body axes) \[rad/s\].
fn spheres_spinning(
    force: Vector6<f64>,
    attitude: UnitQuaternion<f64>,
    spin: Vector3<f64>,
) -> (App, Vec<(Entity, f64, f64)>) {
    let mut app = headless_app(DT, Environment::default());
    let mut bodies = vec![];
    for (k, ratio) in RATIOS.iter().enumerate() {
        let model = Arc::new(common::sphere(*ratio));
        let mass = model.mass();
        let initial = InitialState {
            position: Vector3::new(10.0 * k as f64, 0.0, 20.0),
            attitude,
            nu: Vector6::new(0.0, 0.0, 0.0, spin.x, spin.y, spin.z),
        };
        let e = app
            .world_mut()
            .spawn((
                hydro_body_bundle(model, &initial),
                ExternalGeneralizedForce(force),
            ))
            .id();
        bodies.push((e, mass, ratio * mass));
    }
    app.update(); // start-up, no step
    (app, bodies)
}

/// [`spheres_spinning`] level and at rest.
fn spheres(force: Vector6<f64>) -> (App, Vec<(Entity, f64, f64)>) {
    spheres_spinning(force, UnitQuaternion::identity(), Vector3::zeros())
}

fn world_velocity(app: &App, e: Entity) -> Vector3<f64> {
    bevy_to_ned(app.world().get::<Velocity>(e).expect("velocity").linear)
}

#[test]
fn one_step_reaches_f_over_m_plus_m_a_in_every_axis() {
    for axis in 0..3 {
        let mut force = Vector6::zeros();
        force[axis] = 7.5;
        let (mut app, bodies) = spheres(force);
        app.update();
        for (e, m, m_a) in bodies {
            let a = world_velocity(&app, e) / DT;
            let expected = 7.5 / (m + m_a);
            let rel = (a[axis] - expected).abs() / expected;
            assert!(
                rel < 1e-6,
                "axis {axis}, M_A/m = {}: a = {}, F/(m + m_a) = {expected}, rel {rel:e}",
                m_a / m,
                a[axis]
            );
            for other in (0..3).filter(|o| *o != axis) {
                assert!(
                    a[other].abs() < 1e-6 * expected,
                    "axis {axis}: cross acceleration {}",
                    a[other]
                );
            }
        }
    }
}

/// The same while tilted and spinning: the sphere's rotation does not leak into its
/// translation, and the body-axes force, which turns with the body during the step, is held in
/// the world at its mid-step direction R_mid·F, R_mid = exp(½ dt ω) R (the midpoint rule). Its
/// step average differs from that by (|ω| dt)²/24 ≈ 4·10⁻⁶ relative.
#[test]
fn one_step_reaches_f_over_m_plus_m_a_while_spinning() {
    let attitude = rzyx(0.4, -0.3, 1.1);
    let spin = Vector3::new(0.5, -0.3, 0.8);
    let omega_world = attitude * spin;
    let r_mid = UnitQuaternion::from_scaled_axis(0.5 * DT * omega_world) * attitude;
    for axis in 0..3 {
        let mut force = Vector6::zeros();
        force[axis] = 7.5;
        let (mut app, bodies) = spheres_spinning(force, attitude, spin);
        app.update();
        for (e, m, m_a) in bodies {
            let a = world_velocity(&app, e) / DT;
            let f = force.fixed_rows::<3>(0).into_owned() / (m + m_a);
            let expected = r_mid * f;
            // the midpoint rule on the whole state (body-axes ν, the attitude turning) is second
            // order: off by a few (|ω| dt)² relative
            let bound = (omega_world.norm() * DT).powi(2);
            let rel = (a - expected).norm() / expected.norm();
            assert!(
                rel < bound,
                "axis {axis}, M_A/m = {}: a = {a}, R_mid F/(m + m_a) = {expected}, rel {rel:e}",
                m_a / m
            );
            // the exact average of R(t) F/(m + m_a) over the step, by fine quadrature
            let n = 1000;
            let exact: Vector3<f64> = (0..n)
                .map(|k| {
                    UnitQuaternion::from_scaled_axis((k as f64 + 0.5) / n as f64 * DT * omega_world)
                        * attitude
                        * f
                })
                .sum::<Vector3<f64>>()
                / n as f64;
            let rel_exact = (a - exact).norm() / exact.norm();
            assert!(
                rel_exact < bound,
                "axis {axis}: against the exact step average, rel {rel_exact:e}"
            );
        }
    }
}

#[test]
fn stable_for_100_000_steps_at_every_ratio() {
    let force = Vector6::new(0.3, -0.2, 0.1, 0.0, 0.0, 0.0);
    let (mut app, bodies) = spheres(force);
    let steps = 100_000;
    for _ in 0..steps {
        app.update();
    }
    let t = steps as f64 * DT;
    for (e, m, m_a) in bodies {
        assert!(app.world().get::<Diverged>(e).is_none());
        let v = world_velocity(&app, e);
        let expected = force.fixed_rows::<3>(0) * t / (m + m_a);
        let rel = (v - expected).norm() / expected.norm();
        // Rapier's f32 velocity takes 10⁵ increments, each rounded to half an ulp of the
        // velocity: the accumulated error is bounded by steps × f32::EPSILON (1.2 %) relative,
        // and lands at about 0.4 %; an unstable scheme is off by orders of magnitude.
        let bound = steps as f64 * f32::EPSILON as f64;
        assert!(
            v.iter().all(|x| x.is_finite()) && rel < bound,
            "M_A/m = {}: v = {v}, expected {expected}, rel {rel:e}",
            m_a / m
        );
    }
}

#[test]
fn a_rotating_body_with_cg_offset_and_full_added_mass_matches_the_model() {
    let model = Arc::new(common::coupled());
    let attitude = rzyx(0.3, -0.2, 0.8);
    let nu = Vector6::new(1.2, -0.3, 0.25, 0.4, -0.35, 0.5);
    let origin = Vector3::new(1.0, 2.0, 30.0);
    let mut app = headless_app(DT, Environment::default());
    let e = app
        .world_mut()
        .spawn(hydro_body_bundle(
            model.clone(),
            &InitialState {
                position: origin,
                attitude,
                nu,
            },
        ))
        .id();
    app.update();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let mut state = VehicleState::new(origin, attitude, nu);
    // rapier integrates with dt in f32
    let dt = DT as f32 as f64;
    for step in 1..=50 {
        app.update();
        integrator::step(
            &model,
            &list,
            &mut state,
            &mut ActuatorState::default(),
            &[],
            &Environment::default(),
            dt,
        );
        let vel = app.world().get::<Velocity>(e).expect("velocity");
        let (v, w) = (bevy_to_ned(vel.linear), bevy_to_ned(vel.angular));
        let (v_com, omega) = kinematics::world_velocity(&state.attitude, &model.r_g, &state.nu);
        let (dv, dw) = ((v - v_com).norm(), (w - omega).norm());
        assert!(
            dv < 1e-5 * (1.0 + v_com.norm()) && dw < 1e-5 * (1.0 + omega.norm()),
            "step {step}: Δv = {dv:e}, Δω = {dw:e}"
        );
        let pose = app.world().get::<EarthPose>(e).expect("pose").state;
        assert_eq!(
            pose,
            Some(state),
            "step {step}: the f64 state is the model's"
        );
    }
    // the solve's ω̇ is not Rapier's: the gyroscopic term is the model's alone
    let omega = kinematics::world_velocity(&state.attitude, &model.r_g, &state.nu).1;
    assert!(omega.norm() > 0.1, "the body really rotates");
}
