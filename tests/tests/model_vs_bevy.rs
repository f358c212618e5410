//! The Bevy + Rapier path against the same equations integrated by the model alone (no Bevy,
//! same dt, Rapier's substeps): REMUS with a 10° rudder for 120 s.

mod common;

#[test]
fn remus_turn_matches_the_model_alone() {
    let (worst, distance) = common::bevy_against_model("remus_turn_10.ron", &[]);
    println!(
        "distance run {distance:.3} m, largest position difference {worst:.3e} m ({:.2e} of the distance)",
        worst / distance
    );
    assert!(distance > 50.0, "the vehicle really moved: {distance} m");
    assert!(
        worst <= 1e-3 * distance,
        "position difference {worst} m over {distance} m"
    );
}
