//! The scene's seabed is solid through Rapier: a heavy vehicle released just above it sinks,
//! lands and stays on it, neither sinking in nor bouncing or sliding away.

use std::path::Path;

use bevy::prelude::*;
use bevy_hydrodynamics::nalgebra::Vector6;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;
use hydro_demo::simulation::{DemoVehicle, SimClock};
use hydro_demo::{StartPlan, headless_demo_app};

/// What a landing looked like, sampled every step.
#[derive(Debug, Default)]
struct Landing {
    /// Lowest point of the hull at the end [m, Bevy y].
    lowest: f32,
    /// Lowest point of the hull ever [m, Bevy y].
    deepest: f32,
    /// Largest horizontal distance from the release point in the last 10 s \[m\].
    wander: f32,
    /// Largest speed of the centre of mass in the last 10 s \[m/s\].
    speed: f32,
    /// Largest roll rate in the last 10 s \[rad/s\].
    roll_rate: f32,
}

/// Releases REMUS at rest 1 m above the seabed with W = 299 N, B = 200 N (99 N net down) and
/// runs `steps` steps. Returns the landing and the seabed height (Bevy y).
fn land(steps: u64) -> (Landing, f32) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron");
    let mut plan = StartPlan::from_vehicle(&file).expect("plan");
    plan.overrides = vec!["buoyancy.force=200.0".into()];
    plan.initial.position.z = plan.seabed_depth - 1.0;
    plan.initial.nu = Vector6::zeros();
    plan.initial_commands.clear();
    let seabed_y = -(plan.seabed_depth as f32);
    let mut app = headless_demo_app(plan);
    let mut landing = Landing {
        deepest: f32::INFINITY,
        ..default()
    };
    let mut released = None;
    let mut updates = 0u64;
    while app.world().resource::<SimClock>().steps < steps {
        updates += 1;
        assert!(updates < steps + 10_000, "the simulation stopped stepping");
        app.update();
        let step = app.world().resource::<SimClock>().steps;
        let world = app.world_mut();
        let Some((t, v, body)) = world
            .query_filtered::<(&Transform, &Velocity, &HydroBody), With<DemoVehicle>>()
            .iter(world)
            .next()
        else {
            std::thread::sleep(std::time::Duration::from_millis(1));
            continue;
        };
        let start = *released.get_or_insert(t.translation);
        let hull = &body.model.spec.hull;
        let r = 0.5 * hull.diameter as f32;
        // the capsule's axis ends, r and length − r aft of the nose
        let ends = [r, hull.length as f32 - r].map(|s| {
            let x = hull.origin() as f32 - s;
            t.transform_point(Vec3::new(0.0, 0.0, -x)).y
        });
        landing.lowest = ends[0].min(ends[1]) - r;
        landing.deepest = landing.deepest.min(landing.lowest);
        if step + 1000 >= steps {
            let d = t.translation - start;
            landing.wander = landing.wander.max(Vec2::new(d.x, d.z).length());
            landing.speed = landing.speed.max(v.linear.length());
            // roll: about body x, Bevy-local −Z
            let roll_axis = t.rotation * Vec3::NEG_Z;
            landing.roll_rate = landing.roll_rate.max(v.angular.dot(roll_axis).abs());
        }
    }
    (landing, seabed_y)
}

#[test]
fn a_heavy_vehicle_lands_and_stays_on_the_seabed() {
    let (l, seabed_y) = land(3000);
    println!("seabed {seabed_y} m: {l:?}");
    assert!(
        (l.lowest - seabed_y).abs() < 0.01,
        "lies on the seabed: {l:?}"
    );
    assert!(l.deepest > seabed_y - 0.01, "never sinks into it: {l:?}");
    assert!(l.wander < 0.1, "stays where it landed: {l:?}");
    assert!(l.speed < 0.05, "no bouncing or sliding: {l:?}");
}

#[test]
fn a_vehicle_on_the_seabed_comes_to_a_stop() {
    let (l, _) = land(6000);
    println!("{l:?}");
    assert!(l.roll_rate < 0.01, "rocks in roll: {l:?}");
}
