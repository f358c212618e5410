//! Contacts and the plugin's own integration: a seabed the vehicle never reaches changes no bit
//! of its flight, and a vehicle resting on the seabed presses on it with its whole net weight
//! (Rapier carries the contact mass, `VehicleModel::contact_mass`, the heave mass with the
//! entrained water, not the dry mass that pressed with 46 of REMUS's 99 N).

mod common;

use bevy_hydrodynamics::prelude::*;

#[test]
fn a_seabed_out_of_reach_changes_no_bit_of_the_flight() {
    let (_, free) = common::run("remus_turn_10.ron", &["duration=30"]);
    let (_, over_seabed) = common::run("remus_turn_10.ron", &["duration=30", "seabed=200.0"]);
    assert_eq!(free.len(), over_seabed.len());
    for (a, b) in free.iter().zip(&over_seabed) {
        assert_eq!(a.eta, b.eta, "t = {}", a.t);
        assert_eq!(a.nu, b.nu, "t = {}", a.t);
    }
}

#[test]
fn a_vehicle_on_the_seabed_presses_with_its_whole_net_weight() {
    let loaded = common::scenario("remus_on_seabed.ron", &[]);
    let net = loaded.vehicle.mass() * 9.81 - loaded.vehicle.spec.buoyancy.force;
    let mut sim = hydro_headless::run::Simulation::new(loaded);
    let (mut impulse, mut free_steps, mut seconds) = (0.0, 0, 0.0);
    while sim.step < 3000 {
        assert!(sim.step().is_none(), "diverged");
        let forces = *sim
            .app
            .world()
            .get::<ContactForces>(sim.vehicle)
            .expect("forces");
        if sim.step <= 50 {
            // released 0.4 m above the seabed: no contact before it lands
            assert_eq!(forces, ContactForces::default(), "step {}", sim.step);
        }
        if sim.step > 1000 {
            impulse -= forces.force.z * 0.01;
            seconds += 0.01;
            free_steps += usize::from(forces.points == 0);
        }
    }
    let mean = impulse / seconds;
    println!(
        "net weight {net:.2} N; mean upward contact force over 20 s {mean:.2} N; steps without contact {free_steps}"
    );
    assert!(
        (mean - net).abs() < 0.05 * net,
        "presses with {mean} N, weighs {net} N"
    );
    let depth = sim.row().eta[2];
    assert!((depth - (60.0 - 0.095)).abs() < 5e-3, "rests at {depth} m");
}
