//! Each divergence limit trips, at the step it should, naming the vehicle and why: a runaway
//! speed, a runaway rotation, and a force that is no longer a number.

mod common;

use hydro_scenario::run::run_with;

fn diverge(overrides: &[&str]) -> hydro_scenario::record::DivergenceReport {
    let mut rows = 0;
    let summary = run_with(common::scenario("remus_turn_10.ron", overrides), |_| {
        rows += 1;
        Ok(())
    })
    .expect("run");
    let report = summary.diverged.expect("it diverges");
    // every step before the bad one was recorded (and the start)
    assert_eq!(rows as u64, report.step, "{report:?}");
    report
}

#[test]
fn a_runaway_speed_stops_the_run_at_the_first_step_past_the_limit() {
    // the start, 1.5 m/s, is past a 1 m/s limit: the first step's check trips
    let r = diverge(&["divergence.max_speed=1.0"]);
    assert_eq!(r.step, 1);
    assert_eq!(r.vehicle, "REMUS 100");
    assert!(
        r.reason.contains("speed 1.500 m/s exceeds the limit 1 m/s"),
        "{}",
        r.reason
    );
}

#[test]
fn a_runaway_rotation_trips_the_angular_speed_limit() {
    // REMUS starts without rotation; the propeller's roll torque and the rudder turn it in
    // the first step: the state at the end of that step, checked before Rapier takes it, trips
    let r = diverge(&["divergence.max_angular_speed=1e-9"]);
    assert_eq!(r.step, 1);
    assert!(
        r.reason.contains("angular speed") && r.reason.contains("at the end of the step"),
        "{}",
        r.reason
    );
}

/// A thrust that overflows (1e17 and 1e100 times REMUS's thrust coefficient) stops the run at
/// the first step, before Rapier takes the force, and names the propeller.
#[test]
fn an_overflowing_thrust_is_caught_in_its_step_and_named() {
    for k in ["1e17", "1e100"] {
        let r = diverge(&[&format!(
            "vehicle.actuators[0].Thruster.thrust_coefficient={k}"
        )]);
        assert_eq!(r.step, 1, "{k}: {r:?}");
        assert!(
            r.reason.contains("at the end of the step")
                && r.reason.contains("`propeller thruster` at the start"),
            "{k}: {}",
            r.reason
        );
    }
}

/// A coefficient that overflows as soon as the vehicle sways names the coefficient model.
#[test]
fn an_overflowing_coefficient_is_named() {
    let r = diverge(&["vehicle.hydrodynamics.Coefficients.Yvv=1e308"]);
    assert_eq!(r.step, 1, "{r:?}");
    assert!(r.reason.contains("`coefficient model`"), "{}", r.reason);
}

/// The last step is checked: a one-step run whose step ends past the speed limit diverges.
#[test]
fn the_last_step_is_checked() {
    let r = diverge(&[
        "duration=0.01",
        "vehicle.actuators[0].Thruster.thrust_coefficient=1e6",
    ]);
    assert_eq!(r.step, 1, "{r:?}");
    assert!(
        r.reason
            .contains("m/s at the end of the step exceeds the limit 50 m/s"),
        "{}",
        r.reason
    );
}

#[test]
fn a_force_that_overflows_is_reported_as_non_finite() {
    // X_u|u| u² = −1e308 × 2.25 overflows to −∞ at the start's 1.5 m/s
    let r = diverge(&["vehicle.hydrodynamics.Coefficients.Xuu=-1e308"]);
    assert_eq!(r.step, 1);
    assert!(r.reason.contains("non-finite"), "{}", r.reason);
}

/// With the speed limits out of the way, a force finite in f64 but not in Rapier's f32 is still
/// caught before Rapier takes it (in Solve, with the vehicle parked in Rapier or not).
#[test]
fn a_wrench_past_f32_is_caught_before_rapier_takes_it() {
    let r = diverge(&[
        "divergence.max_speed=1e300",
        "divergence.max_angular_speed=1e300",
        "vehicle.actuators[0].Thruster.thrust_coefficient=1e40",
    ]);
    assert_eq!(r.step, 1, "{r:?}");
    assert!(
        r.reason
            .contains("the wrench handed to Rapier is not finite in f32"),
        "{}",
        r.reason
    );
}
