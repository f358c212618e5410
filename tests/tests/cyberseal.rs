//! Seed 000's four course changes of the mini CyberSeal at 2 Hz, run as scenarios
//! (`assets/scenarios/cyberseal_case{1..4}.ron`): the orderings the paper reports, and what
//! the model says about its one calibrated number.

mod common;

/// One case's steady turn: radius R \[m\], surge u \[m/s\], sway v \[m/s\], yaw rate r \[rad/s\].
#[derive(Debug, Clone, Copy)]
struct Turn {
    radius: f64,
    u: f64,
    v: f64,
    r: f64,
}

fn case(k: usize, overrides: &[&str]) -> Turn {
    let (_, s) = common::run_rows(&format!("cyberseal_case{k}.ron"), overrides);
    Turn {
        radius: 0.5 * s.turning_diameter.expect("a steady turn"),
        u: s.steady_u,
        v: s.steady_v,
        r: s.steady_yaw_rate,
    }
}

#[test]
fn the_four_course_changes_order_as_the_paper_says() {
    let [c1, c2, c3, c4] = [1, 2, 3, 4].map(|k| case(k, &[]));
    for (k, c) in [c1, c2, c3, c4].iter().enumerate() {
        // a blade swung to port turns the vehicle to port (fin_propulsion.rs), sliding
        // outwards (to starboard) as it turns
        assert!(c.r < 0.0, "case {}: {c:?}", k + 1);
        assert!(c.u > 0.0, "case {}: {c:?}", k + 1);
    }
    // "course change No. 2 ... turns out to be the most effective" (the tightest circle)
    for (k, c) in [(1, c1), (3, c3), (4, c4)] {
        assert!(c2.radius < c.radius, "case 2 {c2:?} vs case {k} {c:?}");
    }
    // "in both cases [2 and 4], smaller circulation radii were obtained" than in 1 and 3
    assert!(c4.radius < c3.radius, "case 4 {c4:?} vs case 3 {c3:?}");
    // with the side fins working, "the BUV moved faster but along a trajectory with a larger
    // circulation radius"
    assert!(c3.u > c1.u && c3.radius > c1.radius, "{c3:?} vs {c1:?}");
}

#[test]
fn the_radius_does_not_depend_on_the_thrust_scale() {
    // Every force on the hull is quadratic in the speed, so four times the thrust doubles
    // the speeds and leaves the circle as it was: T_av(2 Hz) cannot set case 1's radius.
    let base = case(1, &[]);
    let mut set = Vec::new();
    for fin in 0..4 {
        for (col, v) in [(1, 0.2), (2, 0.2)] {
            set.push(format!(
                "vehicle.actuators[{fin}].OscillatingFin.thrust_table[2][{col}]={v}"
            ));
        }
    }
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    let strong = case(1, &set);
    assert!(
        (strong.radius / base.radius - 1.0).abs() < 0.02,
        "{strong:?} vs {base:?}"
    );
    assert!(
        (strong.u / base.u - 2.0).abs() < 0.1,
        "{strong:?} vs {base:?}"
    );
    assert!(
        (strong.v / base.v - 2.0).abs() < 0.1,
        "{strong:?} vs {base:?}"
    );
}

#[test]
fn a_step_that_cannot_resolve_the_beat_is_refused() {
    let path = common::assets().join("scenarios/cyberseal_case1.ron");
    let err = hydro_scenario::scenario::load(&path, &["dt=0.02".to_string()])
        .expect_err("dt too long for 4 Hz fins");
    let text = err.to_string();
    assert!(
        text.contains("dt") && text.contains("20 steps") && text.contains("0.0125"),
        "{text}"
    );
}

#[test]
fn the_fins_through_bevy_agree_with_the_model_alone() {
    // case 4: all four fins beating, two inclined, 30 s (the circle's first half-turn)
    let (worst, distance) = common::bevy_against_model("cyberseal_case4.ron", &["duration=30"]);
    println!("CyberSeal: {worst:.3e} m over {distance:.3} m");
    assert!(
        distance > 0.5 && worst <= 1e-3 * distance,
        "{worst} m over {distance} m"
    );
}

#[test]
fn without_fin_propulsion_the_vehicle_stays_put() {
    use bevy::app::PluginGroup;
    use bevy_hydrodynamics::prelude::*;
    use hydro_scenario::simulation::Simulation;
    let run = |plugins: bevy::app::PluginGroupBuilder| {
        let mut sim = Simulation::with_plugins(
            common::scenario("cyberseal_case1.ron", &["duration=3"]),
            plugins,
        );
        for _ in 0..300 {
            assert!(sim.step().is_none());
        }
        sim.row()
    };
    let with = run(HydroPlugins::default().build());
    let without = run(HydroPlugins::default()
        .build()
        .disable::<FinPropulsionPlugin>());
    assert!(with.nu[0] > 0.005, "the fins push: u = {}", with.nu[0]);
    // neutral, at rest, CG under CB: nothing else moves it
    assert!(
        without.nu.norm() < 1e-9 && (without.eta[0]).abs() < 1e-9,
        "{:?}",
        without.nu
    );
}
