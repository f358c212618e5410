//! The arena core (`hydro_scenario::arena`): the same bits as Bevy + Rapier in free flight and
//! under a crew (schedules, sensors with noise, autopilots), whatever the number of threads,
//! refusing what it does not serve, stopping a diverging vehicle alone, restarting one alone.

mod common;

use bevy_hydrodynamics::ContactForces;
use bevy_hydrodynamics::model::VehicleState;
use hydro_scenario::arena::Arena;
use hydro_scenario::fleet::{self, Loaded, LoadedFleet};
use hydro_scenario::sensor_telemetry;
use hydro_scenario::simulation::Simulation;

/// Steps a scenario through Bevy (`Simulation`) and through a one-vehicle arena side by side
/// for at most `steps` steps, each following the scenario's schedules on its own; returns how
/// many steps matched to the bit in the state, the actuators, the commands, the contacts and
/// the sensors' readings (all of them, or the test fails first).
fn same_bits(file: &str, overrides: &[&str], steps: u64) -> u64 {
    same_bits_touching(file, overrides, steps).0
}

/// [`same_bits`], and in how many of the steps the vehicle touched something.
fn same_bits_touching(file: &str, overrides: &[&str], steps: u64) -> (u64, u64) {
    let mut touching = 0;
    let loaded = common::scenario(file, overrides);
    let suite = loaded.scenario.sensors.clone();
    let mut arena = Arena::from_scenario(&loaded, 1).expect("an arena scenario");
    let total = loaded.scenario.steps().min(steps);
    let mut sim = Simulation::new(loaded);
    let mut readings = vec![0.0; arena.sensors(0).map_or(0, |s| s.width())];
    while sim.step < total {
        assert_eq!(arena.time(), sim.time());
        assert!(sim.step().is_none(), "{file}: Bevy diverged");
        arena.step();
        assert!(
            arena.diverged(0).is_none(),
            "{file}: {:?}",
            arena.diverged(0)
        );
        let row = sim.row();
        let ours = &arena.states()[0];
        let at = format!("{file}: step {}", sim.step);
        assert_eq!((row.eta, row.nu), (ours.eta(), ours.nu), "{at}");
        let n = arena.actuators(0).state.len();
        assert_eq!(&row.actuators[..n], &arena.actuators(0).state[..], "{at}");
        if let Some(forces) = arena.contact_forces(0) {
            let bevy = sim.app.world().get::<ContactForces>(sim.vehicle());
            assert_eq!(bevy, Some(forces), "{at}: contacts");
            touching += u64::from(forces.points > 0);
        }
        assert_eq!(row.commands, arena.commands(0), "{at}");
        if let (Some(suite), Some(sensors)) = (&suite, arena.sensors(0)) {
            let bevy = sensor_telemetry::values(suite, sim.app.world(), sim.vehicle());
            sensors.read(&mut readings);
            // NaN (no reading) against NaN counts as the same: compare the bits
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&bevy), bits(&readings), "{at}: sensors");
        }
    }
    (total, touching)
}

#[test]
fn a_vehicle_in_the_arena_flies_as_through_bevy_to_the_bit() {
    // a coefficient table, a geometry hull with pump and sliding battery, thrusters with lag
    // and through their allocation, a physical sphere, oscillating fins: the midpoint rule,
    // then semi-implicit Euler and RK4 on three of them
    let sie = ["integrator=SemiImplicitEuler"];
    let rk4 = ["integrator=Rk4"];
    for (file, overrides, steps) in [
        ("remus_turn_10.ron", &sie[..], 1000),
        ("hybrid_glider_helix_descent.ron", &sie[..], 1000),
        ("rov_yaw.ron", &rk4[..], 1000),
        ("cyberseal_case4.ron", &rk4[..], 1000),
    ] {
        let n = same_bits(file, overrides, steps);
        println!("{file} {overrides:?}: {n} steps, the same bits");
        assert_eq!(n, steps, "{file}");
    }
    for (file, steps) in [
        ("remus_turn_10.ron", 3000),
        ("remus_dive.ron", 3000),
        ("hybrid_glider_helix_descent.ron", 3000),
        ("rov_surge.ron", 3000),
        ("x4_sphere_manoeuvre.ron", 3000),
        ("rov_yaw.ron", 3000),
        ("cyberseal_case4.ron", 3000),
    ] {
        let n = same_bits(file, &[], steps);
        println!("{file}: {n} steps, the same bits");
        assert!(n >= 1000, "{file}: {n} steps");
    }
}

#[test]
fn a_vehicle_on_the_seabed_in_the_arena_lands_and_rests_as_through_bevy_to_the_bit() {
    // released above the seabed: it sinks, lands and rests (the whole run); landing at 1 m/s
    // and turning, it slides to rest under friction; 5 km north and 3 km east of the origin
    // (the floating origin moves the world, the seabed with it); by semi-implicit Euler
    let file = "remus_on_seabed.ron";
    let sliding = "initial.velocity=[1.0,0.0,0.3,0.0,0.0,0.2]";
    let far = "initial.position=[5000.0,3000.0,59.5]";
    let sie = "integrator=SemiImplicitEuler";
    // and a hybrid glider (its tank changes its mass and centre of gravity) gliding down onto
    // a seabed 3 m below its start
    let glider = "hybrid_glider_helix_descent.ron";
    for (file, overrides, steps) in [
        (file, &[][..], 3000),
        (file, &[sliding][..], 1500),
        (file, &[far, sliding][..], 1000),
        (file, &[sie, sliding][..], 1000),
        (glider, &["seabed=103.0"][..], 6000),
    ] {
        let (n, touching) = same_bits_touching(file, overrides, steps);
        println!("{file} {overrides:?}: {n} steps, the same bits, {touching} in contact");
        assert_eq!(n, steps, "{file} {overrides:?}");
        assert!(
            touching > 100,
            "{file} {overrides:?}: {touching} steps in contact"
        );
    }
    // and the contacts carried it: at rest, the seabed takes its net weight, 99 N
    let loaded = common::scenario(file, &[]);
    let mut arena = Arena::from_scenario(&loaded, 1).expect("an arena scenario");
    for _ in 0..2000 {
        arena.step();
    }
    let forces = arena.contact_forces(0).expect("in a basin");
    assert!((forces.normal - 99.0).abs() < 0.1, "{forces:?}");
    assert!(!forces.by_rapier && forces.points >= 2, "{forces:?}");
    // the sensor suite's DVL (30 m range) locks on the seabed at 40 m once below 10 m
    let loaded = common::scenario("remus_sensor_suite.ron", &[]);
    let suite = loaded.scenario.sensors.clone().expect("a suite");
    let mut arena = Arena::from_scenario(&loaded, 1).expect("an arena scenario");
    for _ in 0..loaded.scenario.steps() {
        arena.step();
    }
    let sensors = arena.sensors(0).expect("sensors");
    let mut readings = vec![0.0; sensors.width()];
    sensors.read(&mut readings);
    let columns = sensor_telemetry::columns(&suite);
    let altitude = readings[columns
        .iter()
        .position(|c| c == "dvl.altitude")
        .expect("column")];
    // (the beam starts 5 cm below the axis and slants with the pitch: within a metre)
    let depth = arena.states()[0].position.z;
    assert!(
        (altitude - (40.0 - depth)).abs() < 1.0,
        "altitude {altitude} m at {depth} m"
    );
}

/// A shipped fleet scenario with overrides.
fn fleet(file: &str, overrides: &[&str]) -> LoadedFleet {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let path = common::assets().join("scenarios").join(file);
    match fleet::load_any(&path, &o).unwrap_or_else(|e| panic!("{e}")) {
        Loaded::Fleet(f) => *f,
        Loaded::One(_) => panic!("{file} is not a fleet"),
    }
}

#[test]
fn a_fleet_in_one_basin_collides_as_through_bevy_to_the_bit() {
    // remus_fleet: `red` and `blue` meet head on after about 3 s and glance off each other;
    // then heavy (99 N) over a seabed 0.3 m under them: they land, drive on along it and
    // meet there (the grid sinks from 20 m meanwhile)
    let heavy_on_seabed = ["seabed=30.3", "vehicle.buoyancy.force=200.0"];
    for (overrides, steps) in [(&[][..], 800), (&heavy_on_seabed[..], 1500)] {
        let loaded = fleet("remus_fleet.ron", overrides);
        let mut arena = Arena::from_fleet(&loaded).expect("an arena fleet");
        let names: Vec<String> = loaded.members.iter().map(|m| m.name.clone()).collect();
        let mut sim = Simulation::fleet(loaded);
        let mut touched = vec![0u64; names.len()];
        for step in 1..=steps {
            assert!(sim.step().is_none(), "Bevy diverged");
            arena.step();
            for (i, name) in names.iter().enumerate() {
                let at = format!("{overrides:?}: {name}, step {step}");
                assert!(arena.diverged(i).is_none(), "{at}: {:?}", arena.diverged(i));
                let (row, ours) = (sim.row_of(i), &arena.states()[i]);
                assert_eq!((row.eta, row.nu), (ours.eta(), ours.nu), "{at}");
                let forces = arena.contact_forces(i).expect("in the basin");
                let bevy = sim.app.world().get::<ContactForces>(sim.members[i].entity);
                assert_eq!(bevy, Some(forces), "{at}: contacts");
                touched[i] += u64::from(forces.points > 0);
            }
        }
        println!("{overrides:?}: {steps} steps, the same bits; steps in contact {touched:?}");
        let (red, blue) = (
            names.iter().position(|n| n == "red"),
            names.iter().position(|n| n == "blue"),
        );
        let (red, blue) = (red.expect("red"), blue.expect("blue"));
        assert!(touched[red] > 0 && touched[blue] > 0, "{touched:?}");
    }
}

#[test]
fn vehicles_of_other_kinds_in_one_basin_touch_in_the_order_they_were_spawned() {
    // a REMUS far off, a REMUS running into an X4 at rest: the X4 has a thrust allocation,
    // other components in Bevy's world, whose query meets it first; the plugin's contacts
    // take the bodies in the order they were spawned, as the arena does (the pair's first
    // body is the REMUS; taken the other way, the bits differ)
    let x4 = r#"{"name":"x4","vehicle":"../vehicles/x4_auv_sphere.ron","initial":{"position":[0.0,50.0,30.0]},"inputs":[]}"#;
    let blue = r#"{"name":"blue","initial":{"position":[-3.0,50.1,30.0],"velocity":[1.5,0.0,0.0,0.0,0.0,0.0],"actuators":{"propeller":25.0}}}"#;
    let far = r#"{"name":"far"}"#;
    let vehicles = format!("fleet.vehicles=[{far},{blue},{x4}]");
    let loaded = fleet("remus_fleet.ron", &["fleet.grids=[]", &vehicles]);
    let mut arena = Arena::from_fleet(&loaded).expect("an arena fleet");
    let mut sim = Simulation::fleet(loaded);
    let mut touched = 0;
    for step in 1..=600 {
        assert!(sim.step().is_none(), "Bevy diverged");
        arena.step();
        for i in 0..3 {
            let (row, ours) = (sim.row_of(i), &arena.states()[i]);
            assert_eq!(
                (row.eta, row.nu),
                (ours.eta(), ours.nu),
                "vehicle {i}, step {step}"
            );
        }
        touched += u64::from(arena.contact_forces(2).is_some_and(|f| f.points > 0));
    }
    assert!(touched > 0, "the X4 was never touched");
}

#[test]
fn the_bits_do_not_depend_on_the_number_of_threads() {
    // 64 REMUS, each with its own rudder and propeller, on one thread and on two
    let loaded = common::scenario("remus_turn_10.ron", &[]);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        pool.install(|| {
            let mut arena = Arena::from_scenario(&loaded, 64).expect("arena");
            let set = &loaded.vehicle.actuators;
            let (rudder, propeller) = (
                set.channel("rudder").expect("rudder"),
                set.channel("propeller").expect("propeller"),
            );
            for i in 0..arena.len() {
                arena.control(i, &[rudder, propeller]);
                let c = arena.commands_mut(i);
                c[rudder] = -0.2 + 0.4 * i as f64 / 63.0;
                c[propeller] = 10.0 + 0.2 * i as f64;
            }
            for _ in 0..500 {
                arena.step();
            }
            arena.states().to_vec()
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    // and they did not all fly alike
    assert_ne!(one[0], one[63]);
}

#[test]
fn a_crewed_vehicle_in_the_arena_flies_as_through_bevy_to_the_bit() {
    // the depth cascade; the depth loop on sensors with noise (depth, compass, IMU, a DVL
    // locked on the seabed, GPS); a REMUS under a depth sensor and compass with noise (the
    // training scenario); LOS waypoint guidance; the station, goto and circle-tracking loops
    // through the allocation; the glider's yo-yo; the hybrid's depth and heading hold
    for (file, steps) in [
        ("remus_depth_step_1m.ron", 3000),
        ("remus_sensor_suite.ron", 8000),
        ("gym_remus_depth.ron", 2000),
        ("gym_remus_waypoints.ron", 2000),
        ("remus_mission.ron", 3000),
        ("rov_station_keeping.ron", 2000),
        ("x4_go_to_point.ron", 2000),
        ("x4_circle_tracking.ron", 2000),
        ("hybrid_glider_yo_yo.ron", 2000),
        ("hybrid_depth_heading_hold.ron", 2000),
    ] {
        let n = same_bits(file, &[], steps);
        println!("{file}: {n} steps, the same bits");
        assert_eq!(n, steps, "{file}");
    }
}

#[test]
fn the_input_schedule_leaves_the_callers_channels_alone() {
    // remus_turn_10: the rudder at 10° from the start. Vehicle 1 holds it at 0 itself;
    // vehicle 2 has no crew, its commands the schedule's with the rudder at 0, held
    // throughout: the two fly alike to the bit, and vehicle 0 turns
    let loaded = common::scenario("remus_turn_10.ron", &[]);
    let rudder = loaded.vehicle.actuators.channel("rudder").expect("rudder");
    let mut arena = Arena::from_scenario(&loaded, 2).expect("arena");
    arena.control(1, &[rudder]);
    arena.commands_mut(1)[rudder] = 0.0;
    let start = arena.states()[0];
    let i = arena
        .push(
            loaded.vehicle.clone(),
            start,
            loaded.initial_actuators.clone(),
        )
        .expect("push");
    arena
        .commands_mut(i)
        .copy_from_slice(loaded.schedule.at(0.0));
    arena.commands_mut(i)[rudder] = 0.0;
    for _ in 0..300 {
        arena.step();
    }
    let scheduled = loaded.schedule.at(arena.time());
    assert!(scheduled[rudder] != 0.0, "the schedule moves the rudder");
    assert_eq!(arena.commands(0)[rudder], scheduled[rudder]);
    assert_eq!(arena.commands(1)[rudder], 0.0);
    assert_eq!(arena.states()[1], arena.states()[2]);
    assert_eq!(arena.commands(1), arena.commands(2));
    let (turned, held) = (arena.states()[0].eta()[5], arena.states()[1].eta()[5]);
    assert!((turned - held).abs() > 0.1, "{turned} {held}");
}

#[test]
fn a_restarted_vehicle_flies_its_first_steps_again_alone() {
    // two REMUS under the depth autopilot and sensors with noise; the second restarts at
    // step 500 and flies what the first flew from step 0, to the bit (its sensors' noise and
    // its loops start afresh); the first goes on undisturbed
    let loaded = common::scenario("remus_sensor_suite.ron", &[]);
    let mut arena = Arena::from_scenario(&loaded, 2).expect("arena");
    let mut first = Vec::new();
    for _ in 0..500 {
        arena.step();
        first.push(arena.states()[0]);
    }
    let init = loaded.scenario.initial_state();
    let start = VehicleState::new(init.position, init.attitude, init.nu);
    let (model, actuators) = (loaded.vehicle.clone(), loaded.initial_actuators.clone());
    arena.restart(1, model, start, actuators).expect("restart");
    assert_eq!(arena.time_of(1), 0.0);
    let again: Vec<_> = (0..500)
        .map(|_| {
            arena.step();
            arena.states()[1]
        })
        .collect();
    // its schedules read its own clock, from 0 again
    assert_eq!(first, again);
    assert_ne!(arena.states()[0], arena.states()[1]);
    // held, it stands still while the other goes on
    arena.hold(1, true);
    let (held, other) = (arena.states()[1], arena.states()[0]);
    arena.step();
    assert_eq!(arena.states()[1], held);
    assert_ne!(arena.states()[0], other);
    assert_eq!(arena.time_of(1), 500.0 * loaded.scenario.dt);
}

#[test]
fn each_vehicle_has_its_own_water() {
    let loaded = common::scenario("rov_surge.ron", &[]);
    let mut arena = Arena::from_scenario(&loaded, 2).expect("arena");
    arena.environment_mut(1).current = [0.0, 0.3, 0.0];
    for _ in 0..500 {
        arena.step();
    }
    let (still, carried) = (arena.states()[0].eta()[1], arena.states()[1].eta()[1]);
    assert!(still.abs() < 1e-9 && carried > 0.05, "{still} {carried}");
}

#[test]
fn what_the_arena_does_not_serve_is_refused_naming_the_field() {
    // a DVL in a fleet: through Bevy its beam sees the other vehicles where Rapier moves them
    let dvl = r#"sensors={"dvl":{"position":[0.3,0.0,0.05],"max_altitude":30.0}}"#;
    let loaded = fleet("remus_fleet.ron", &[dvl]);
    let err = Arena::from_fleet(&loaded)
        .err()
        .expect("a fleet with a DVL was taken");
    let text = err.to_string();
    assert!(
        err.field == "sensors.dvl"
            && text.contains("remus_fleet.ron")
            && text.contains("does not run"),
        "{text}"
    );
    // one vehicle alone with its DVL is served, on its seabed
    let one = fleet(
        "remus_fleet.ron",
        &[dvl, "fleet.grids=[]", "fleet.vehicles=[{\"name\":\"red\"}]"],
    );
    assert_eq!(one.members.len(), 1);
    assert!(Arena::from_fleet(&one).is_ok());
}

#[test]
fn a_diverging_vehicle_stops_alone_with_its_step() {
    let loaded = common::scenario("remus_turn_10.ron", &[]);
    let mut arena = Arena::from_scenario(&loaded, 3).expect("arena");
    for _ in 0..10 {
        arena.step();
    }
    // the middle one is pushed past the divergence limit (50 m/s) by a wild propeller
    let propeller = loaded
        .vehicle
        .actuators
        .channel("propeller")
        .expect("propeller");
    let mut wild = Arena::from_scenario(&loaded, 0).expect("arena");
    let model = loaded.vehicle.clone();
    for i in 0..3 {
        let mut state = arena.states()[i];
        if i == 1 {
            state.nu[0] = 60.0;
        }
        wild.push(model.clone(), state, arena.actuators(i).clone())
            .expect("its own actuators");
        wild.commands_mut(i)[propeller] = 25.0;
    }
    for _ in 0..5 {
        wild.step();
    }
    let d = wild.diverged(1).expect("the fast one diverged");
    assert_eq!(d.step, 0);
    assert!(
        d.reason.contains("speed") && d.reason.contains("50"),
        "{}",
        d.reason
    );
    // it keeps the state it had; the others go on
    assert_eq!(wild.states()[1].nu[0], 60.0);
    assert!(wild.diverged(0).is_none() && wild.diverged(2).is_none());
    assert_eq!(wild.steps(), 5);
}

#[test]
fn an_actuator_state_of_another_vehicle_is_refused() {
    let remus = common::scenario("remus_turn_10.ron", &[]);
    let rov = common::scenario("rov_surge.ron", &[]);
    let mut arena = Arena::from_scenario(&remus, 0).expect("arena");
    let start = arena.states().first().copied();
    assert!(start.is_none());
    let init = remus.scenario.initial_state();
    let state = VehicleState::new(init.position, init.attitude, init.nu);
    let err = arena
        .push(remus.vehicle.clone(), state, rov.initial_actuators.clone())
        .expect_err("the ROV's actuators on a REMUS");
    assert!(
        err.field.starts_with("actuators.") && err.to_string().contains("not this vehicle"),
        "{err}"
    );
    assert!(arena.is_empty());
}
