//! The vehicle's meshes come from its file, with no renderer: the open-frame ROV is a frame of
//! twelve tubes with four ducted thrusters, the X4-AUV a sphere with four, REMUS a hull, four
//! fins and one open propeller; the rotors spin with the actual shaft speed.

use std::path::Path;

use bevy::prelude::*;
use hydro_demo::thruster_visuals::{Duct, RotorVisual};
use hydro_demo::vehicle_mesh::{FinVisual, VehicleVisualsPlugin};
use hydro_demo::{StartPlan, headless_demo_app};

/// What was spawned for the vehicle of `file` (after `steps` more steps).
#[derive(Debug, Default, PartialEq)]
struct Dressed {
    rotors: usize,
    ducts: usize,
    fins: usize,
    frame_tubes: usize,
    hulls: usize,
    /// Largest |blade angle| of the rotors \[rad\].
    turned: f32,
}

fn dress(file: &str, steps: usize) -> Dressed {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/vehicles")
        .join(file);
    let plan = StartPlan::from_vehicle(&path).expect("plan");
    let mut app = headless_demo_app(plan);
    app.init_asset::<Mesh>()
        .init_asset::<StandardMaterial>()
        .add_plugins(VehicleVisualsPlugin);
    hydro_demo::wait_for_vehicle(&mut app, file);
    for _ in 0..steps + 2 {
        app.update();
    }
    let world = app.world_mut();
    let names: Vec<String> = world
        .query::<&Name>()
        .iter(world)
        .map(|n| n.as_str().to_string())
        .collect();
    let count = |name: &str| names.iter().filter(|n| *n == name).count();
    Dressed {
        rotors: world.query::<&RotorVisual>().iter(world).count(),
        ducts: world.query::<&Duct>().iter(world).count(),
        fins: world.query::<&FinVisual>().iter(world).count(),
        frame_tubes: count("frame tube"),
        hulls: count("hull"),
        turned: world
            .query::<&RotorVisual>()
            .iter(world)
            .map(|r| r.angle.abs())
            .fold(0.0, f32::max),
    }
}

#[test]
fn the_rov_is_a_frame_with_four_ducted_thrusters() {
    let d = dress("rrc_rov.ron", 0);
    assert_eq!(
        (d.rotors, d.ducts, d.frame_tubes, d.hulls, d.fins),
        (4, 4, 12, 0, 0),
        "{d:?}"
    );
}

#[test]
fn the_x4_is_a_hull_with_four_ducted_thrusters() {
    for file in ["x4_auv_sphere.ron", "x4_auv_ellipsoid.ron"] {
        let d = dress(file, 0);
        assert_eq!(
            (d.rotors, d.ducts, d.hulls, d.frame_tubes),
            (4, 4, 1, 0),
            "{file}: {d:?}"
        );
    }
}

#[test]
fn remus_has_a_hull_fins_and_a_propeller_that_turns() {
    // a free flight starts REMUS under way with its shaft turning: the propeller spins
    let d = dress("remus100.ron", 20);
    assert_eq!((d.rotors, d.ducts, d.hulls, d.fins), (1, 0, 1, 4), "{d:?}");
    assert!(d.turned > 0.0, "the propeller turns: {d:?}");
}
