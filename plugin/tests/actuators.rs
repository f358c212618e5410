//! The actuator kinds alone (pure model): each one's law, its dynamics, its limits, and the
//! allocation, against closed forms and a second method.

use std::path::Path;

use bevy_hydrodynamics::files::vehicle_from_str;
use bevy_hydrodynamics::model::actuators::{
    ActuatorContext, AllocationSpec, Allocator, Dof, Response,
};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{Environment, VehicleModel};
use nalgebra::{DMatrix, DVector, Vector6};
use proptest::prelude::*;

fn load(file: &str) -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/vehicles")
        .join(file);
    let text = std::fs::read_to_string(&path).expect("vehicle file");
    vehicle_from_str(&path, &text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn ctx<'a>(
    nu_r: &'a Vector6<f64>,
    env: &'a Environment,
    q: &'a nalgebra::UnitQuaternion<f64>,
) -> ActuatorContext<'a> {
    ActuatorContext {
        attitude: q,
        nu_r,
        environment: env,
        submerged: 1.0,
        depth: 50.0,
    }
}

#[test]
fn remus_propeller_gives_prestero_thrust_and_torque_at_1500_rpm() {
    let v = load("remus100.ron");
    let t = v.actuators.actuators[0].as_thruster().expect("a thruster");
    let rho = 1030.0;
    // Prestero Table C.9: X_prop = 3.86 N, K_prop = −0.543 N·m at 1500 rpm
    assert!((t.thrust(25.0, 0.0, rho) - 3.86).abs() < 1e-12);
    assert!((t.torque(25.0, rho) + 0.543).abs() < 1e-12);
    // quadratic in n: half the speed, a quarter of the thrust; reversing reverses it
    assert!((t.thrust(12.5, 0.0, rho) - 3.86 / 4.0).abs() < 1e-12);
    assert!((t.thrust(-25.0, 0.0, rho) + 3.86).abs() < 1e-12);
    assert!((t.torque(-25.0, rho) - 0.543).abs() < 1e-12);
    // and proportional to the water's density
    assert!((t.thrust(25.0, 0.0, 1000.0) - 3.86 * 1000.0 / 1030.0).abs() < 1e-12);
}

#[test]
fn rov_thrusters_are_weaker_astern_and_their_torque_reacts_about_the_axis() {
    let v = load("rrc_rov.ron");
    let env = Environment::default();
    let (q, nu) = (rzyx(0.0, 0.0, 0.0), Vector6::zeros());
    let port = &v.actuators.actuators[0];
    let t = port.as_thruster().expect("thruster");
    let ahead = port.tau(&[30.0], &ctx(&nu, &env, &q));
    let astern = port.tau(&[-30.0], &ctx(&nu, &env, &q));
    // T = K_T ρ D⁴ n|n|: 0.4 ahead, 0.3 astern
    let t_ahead = 0.4 * env.density * 0.1f64.powi(4) * 900.0;
    assert!((ahead[0] - t_ahead).abs() < 1e-9, "{ahead}");
    assert!((astern[0] + 0.75 * t_ahead).abs() < 1e-9, "{astern}");
    // at y = −0.35 m pushing +x: yaw moment N = x F_y − y F_x = +0.35 T (turns to starboard)
    assert!((ahead[5] - 0.35 * t_ahead).abs() < 1e-9);
    // the reaction torque Q = K_Q ρ D⁵ n|n| acts about the thrust axis (roll, here)
    assert!((ahead[3] - 0.05 * env.density * 0.1f64.powi(5) * 900.0).abs() < 1e-12);
    assert_eq!((ahead[1], ahead[2], ahead[4]), (0.0, 0.0, 0.0));
    assert_eq!(
        t.thrust_range(env.density).1,
        t.thrust(50.0, 0.0, env.density)
    );
}

#[test]
fn thrust_falls_with_the_advance_ratio_when_a_slope_is_given() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron"),
    )
    .expect("file");
    let v = vehicle_from_str(
        Path::new("remus100.ron"),
        &text,
        &[
            "actuators[0].Thruster.advance_coefficient=-0.01".into(),
            "actuators[0].Thruster.wake_fraction=0.2".into(),
        ],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let t = v.actuators.actuators[0].as_thruster().expect("thruster");
    let nu = Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0);
    let va = t.advance_speed(&nu);
    assert!((va - 0.8 * 1.5).abs() < 1e-12, "V_a = (1 − w) u");
    // Fossen 2011 eq. 9.7: T = ρ D⁴ K_T0 |n| n + α ρ D³ V_a |n|
    let (rho, d, n) = (1030.0, 0.14f64, 25.0);
    let expected = 3.86 - 0.01 * rho * d.powi(3) * va * n;
    assert!((t.thrust(n, va, rho) - expected).abs() < 1e-12);
    assert!(t.thrust(n, va, rho) < t.thrust(n, 0.0, rho));
}

#[test]
fn shaft_speed_follows_a_first_order_step_response() {
    let v = load("hybrid_auv.ron");
    let set = &v.actuators;
    let mut st = set.initial_state();
    let k = set.channel("propeller").expect("propeller");
    let mut commands = st.state.clone();
    commands[k] = 20.0;
    let (dt, tau) = (0.01, 0.2);
    for step in 1..=100 {
        set.actuate(&commands, &mut st, dt, |_| true);
        let t = step as f64 * dt;
        let exact = 20.0 * (1.0 - (-t / tau).exp());
        assert!(
            (st.state[k] - exact).abs() < 1e-9,
            "t = {t}: {} vs {exact}",
            st.state[k]
        );
        // forces act with the state at mid-step
        let mid = 20.0 * (1.0 - (-(t - 0.5 * dt) / tau).exp());
        assert!((st.acting[k] - mid).abs() < 1e-9);
    }
}

#[test]
fn commands_beyond_a_range_are_clamped_and_say_so() {
    let v = load("remus100.ron");
    let set = &v.actuators;
    let mut st = set.initial_state();
    set.actuate(&[40.0, -1.0, 0.1], &mut st, 0.01, |_| true);
    let fin = set.channels[1].max; // the file's 0.5236 rad
    assert_eq!(st.commands, vec![25.0, -fin, 0.1]);
    assert_eq!(st.clamped, vec![true, true, false]);
    assert_eq!(
        st.state,
        vec![25.0, -fin, 0.1],
        "ideal actuators reach the clamped command"
    );
}

#[test]
fn fin_servos_move_at_their_rate_limit() {
    let v = load("hybrid_auv.ron");
    let set = &v.actuators;
    let mut st = set.initial_state();
    let k = set.channel("rudder").expect("rudder");
    let mut commands = st.state.clone();
    commands[k] = 0.5;
    for _ in 0..25 {
        set.actuate(&commands, &mut st, 0.01, |_| true);
    }
    // the file's servo rate, 1.0472 rad/s (60°/s), for 0.25 s
    let rate = set.actuators[k]
        .response(0)
        .rate_limit
        .expect("a rate limit");
    assert_eq!(rate, "1.0472".parse::<f64>().expect("a number"));
    assert!((st.state[k] - rate * 0.25).abs() < 1e-12);
    assert!((set.deflections(&st.acting).rudder - rate * 0.245).abs() < 1e-12);
    for _ in 0..100 {
        set.actuate(&commands, &mut st, 0.01, |_| true);
    }
    assert_eq!(st.state[k], 0.5, "stops at its command");
}

#[test]
fn ballast_ramps_at_the_pump_rate_and_stops_at_its_limits() {
    let v = load("hybrid_auv.ron");
    let set = &v.actuators;
    let mut st = set.initial_state();
    let k = set.channel("ballast").expect("ballast");
    assert_eq!(st.state[k], 0.0004, "starts at its trim volume");
    let mut commands = st.state.clone();
    commands[k] = 1.0; // far beyond the tank: clamped to 0.8 L
    for step in 1..=1000 {
        set.actuate(&commands, &mut st, 0.1, |_| true);
        let expected = (0.0004 + 2e-5 * 0.1 * step as f64).min(0.0008);
        assert!((st.state[k] - expected).abs() < 1e-15, "step {step}");
    }
    assert_eq!(st.state[k], 0.0008);
    assert!(st.clamped[k]);
}

#[test]
fn internal_ballast_adds_its_water_to_the_mass_matrix() {
    let v = load("hybrid_auv.ron");
    let set = &v.actuators;
    let k = set.channel("ballast").expect("ballast");
    let mut acting = set.initial_state().state;
    assert!(set.point_masses(&acting, 1025.0).is_empty(), "none at trim");
    acting[k] = 0.0008;
    let masses = set.point_masses(&acting, 1025.0);
    let m = v.mass_matrices(&masses).expect("invertible");
    let dm = 1025.0 * 0.0004;
    assert!((m.m_rb[(0, 0)] - (v.mass() + dm)).abs() < 1e-12);
    // the water sits 0.45 m forward: first moment m x on the (2, 4) block, m x² in I_yy
    assert!((m.m_rb[(2, 4)] - (v.m_rb[(2, 4)] - dm * 0.45)).abs() < 1e-12);
    assert!((m.m_rb[(4, 4)] - (v.m_rb[(4, 4)] + dm * 0.45 * 0.45)).abs() < 1e-12);
    // its weight pitches the nose down at level trim: M = x × F, F down → M = −x F_z < 0
    let env = Environment {
        density: 1025.0,
        ..Environment::default()
    };
    let (q, nu) = (rzyx(0.0, 0.0, 0.0), Vector6::zeros());
    let tau = set.actuators[k].tau(&[0.0008], &ctx(&nu, &env, &q));
    assert!((tau[2] - dm * 9.81).abs() < 1e-12 && (tau[4] + 0.45 * dm * 9.81).abs() < 1e-12);
}

#[test]
fn moving_mass_shifts_the_centre_of_gravity() {
    let v = load("hybrid_auv.ron");
    let set = &v.actuators;
    let k = set.channel("moving_mass").expect("moving mass");
    let mut acting = set.initial_state().state;
    acting[k] = -0.2058;
    let m = v
        .mass_matrices(&set.point_masses(&acting, 1025.0))
        .expect("invertible");
    // mass unchanged; first moment m x_G = 6 × (−0.2058): x_G = −0.02 m (seed 002)
    assert!((m.m_rb[(0, 0)] - v.mass()).abs() < 1e-12);
    let x_g = -m.m_rb[(2, 4)] / v.mass();
    assert!((x_g + 0.02).abs() < 1e-4, "x_G = {x_g}");
}

fn allocator(file: &str) -> (VehicleModel, Allocator) {
    let v = load(file);
    let a = v.allocator.clone().expect("an allocation");
    (v, a)
}

#[test]
fn weighted_pseudo_inverse_equals_the_svd_one() {
    for file in ["rrc_rov.ron", "x4_auv_sphere.ron"] {
        let (_, a) = allocator(file);
        let b = a.commanded_rows();
        let free = vec![true; b.ncols()];
        let ours = a.pseudo_inverse(&free);
        // unit weights: the Moore–Penrose pseudo-inverse
        let svd = b.clone().pseudo_inverse(1e-12).expect("svd");
        assert!(
            (&ours - &svd).norm() < 1e-10 * svd.norm(),
            "{file}: {ours} vs {svd}"
        );
        assert!((&b * &ours - DMatrix::identity(b.nrows(), b.nrows())).norm() < 1e-10);
    }
}

proptest! {
    /// Any τ within the thrusters' reach is allocated exactly.
    #[test]
    fn reachable_tau_is_allocated_exactly(x in -20.0f64..20.0, z in -20.0f64..20.0, n in -5.0f64..5.0) {
        let (v, a) = allocator("rrc_rov.ron");
        let tau = Vector6::new(x, 0.0, z, 0.0, 0.0, n);
        let limits = vec![(-1e3, 1e3); a.thrusters.len()];
        let r = a.allocate(&tau, &limits);
        prop_assert!(!r.saturated);
        prop_assert!(r.unmet.norm() < 1e-9);
        let f = DVector::from_vec(r.thrusts.clone());
        let got = &a.matrix * f;
        for d in [Dof::Surge, Dof::Heave, Dof::Yaw] {
            prop_assert!((got[d.index()] - tau[d.index()]).abs() < 1e-9);
        }
        // and through the shaft speeds, with the thrusters' real limits
        let mut commands = vec![0.0; v.actuators.channels.len()];
        let r = a.command(&v.actuators, &tau, 1030.0, &Vector6::zeros(), &mut commands);
        let env = Environment::default();
        let (q, nu) = (rzyx(0.0, 0.0, 0.0), Vector6::zeros());
        let total: Vector6<f64> = v.actuators.actuators.iter().zip(&commands)
            .map(|(t, &n)| t.tau(&[n], &ctx(&nu, &env, &q))).sum();
        for d in [Dof::Surge, Dof::Heave, Dof::Yaw] {
            prop_assert!((total[d.index()] - tau[d.index()]).abs() < 1e-6, "{d:?}: {} vs {}", total[d.index()], tau[d.index()]);
        }
        prop_assert!(r.unmet.norm() < 1e-9);
    }
}

#[test]
fn saturated_allocation_redistributes_and_reports_what_it_cannot_meet() {
    let (_, a) = allocator("rrc_rov.ron");
    let limits = vec![(-30.0, 40.0); 4];
    // surge 60 N with a yaw moment: the starboard thruster would need more than 40 N
    let tau = Vector6::new(60.0, 0.0, 0.0, 0.0, 0.0, -8.0);
    let r = a.allocate(&tau, &limits);
    assert!(r.saturated);
    for (f, (lo, hi)) in r.thrusts.iter().zip(&limits) {
        assert!(
            *f >= *lo - 1e-12 && *f <= *hi + 1e-12,
            "{f} outside its limits"
        );
    }
    let got = &a.matrix * DVector::from_vec(r.thrusts.clone());
    // what it reports as unmet is exactly what is missing
    for d in [Dof::Surge, Dof::Heave, Dof::Yaw] {
        assert!((tau[d.index()] - got[d.index()] - r.unmet[d.index()]).abs() < 1e-9);
    }
    assert!(r.unmet.norm() > 0.5, "something is unmet: {}", r.unmet);
    // the saturated thruster is at its limit; the other took up what it could
    assert!(r.thrusts.iter().any(|f| (f - 40.0).abs() < 1e-12));
    // far beyond reach, every thruster ends at a limit and the unmet part is reported
    let r = a.allocate(&Vector6::new(1e4, 0.0, 1e4, 0.0, 0.0, 0.0), &limits);
    assert!(
        r.thrusts.iter().all(|f| (f - 40.0).abs() < 1e-12),
        "{:?}",
        r.thrusts
    );
    assert!((r.unmet[0] - (1e4 - 80.0)).abs() < 1e-9 && (r.unmet[2] - (1e4 - 80.0)).abs() < 1e-9);
}

#[test]
fn an_allocation_that_cannot_reach_a_dof_is_refused() {
    let v = load("rrc_rov.ron");
    // no thruster pushes sideways
    let spec = AllocationSpec {
        dofs: vec![Dof::Surge, Dof::Sway],
        thrusters: None,
        weights: None,
    };
    let e = Allocator::new(&spec, &v.actuators).expect_err("sway is unreachable");
    assert_eq!(e.field, "allocation.dofs[1]");
    assert!(e.message.contains("Sway"), "{e}");
    // surge and yaw need both laterals; with one of them they are not independent
    let spec = AllocationSpec {
        dofs: vec![Dof::Surge, Dof::Yaw],
        thrusters: Some(vec!["lateral_port".into()]),
        weights: None,
    };
    let e = Allocator::new(&spec, &v.actuators).expect_err("rank 1");
    assert!(e.message.contains("rank 1"), "{e}");
}

#[test]
fn response_validates_its_numbers() {
    let bad = Response {
        time_constant: Some(-1.0),
        rate_limit: None,
    };
    assert!(bad.validate("x").is_err());
    let bad = Response {
        time_constant: None,
        rate_limit: Some(0.0),
    };
    assert_eq!(
        bad.validate("x").expect_err("zero rate").field,
        "x.rate_limit"
    );
}

#[test]
fn an_external_bladder_lifts_as_far_as_it_is_under_water() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/hybrid_auv.ron");
    let text = std::fs::read_to_string(&path).expect("vehicle file");
    let bladder = ["actuators[3].Ballast.design=\"ExternalBladder\"".to_string()];
    let v = vehicle_from_str(&path, &text, &bladder).unwrap_or_else(|e| panic!("{e}"));
    let set = &v.actuators;
    let mut acting = set.initial_state().state;
    let k = set
        .state_names()
        .iter()
        .position(|n| n == "ballast.volume")
        .expect("ballast");
    acting[k] = 0.0008; // the bladder at its largest, 0.4 L beyond the reference
    let env = Environment {
        density: 1025.0,
        ..Environment::default()
    };
    let full = 1025.0 * env.gravity * 0.0004; // ρ g ΔV [N]
    // a sphere of 0.8 L: radius (3V/4π)^(1/3)
    let a = (3.0 * 0.0008 / (4.0 * std::f64::consts::PI)).cbrt();
    let q = rzyx(0.0, 0.0, 0.0);
    let nu = Vector6::zeros();
    let out_k = set
        .output_names()
        .iter()
        .position(|n| n == "ballast.net_buoyancy")
        .expect("output");
    // the bladder's centre (0.45, 0, 0) at the body's depth, level: deep, half a radius above
    // its centre's surface crossing, at the surface, out of the water
    for (depth, f) in [
        (10.0, 1.0),
        (a / 2.0, 27.0 / 32.0),
        (0.0, 0.5),
        (-a / 2.0, 5.0 / 32.0),
        (-a, 0.0),
    ] {
        let ctx = ActuatorContext {
            attitude: &q,
            nu_r: &nu,
            environment: &env,
            submerged: 1.0,
            depth,
        };
        let tau = set.tau_of_kind("ballast", &acting, &ctx);
        // up (−z) by f ρ g ΔV at x = 0.45 m: a nose-up moment M = 0.45 f ρ g ΔV
        let expected = Vector6::new(0.0, 0.0, -f * full, 0.0, 0.45 * f * full, 0.0);
        assert!(
            (tau - expected).norm() < 1e-12,
            "depth {depth}: {tau} vs {expected}"
        );
        let mut out = Vec::new();
        set.outputs(&acting, &ctx, &mut out);
        assert!(
            (out[out_k] - f * full).abs() < 1e-12,
            "depth {depth}: net buoyancy {} vs {}",
            out[out_k],
            f * full
        );
    }
}

/// A shifted battery takes its part in the rigid body's Coriolis and centripetal forces:
/// with no force at all, a tumbling hybrid AUV with its moving mass 0.2 m forward accelerates
/// as Newton–Euler says of the whole rigid body, battery included (Fossen 2011 eq. 3.57 about
/// the origin: M ν̇ + C_RB(ν) ν = 0, C_RB(ν) ν = [m(ω × v + ω × (ω × r_G));
/// ω × (I_O ω) + m r_G × (ω × v)]), with m, r_G and I_O of the body and the battery together.
#[test]
fn a_shifted_mass_turns_with_the_body_in_the_rigid_body_coriolis_forces() {
    use bevy_hydrodynamics::model::dynamics::{Actuation, Dynamics, VehicleState};
    use bevy_hydrodynamics::model::math::smtrx;
    use nalgebra::{Matrix3, Vector3};

    let v = load("hybrid_auv.ron");
    // the water the file's numbers are given in: M_A as it stands
    let env = Environment {
        density: v.reference_density,
        ..Environment::default()
    };
    let k = v.actuators.channel("moving_mass").expect("moving mass");
    let mut acting = v.actuators.initial_state().state;
    acting[v.actuators.follower(k)] = 0.2;
    // M_RB of the body and the battery: the file's plus each point mass's own
    let mut m_rb = v.m_rb;
    for p in v.actuators.point_masses(&acting, env.density) {
        let (m, r) = (p.mass, p.position);
        let s = smtrx(&r);
        let inertia = m * (r.norm_squared() * Matrix3::identity() - r * r.transpose());
        // Fossen 2011 eq. 3.44: [m I, −m S(r); m S(r), I_O]
        let mut block = |row: usize, col: usize, add: Matrix3<f64>| {
            let mut view = m_rb.fixed_view_mut::<3, 3>(row, col);
            view += add;
        };
        block(0, 0, m * Matrix3::identity());
        block(0, 3, -m * s);
        block(3, 0, m * s);
        block(3, 3, inertia);
    }
    let m = m_rb[(0, 0)];
    let m_rg = Vector3::new(m_rb[(5, 1)], m_rb[(3, 2)], m_rb[(4, 0)]);
    let r_g = m_rg / m;
    assert!(r_g.x > 0.0, "the battery forward moves r_G forward: {r_g}");
    let i_o: Matrix3<f64> = m_rb.fixed_view::<3, 3>(3, 3).into();
    let dynamics = Dynamics {
        vehicle: &v,
        effects: &[],
        actuation: Actuation::new(&v, &acting, &env),
        environment: &env,
        tau_external: Vector6::zeros(),
    };
    let nu = Vector6::new(1.2, 0.15, -0.1, 0.3, -0.4, 0.5);
    let state = VehicleState::new(Vector3::new(0.0, 0.0, 50.0), rzyx(0.1, 0.2, 0.3), nu);
    let nu_dot = dynamics.acceleration(&state.body());
    let (lin, w) = (
        nu.fixed_rows::<3>(0).into_owned(),
        nu.fixed_rows::<3>(3).into_owned(),
    );
    let coriolis_lin = m * (w.cross(&lin) + w.cross(&w.cross(&r_g)));
    let coriolis_ang = w.cross(&(i_o * w)) + m * r_g.cross(&w.cross(&lin));
    let c_nu = Vector6::new(
        coriolis_lin.x,
        coriolis_lin.y,
        coriolis_lin.z,
        coriolis_ang.x,
        coriolis_ang.y,
        coriolis_ang.z,
    );
    let residual = (m_rb + v.m_a) * nu_dot + c_nu;
    assert!(
        residual.norm() < 1e-9 * c_nu.norm(),
        "M ν̇ + C_RB ν = {residual} (C_RB ν = {c_nu})"
    );
}

/// The least-squares thrusts within box limits, by projected gradient descent (a reference for
/// the saturated allocation: convex, so it converges to the optimum): min |B f − τ_d|² with
/// lo ≤ f ≤ hi.
fn box_least_squares(
    b: &DMatrix<f64>,
    target: &DVector<f64>,
    limits: &[(f64, f64)],
) -> DVector<f64> {
    let step = 1.0 / (b.transpose() * b).symmetric_eigenvalues().max();
    let mut f = DVector::zeros(b.ncols());
    for _ in 0..200_000 {
        let gradient = b.transpose() * (b * &f - target);
        f -= step * gradient;
        for (x, (lo, hi)) in f.iter_mut().zip(limits) {
            *x = x.clamp(*lo, *hi);
        }
    }
    f
}

/// Under saturation the redistributed allocation meets τ as closely as any thrusts within the
/// limits can: its residual is the box-constrained least-squares optimum's (the thrusters left
/// free take up what the clamped ones cannot give).
#[test]
fn saturated_allocation_is_as_close_as_the_limits_allow() {
    let (_, a) = allocator("rrc_rov.ron");
    let b = a.commanded_rows();
    let limits = vec![(-30.0, 40.0); 4];
    for tau in [
        Vector6::new(60.0, 0.0, 0.0, 0.0, 0.0, -8.0),
        Vector6::new(75.0, 0.0, 20.0, 0.0, 0.0, 6.0),
        Vector6::new(-55.0, 0.0, -65.0, 0.0, 0.0, 3.0),
        Vector6::new(70.0, 0.0, 85.0, 0.0, 0.0, 0.0),
    ] {
        let target = DVector::from_iterator(3, a.dofs.iter().map(|d| tau[d.index()]));
        let r = a.allocate(&tau, &limits);
        assert!(r.saturated, "{tau}: saturates");
        let ours = (&b * DVector::from_vec(r.thrusts.clone()) - &target).norm();
        let best = (&b * box_least_squares(&b, &target, &limits) - &target).norm();
        assert!(
            ours <= best + 1e-6,
            "τ {tau}: residual {ours} where {best} is possible within the limits"
        );
    }
}

/// The ROV with `overrides` and its allocation.
fn rov_with(overrides: &[&str]) -> (VehicleModel, Allocator) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/rrc_rov.ron");
    let text = std::fs::read_to_string(&path).expect("vehicle file");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let v = vehicle_from_str(&path, &text, &overrides).unwrap_or_else(|e| panic!("{e}"));
    let a = v.allocator.clone().expect("an allocation");
    (v, a)
}

/// The generalized force the thrusters apply at shaft speeds `commands` with the body moving
/// at `nu_r` (each thruster's own τ: thrust along d, its moment, its reaction torque Q d).
fn applied(v: &VehicleModel, commands: &[f64], nu_r: &Vector6<f64>) -> Vector6<f64> {
    let env = Environment::default();
    let q = rzyx(0.0, 0.0, 0.0);
    v.actuators
        .actuators
        .iter()
        .zip(commands)
        .map(|(t, &n)| t.tau(&[n], &ctx(nu_r, &env, &q)))
        .sum()
}

/// The ROV's vertical pair counter-rotates (K_Q ±0.05), so equal thrusts cancel their reaction
/// torques in yaw; weighted 1 : 4 they push unequally, and their torques differ by Q/T = D K_Q/K_T
/// = 1.25 cm times the difference of their thrusts. The allocation takes the torques out of τ_d
/// and lets the lateral pair (arms ±0.35 m) cancel them: what the thrusters apply, torques
/// included, is τ_d on every commanded DOF, and nothing is reported unmet. Turning the thrusts
/// into speeds without that (the allocation alone) leaves the yaw 0.375 N·m off.
#[test]
fn the_allocation_meets_tau_with_the_thrusters_reaction_torques() {
    let (v, a) = rov_with(&["allocation.weights=[1.0, 1.0, 1.0, 4.0]"]);
    let tau = Vector6::new(10.0, 0.0, 50.0, 0.0, 0.0, 0.5);
    let nu_r = Vector6::zeros();
    let mut commands = vec![0.0; v.actuators.channels.len()];
    let r = a.command(&v.actuators, &tau, 1030.0, &nu_r, &mut commands);
    let got = applied(&v, &commands, &nu_r);
    for d in [Dof::Surge, Dof::Heave, Dof::Yaw] {
        let (g, w) = (got[d.index()], tau[d.index()]);
        assert!((g - w).abs() < 1e-6, "{d:?}: {g} against {w}");
    }
    assert!(r.unmet.norm() < 1e-6 && !r.saturated, "{r:?}");
    assert!(
        (r.thrusts[2] - r.thrusts[3]).abs() > 20.0,
        "unequal pair: {:?}",
        r.thrusts
    );
    // the thrusts alone, turned into speeds by the bollard law: the pair's torques leak
    let limits: Vec<(f64, f64)> = a
        .thrusters
        .iter()
        .map(|&i| {
            v.actuators.actuators[i]
                .as_thruster()
                .expect("a thruster")
                .thrust_range(1030.0)
        })
        .collect();
    let alone = a.allocate(&tau, &limits);
    let mut naive = vec![0.0; v.actuators.channels.len()];
    for (&i, f) in a.thrusters.iter().zip(&alone.thrusts) {
        let t = v.actuators.actuators[i].as_thruster().expect("a thruster");
        naive[v.actuators.channel_range(i).start] = t.speed_for_thrust(*f, 1030.0);
    }
    let leak = applied(&v, &naive, &nu_r)[5] - tau[5];
    println!(
        "yaw: {:.3e} N·m off with the torques allocated, {leak:.3} N·m without",
        got[5] - tau[5]
    );
    assert!(leak.abs() > 0.2, "the torques do leak without: {leak}");
}

/// Under way the thrust falls with the inflow (K_T(J) = K_T0 + α J, here α = −0.2 on the
/// lateral pair): the allocation inverts the thrust law with each thruster's inflow, so at
/// 1.5 m/s ahead the surge the thrusters give is the one commanded (within 1 %; exactly, to
/// rounding), where the bollard law's speeds give 28 % less (43.3 N for 60 N).
#[test]
fn under_way_the_commanded_thrust_is_the_thrust_that_acts() {
    let (v, a) = rov_with(&[
        "actuators[0].Thruster.advance_coefficient=-0.2",
        "actuators[1].Thruster.advance_coefficient=-0.2",
    ]);
    let tau = Vector6::new(60.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let nu_r = Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut commands = vec![0.0; v.actuators.channels.len()];
    let r = a.command(&v.actuators, &tau, 1030.0, &nu_r, &mut commands);
    let got = applied(&v, &commands, &nu_r);
    println!("surge {:.6} N for {} N commanded", got[0], tau[0]);
    assert!(((got[0] - tau[0]) / tau[0]).abs() < 0.01, "{} N", got[0]);
    assert!(
        (got[0] - tau[0]).abs() < 1e-6 && r.unmet.norm() < 1e-6,
        "{r:?}"
    );
    // the bollard law's speeds for the same thrusts
    let mut bollard = commands.clone();
    for (&i, f) in a.thrusters.iter().zip(&r.thrusts) {
        let t = v.actuators.actuators[i].as_thruster().expect("a thruster");
        bollard[v.actuators.channel_range(i).start] = t.speed_for_thrust(*f, 1030.0);
    }
    let short = applied(&v, &bollard, &nu_r)[0];
    println!("with the bollard law's speeds: {short:.3} N");
    assert!(short < 0.95 * tau[0], "{short} N");
}

/// Thrusters that cannot reverse (speeds 0–10 rev/s), in a strong inflow (α = −0.3, 2 m/s
/// along their axes): full speed ahead pushes the lateral pair less than stopped does, so the
/// ends of each range are ordered, the allocation does not panic, and what it reports unmet is
/// what the thrusts that act at the commanded speeds (as the actuators clamp them) leave of
/// τ_d.
#[test]
fn a_strong_inflow_on_thrusters_that_cannot_reverse_is_reported_not_a_panic() {
    let mut overrides = Vec::new();
    for i in 0..4 {
        overrides.push(format!("actuators[{i}].Thruster.speed_range=[0.0, 10.0]"));
        overrides.push(format!("actuators[{i}].Thruster.advance_coefficient=-0.3"));
    }
    let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let (v, a) = rov_with(&overrides);
    let nu_r = Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let t = v.actuators.actuators[0].as_thruster().expect("a thruster");
    let (lo, hi) = t.thrust_range_at(t.advance_speed(&nu_r), 1030.0);
    assert!(lo <= hi && hi <= 0.0, "({lo}, {hi}): no thrust ahead left");
    let tau = Vector6::new(20.0, 0.0, 10.0, 0.0, 0.0, 0.0);
    let mut commands = vec![0.0; v.actuators.channels.len()];
    let r = a.command(&v.actuators, &tau, 1030.0, &nu_r, &mut commands);
    let acting: Vec<f64> = commands.iter().map(|n| n.clamp(0.0, 10.0)).collect();
    let got = applied(&v, &acting, &nu_r);
    for d in [Dof::Surge, Dof::Heave, Dof::Yaw] {
        let (missing, said) = (tau[d.index()] - got[d.index()], r.unmet[d.index()]);
        assert!(
            (missing - said).abs() < 1e-9,
            "{d:?}: {missing} missing, {said} reported"
        );
    }
    assert!(r.unmet[0] >= 20.0, "the surge cannot be met: {}", r.unmet);
}

/// An actuator that says it rests at its commands (`Actuator::at_rest`, which lets a step skip
/// its advance) keeps its state to the bit over any step: every kind of every shipped vehicle,
/// random states and steps, half of them with the commands at the state. The fins' own advance
/// (a phase that runs on) never claims rest.
#[test]
fn an_actuator_at_rest_keeps_its_state_over_any_step() {
    let mut seed = 0x5eed_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut resting = 0;
    for file in [
        "remus100.ron",
        "hybrid_auv.ron",
        "rrc_rov.ron",
        "x4_auv_sphere.ron",
        "cyberseal.ron",
    ] {
        for a in &load(file).actuators.actuators {
            let channels = a.channels().len();
            for trial in 0..200 {
                let mut x = a.initial_state();
                for xi in x.iter_mut() {
                    *xi += uniform() - 0.5;
                }
                let commands: Vec<f64> = if trial % 2 == 0 {
                    x[..channels].to_vec()
                } else {
                    (0..channels).map(|_| uniform() - 0.5).collect()
                };
                if !a.at_rest(&commands, &x) {
                    continue;
                }
                assert_ne!(a.kind(), "OscillatingFin", "{file}");
                resting += 1;
                let before = x.clone();
                a.advance(&commands, &mut x, 0.5 * uniform());
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&x), bits(&before), "{file}: {} moved", a.kind());
            }
        }
    }
    assert!(resting > 1000, "{resting} trials at rest");
}
