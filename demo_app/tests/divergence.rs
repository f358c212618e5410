//! A diverging simulation in the demo stops with a message naming the vehicle and the step, and
//! keeps what it recorded.

use std::path::Path;

use bevy::prelude::*;
use hydro_demo::simulation::{SimClock, SimStatus, Telemetry};
use hydro_demo::{StartPlan, headless_demo_app};

#[test]
fn a_divergence_pauses_and_names_the_vehicle_and_the_step() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron");
    let mut plan = StartPlan::from_vehicle(&file).expect("plan");
    // the vehicle starts at 1.5 m/s: a 1 m/s limit is crossed at the first step
    plan.settings.max_speed = 1.0;
    let mut app = headless_demo_app(plan);
    app.world_mut().resource_mut::<Telemetry>().keep_all = true;
    for _ in 0..2000 {
        app.update();
        if app.world().resource::<SimStatus>().diverged.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let message = app
        .world()
        .resource::<SimStatus>()
        .diverged
        .clone()
        .expect("the divergence is reported");
    // the start is already past the limit, so it is the first step, whatever the clock says
    assert_eq!(app.world().resource::<SimClock>().steps, 1);
    assert!(
        message.contains("REMUS 100"),
        "names the vehicle: {message}"
    );
    assert!(message.contains("step 1 "), "names the step: {message}");
    assert!(message.contains("speed"), "says why: {message}");
    assert!(
        app.world().resource::<Time<Virtual>>().is_paused(),
        "paused"
    );
    println!("{message}");
    let recorded = app.world().resource::<Telemetry>().all.len();
    assert!(recorded >= 1, "keeps what it recorded ({recorded} rows)");
}
