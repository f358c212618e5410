//! Contacts with fixed geometry, solved by the plugin with the full mass matrix M = M_RB + M_A
//! (`plugins::contacts`): a seabed or a wall the vehicle never reaches changes no bit of its
//! flight; a vehicle resting on the seabed presses on it with its whole net weight (with
//! Rapier's rigid mass it pressed with 46 of REMUS's 99 N) and comes to rest (it rocked at
//! 0.25 rad/s); one driven into a wall stops with the impulse of its surge mass m − X_u̇ and does
//! not bounce; friction holds below μN and slips above it with the full normal force; no
//! contact adds kinetic energy. A vehicle pushing a movable body without hydrodynamics takes
//! Rapier's step, on the contact mass, and the two exchange equal and opposite impulses.

mod common;

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::Vector6;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{Collider, ColliderMassProperties, GravityScale, RigidBody, Velocity};
use hydro_scenario::simulation::Simulation;

/// Rapier's default friction coefficient, on the hull and on the seabed (combined: their mean).
const MU: f64 = 0.5;

/// The contacts of the last step.
fn contacts(sim: &Simulation) -> ContactForces {
    *sim.app
        .world()
        .get::<ContactForces>(sim.vehicle())
        .expect("forces")
}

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
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    let (mut impulse, mut free_steps, mut seconds) = (0.0, 0, 0.0);
    while sim.step < 3000 {
        assert!(sim.step().is_none(), "diverged");
        let forces = contacts(&sim);
        assert!(forces.work <= 1e-12, "step {}: {forces:?}", sim.step);
        assert!(!forces.by_rapier, "step {}", sim.step);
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
        (mean - net).abs() < 1e-3 * net,
        "presses with {mean} N, weighs {net} N"
    );
    assert_eq!(free_steps, 0, "the seabed holds the vehicle in every step");
    let depth = sim.row().eta[2];
    assert!((depth - (60.0 - 0.095)).abs() < 5e-3, "rests at {depth} m");
}

#[test]
fn a_vehicle_on_the_seabed_comes_to_rest() {
    let loaded = common::scenario("remus_on_seabed.ron", &[]);
    let mut sim = Simulation::new(loaded);
    let mut largest = Vector6::<f64>::zeros();
    while sim.step < 3000 {
        assert!(sim.step().is_none(), "diverged");
        if sim.step > 2000 {
            largest = largest.sup(&sim.row().nu.abs());
        }
    }
    println!("largest |ν| over the last 10 s: {largest:?}");
    assert!(
        largest.fixed_rows::<3>(0).max() < 1e-4,
        "still moving: {largest:?}"
    );
    assert!(largest[3] < 1e-3, "still rolling: {largest:?}");
    assert!(
        largest.fixed_rows::<3>(3).max() < 1e-3,
        "still turning: {largest:?}"
    );
}

#[test]
fn friction_holds_below_mu_n_and_slips_above_it() {
    // settled on the seabed for 10 s, then pushed ahead for 3 s with `push` μN at the origin;
    // returns the distance moved and, over the last 2 s, the mean friction force against the
    // mean normal force
    let slide = |push: f64| {
        let loaded = common::scenario("remus_on_seabed.ron", &[]);
        let net = loaded.vehicle.mass() * 9.81 - loaded.vehicle.spec.buoyancy.force;
        let mut sim = Simulation::new(loaded);
        while sim.step < 1000 {
            assert!(sim.step().is_none(), "diverged");
        }
        let before = sim.row().eta;
        let force = Vector6::new(push * MU * net, 0.0, 0.0, 0.0, 0.0, 0.0);
        let vehicle = sim.vehicle();
        sim.app
            .world_mut()
            .entity_mut(vehicle)
            .insert(ExternalGeneralizedForce(force));
        let (mut friction, mut normal) = (0.0, 0.0);
        while sim.step < 1300 {
            assert!(sim.step().is_none(), "diverged");
            let c = contacts(&sim);
            assert!(c.work <= 1e-12, "step {}", sim.step);
            if sim.step > 1100 {
                friction -= c.force.x;
                normal += c.normal;
            }
        }
        (sim.row().eta[0] - before[0], friction / normal)
    };
    let (held, slipped) = (slide(0.9), slide(1.1));
    println!("pushed with 0.9 μN: {held:?}; with 1.1 μN: {slipped:?} (moved [m], friction/normal)");
    assert!(held.0.abs() < 1e-4, "0.9 μN: moved {} m", held.0);
    assert!(
        (held.1 - 0.9 * MU).abs() < 1e-3,
        "holds with the push: {}",
        held.1
    );
    assert!(
        (slipped.1 - MU).abs() < 1e-3,
        "slides with μN: {}",
        slipped.1
    );
    // 0.1 μN = 4.95 N on m − X_u̇ = 31.4 kg: 0.158 m/s², 0.71 m in 3 s, less the drag
    assert!(
        slipped.0 > 0.6 && slipped.0 < 0.71,
        "1.1 μN: moved {} m",
        slipped.0
    );
}

/// REMUS under way at 1.5 m/s (`remus_straight_neutral.ron`) with a wall `gap` \[m\] ahead of its
/// nose, or none; every step's row and contacts over `steps` steps.
fn towards_a_wall(
    gap: Option<f64>,
    steps: u64,
) -> Vec<(hydro_scenario::record::Row, ContactForces)> {
    let loaded = common::scenario("remus_straight_neutral.ron", &[]);
    let nose = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin();
    let depth = loaded.scenario.initial.position[2] as f32;
    let mut sim = Simulation::new(loaded);
    if let Some(gap) = gap {
        // a 10 m × 10 m × 1 m slab across the track (Bevy: north is −Z, down is −Y)
        sim.app.world_mut().spawn((
            RigidBody::Fixed,
            Collider::cuboid(5.0, 5.0, 0.5),
            Transform::from_xyz(0.0, -depth, -(nose + gap + 0.5) as f32),
        ));
    }
    let mut out = Vec::new();
    while sim.step < steps {
        assert!(sim.step().is_none(), "diverged");
        out.push((sim.row(), contacts(&sim)));
    }
    out
}

#[test]
fn a_vehicle_driven_into_a_wall_stops_without_a_bounce() {
    let free = towards_a_wall(None, 500);
    let walled = towards_a_wall(Some(2.0), 500);
    let first = walled
        .iter()
        .position(|(_, c)| c.points > 0)
        .expect("it reaches the wall");
    // until the contact, the flight is the free one to the bit
    for ((a, _), (b, _)) in free.iter().zip(&walled).take(first) {
        assert_eq!((a.eta, a.nu), (b.eta, b.nu), "t = {}", a.t);
    }
    let loaded = common::scenario("remus_straight_neutral.ron", &[]);
    let surge_mass = loaded.vehicle.m_rb[(0, 0)] + loaded.vehicle.m_a[(0, 0)].abs();
    let u_before = walled[first - 1].0.nu[0];
    // the speculative contact lets the nose close the gap in the first step, the next stops it
    let stopped = first
        + walled[first..]
            .iter()
            .position(|(r, _)| r.nu[0].abs() < 1e-2)
            .expect("it stops");
    let impulse: f64 = walled[first..=stopped]
        .iter()
        .map(|(_, c)| -c.force.x * 0.01)
        .sum();
    let work: f64 = walled[first..=stopped].iter().map(|(_, c)| c.work).sum();
    let energy = 0.5 * surge_mass * u_before * u_before;
    println!(
        "t = {}–{} s: impulse {impulse} N s against (m − X_u̇) u = {} N s; work {work} J against ½(m − X_u̇)u² = {energy} J",
        walled[first].0.t,
        walled[stopped].0.t,
        surge_mass * u_before,
    );
    assert!(stopped - first <= 2, "stops within two steps of touching");
    assert!(
        (impulse - surge_mass * u_before).abs() < 0.01 * surge_mass * u_before,
        "impulse {impulse} N s for (m − X_u̇) u = {}",
        surge_mass * u_before
    );
    assert!(
        (work + energy).abs() < 0.01 * energy,
        "the contact takes {work} J of {energy} J"
    );
    for (row, c) in &walled[first..] {
        assert!(
            row.nu[0] > -1e-3,
            "bounces back: u = {} at {}",
            row.nu[0],
            row.t
        );
        assert!(
            c.work <= 1e-12,
            "the contact adds {} J at {}",
            c.work,
            row.t
        );
        assert!(!c.by_rapier);
    }
    let (last, _) = walled.last().expect("rows");
    assert!(
        last.nu[0].abs() < 1e-3,
        "pressed on the wall: u = {}",
        last.nu[0]
    );
    let nose = last.eta[0] + loaded.vehicle.spec.hull.origin();
    let face = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin() + 2.0;
    assert!(
        nose < face + 1e-3 && nose > face - 1e-2,
        "nose at {nose} m, wall at {face} m"
    );
}

/// Mass of the free blocks of [`spawn_block`] \[kg\].
const BLOCK_MASS: f32 = 100.0;

/// A free 1 m cube without hydrodynamics (no gravity), its south face `face` \[m\] north of the
/// origin at `depth` \[m\] on the track of a vehicle heading north along east = 0.
fn spawn_block(sim: &mut Simulation, face: f64, depth: f32) -> Entity {
    sim.app.world_mut().spawn(block(face, depth)).id()
}

/// The block of [`spawn_block`].
fn block(face: f64, depth: f32) -> impl Bundle {
    (
        RigidBody::Dynamic,
        Collider::cuboid(0.5, 0.5, 0.5),
        ColliderMassProperties::Mass(BLOCK_MASS),
        GravityScale(0.0),
        Velocity::zero(),
        Transform::from_xyz(0.0, -depth, -(face + 0.5) as f32),
    )
}

#[test]
fn a_vehicle_pushing_a_free_block_takes_rapiers_step() {
    // a 1 m cube without hydrodynamics, free to move (no gravity), 1 m ahead of the nose:
    // Rapier resolves the vehicle's contacts with it, on the contact mass
    let loaded = common::scenario("remus_straight_neutral.ron", &[]);
    let nose = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin();
    let depth = loaded.scenario.initial.position[2] as f32;
    let mut sim = Simulation::new(loaded);
    let block = spawn_block(&mut sim, nose + 1.0, depth);
    let (mut impulse, mut rapier_steps) = (0.0, 0);
    while sim.step < 300 {
        assert!(sim.step().is_none(), "diverged");
        let c = contacts(&sim);
        assert_eq!(c.by_rapier, c.points > 0, "step {}: {c:?}", sim.step);
        if c.by_rapier {
            rapier_steps += 1;
            impulse -= c.force.x * 0.01;
        }
    }
    let world = sim.app.world();
    let block_north = -f64::from(world.get::<Velocity>(block).expect("block").linear.z);
    let momentum = f64::from(BLOCK_MASS) * block_north;
    println!(
        "{rapier_steps} steps in Rapier's contact; impulse on the vehicle {impulse} N s, block's momentum {momentum} kg m/s"
    );
    assert!(rapier_steps > 0, "the vehicle reaches the block");
    assert!(
        block_north > 0.05,
        "the block is pushed north: {block_north} m/s"
    );
    // equal and opposite: what the vehicle lost to the contacts, the block gained
    assert!(
        (impulse - momentum).abs() < 1e-3 * momentum,
        "impulse {impulse} N s against the block's {momentum} kg m/s"
    );
}

#[test]
fn rapier_leaves_the_vehicles_out_until_a_movable_body_appears_and_no_bit_changes() {
    // the fleet (two vehicles meeting nose to nose among six) with and without the vehicles
    // parked in Rapier: the same bits
    let run = |park: bool| {
        let path = common::assets().join("scenarios/remus_fleet.ron");
        let fleet = match hydro_scenario::fleet::load_any(&path, &["duration=6".to_string()]) {
            Ok(hydro_scenario::fleet::Loaded::Fleet(f)) => *f,
            _ => panic!("remus_fleet.ron holds a fleet"),
        };
        let mut sim = hydro_scenario::simulation::Simulation::fleet(fleet);
        sim.app.insert_resource(ParkInRapier(park));
        let mut rows = Vec::new();
        while sim.step < 600 {
            sim.step();
            assert_eq!(sim.app.world().resource::<RapierParked>().0, park);
            rows.extend((0..sim.members.len()).map(|i| sim.row_of(i)));
        }
        rows
    };
    let (parked, stepped) = (run(true), run(false));
    assert_eq!(parked.len(), stepped.len());
    for (a, b) in parked.iter().zip(&stepped) {
        assert_eq!((a.eta, a.nu), (b.eta, b.nu), "t = {}", a.t);
    }
    // a free block appearing ahead of a vehicle under way: Rapier takes the vehicles back in the
    // step it appears, and resolves their contacts with it
    let loaded = common::scenario("remus_straight_neutral.ron", &[]);
    let nose = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin();
    let depth = loaded.scenario.initial.position[2] as f32;
    let mut sim = Simulation::new(loaded);
    for _ in 0..50 {
        assert!(sim.step().is_none(), "diverged");
        assert!(sim.app.world().resource::<RapierParked>().0);
    }
    let ahead = nose + 50.0 * 0.01 * 1.5 + 0.3;
    spawn_block(&mut sim, ahead, depth);
    let mut touched = false;
    while sim.step < 200 {
        assert!(sim.step().is_none(), "diverged");
        assert!(!sim.app.world().resource::<RapierParked>().0);
        let c = contacts(&sim);
        assert_eq!(c.by_rapier, c.points > 0, "step {}: {c:?}", sim.step);
        touched |= c.by_rapier;
    }
    assert!(touched, "the vehicle reaches the block through Rapier");
}

/// A free block that a system spawns after Apply and before Rapier's sync, touching the nose
/// of the vehicle: Apply, which found the vehicle parked, computed no forces, so
/// `prepare_rapier_bodies` hands them to Rapier itself. Rapier's step of that contact is then
/// the same to the bit as with the vehicles never parked (with no forces it was not).
#[test]
fn a_body_that_needs_rapier_after_apply_still_gets_the_vehicles_forces() {
    let run = |park: bool| {
        let loaded = common::scenario("remus_straight_neutral.ron", &[]);
        let origin = loaded.vehicle.spec.hull.origin();
        let depth = loaded.scenario.initial.position[2] as f32;
        let mut sim = Simulation::new(loaded);
        sim.app.insert_resource(ParkInRapier(park));
        for _ in 0..50 {
            assert!(sim.step().is_none(), "diverged");
        }
        // 5 mm ahead of the nose: the vehicle (15 mm per step) reaches it in the step
        let face = sim.row().eta[0] + origin + 0.005;
        let spawner = move |mut commands: Commands, mut done: Local<bool>| {
            if !std::mem::replace(&mut *done, true) {
                commands.spawn(block(face, depth));
            }
        };
        sim.app.add_systems(
            FixedUpdate,
            spawner
                .after(HydroSystems::Apply)
                .before(bevy_rapier3d::prelude::PhysicsSet::SyncBackend),
        );
        let mut rows = Vec::new();
        while sim.step < 60 {
            assert!(sim.step().is_none(), "diverged");
            if sim.step == 51 {
                assert!(!sim.app.world().resource::<RapierParked>().0);
                assert!(
                    contacts(&sim).by_rapier,
                    "Rapier resolves the first step's contact"
                );
            }
            rows.push(sim.row());
        }
        rows
    };
    let (parked, stepped) = (run(true), run(false));
    for (a, b) in parked.iter().zip(&stepped) {
        assert_eq!((a.eta, a.nu), (b.eta, b.nu), "t = {}", a.t);
    }
}

#[test]
fn an_open_frame_rov_rests_on_its_corners_with_its_whole_net_weight() {
    // the RRC ROV, 100 N heavy, released at rest 0.3 m above the seabed; its collider is a box
    let loaded = common::scenario(
        "rov_heave.ron",
        &[
            "vehicle.buoyancy.force=1028.15",
            "vehicle.buoyancy.neutral=false",
            "inputs=[]",
            "seabed=20.75",
        ],
    );
    let net = loaded.vehicle.mass() * 9.81 - loaded.vehicle.spec.buoyancy.force;
    let mut sim = Simulation::new(loaded);
    let (mut push, mut largest) = (0.0, Vector6::<f64>::zeros());
    while sim.step < 3000 {
        assert!(sim.step().is_none(), "diverged");
        let c = contacts(&sim);
        assert!(c.work <= 1e-12, "step {}: {c:?}", sim.step);
        if sim.step > 2000 {
            push -= c.force.z / 1000.0;
            largest = largest.sup(&sim.row().nu.abs());
            assert!(c.points >= 3, "step {}: {} points", sim.step, c.points);
        }
    }
    let depth = sim.row().eta[2];
    println!(
        "net weight {net} N, mean contact force {push} N, depth {depth} m, largest |ν| {largest:?}"
    );
    assert!(
        (push - net).abs() < 1e-3 * net,
        "presses with {push} N of {net} N"
    );
    assert!(largest.max() < 1e-4, "still moving: {largest:?}");
    // the box's bottom (0.45 m below its centre) on the seabed, within the slop
    assert!((depth + 0.45 - 20.75).abs() < 1e-3, "rests at {depth} m");
}

#[test]
fn two_vehicles_meeting_head_on_push_each_other_equally_and_add_no_energy() {
    // `red` and `blue` of remus_fleet.ron, without the grid: nose to nose after about 3 s
    let path = common::assets().join("scenarios/remus_fleet.ron");
    let overrides = ["fleet.grids=[]".to_string()];
    let Ok(hydro_scenario::fleet::Loaded::Fleet(fleet)) =
        hydro_scenario::fleet::load_any(&path, &overrides)
    else {
        panic!("remus_fleet.ron holds a fleet");
    };
    let mut sim = hydro_scenario::simulation::Simulation::fleet(*fleet);
    let (red, blue) = (sim.members[0].entity, sim.members[1].entity);
    let mut touching = 0;
    while sim.step < 600 {
        sim.step();
        let world = sim.app.world();
        let get = |e| *world.get::<ContactForces>(e).expect("forces");
        let (a, b) = (get(red), get(blue));
        assert!(!a.by_rapier && !b.by_rapier, "step {}", sim.step);
        assert!(
            a.work <= 1e-12 && b.work <= 1e-12,
            "step {}: {a:?} {b:?}",
            sim.step
        );
        // Newton's third law: the contact force on one is the other's, reversed
        let sum = (a.force + b.force).norm();
        assert!(
            sum <= 1e-9 * a.force.norm().max(1.0),
            "step {}: {a:?} {b:?}",
            sim.step
        );
        touching += usize::from(a.points > 0);
    }
    println!("{touching} steps in contact");
    assert!(touching > 0, "they meet");
}

/// The divergence rule holds after Rapier's step too, in the plugin, so that every front end
/// (an app, `Simulation::step`, Python) sees it: a 10 t block thrown at a vehicle at 20 m/s
/// knocks it past a 5 m/s limit in the step Rapier resolves the contact, where the plugin's
/// own checks of the step's start and free end saw 1.5 m/s. (Before, only the runner's
/// `run_with` checked the state Rapier left, and `Simulation::step` flew on.)
#[test]
fn a_vehicle_knocked_past_the_speed_limit_by_rapier_diverges_in_that_step() {
    let loaded = common::scenario("remus_straight_neutral.ron", &["divergence.max_speed=5"]);
    let nose = loaded.scenario.initial.position[0] + loaded.vehicle.spec.hull.origin();
    let depth = loaded.scenario.initial.position[2] as f32;
    let mut sim = Simulation::new(loaded);
    sim.app.world_mut().spawn(block(nose + 5.0, depth)).insert((
        ColliderMassProperties::Mass(10_000.0),
        Velocity::linear(Vec3::new(0.0, 0.0, 20.0)), // 20 m/s south, at the vehicle
    ));
    let report = loop {
        assert!(sim.step < 100, "the block never reached the vehicle");
        if let Some(report) = sim.step() {
            break report;
        }
        assert!(!contacts(&sim).by_rapier, "touched without diverging");
    };
    assert!(contacts(&sim).by_rapier, "{report:?}");
    assert!(
        report.reason.starts_with("after Rapier's step: speed ")
            && report.reason.ends_with("exceeds the limit 5 m/s"),
        "{}",
        report.reason
    );
    assert_eq!(report.vehicle, "REMUS 100");
}
