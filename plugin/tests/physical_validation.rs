//! Validation that knows physics: numbers no vehicle can have are refused at load, naming the
//! file, the field and the line, and a file that claims neutral buoyancy is neutral.

use std::path::Path;

use bevy_hydrodynamics::files::{FileError, load_vehicle, vehicle_from_str};
use bevy_hydrodynamics::model::physical_limits::NEUTRAL_TOLERANCE;

const REMUS: &str = include_str!("../../assets/vehicles/remus100.ron");
const HYBRID: &str = include_str!("../../assets/vehicles/hybrid_auv.ron");
const PATH: &str = "test/vehicle.ron";

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle in text")]
        .matches('\n')
        .count()
        + 1
}

/// `text` with `from` replaced by `to` is refused with `field`, at the line of `to`.
fn refused(text: &str, from: &str, to: &str, field: &str) -> String {
    let edited = text.replacen(from, to, 1);
    assert_ne!(edited, text, "`{from}` is in the file");
    let err = vehicle_from_str(Path::new(PATH), &edited, &[]).expect_err(to);
    let FileError::Invalid { field: f, line, .. } = &err else {
        panic!("{to}: {err:?}")
    };
    assert_eq!(f, field, "{to}: {err}");
    assert_eq!(*line, Some(line_of(&edited, to)), "{to}: {err}");
    assert!(err.to_string().starts_with(PATH), "{err}");
    err.to_string()
}

#[test]
fn absurd_hull_dimensions_are_refused() {
    let hull = "hull: (length: 1.33, diameter: 0.191, origin_from_nose: 0.611)";
    for (to, field) in [
        (
            "hull: (length: 1e308, diameter: 0.191, origin_from_nose: 0.611)",
            "hull.length",
        ),
        (
            "hull: (length: 1.33, diameter: 2.0, origin_from_nose: 0.611)",
            "hull.diameter",
        ),
        (
            "hull: (length: 1.33, diameter: 0.191, origin_from_nose: NaN)",
            "hull.origin_from_nose",
        ),
        (
            "hull: (length: 1.33, diameter: 0.191, origin_from_nose: -5.0)",
            "hull.origin_from_nose",
        ),
        (
            "hull: (length: 1.33, diameter: 0.191, origin_from_nose: 1e6)",
            "hull.origin_from_nose",
        ),
    ] {
        refused(REMUS, hull, to, field);
    }
}

#[test]
fn absurd_mass_properties_are_refused() {
    for (from, to, field) in [
        ("mass: 30.479102956167175", "mass: 1e-46", "rigid_body.mass"),
        ("mass: 30.479102956167175", "mass: 1e308", "rigid_body.mass"),
        (
            "inertia: (0.177, 3.45, 3.45)",
            "inertia: (1e308, 3.45, 3.45)",
            "rigid_body.inertia[0]",
        ),
        (
            "buoyancy: (force: 306.0",
            "buoyancy: (force: 1e308",
            "buoyancy.force",
        ),
        (
            "r_g: (0.0, 0.0, 0.0196)",
            "r_g: (0.0, 0.0, 1e9)",
            "rigid_body.r_g",
        ),
        (
            "buoyancy: (force: 306.0, r_b: (0.0, 0.0, 0.0))",
            "buoyancy: (force: 306.0, r_b: (50.0, 0.0, 0.0))",
            "buoyancy.r_b",
        ),
    ] {
        refused(REMUS, from, to, field);
    }
}

#[test]
fn an_inertia_that_violates_the_triangle_inequality_is_refused() {
    let err = refused(
        REMUS,
        "inertia: (0.177, 3.45, 3.45)",
        "inertia: (0.1, 0.1, 5.0)",
        "rigid_body.inertia",
    );
    assert!(err.contains("triangle inequality"), "{err}");
}

#[test]
fn an_absurd_reference_density_is_refused() {
    refused(
        REMUS,
        "    hull: (length",
        "    reference_density: 1e308,\n    hull: (length",
        "reference_density",
    );
}

#[test]
fn an_impossible_tail_is_refused() {
    for tail in ["Ellipsoid(NaN)", "Ellipsoid(-0.3)", "Ellipsoid(30.0)"] {
        refused(
            HYBRID,
            "tail: Ellipsoid(0.30)",
            &format!("tail: {tail}"),
            "hydrodynamics.Geometry.hull.tail",
        );
    }
}

#[test]
fn a_file_that_claims_neutral_buoyancy_must_be_neutral() {
    // the buoyancy the hybrid AUV's file had: 605.55 N against W = 605.55168 N
    let err = refused(
        HYBRID,
        "force: 605.55168,",
        "force: 605.55,",
        "buoyancy.force",
    );
    assert!(err.contains("neutral"), "{err}");
}

/// Every shipped vehicle loads; every one whose text calls it neutral says `neutral: true`
/// (so that the load checks it), and is then neutral to the stated tolerance.
#[test]
fn every_shipped_vehicle_that_claims_neutrality_is_neutral() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles");
    let mut neutral = 0;
    for entry in std::fs::read_dir(&dir).expect("vehicles") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("text");
        let v = load_vehicle(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        let claims = text.to_lowercase().contains("neutral");
        assert_eq!(
            claims,
            v.spec.buoyancy.neutral,
            "{}: says neutral in its text but not `neutral: true` (or the reverse)",
            path.display()
        );
        if claims {
            neutral += 1;
            let (b, w) = (v.spec.buoyancy.force, v.mass() * 9.81);
            assert!(
                (b - w).abs() <= NEUTRAL_TOLERANCE * w,
                "{}: B {b} W {w}",
                path.display()
            );
        }
    }
    assert_eq!(neutral, 6, "the neutral vehicles shipped");
}

#[test]
fn invalid_utf8_names_its_line() {
    let dir = std::env::temp_dir().join(format!("hydro-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("v.ron");
    let mut bytes = REMUS.as_bytes().to_vec();
    let at = REMUS.find("mass: 30.479").expect("mass");
    bytes[at] = 0xff;
    std::fs::write(&path, &bytes).expect("write");
    let err = load_vehicle(&path, &[]).expect_err("not UTF-8");
    let FileError::Parse { line, column, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*line, line_of(REMUS, "mass: 30.479"), "{err}");
    assert_eq!(*column, 9, "{err}");
    assert!(err.to_string().contains("UTF-8"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A NaN written in the file is the file's own error, at its line, whatever override is
/// given beside it; an override the type refuses is named alone.
#[test]
fn errors_are_blamed_on_the_file_or_on_one_override() {
    let text = REMUS.replace("Yvv: -1310.0", "Yvv: NaN");
    let overrides = ["name=other".to_string(), "buoyancy.force=300".to_string()];
    let err = vehicle_from_str(Path::new(PATH), &text, &overrides).expect_err("NaN");
    let FileError::Invalid { field, line, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(field, "hydrodynamics.Coefficients.Yvv", "{err}");
    assert_eq!(*line, Some(line_of(&text, "Yvv: NaN")), "{err}");
    let overrides = [
        "name=other".to_string(),
        "rigid_body.mass=heavy".to_string(),
        "buoyancy.force=300".to_string(),
    ];
    let err = vehicle_from_str(Path::new(PATH), REMUS, &overrides).expect_err("a string mass");
    let FileError::Override { spec, message, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(spec, "rigid_body.mass=heavy", "{err}");
    assert!(message.contains("rigid_body.mass"), "{err}");
}

/// The claim is the file's: an override that changes B or m makes none, one that leaves them
/// keeps it, and a file that breaks it is refused whatever the overrides.
#[test]
fn the_neutral_claim_is_about_the_file() {
    let set = |o: &[&str]| o.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let v =
        vehicle_from_str(Path::new(PATH), HYBRID, &set(&["buoyancy.force=0"])).expect("a sweep");
    assert!(!v.spec.buoyancy.neutral);
    let v = vehicle_from_str(Path::new(PATH), HYBRID, &set(&["name=x"])).expect("loads");
    assert!(v.spec.buoyancy.neutral);
    let broken = HYBRID.replacen("force: 605.55168,", "force: 605.55,", 1);
    let err =
        vehicle_from_str(Path::new(PATH), &broken, &set(&["name=x"])).expect_err("not neutral");
    assert!(
        matches!(&err, FileError::Invalid { field, .. } if field == "buoyancy.force"),
        "{err}"
    );
}
