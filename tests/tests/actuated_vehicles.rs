//! The seed runs that need actuators: the hybrid AUV in thrust and glider mode (seeds 002/004),
//! the RRC ROV and the X4-AUV (seed 003), each checked for what its document says, or for the
//! closed form its physics gives.

mod common;

use hydro_scenario::record::Row;

/// Mean of `f` over the rows with `from <= t <= to`.
fn mean(rows: &[Row], from: f64, to: f64, f: impl Fn(&Row) -> f64) -> f64 {
    let sel: Vec<f64> = rows
        .iter()
        .filter(|r| r.t >= from && r.t <= to)
        .map(f)
        .collect();
    sel.iter().sum::<f64>() / sel.len() as f64
}

/// Rate of change of `f` between the rows nearest `from` and `to`.
fn rate(rows: &[Row], from: f64, to: f64, f: impl Fn(&Row) -> f64) -> f64 {
    let at = |t: f64| {
        rows.iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .expect("rows")
    };
    let (a, b) = (at(from), at(to));
    (f(b) - f(a)) / (b.t - a.t)
}

/// Time at which the heading has changed by `angle` \[rad\] (unwrapped), if it does.
fn time_to_turn(rows: &[Row], angle: f64) -> Option<f64> {
    let mut total = 0.0;
    for w in rows.windows(2) {
        let mut d = w[1].eta[5] - w[0].eta[5];
        d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        total += d;
        if total.abs() >= angle {
            return Some(w[1].t);
        }
    }
    None
}

#[test]
fn hybrid_thrust_mode_straight_turns_dives_and_helix() {
    let (straight, s) = common::run_rows("hybrid_straight.ron", &[]);
    assert!(s.turning_diameter.is_none() && s.steady_yaw_rate.abs() < 1e-6);
    assert!(
        mean(&straight, 60.0, 120.0, |r| r.nu[0]) > 0.9,
        "it cruises"
    );
    // seed 002 case 3: the larger δr, the faster it turns away (and the tighter the circle)
    let turns: Vec<_> = [10, 20, 30]
        .iter()
        .map(|d| common::run_rows(&format!("hybrid_turn_{d}.ron"), &[]))
        .collect();
    let quarter: Vec<f64> = turns
        .iter()
        .map(|(rows, _)| time_to_turn(rows, std::f64::consts::FRAC_PI_2).expect("turns 90°"))
        .collect();
    let diameters: Vec<f64> = turns
        .iter()
        .map(|(_, s)| s.turning_diameter.expect("circles"))
        .collect();
    println!("hybrid turns 10/20/30°: 90° after {quarter:?} s, diameters {diameters:?} m");
    assert!(
        quarter[0] > quarter[1] && quarter[1] > quarter[2],
        "{quarter:?}"
    );
    assert!(
        diameters[0] > diameters[1] && diameters[1] > diameters[2],
        "{diameters:?}"
    );
    for (_, s) in &turns {
        assert!(s.steady_yaw_rate < 0.0, "δr > 0 turns to port");
    }
    // seed 002 case 2: the larger δs, the larger the depth excursion (see the README: not
    // beyond 20°)
    let dives: Vec<_> = [10, 20, 30]
        .iter()
        .map(|d| common::run_rows(&format!("hybrid_dive_{d}.ron"), &[]).1)
        .collect();
    let excursion: Vec<f64> = dives.iter().map(|s| s.max_depth_excursion).collect();
    let pitch: Vec<f64> = dives.iter().map(|s| s.max_abs_pitch_deg).collect();
    println!("hybrid dives 10/20/30°: depth excursion {excursion:?} m, max pitch {pitch:?}°");
    assert!(
        excursion[0] > 4.0 * s.max_depth_excursion.max(0.5),
        "dives: {excursion:?}"
    );
    assert!(excursion[1] > excursion[0], "{excursion:?}");
    assert!(pitch[0] < pitch[1] && pitch[1] < pitch[2], "{pitch:?}");
    // seed 002 case 4: the helix sinks steadily while it circles
    let (helix, s) = common::run_rows("hybrid_helix.ron", &[]);
    let (early, late) = (
        rate(&helix, 60.0, 120.0, |r| r.eta[2]),
        rate(&helix, 120.0, 180.0, |r| r.eta[2]),
    );
    println!(
        "hybrid helix: sinks {early:.4} then {late:.4} m/s, diameter {:?}",
        s.turning_diameter
    );
    assert!(s.turning_diameter.is_some());
    assert!(
        early > 0.01 && (late - early).abs() < 0.1 * early,
        "{early} vs {late}"
    );
}

#[test]
fn hybrid_glider_zig_zags_on_its_pump() {
    let (rows, _) = common::run_rows("hybrid_glider_zigzag.ron", &[]);
    let model = common::scenario("hybrid_glider_zigzag.ron", &[]).vehicle;
    let volume = common::column(&model, &rows, "ballast.volume");
    let mut angles = Vec::new();
    for leg in 0..6 {
        let (a, b) = (leg as f64 * 100.0 + 50.0, leg as f64 * 100.0 + 100.0);
        let dz = rate(&rows, a, b, |r| r.eta[2]);
        let dx = rate(&rows, a, b, |r| r.eta[0]);
        let gamma = dz.atan2(dx).to_degrees();
        println!(
            "leg {leg}: glide angle {gamma:+.2}°, speed {:.4} m/s",
            dz.hypot(dx)
        );
        // even legs: tank full, heavy, glides down; odd legs: empty, light, glides up
        assert_eq!(dz > 0.0, leg % 2 == 0, "leg {leg}: dz/dt = {dz}");
        assert!(dx > 0.1, "leg {leg} glides forward: {dx} m/s");
        angles.push(gamma.abs());
        let v = volume[rows.iter().position(|r| r.t >= b - 1.0).expect("row")];
        assert_eq!(v, if leg % 2 == 0 { 0.0008 } else { 0.0 });
    }
    // once the first leg's transient is over, every leg glides at the same angle
    for g in &angles[2..] {
        assert!((g - angles[1]).abs() < 0.5, "{angles:?}");
    }
}

#[test]
fn hybrid_glider_helices_descend_and_ascend() {
    let (down, _) = common::run_rows("hybrid_glider_helix_descent.ron", &[]);
    let (up, _) = common::run_rows("hybrid_glider_helix_ascent.ron", &[]);
    for (rows, sign) in [(&down, 1.0), (&up, -1.0)] {
        let dz = rate(rows, 200.0, 400.0, |r| r.eta[2]);
        let yaw = mean(rows, 200.0, 400.0, |r| r.nu[5]);
        println!("glider helix: dz/dt {dz:.4} m/s, yaw rate {yaw:.4} rad/s");
        assert!(sign * dz > 0.05, "{dz}");
        assert!(yaw < -0.02, "δr > 0 circles to port: {yaw}");
    }
}

#[test]
fn rov_surges_and_heaves_at_the_speed_its_damping_allows() {
    let model = common::vehicle("rrc_rov.ron", &[]);
    let t = model.actuators.actuators[0]
        .as_thruster()
        .expect("thruster")
        .thrust(30.0, 0.0, 1030.0);
    let (rows, _) = common::run_rows("rov_surge.ron", &[]);
    let u = rows.last().expect("rows").nu[0];
    let expected = (2.0 * t / 424.0).sqrt(); // 2 T = X_u|u| u²
    assert!(
        (u - expected).abs() < 1e-4 * expected,
        "u = {u}, √(2T/424) = {expected}"
    );
    let (rows, _) = common::run_rows("rov_heave.ron", &[]);
    let w = rows.last().expect("rows").nu[2];
    let expected = (2.0 * t / 735.0).sqrt();
    assert!(
        (w - expected).abs() < 1e-4 * expected,
        "w = {w}, √(2T/735) = {expected}"
    );
    let thrust = common::column(&model, &rows, "vertical_fore.thrust");
    assert!((thrust.last().expect("rows") - t).abs() < 1e-9);
}

#[test]
fn rov_turns_on_the_spot_through_the_allocation() {
    let (rows, s) = common::run_rows("rov_yaw.ron", &[]);
    let r = rows.last().expect("rows").nu[5];
    // N = N_r|r| r²
    let expected = (10.0f64 / 62.3).sqrt();
    assert!(
        (r - expected).abs() < 2e-3 * expected,
        "r = {r}, √(N/62.3) = {expected}"
    );
    let drift = rows
        .iter()
        .map(|r| r.eta[0].hypot(r.eta[1]))
        .fold(0.0, f64::max);
    assert!(drift < 0.05, "stays on the spot: {drift} m");
    assert!(
        s.turning_diameter.is_none(),
        "no circle: {:?}",
        s.turning_diameter
    );
    // the allocation ran the laterals against each other; the port one astern is weaker
    // (K_T 0.3 against 0.4), so it turns faster to give the same thrust
    let model = common::vehicle("rrc_rov.ron", &[]);
    let port = common::column(&model, &rows, "lateral_port.n");
    let star = common::column(&model, &rows, "lateral_starboard.n");
    let (p, q) = (port.last().expect("rows"), star.last().expect("rows"));
    assert!(*p > 0.0 && *q < 0.0 && (q.abs() / p - (0.4f64 / 0.3).sqrt()).abs() < 1e-9);
}

/// Times at which `y` crosses zero.
fn crossings(rows: &[Row], y: impl Fn(&Row) -> f64) -> Vec<f64> {
    rows.windows(2)
        .filter(|w| (y(&w[0]) > 0.0) != (y(&w[1]) > 0.0))
        .map(|w| w[0].t + (w[1].t - w[0].t) * y(&w[0]) / (y(&w[0]) - y(&w[1])))
        .collect()
}

#[test]
fn rov_rights_itself_with_the_period_of_its_metacentric_height() {
    let (rows, _) = common::run_rows("rov_roll_pitch_decay.ron", &[]);
    let model = common::vehicle("rrc_rov.ron", &[]);
    let bg = -model.spec.buoyancy.r_b[2];
    let w = model.mass() * 9.81;
    for (axis, k) in [("roll", 3), ("pitch", 4)] {
        let inertia = model.spec.rigid_body.inertia[k - 3] + model.m_a[(k, k)];
        // small oscillations: (I + A) φ̈ = −W BG φ (the damping is quadratic: it fades)
        let predicted = std::f64::consts::TAU * (inertia / (w * bg)).sqrt();
        let c = crossings(&rows, |r| r.eta[k]);
        assert!(c.len() > 20, "{axis}: it oscillates");
        // two zero crossings a period; the last ones, at the smallest amplitude
        let late = c[c.len() - 1] - c[c.len() - 3];
        println!("{axis}: period {late:.4} s, predicted {predicted:.4} s");
        assert!(
            (late - predicted).abs() < 2e-3 * predicted,
            "{axis}: {late} vs {predicted}"
        );
        // and it decays
        let first = rows
            .iter()
            .take(300)
            .map(|r| r.eta[k].abs())
            .fold(0.0, f64::max);
        let last = rows
            .iter()
            .rev()
            .take(300)
            .map(|r| r.eta[k].abs())
            .fold(0.0, f64::max);
        assert!(last < 0.25 * first, "{axis}: {first} → {last}");
    }
}

#[test]
fn x4_runs_straight_turns_on_the_spot_and_manoeuvres() {
    let model = common::vehicle("x4_auv_sphere.ron", &[]);
    let t = model.actuators.actuators[0]
        .as_thruster()
        .expect("thruster")
        .thrust(30.0, 0.0, 1030.0);
    let (rows, s) = common::run_rows("x4_sphere_straight.ron", &[]);
    let u = rows.last().expect("rows").nu[0];
    let x_uu = 0.5 * 1030.0 * 0.47 * std::f64::consts::PI * 0.15 * 0.15;
    let expected = (4.0 * t / x_uu).sqrt();
    assert!(
        (u - expected).abs() < 1e-3 * expected,
        "u = {u} vs {expected}"
    );
    assert!(s.steady_yaw_rate.abs() < 1e-9 && rows.last().expect("rows").eta[1].abs() < 1e-6);
    for hull in ["sphere", "ellipsoid"] {
        let (rows, s) = common::run_rows(&format!("x4_{hull}_turn_on_the_spot.ron"), &[]);
        let drift = rows
            .iter()
            .map(|r| r.eta[0].hypot(r.eta[1]))
            .fold(0.0, f64::max);
        println!(
            "x4 {hull}: yaw rate {:.4} rad/s, drift {drift:.2e} m",
            s.steady_yaw_rate
        );
        assert!(s.steady_yaw_rate > 0.3 && drift < 1e-3, "{hull}");
    }
    let (rows, _) = common::run_rows("x4_sphere_manoeuvre.ron", &[]);
    let straight = rows.iter().find(|r| r.t >= 10.0).expect("row");
    assert!(
        straight.eta[5].abs() < 1e-9 && straight.eta[0] > 1.0,
        "straight first"
    );
    let turning = mean(&rows, 20.0, 40.0, |r| r.nu[5]);
    assert!(turning > 0.1, "then turns to starboard: {turning}");
    // a nose-up pitch moment (M > 0) pitches it up and makes it climb out of the turn's
    // descent (the yawing pair's unequal reaction torques roll it)
    let (before, after) = (
        (
            mean(&rows, 20.0, 40.0, |r| r.eta[4]),
            rate(&rows, 20.0, 40.0, |r| r.eta[2]),
        ),
        (
            mean(&rows, 45.0, 60.0, |r| r.eta[4]),
            rate(&rows, 45.0, 60.0, |r| r.eta[2]),
        ),
    );
    println!(
        "x4 manoeuvre: pitch {:.4} → {:.4} rad, dz/dt {:.4} → {:.4} m/s",
        before.0, after.0, before.1, after.1
    );
    assert!(after.0 > before.0 + 0.05, "pitches up");
    assert!(after.1 < -0.01 && after.1 < before.1, "climbs");
}

#[test]
fn x4_ellipsoid_is_directionally_unstable_without_control() {
    // the Munk moment (Y_v̇ − X_u̇) u v turns a spheroid broadside to the flow; the sphere
    // has none (Fossen 2011 §6.4): open-loop, the sphere runs straight, the ellipsoid veers
    let start = ["initial.velocity=[0.5,0.01,0,0,0,0]"];
    let sphere = common::run_rows("x4_sphere_straight.ron", &start).0;
    let ellipsoid = common::run_rows("x4_ellipsoid_straight.ron", &start).0;
    let heading = |rows: &[Row]| rows.last().expect("rows").eta[5].abs();
    println!(
        "heading after 30 s: sphere {:.2e}, ellipsoid {:.3} rad",
        heading(&sphere),
        heading(&ellipsoid)
    );
    // (the sphere's heading moves only through the roll its CG offset couples in)
    assert!(heading(&sphere) < 1e-3);
    assert!(heading(&ellipsoid) > 0.5);
}

/// Seed 003 VII: the modified X4-AUV's ellipsoid body was made "to reduce the drag forces
/// against a stream". Checked two ways on the shipped hulls: pushed by the same four thrusters
/// at 30 rev/s straight ahead for 30 s, the ellipsoid is the faster (1.43 m/s and still
/// gaining, against the sphere's terminal 1.06 m/s), and at the same surge speed through the
/// water its drag (the damping effect's surge force) is the lower.
#[test]
fn x4_ellipsoid_has_less_drag_than_the_sphere_as_seed_003_says() {
    let last_u = |file: &str| common::run_rows(file, &[]).0.last().expect("rows").nu[0];
    let (u_s, u_e) = (
        last_u("x4_sphere_straight.ron"),
        last_u("x4_ellipsoid_straight.ron"),
    );
    println!("surge speed after 30 s at 30 rev/s: sphere {u_s:.4} m/s, ellipsoid {u_e:.4} m/s");
    assert!(u_e > 1.2 * u_s, "ellipsoid {u_e} against sphere {u_s}");
    // the drag of each at 1 m/s, from the surge damping of its file (X_u, X_u|u|)
    let drag = |file: &str| {
        use bevy_hydrodynamics::model::{EffectContext, all_effects};
        let v = common::vehicle(file, &[]);
        let env = bevy_hydrodynamics::model::Environment::default();
        let nu = nalgebra::Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let actuators = v.actuators.initial_state();
        let dynamics = bevy_hydrodynamics::model::dynamics::Dynamics {
            vehicle: &v,
            effects: &[],
            actuation: bevy_hydrodynamics::model::dynamics::Actuation::new(
                &v,
                &actuators.acting,
                &env,
            ),
            environment: &env,
            tau_external: nalgebra::Vector6::zeros(),
        };
        let state = bevy_hydrodynamics::model::VehicleState::new(
            nalgebra::Vector3::new(0.0, 0.0, 10.0),
            bevy_hydrodynamics::model::math::rzyx(0.0, 0.0, 0.0),
            nu,
        )
        .body();
        let submersion = v
            .slices
            .submersion(&state.attitude, state.depth, env.surface);
        let ctx: EffectContext = dynamics.context(&state, &nu, &submersion);
        let effects = all_effects();
        let damping: Vec<_> = effects
            .iter()
            .filter(|e| e.name().contains("damping"))
            .collect();
        assert!(!damping.is_empty(), "a damping effect");
        -damping.iter().map(|e| e.tau(&ctx)[0]).sum::<f64>()
    };
    let (d_s, d_e) = (drag("x4_auv_sphere.ron"), drag("x4_auv_ellipsoid.ron"));
    println!("surge drag at 1 m/s: sphere {d_s:.3} N, ellipsoid {d_e:.3} N");
    assert!(d_e < d_s, "ellipsoid {d_e} N against sphere {d_s} N");
}
