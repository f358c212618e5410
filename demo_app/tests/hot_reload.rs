//! Vehicle files in the demo: an invalid edit is reported (file, field, line) and the last good
//! vehicle flies on; a valid edit is picked up without a restart; a bad file at start does not
//! crash the demo.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;
use hydro_demo::simulation::{DemoVehicle, SimClock};
use hydro_demo::vehicle_files::CurrentVehicle;
use hydro_demo::{StartPlan, headless_demo_app};

fn vehicles_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles")
}

/// Writes `text` to `file` as an editor saving it would, all at once: to a temporary file
/// beside it, then renamed over it, so the watcher never sees half a file.
fn save(file: &Path, text: &str) {
    let tmp = file.with_extension("saving");
    std::fs::write(&tmp, text).expect("write the vehicle");
    std::fs::rename(&tmp, file).expect("rename over the vehicle");
}

/// A fresh folder under the target directory with `text` as `name`.
fn scratch(test: &str, name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hot_reload_{test}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let file = dir.join(name);
    save(&file, text);
    file
}

/// Updates until `done` holds, or panics after `seconds` of wall-clock time (the file watcher
/// reports changes after ≈ 0.3 s).
fn update_until(app: &mut App, seconds: f64, what: &str, mut done: impl FnMut(&mut World) -> bool) {
    let start = Instant::now();
    loop {
        app.update();
        if done(app.world_mut()) {
            return;
        }
        assert!(
            start.elapsed().as_secs_f64() < seconds,
            "timed out waiting for: {what}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn vehicle(world: &mut World) -> Option<(Entity, Vec3, f64, u64)> {
    world
        .query::<(Entity, &Transform, &HydroBody, &DemoVehicle)>()
        .iter(world)
        .next()
        .map(|(e, t, b, d)| (e, t.translation, b.model.spec.rigid_body.mass, d.generation))
}

/// The error the HUD shows.
fn error_of(app: &App) -> String {
    let current = app.world().resource::<CurrentVehicle>();
    current.error.clone().expect("an error is shown")
}

#[test]
fn an_invalid_edit_keeps_the_last_good_vehicle_and_a_valid_one_reloads() {
    let good = std::fs::read_to_string(vehicles_dir().join("remus100.ron")).expect("remus file");
    let file = scratch("edit", "remus100.ron", &good);
    let plan = StartPlan::from_vehicle(&file).expect("plan");
    let start = plan.initial.position;
    let mut app = headless_demo_app(plan);
    update_until(&mut app, 20.0, "the vehicle", |w| vehicle(w).is_some());
    let (_, _, mass, generation) = vehicle(app.world_mut()).expect("vehicle");
    assert_eq!(mass, 30.479102956167175);
    for _ in 0..200 {
        app.update();
    }

    // a negative mass: rejected with the file, the field and its line
    let bad = good.replacen("mass: 30.479102956167175", "mass: -30.479102956167175", 1);
    assert_ne!(bad, good, "the edit applies");
    save(&file, &bad);
    update_until(&mut app, 20.0, "the error", |w| {
        w.resource::<CurrentVehicle>().error.is_some()
    });
    let error = error_of(&app);
    assert!(error.contains("remus100.ron"), "names the file: {error}");
    assert!(
        error.contains("rigid_body.mass"),
        "names the field: {error}"
    );
    let line = bad
        .lines()
        .position(|l| l.contains("mass: -30.479102956167175"))
        .expect("line")
        + 1;
    assert!(
        error.contains(&format!(":{line}:")),
        "gives line {line}: {error}"
    );
    for _ in 0..100 {
        app.update();
    }
    let (_, _, mass, same) = vehicle(app.world_mut()).expect("still flying");
    assert_eq!(
        (mass, same),
        (30.479102956167175, generation),
        "the last good vehicle flies on"
    );

    // malformed RON: reported with its position, still no crash
    save(&file, "Vehicle(name: \"x\", rigid_body: (mass: 1.0,");
    update_until(&mut app, 20.0, "the syntax error", |w| {
        w.resource::<CurrentVehicle>()
            .error
            .as_ref()
            .is_some_and(|e| e.contains(":1:"))
    });
    assert!(vehicle(app.world_mut()).is_some());

    // a valid edit: the new mass, carrying on from where the vehicle was
    let steps_before = app.world().resource::<SimClock>().steps;
    let heavier = good.replacen("mass: 30.479102956167175", "mass: 31.0", 1);
    save(&file, &heavier);
    update_until(&mut app, 20.0, "the reload", |w| {
        vehicle(w).is_some_and(|v| v.3 > generation)
    });
    let (_, position, mass, _) = vehicle(app.world_mut()).expect("vehicle");
    assert_eq!(mass, 31.0);
    assert!(app.world().resource::<CurrentVehicle>().error.is_none());
    assert!(
        app.world().resource::<SimClock>().steps >= steps_before,
        "the clock carries on"
    );
    // 1.5 m/s for ≥ 3 s: well away from the start, not put back there
    let from_start =
        (position - Vec3::new(start.y as f32, -start.z as f32, -start.x as f32)).length();
    assert!(
        from_start > 3.0,
        "carried on from its pose, {from_start} m from the start"
    );
}

#[test]
fn a_bad_file_at_start_shows_the_error_and_flies_nothing() {
    let file = scratch(
        "start",
        "broken.ron",
        "Vehicle(name: \"broken\", rigid_body: (mass: 0.0))",
    );
    let plan = StartPlan::from_vehicle(&file).expect("plan");
    let mut app = headless_demo_app(plan);
    update_until(&mut app, 20.0, "the error", |w| {
        w.resource::<CurrentVehicle>().error.is_some()
    });
    for _ in 0..50 {
        app.update();
    }
    assert!(vehicle(app.world_mut()).is_none());
    let error = error_of(&app);
    assert!(error.contains("broken.ron"), "{error}");
}

#[test]
fn a_missing_vehicle_file_is_a_start_error() {
    let error = StartPlan::from_vehicle(Path::new("no/such/vehicle.ron")).expect_err("missing");
    assert!(error.to_string().contains("no/such/vehicle.ron"), "{error}");
    let error = StartPlan::from_scenario(Path::new("no/such/scenario.ron")).expect_err("missing");
    assert!(
        error.to_string().contains("no/such/scenario.ron"),
        "{error}"
    );
}
