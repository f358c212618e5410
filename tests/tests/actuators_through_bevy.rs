//! Actuators through Bevy + Rapier: the same equations as the model alone, mass changes handed
//! over right, one plugin per kind, and no energy or momentum from idle actuators or pumping.

mod common;

use bevy::prelude::PluginGroup;
use bevy_hydrodynamics::model::actuators::ActuatorContext;
use bevy_hydrodynamics::model::effects::Restoring;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::waterline::Submersion;
use bevy_hydrodynamics::model::{Effect, EffectContext, Environment};
use bevy_hydrodynamics::prelude::*;
use hydro_scenario::simulation::Simulation;
use nalgebra::Vector6;

#[test]
fn moving_actuators_and_changing_mass_agree_with_the_model_alone() {
    // glider helix: the pump fills the tank (mass grows), the battery slides (r_G moves), the
    // fin servos slew: everything the actuators do, for 60 s
    let (worst, distance) =
        common::bevy_against_model("hybrid_glider_helix_descent.ron", &["duration=60"]);
    println!("glider: {worst:.3e} m over {distance:.2} m");
    assert!(
        distance > 10.0 && worst <= 1e-3 * distance,
        "{worst} m over {distance} m"
    );
    // thrusters with lag and slew, asymmetric in reverse
    let (worst, distance) = common::bevy_against_model(
        "rov_surge.ron",
        &[
            "inputs[0].commands.lateral_starboard=-40",
            "inputs[0].commands.vertical_aft=20",
        ],
    );
    println!("ROV: {worst:.3e} m over {distance:.2} m");
    assert!(
        distance > 5.0 && worst <= 1e-3 * distance,
        "{worst} m over {distance} m"
    );
}

#[test]
fn ballast_water_is_accelerated_with_the_hull() {
    // no gravity or buoyancy, CG at the origin, at rest, a surge force: one step accelerates
    // at F / (m + ρ ΔV − X_u̇), the water in the tank included, though Rapier's body keeps the
    // file's mass (the tank is on the x axis: it couples no other DOF with surge)
    let accel = |volume: f64| {
        let init = format!("initial.actuators={{\"ballast\":{volume}}}");
        let loaded = common::scenario(
            "hybrid_glider_zigzag.ron",
            &[
                "environment.gravity=0",
                "vehicle.buoyancy.force=0",
                "vehicle.rigid_body.r_g=[0,0,0]",
                &init,
                "inputs=[]",
            ],
        );
        let model = loaded.vehicle.clone();
        let mut sim = Simulation::new(loaded);
        let vehicle = sim.vehicle();
        sim.app
            .world_mut()
            .get_mut::<ExternalGeneralizedForce>(vehicle)
            .expect("force")
            .0 = Vector6::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(sim.step().is_none());
        let u = sim.row().nu[0] / sim.loaded().scenario.dt;
        (u, model.mass(), model.m_a[(0, 0)])
    };
    let (full, m, x_ud) = accel(0.0008);
    let (trim, _, _) = accel(0.0004);
    let water = 1025.0 * 0.0004;
    assert!(
        (trim - 10.0 / (m + x_ud)).abs() < 1e-5 * trim,
        "trim: {trim}"
    );
    assert!(
        (full - 10.0 / (m + water + x_ud)).abs() < 1e-5 * full,
        "full: {full}"
    );
}

#[test]
fn pumping_changes_no_momentum() {
    // no gravity and no buoyancy (so no weight or buoyancy changes either): the pump fills,
    // the battery slides, the vehicle stays at rest
    for design in ["InternalTank", "ExternalBladder"] {
        let d = format!("vehicle.actuators[3].Ballast.design=\"{design}\"");
        let (rows, _) = common::run_rows(
            "hybrid_glider_helix_descent.ron",
            &[
                "environment.gravity=0",
                "vehicle.buoyancy.force=0",
                "duration=60",
                &d,
            ],
        );
        let model = common::scenario("hybrid_glider_helix_descent.ron", &[&d]).vehicle;
        let volume = common::column(&model, &rows, "ballast.volume");
        assert!(volume.last().expect("rows") > &0.0007, "it pumped");
        let fastest = rows.iter().map(|r| r.nu.norm()).fold(0.0, f64::max);
        assert!(fastest < 1e-12, "{design}: |ν| reached {fastest}");
    }
}

#[test]
fn a_moving_mass_trims_the_vehicle_to_atan_of_its_shift() {
    // the static case: the pitch moment of weight, buoyancy and the shifted battery vanishes
    // at θ = −atan(m_p Δx / (m z_G)) (nose down for a shift forward)
    let v = common::vehicle("hybrid_auv.ron", &["buoyancy.force=605.55168"]);
    let k = v.actuators.channel("moving_mass").expect("moving mass");
    let env = Environment {
        density: 1025.0,
        ..Environment::default()
    };
    for dx in [0.01, -0.03, 0.1] {
        let mut acting = v.actuators.initial_state().state;
        acting[k] = dx;
        let moment = |theta: f64| {
            let q = rzyx(0.0, theta, 0.0);
            let (nu, sub) = (Vector6::zeros(), Submersion::full(&v.slices));
            let ctx = EffectContext {
                vehicle: &v,
                attitude: &q,
                depth: 50.0,
                nu: &nu,
                nu_r: &nu,
                deflections: &Default::default(),
                actuators: &acting,
                environment: &env,
                submersion: &sub,
            };
            let actx = ActuatorContext {
                attitude: &q,
                nu_r: &nu,
                environment: &env,
                submerged: 1.0,
                depth: 50.0,
            };
            Restoring.tau(&ctx)[4] + v.actuators.tau_of_kind("moving mass", &acting, &actx)[4]
        };
        let (mut lo, mut hi) = (-1.5, 1.5);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if moment(mid) > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let trim = 0.5 * (lo + hi);
        let expected = -(6.0 * dx / (v.mass() * v.r_g.z)).atan();
        assert!(
            (trim - expected).abs() < 1e-9,
            "Δx = {dx}: θ = {trim}, atan formula {expected}"
        );
    }
}

#[test]
fn disabling_a_kind_removes_exactly_its_forces() {
    let run = |plugins: bevy::app::PluginGroupBuilder| {
        let loaded = common::scenario("rov_surge.ron", &["duration=5"]);
        let mut sim = Simulation::with_plugins(loaded, plugins);
        for _ in 0..500 {
            assert!(sim.step().is_none());
        }
        sim.row()
    };
    let with = run(HydroPlugins::default().build());
    let without = run(HydroPlugins::default().build().disable::<ThrusterPlugin>());
    assert!(with.nu[0] > 0.3, "thrusters push: {}", with.nu[0]);
    assert_eq!(without.nu[0], 0.0, "no thruster plugin, no thrust");
    assert_eq!(
        &without.actuators[..4],
        &[0.0; 4],
        "and the shafts never turn"
    );
    // the fin servos' plugin: without it the rudder stays at its initial deflection, 0, and
    // the run is the one with the rudder at 0
    let turn = |plugins: bevy::app::PluginGroupBuilder, rudder: &str| {
        let loaded = common::scenario("remus_turn_10.ron", &["duration=10", rudder]);
        let mut sim = Simulation::with_plugins(loaded, plugins);
        for _ in 0..1000 {
            assert!(sim.step().is_none());
        }
        sim.row().eta
    };
    let ten = "inputs[0].commands.rudder=0.1745";
    let zero = "inputs[0].commands.rudder=0";
    let turning = turn(HydroPlugins::default().build(), ten);
    let disabled = turn(
        HydroPlugins::default()
            .build()
            .disable::<ControlSurfacePlugin>(),
        ten,
    );
    let straight = turn(HydroPlugins::default().build(), zero);
    assert!(
        turning[5] < straight[5] - 0.5,
        "the rudder turns it to port"
    );
    assert_eq!(disabled, straight);
}

#[test]
fn idle_actuators_put_no_energy_in() {
    // the ROV coasting with every thruster idle: kinetic energy of body and water plus the
    // potential energy of its metacentric height only falls
    let (rows, _) = common::run_rows(
        "rov_roll_pitch_decay.ron",
        &["initial.velocity=[0.6,0.2,-0.1,0.2,0.1,0.3]", "duration=20"],
    );
    let v = common::vehicle("rrc_rov.ron", &[]);
    let (w, bg) = (v.mass() * 9.81, -v.spec.buoyancy.r_b[2]);
    let energy = |r: &hydro_scenario::record::Row| {
        let pe = w * bg * (1.0 - r.eta[3].cos() * r.eta[4].cos());
        v.kinetic_energy(&r.nu) + pe
    };
    let e: Vec<f64> = rows.iter().map(energy).collect();
    for (i, pair) in e.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0] + 1e-6 * e[0],
            "row {i}: {} → {}",
            pair[0],
            pair[1]
        );
    }
    assert!(
        e[e.len() - 1] < 0.2 * e[0],
        "and it is damped: {} → {}",
        e[0],
        e[e.len() - 1]
    );
    for thrust in v
        .actuators
        .output_names()
        .iter()
        .filter(|n| n.ends_with(".thrust"))
    {
        assert!(common::column(&v, &rows, thrust).iter().all(|t| *t == 0.0));
    }
}
