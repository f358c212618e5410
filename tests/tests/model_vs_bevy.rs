//! The Bevy + Rapier path against the same equations integrated by the model alone (no Bevy,
//! same dt): REMUS with a 10° rudder for 120 s. The plugin integrates the state itself and hands
//! Rapier only the pose to find contacts at, so in free flight the two agree to the bit.

mod common;

#[test]
fn remus_turn_matches_the_model_alone() {
    let (worst, distance) = common::bevy_against_model("remus_turn_10.ron", &[]);
    println!(
        "distance run {distance:.3} m, largest position difference {worst:.3e} m ({:.2e} of the distance)",
        worst / distance
    );
    assert!(distance > 50.0, "the vehicle really moved: {distance} m");
    assert_eq!(
        worst, 0.0,
        "position difference {worst} m over {distance} m"
    );
}
