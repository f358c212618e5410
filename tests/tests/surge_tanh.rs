//! Pure surge from rest through the whole Bevy + Rapier stack follows the closed form
//! u(t) = U tanh(t U |X_u|u|| / (m − X_u̇)), U = √(X_prop / |X_u|u||)
//! (../shared/reference/remus100_prestero.md, "Behaviour to expect").

mod common;

#[test]
fn surge_from_rest_follows_tanh() {
    let (worst, row) = common::surge_from_rest(25.0);
    let m = common::vehicle("remus100.ron", &[]).mass();
    let exact = common::surge_closed_form(m, 25.0, 10.0);
    let rel = ((row.nu[0] - exact) / exact).abs();
    println!(
        "u(10 s) = {} m/s, closed form {exact} m/s, relative error {rel:e} (worst over the run {worst:e})",
        row.nu[0]
    );
    assert!((row.t - 10.0).abs() < 1e-9);
    // the whole curve, every step from the first: the midpoint rule's error is of order
    // (dt/τ)² ≈ 10⁻⁶ here, Rapier's f32 velocity 6·10⁻⁸; measured 4.3·10⁻⁶ at worst
    assert!(worst < 1e-5, "worst relative error {worst:e} along the run");
    assert!(rel < 1e-5, "relative error {rel:e} at 10 s");
}
