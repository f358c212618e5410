//! Bad vehicle files give errors that name the file, the field and the line; good ones load.

use std::path::Path;

use bevy_hydrodynamics::files::{FileError, vehicle_from_str};

const REMUS: &str = include_str!("../../assets/vehicles/remus100.ron");
const PATH: &str = "test/vehicle.ron";
const CYBERSEAL: &str = include_str!("../../assets/vehicles/cyberseal.ron");

fn load(text: &str) -> Result<bevy_hydrodynamics::model::VehicleModel, FileError> {
    vehicle_from_str(Path::new(PATH), text, &[])
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle in text")]
        .matches('\n')
        .count()
        + 1
}

#[test]
fn the_shipped_vehicles_load() {
    for f in ["remus100.ron", "remus100_seed.ron"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../assets/vehicles")
            .join(f);
        bevy_hydrodynamics::files::load_vehicle(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn malformed_ron_names_file_and_line() {
    let text = REMUS.replace("mass: 30.479102956167175,", "mass: 30.47,,");
    let err = load(&text).expect_err("malformed");
    let FileError::Parse { line, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*line, line_of(&text, "mass: 30.47,,"));
    assert!(
        err.to_string().starts_with(&format!("{PATH}:{line}:")),
        "{err}"
    );
}

#[test]
fn a_missing_field_is_named() {
    let text = REMUS.replace("inertia: (0.177, 3.45, 3.45),", "");
    let err = load(&text).expect_err("missing field").to_string();
    assert!(err.contains(PATH) && err.contains("inertia"), "{err}");
}

#[test]
fn a_negative_mass_is_rejected_with_field_and_line() {
    let text = REMUS.replace("mass: 30.479102956167175", "mass: -30.0");
    let err = load(&text).expect_err("negative mass");
    let FileError::Invalid { field, line, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(field, "rigid_body.mass");
    assert_eq!(*line, Some(line_of(&text, "mass: -30.0")));
    assert!(err.to_string().contains("must be positive"), "{err}");
}

#[test]
fn a_nan_coefficient_is_named() {
    let text = REMUS.replace("Zww: -131.0", "Zww: NaN");
    let err = load(&text).expect_err("NaN");
    let FileError::Invalid { field, line, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(field, "hydrodynamics.Coefficients.Zww");
    assert_eq!(*line, Some(line_of(&text, "Zww: NaN")));
}

const PHYSICAL: &str = include_str!("../../assets/vehicles/sphere.ron");

/// The sphere's file with row `i` of its added-mass matrix replaced by `row`.
fn with_added_mass_row(i: usize, row: &str) -> String {
    let start = PHYSICAL.find("added_mass: [").expect("added_mass");
    let old = PHYSICAL[start..]
        .lines()
        .nth(1 + i)
        .expect("row")
        .trim()
        .trim_end_matches(',');
    PHYSICAL.replacen(old, row, 1)
}

#[test]
fn a_physical_vehicle_loads() {
    let v = load(PHYSICAL).expect("valid");
    // ½ ρ V of a sphere of radius 0.1 m in sea water
    let half_rho_v = 0.5 * 1030.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.1f64.powi(3);
    assert!((v.m_a[(0, 0)] - half_rho_v).abs() < 1e-12 && v.m_a[(3, 3)] == 0.0);
}

#[test]
fn a_non_symmetric_added_mass_is_rejected() {
    let text = with_added_mass_row(1, "(0.0, 2.0, 0.0, 0.0, 0.0, 1.5)");
    let err = load(&text).expect_err("asymmetric");
    let FileError::Invalid { field, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(field, "hydrodynamics.Physical.added_mass[1][5]");
    assert!(err.to_string().contains("symmetric"), "{err}");
}

#[test]
fn a_non_positive_definite_mass_matrix_is_rejected() {
    // m = 4.3 kg: an added mass of −15 kg in surge leaves M with a negative entry
    let text = with_added_mass_row(0, "(-15.0, 0.0, 0.0, 0.0, 0.0, 0.0)");
    let err = load(&text).expect_err("not positive definite").to_string();
    assert!(
        err.contains("positive") && err.contains("added_mass"),
        "{err}"
    );
}

#[test]
fn negative_damping_is_rejected() {
    let text = PHYSICAL.replace(
        "linear_damping: (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)",
        "linear_damping: (1.0, 1.0, -2.0, 0.0, 0.0, 0.0)",
    );
    let err = load(&text).expect_err("negative damping");
    let FileError::Invalid { field, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(field, "hydrodynamics.Physical.linear_damping[2]");
}

#[test]
fn an_unknown_field_is_named() {
    let text = REMUS.replace(
        "r_g: (0.0, 0.0, 0.0196),",
        "r_g: (0.0, 0.0, 0.0196), r_q: (0.0, 0.0, 0.0),",
    );
    let err = load(&text).expect_err("unknown field").to_string();
    assert!(err.contains("r_q"), "{err}");
}

#[test]
fn overrides_change_fields_and_report_bad_paths() {
    let v = vehicle_from_str(
        Path::new(PATH),
        REMUS,
        &[
            "buoyancy.force=299".into(),
            "hydrodynamics.Coefficients.Xuu=-2.0".into(),
        ],
    )
    .expect("valid overrides");
    assert_eq!(v.spec.buoyancy.force, 299.0);
    let bevy_hydrodynamics::model::Hydrodynamics::Coefficients(c) = &v.spec.hydrodynamics else {
        unreachable!()
    };
    assert_eq!(c.Xuu, -2.0);
    let err = vehicle_from_str(Path::new(PATH), REMUS, &["buoyancy.forse=299".into()])
        .expect_err("bad path")
        .to_string();
    assert!(err.contains("forse") && err.contains(PATH), "{err}");
}

const GEOMETRY: &str = include_str!("../../assets/vehicles/remus100_geometry.ron");

#[test]
fn bad_geometry_is_named_with_field_and_line() {
    for (from, to, field) in [
        (
            "area: 0.00665",
            "area: -0.00665",
            "hydrodynamics.Geometry.fins.area",
        ),
        (
            "x_range: (-0.685, -0.611)",
            "x_range: (-0.611, -0.685)",
            "hydrodynamics.Geometry.fins.x_range",
        ),
        ("n: 2.0", "n: 0.0", "hydrodynamics.Geometry.hull.n"),
        (
            "water_density: 1030.0",
            "water_density: NaN",
            "hydrodynamics.Geometry.water_density",
        ),
    ] {
        let text = GEOMETRY.replace(from, to);
        assert_ne!(text, GEOMETRY, "{from} is in the file");
        let err = load(&text).expect_err("invalid geometry");
        let FileError::Invalid { field: f, line, .. } = &err else {
            panic!("{err:?}")
        };
        assert_eq!(f, field);
        assert_eq!(*line, Some(line_of(&text, to)), "{err}");
    }
}

const ROV: &str = include_str!("../../assets/vehicles/rrc_rov.ron");
const HYBRID: &str = include_str!("../../assets/vehicles/hybrid_auv.ron");

/// Replaces the `nth` occurrence (from 0) of `from` in `text`; the new text and the line of
/// the edit.
fn replace_nth(text: &str, from: &str, to: &str, nth: usize) -> (String, usize) {
    let at = text.match_indices(from).nth(nth).expect("occurrence").0;
    let line = text[..at].matches('\n').count() + 1;
    (
        format!("{}{to}{}", &text[..at], &text[at + from.len()..]),
        line,
    )
}

#[test]
fn bad_actuators_are_named_with_field_and_line() {
    for (base, from, nth, to, field, says) in [
        // a zero-length direction on the third thruster
        (
            ROV,
            "direction: (0.0, 0.0, 1.0)",
            0,
            "direction: (0.0, 0.0, 0.0)",
            "actuators[2].Thruster.direction",
            "zero length",
        ),
        // a thruster 10 m off a 1 m vehicle
        (
            ROV,
            "position: (0.0, 0.35, 0.0)",
            0,
            "position: (0.0, 10.0, 0.0)",
            "actuators[1].Thruster.position",
            "not on this vehicle",
        ),
        // limits in the wrong order
        (
            ROV,
            "speed_range: (-50.0, 50.0)",
            3,
            "speed_range: (50.0, -50.0)",
            "actuators[3].Thruster.speed_range",
            "wrong order",
        ),
        (
            HYBRID,
            "range: (-0.5236, 0.5236)",
            1,
            "range: (0.5236, -0.5236)",
            "actuators[2].ControlSurface.range",
            "wrong order",
        ),
        // a ballast larger than the hull (0.0602 m³)
        (
            HYBRID,
            "volume_range: (0.0, 0.0008)",
            0,
            "volume_range: (0.0, 0.08)",
            "actuators[3].Ballast.volume_range",
            "larger than the hull",
        ),
        // a moving mass that would leave the hull
        (
            HYBRID,
            "range: (-0.25, 0.25)",
            0,
            "range: (-2.5, 0.25)",
            "actuators[4].MovingMass.range",
            "outside the hull",
        ),
        // a negative thrust coefficient
        (
            ROV,
            "thrust_coefficient: 0.4",
            0,
            "thrust_coefficient: -0.4",
            "actuators[0].Thruster.thrust_coefficient",
            "positive",
        ),
        // an allocation asked for a DOF no thruster reaches
        (
            ROV,
            "dofs: [Surge, Heave, Yaw]",
            0,
            "dofs: [Surge, Sway, Yaw]",
            "allocation.dofs[1]",
            "no thruster acts",
        ),
        // an oscillating fin's table whose frequencies go back
        (
            CYBERSEAL,
            "(3.0, 0.1125, 0.1125)",
            0,
            "(1.5, 0.1125, 0.1125)",
            "actuators[0].OscillatingFin.thrust_table[3]",
            "must increase",
        ),
        // a negative oscillation amplitude
        (
            CYBERSEAL,
            "(2.0, 0.05, 0.05)",
            1,
            "(2.0, 0.05, -0.05)",
            "actuators[1].OscillatingFin.thrust_table[2]",
            "cannot be negative",
        ),
        // a tail fin moved forward, its blade then wholly inside the hull
        (
            CYBERSEAL,
            "position: (-0.11, -0.015, 0.0)",
            0,
            "position: (-0.05, -0.015, 0.0)",
            "actuators[0].OscillatingFin.position",
            "inside the hull",
        ),
        // a frequency range the table does not cover
        (
            CYBERSEAL,
            "frequency_range: (0.0, 4.0)",
            2,
            "frequency_range: (0.0, 6.0)",
            "actuators[2].OscillatingFin.frequency_range",
            "beyond the thrust table",
        ),
        // an inclination axis along the thrust
        (
            CYBERSEAL,
            "inclination_axis: (0.0, 1.0, 0.0)",
            1,
            "inclination_axis: (1.0, 1.0, 0.0)",
            "actuators[3].OscillatingFin.inclination_axis",
            "not perpendicular",
        ),
        // two actuators of the same name
        (
            ROV,
            "name: \"lateral_starboard\"",
            0,
            "name: \"lateral_port\"",
            "actuators[1].name",
            "two actuators",
        ),
    ] {
        let (text, expected) = replace_nth(base, from, to, nth);
        let err = load(&text).expect_err("invalid actuator");
        let FileError::Invalid {
            field: f,
            line,
            message,
            ..
        } = &err
        else {
            panic!("{err:?}")
        };
        assert_eq!(f, field, "{err}");
        assert!(message.contains(says), "{err}");
        if field.starts_with("actuators") {
            assert_eq!(*line, Some(expected), "{err}");
        }
        assert!(err.to_string().starts_with(PATH), "{err}");
    }
}

#[test]
fn an_unknown_actuator_kind_names_its_line() {
    let text = ROV.replace(
        "        Thruster(\n            name: \"vertical_fore\"",
        "        Propeller(\n            name: \"vertical_fore\"",
    );
    let err = load(&text).expect_err("unknown kind");
    let FileError::Parse { line, message, .. } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(*line, line_of(&text, "Propeller("), "{err}");
    assert!(
        message.contains("Propeller") && message.contains("Thruster"),
        "{err}"
    );
}
