//! The one-evaluation integrator, `Integrator::SemiImplicitEuler` (a scenario's
//! `integrator`), and the four-evaluation `Integrator::Rk4` (fourth order; each REMUS scenario
//! at its step within 10⁻⁷ of its step over 16), against the default explicit midpoint rule: its order (first, where the
//! midpoint rule is second), its invariants (a neutral vehicle at rest stays put; an undamped
//! roll neither grows nor decays, where explicit Euler would grow it every step), the seed's
//! turning circle and the other seed vehicles' steady manoeuvres, the midpoint rule's pose
//! update on a closed-form circle (position and attitude coupled), the Bevy + Rapier path
//! following the model alone to the bit, the fleet honouring it, and a clear error for an
//! unknown integrator.

mod common;

use bevy_hydrodynamics::model::dynamics::{Actuation, Dynamics, VehicleState};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{Effect, Environment, Integrator, all_effects};
use hydro_scenario::record::Summary;
use nalgebra::{Vector3, Vector6};

/// Relative error of u(10 s) against the closed form in pure surge at `dt` \[s\].
fn surge_error(integrator: Integrator, dt: f64) -> f64 {
    let (_, row) = common::surge_from_rest_with(25.0, integrator, dt);
    let m = common::vehicle("remus100.ron", &[]).mass();
    let exact = common::surge_closed_form(m, 25.0, row.t);
    ((row.nu[0] - exact) / exact).abs()
}

/// Halving the step halves semi-implicit Euler's error and quarters the midpoint rule's: pure
/// surge from rest against u(t) = U tanh(t U |X_u|u|| / (m − X_u̇)).
#[test]
fn semi_implicit_euler_is_first_order_and_midpoint_second() {
    let (e1, e2) = (
        surge_error(Integrator::SemiImplicitEuler, 0.2),
        surge_error(Integrator::SemiImplicitEuler, 0.1),
    );
    let (m1, m2) = (
        surge_error(Integrator::Midpoint, 0.2),
        surge_error(Integrator::Midpoint, 0.1),
    );
    println!(
        "u(10 s) relative error: semi-implicit Euler {e1:.3e} (dt 0.2 s), {e2:.3e} (0.1 s); \
         midpoint {m1:.3e}, {m2:.3e}"
    );
    // the leading error term is C dt^p: halving dt divides it by 2^p
    let (p_euler, p_mid) = ((e1 / e2).log2(), (m1 / m2).log2());
    assert!(
        (p_euler - 1.0).abs() < 0.1,
        "semi-implicit Euler's observed order {p_euler}"
    );
    assert!(
        (p_mid - 2.0).abs() < 0.2,
        "the midpoint rule's observed order {p_mid}"
    );
    // one evaluation costs accuracy: at the same step Euler's error is well above the midpoint's
    assert!(e2 > 10.0 * m2, "Euler {e2:e} against midpoint {m2:e}");
    let (e, m) = (
        surge_error(Integrator::SemiImplicitEuler, 0.01),
        surge_error(Integrator::Midpoint, 0.01),
    );
    println!("at dt = 0.01 s: semi-implicit Euler {e:.3e}, midpoint {m:.3e}");
}

/// REMUS made neutral (W = B, r_G on the vertical through r_B), level and at rest: every force
/// is zero, so one evaluation per step leaves it where it is, to the bit.
#[test]
fn a_neutral_vehicle_at_rest_stays_put() {
    let loaded = common::scenario(
        "remus_straight.ron",
        &[
            "vehicle_overrides=[\"buoyancy.force=299.0\"]",
            "initial.velocity=[0,0,0,0,0,0]",
            "initial.actuators={\"propeller\": 0.0}",
            "inputs=[]",
            "duration=10",
            "integrator=SemiImplicitEuler",
        ],
    );
    assert_eq!(loaded.scenario.integrator, Integrator::SemiImplicitEuler);
    let start = loaded.scenario.initial.position;
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    while sim.step < 1000 {
        assert!(sim.step().is_none());
    }
    let row = sim.row();
    assert_eq!(&row.eta.as_slice()[..3], &start[..], "moved");
    assert!(row.nu.iter().all(|&x| x == 0.0), "ν = {:?}", row.nu);
}

/// Roll on the restoring moment alone (no damping, no lift; REMUS made neutral, its centre of
/// gravity at the origin and its centre of buoyancy 19.6 mm above, so that roll moves nothing
/// else): semi-implicit Euler keeps the oscillation's amplitude (it conserves a slightly
/// perturbed energy), where explicit Euler would multiply it by √(1 + (ω dt)²) every step,
/// ≈ 1000 times over this minute (ω ≈ 4.8 rad/s: z_B W = 5.86 N·m/rad against
/// I_x − K_ṗ ≈ 0.25 kg·m²).
#[test]
fn an_undamped_roll_neither_grows_nor_decays() {
    let vehicle = common::vehicle(
        "remus100.ron",
        &[
            "buoyancy.force=299.0",
            "buoyancy.r_b=[0,0,-0.0196]",
            "rigid_body.r_g=[0,0,0]",
        ],
    );
    let effects = all_effects();
    let conservative: Vec<&dyn Effect> = effects
        .iter()
        .map(|e| e.as_ref())
        .filter(|e| ["restoring", "added-mass Coriolis"].contains(&e.name()))
        .collect();
    assert_eq!(conservative.len(), 2);
    let env = Environment::default();
    let actuators = vehicle.actuators.initial_state();
    let dynamics = Dynamics {
        vehicle: &vehicle,
        effects: &conservative,
        actuation: Actuation::new(&vehicle, &actuators.acting, &env),
        environment: &env,
        tau_external: Vector6::zeros(),
    };
    let phi0 = 0.3;
    let mut state = VehicleState::new(
        Vector3::new(0.0, 0.0, 50.0),
        rzyx(phi0, 0.0, 0.0),
        Vector6::zeros(),
    );
    let (dt, steps) = (0.01, 6000);
    let mut late_peak: f64 = 0.0;
    let mut crossings = 0;
    let mut last_phi = phi0;
    for i in 0..steps {
        (state, _) = dynamics.step(&state, dt, Integrator::SemiImplicitEuler);
        let phi = state.eta()[3];
        if phi.signum() != last_phi.signum() {
            crossings += 1;
        }
        last_phi = phi;
        if i >= steps - 500 {
            late_peak = late_peak.max(phi.abs());
        }
    }
    let moved = (state.position - Vector3::new(0.0, 0.0, 50.0)).norm();
    println!(
        "roll amplitude over the last 5 s {late_peak:.6} rad from {phi0}, {crossings} zero \
         crossings, the origin moved {moved:.2e} m"
    );
    // it really oscillated: ≈ 2 crossings per period of ≈ 1.3 s over 60 s
    assert!(crossings > 60, "{crossings} zero crossings");
    assert!(
        (late_peak - phi0).abs() < 0.01 * phi0,
        "roll amplitude {late_peak} rad after a minute, from {phi0}"
    );
    assert!(moved < 1e-9, "roll moved the origin by {moved} m");
}

/// The seed's turning circle (REMUS, rudder 10°, 120 s) with one evaluation per step: within
/// 10⁻⁴ of the midpoint rule's diameter at dt = 0.01 s (measured 1.5·10⁻⁶). In the steady
/// turn ν is constant, and both integrators hold still exactly where f(η, ν) = 0, so only what
/// is left of the transient and the chords of the track (the same for both: a regular polygon
/// of side U dt turning by r dt) differ; advancing the attitude with the start's rates instead
/// (explicit Euler) gives 4·10⁻³. The Bevy + Rapier path follows the model alone integrated
/// the same way to the bit.
#[test]
fn the_turning_circle_with_one_evaluation_per_step() {
    let euler = ["integrator=SemiImplicitEuler"];
    let (midpoint, _) = common::run("remus_turn_10.ron", &[]);
    let (summary, rows) = common::run("remus_turn_10.ron", &euler);
    let (d_mid, d_euler) = (
        midpoint.turning_diameter.expect("a circle"),
        summary.turning_diameter.expect("a circle"),
    );
    let rel = (d_euler - d_mid) / d_mid;
    println!("turning diameter {d_euler:.4} m, midpoint rule {d_mid:.4} m ({rel:+.2e})");
    assert!(rel.abs() < 1e-4, "relative difference {rel}");
    assert_ne!(d_euler, d_mid, "the scenario's integrator was not used");
    // same scenario, same bytes
    let (_, again) = common::run("remus_turn_10.ron", &euler);
    assert!(rows == again, "two runs differ");
    let (worst, distance) = common::bevy_against_model("remus_turn_10.ron", &euler);
    assert!(distance > 50.0, "the vehicle really moved: {distance} m");
    assert_eq!(
        worst, 0.0,
        "position difference {worst} m over {distance} m"
    );
}

/// One figure of a run's summary.
type Figure = fn(&Summary) -> f64;

/// The other seed vehicles' steady manoeuvres with one evaluation per step, each at its
/// scenario's own step: the hybrid AUV's rudder turn (seed 002) and its glider helix (seeds
/// 002/004, dt = 0.02 s), the CyberSeal circling on its fins (seed 000; the circle fitted to
/// its wavy track), the X4-AUV sphere's circle through the allocation (seed 003), the X4
/// tracking a circle under the underactuated controller (seed 004), and the RRC ROV turning on
/// the spot (seed 003, its yaw rate). As for REMUS, a steady manoeuvre is where f(η, ν) = 0,
/// which both integrators hold exactly, so each figure is within 10⁻³ of the midpoint rule's
/// (measured at most 1.6·10⁻⁴, the tracking controller's circle). The CyberSeal's track never
/// is steady within a fin cycle: advancing its pose with the start's rates instead (explicit
/// Euler) puts its diameter 2.2·10⁻³ off, and this test fails.
#[test]
fn every_seed_vehicles_steady_manoeuvre_with_one_evaluation_per_step() {
    let euler = ["integrator=SemiImplicitEuler"];
    let diameter: Figure = |s| s.turning_diameter.expect("a circle");
    let yaw_rate: Figure = |s| s.steady_yaw_rate;
    let cases = [
        ("hybrid_turn_10.ron", "diameter", diameter),
        ("hybrid_glider_helix_ascent.ron", "diameter", diameter),
        ("cyberseal_case1.ron", "diameter", diameter),
        ("x4_sphere_manoeuvre.ron", "diameter", diameter),
        ("x4_circle_tracking.ron", "diameter", diameter),
        ("rov_yaw.ron", "yaw rate", yaw_rate),
    ];
    for (file, what, figure) in cases {
        let (midpoint, rows) = common::run(file, &[]);
        let (one, one_rows) = common::run(file, &euler);
        let (m, e) = (figure(&midpoint), figure(&one));
        let rel = (e - m) / m;
        println!("{file}: {what} {e:.6} against the midpoint rule's {m:.6} ({rel:+.2e})");
        assert!(rel.abs() < 1e-3, "{file}: {what} relative difference {rel}");
        // (the transients differ; a steady state may be the same to the bit)
        assert!(rows != one_rows, "{file}: the integrator was not used");
    }
}

/// An integrator the runner does not know is a load error naming the field and the choices.
#[test]
fn an_unknown_integrator_is_a_clear_error() {
    let path = common::assets().join("scenarios/remus_turn_10.ron");
    let err = hydro_scenario::scenario::load(&path, &["integrator=Rk45".to_string()])
        .expect_err("Rk45 is no integrator")
        .to_string();
    println!("{err}");
    for needle in [
        "integrator",
        "Rk45",
        "Midpoint",
        "SemiImplicitEuler",
        "Rk4`",
    ] {
        assert!(err.contains(needle), "`{needle}` missing from: {err}");
    }
}

/// A side force that holds the body on a circle: exactly the rigid body's Coriolis and
/// centripetal term C_RB(ν)ν (Fossen 2011 eq. 3.57), so ν̇ = 0 and the body keeps
/// ν = (u, 0, 0, 0, 0, r).
struct OnACircle;

impl Effect for OnACircle {
    fn name(&self) -> &'static str {
        "on a circle"
    }
    fn tau(&self, ctx: &bevy_hydrodynamics::model::EffectContext) -> Vector6<f64> {
        bevy_hydrodynamics::model::coriolis::c_rb(&ctx.vehicle.m_rb, ctx.nu) * ctx.nu
    }
}

/// The largest distance \[m\] from the closed-form circle x = (u/r) sin rt, y = (u/r)(1 − cos rt)
/// over 30 s of turning at u = 1.5 m/s, r = 0.2 rad/s with steps of `dt` \[s\], and the heading's
/// error at the end \[rad\].
fn circle_error(dt: f64) -> (f64, f64) {
    circle_error_with(Integrator::Midpoint, dt)
}

/// [`circle_error`] stepped by `integrator`.
fn circle_error_with(integrator: Integrator, dt: f64) -> (f64, f64) {
    let vehicle = common::vehicle("sphere.ron", &[]);
    let env = Environment::default();
    let actuators = vehicle.actuators.initial_state();
    let effects: [&dyn Effect; 1] = [&OnACircle];
    let dynamics = Dynamics {
        vehicle: &vehicle,
        effects: &effects,
        actuation: Actuation::new(&vehicle, &actuators.acting, &env),
        environment: &env,
        tau_external: Vector6::zeros(),
    };
    let (u, r) = (1.5, 0.2);
    let start = Vector3::new(0.0, 0.0, 50.0);
    let mut state = VehicleState::new(
        start,
        rzyx(0.0, 0.0, 0.0),
        Vector6::new(u, 0.0, 0.0, 0.0, 0.0, r),
    );
    let steps = (30.0 / dt).round() as usize;
    let mut worst: f64 = 0.0;
    for i in 1..=steps {
        (state, _) = dynamics.step(&state, dt, integrator);
        let t = i as f64 * dt;
        let exact = start + Vector3::new(u / r * (r * t).sin(), u / r * (1.0 - (r * t).cos()), 0.0);
        worst = worst.max((state.position - exact).norm());
    }
    let held = Vector6::new(u, 0.0, 0.0, 0.0, 0.0, r);
    assert!((state.nu - held).norm() < 1e-12, "ν held: {}", state.nu);
    // ψ is wrapped to (−π, π]: the difference from r t, wrapped the same way
    let pi = std::f64::consts::PI;
    let heading = ((state.eta()[5] - r * 30.0 + pi).rem_euclid(2.0 * pi) - pi).abs();
    (worst, heading)
}

/// The midpoint rule's pose update couples position and attitude: the position moves along the
/// attitude of the step's middle. On a circle at constant ν the path stays on the closed-form
/// circle to second order in dt (taking the start's attitude instead would be first order: a
/// spiral).
#[test]
fn a_body_turning_at_a_constant_rate_follows_the_closed_form_circle() {
    let ((e1, h1), (e2, h2)) = (circle_error(0.04), circle_error(0.02));
    println!(
        "distance from the circle: {e1:.3e} m (dt 0.04 s), {e2:.3e} m (0.02 s); heading {h1:.1e}, {h2:.1e} rad"
    );
    let order = (e1 / e2).log2();
    assert!((order - 2.0).abs() < 0.2, "observed order {order}");
    // the chord u dt against the arc's (2u/r) sin(r dt/2): a radius (u/r)(1 + (r dt)²/24)
    let radius_error = 1.5 / 0.2 * (0.2_f64 * 0.02).powi(2) / 24.0;
    assert!(
        e2 < 3.0 * radius_error,
        "{e2:e} m against the chord's {radius_error:e} m"
    );
    assert!(h2 < 1e-9, "heading off by {h2:e} rad");
}

/// [`surge_error`] by the model alone, at exactly `dt` (the Bevy path steps by Rapier's f32
/// dt, whose 10⁻⁸ is below the midpoint rule's error but not RK4's).
fn surge_error_alone(integrator: Integrator, dt: f64) -> f64 {
    use bevy_hydrodynamics::model::integrator::{Integration, step_with};
    let overrides = [
        "buoyancy.force=299.0",
        "rigid_body.r_g=[0,0,0]",
        "actuators[0].Thruster.torque_coefficient=0",
    ];
    let vehicle = common::vehicle("remus100.ron", &overrides);
    let env = Environment::default();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let integration = Integration {
        effects: &list,
        environment: &env,
        integrator,
    };
    let mut state = VehicleState::new(
        Vector3::new(0.0, 0.0, 50.0),
        rzyx(0.0, 0.0, 0.0),
        Vector6::zeros(),
    );
    let mut actuators = vehicle.actuators.initial_state();
    let commands: Vec<f64> = vehicle
        .actuators
        .channel_names()
        .iter()
        .map(|c| if *c == "propeller" { 25.0 } else { 0.0 })
        .collect();
    let steps = (10.0 / dt).round() as u32;
    for _ in 0..steps {
        step_with(
            &integration,
            &vehicle,
            &mut state,
            &mut actuators,
            &commands,
            dt,
        );
    }
    let exact = common::surge_closed_form(vehicle.mass(), 25.0, f64::from(steps) * dt);
    ((state.nu[0] - exact) / exact).abs()
}

/// RK4 is fourth order: in pure surge from rest (u(10 s) against the closed form tanh) and on
/// the closed-form circle (position and attitude together, the quaternion normalised at each
/// stage), halving the step divides the error by 2⁴.
#[test]
fn rk4_is_fourth_order() {
    let (a, b) = (
        surge_error_alone(Integrator::Rk4, 0.4),
        surge_error_alone(Integrator::Rk4, 0.2),
    );
    let ((c, _), (d, h)) = (
        circle_error_with(Integrator::Rk4, 0.4),
        circle_error_with(Integrator::Rk4, 0.2),
    );
    println!(
        "RK4: u(10 s) relative error {a:.3e} (dt 0.4 s), {b:.3e} (0.2 s); circle {c:.3e} m, {d:.3e} m, heading {h:.1e} rad"
    );
    for (what, order) in [("surge", (a / b).log2()), ("circle", (c / d).log2())] {
        assert!((order - 4.0).abs() < 0.3, "{what}: observed order {order}");
    }
    // through Bevy + Rapier, the model alone to the bit
    let rk4 = ["integrator=Rk4"];
    let (worst, distance) = common::bevy_against_model("remus_turn_10.ron", &rk4);
    assert!(distance > 50.0, "the vehicle really moved: {distance} m");
    assert_eq!(
        worst, 0.0,
        "position difference {worst} m over {distance} m"
    );
    // at the same step far below the midpoint rule's
    let m = surge_error_alone(Integrator::Midpoint, 0.2);
    assert!(b < 1e-2 * m, "RK4 {b:e} against midpoint {m:e}");
}

/// The model alone (as the plugin integrates a body in free flight) over a shipped scenario's
/// first `seconds` \[s\] by `integrator` at the scenario's step divided by `split`: the last
/// position \[m\] and the distance run \[m\].
fn model_alone(
    file: &str,
    integrator: Integrator,
    split: u32,
    seconds: f64,
) -> (Vector3<f64>, f64) {
    use bevy_hydrodynamics::model::integrator::{Integration, step_with};
    let loaded = common::scenario(file, &[]);
    let s = &loaded.scenario;
    let dt = s.dt / f64::from(split);
    let init = s.initial_state();
    let mut state = VehicleState::new(init.position, init.attitude, init.nu);
    let mut actuators = loaded.initial_actuators.clone();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let integration = Integration {
        effects: &list,
        environment: &s.environment,
        integrator,
    };
    let mut distance = 0.0;
    for k in 0..(seconds / dt).round() as u64 {
        // the schedule's commands of the scenario's own step (its changes fall on those)
        let t = (k / u64::from(split)) as f64 * s.dt;
        let commands = loaded.schedule.at(t).to_vec();
        let before = state.position;
        step_with(
            &integration,
            &loaded.vehicle,
            &mut state,
            &mut actuators,
            &commands,
            dt,
        );
        distance += (state.position - before).norm();
    }
    (state.position, distance)
}

/// Every REMUS scenario at its dt = 0.01 s by RK4 is within 10⁻⁷ (relative to the distance
/// run) of its own run at dt/16, over the first 20 s (the transients, where the error is
/// made); the midpoint rule, for comparison, is 10⁻⁵–10⁻⁴ off.
#[test]
fn rk4_at_the_scenarios_step_is_within_1e7_of_its_step_over_16() {
    let files = [
        "remus_straight.ron",
        "remus_turn_10.ron",
        "remus_turn_20.ron",
        "remus_dive.ron",
        "remus_straight_neutral.ron",
        "remus_turn_10_neutral.ron",
        "remus_turn_20_neutral.ron",
        "remus_dive_neutral.ron",
    ];
    for file in files {
        let (fine, distance) = model_alone(file, Integrator::Rk4, 16, 20.0);
        let error =
            |integrator| (model_alone(file, integrator, 1, 20.0).0 - fine).norm() / distance;
        let (rk4, midpoint) = (error(Integrator::Rk4), error(Integrator::Midpoint));
        println!("{file}: {distance:.2} m run; RK4 {rk4:.2e}, midpoint {midpoint:.2e} of it");
        assert!(rk4 < 1e-7, "{file}: RK4 {rk4:e}");
    }
}
