//! Pure surge from rest through the whole Bevy + Rapier stack follows the closed form
//! u(t) = U tanh(t U |X_u|u|| / (m − X_u̇)), U = √(X_prop / |X_u|u||)
//! (../shared/reference/remus100_prestero.md, "Behaviour to expect").

mod common;

use hydro_headless::run::Simulation;

#[test]
fn surge_from_rest_follows_tanh() {
    // W = B, z_g = 0, K_prop = 0: nothing but surge is excited
    let v = common::vehicle(
        "remus100.ron",
        &[
            "buoyancy.force=299.0",
            "rigid_body.r_g=[0,0,0]",
            "actuators[0].Thruster.torque_coefficient=0",
        ],
    );
    let m = v.mass();
    let (xuu, xud, xprop): (f64, f64, f64) = (-1.62, -0.93, 3.86);
    let inputs = vec![common::commands(
        0.0,
        &[("rudder", 0.0), ("stern_plane", 0.0), ("propeller", 25.0)],
    )];
    let mut sim = Simulation::new(common::custom(
        v,
        common::at([0.0, 0.0, 50.0], [0.0; 6]),
        inputs,
        10.0,
        0.01,
    ));
    let u_big = (xprop / xuu.abs()).sqrt();
    let mut worst: f64 = 0.0;
    while sim.step < 1000 {
        assert!(sim.step().is_none());
        let row = sim.row();
        let exact = u_big * (row.t * u_big * xuu.abs() / (m - xud)).tanh();
        worst = worst.max(((row.nu[0] - exact) / exact).abs());
        for i in 1..6 {
            assert!(
                row.nu[i].abs() < 1e-9,
                "ν[{i}] = {} in pure surge",
                row.nu[i]
            );
        }
    }
    let row = sim.row();
    let exact = u_big * (10.0 * u_big * xuu.abs() / (m - xud)).tanh();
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
