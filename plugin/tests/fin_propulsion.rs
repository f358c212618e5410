//! The oscillating fin alone (pure model): the sampled thrust averages to T_av, the phase
//! keeps the thrust continuous through a change of frequency, the counter-phased pair, the
//! table, and the signs of each of seed 000's eqs. 9–18 as reconstructed in
//! `model/actuators/fin_propulsion.rs`.

use std::f64::consts::{FRAC_PI_4, PI};
use std::path::Path;

use bevy_hydrodynamics::files::vehicle_from_str;
use bevy_hydrodynamics::model::actuators::{
    ActuatorContext, ActuatorSet, ActuatorState, OscillatingFin,
};
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::model::{Environment, VehicleModel};
use nalgebra::{UnitQuaternion, Vector6};

/// Seed 000's arms \[m\].
const R1: f64 = 0.11;
const R2: f64 = 0.015;
const R3: f64 = 0.08;
const R4: f64 = 0.085;

fn cyberseal() -> VehicleModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/cyberseal.ron");
    let text = std::fs::read_to_string(&path).expect("vehicle file");
    vehicle_from_str(&path, &text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

struct Still {
    nu: Vector6<f64>,
    env: Environment,
    q: UnitQuaternion<f64>,
}

impl Still {
    fn new() -> Self {
        Self {
            nu: Vector6::zeros(),
            env: Environment::default(),
            q: rzyx(0.0, 0.0, 0.0),
        }
    }
    fn ctx(&self) -> ActuatorContext<'_> {
        ActuatorContext {
            attitude: &self.q,
            nu_r: &self.nu,
            environment: &self.env,
            submerged: 1.0,
            depth: 1.0,
        }
    }
}

/// The fin called `name` and its index (the set holds `dyn Actuator`; downcast through `Any`).
fn fin<'a>(set: &'a ActuatorSet, name: &str) -> (usize, &'a OscillatingFin) {
    let i = set.actuator(name).expect("fin");
    let a: &dyn std::any::Any = set.actuators[i].as_ref();
    (
        i,
        a.downcast_ref::<OscillatingFin>()
            .expect("an OscillatingFin"),
    )
}

/// Commands: every fin at `f` Hz, on, with the given inclinations (tail l, tail p, side l,
/// side p) \[rad\].
fn commands(set: &ActuatorSet, f: f64, incl: [f64; 4], on: [f64; 4]) -> Vec<f64> {
    let mut c = vec![0.0; set.channels.len()];
    for (k, name) in ["tail_left", "tail_right", "side_left", "side_right"]
        .iter()
        .enumerate()
    {
        c[set.channel(&format!("{name}_inclination")).expect("ch")] = incl[k];
        c[set.channel(&format!("{name}_frequency")).expect("ch")] = f;
        c[set.channel(&format!("{name}_on")).expect("ch")] = on[k];
    }
    c
}

/// Steps the actuators `n` times and returns the acting τ of each step.
fn run(
    set: &ActuatorSet,
    st: &mut ActuatorState,
    c: &[f64],
    dt: f64,
    n: usize,
) -> Vec<Vector6<f64>> {
    let still = Still::new();
    (0..n)
        .map(|_| {
            set.actuate(c, st, dt, |_| true);
            set.tau_of_kind("oscillating fin", &st.acting, &still.ctx())
        })
        .collect()
}

/// The tail-left fin alone, straight at 2 Hz with steps of `dt` \[s\]: its τ over `steps`
/// steps once the gate and frequency have settled (ideal responses: one step), and the mean X.
fn tail_left_beating(set: &ActuatorSet, dt: f64, steps: usize) -> (Vec<Vector6<f64>>, f64) {
    let mut st = set.initial_state();
    let c = commands(set, 2.0, [0.0; 4], [1.0, 0.0, 0.0, 0.0]);
    run(set, &mut st, &c, dt, 7);
    let taus = run(set, &mut st, &c, dt, steps);
    let mean_x = taus.iter().map(|t| t[0]).sum::<f64>() / steps as f64;
    (taus, mean_x)
}

#[test]
fn the_sampled_thrust_averages_to_t_av_over_a_period() {
    let v = cyberseal();
    let set = &v.actuators;
    let (_, tail) = fin(set, "tail_left");
    let (t_av, t_osc) = tail.thrust_parts(2.0);
    assert!(t_osc > 0.0);
    // one fin alone, straight, 2 Hz: 50 steps a period at 10 ms, 62.5 at 8 ms (two periods)
    for (dt, steps) in [(0.01, 50), (0.008, 125), (0.0125, 40)] {
        let (taus, mean_x) = tail_left_beating(set, dt, steps);
        assert!(
            (mean_x - t_av).abs() < 1e-6,
            "dt {dt}: mean X {mean_x} vs T_av {t_av}"
        );
        // and it does oscillate by T_osc
        let max = taus.iter().map(|t| t[0]).fold(f64::MIN, f64::max);
        assert!(max > t_av + 0.9 * t_osc, "dt {dt}: max {max}");
    }
}

#[test]
fn with_a_step_that_does_not_divide_the_period_the_mean_is_within_its_bound() {
    let v = cyberseal();
    let set = &v.actuators;
    let (_, tail) = fin(set, "tail_left");
    let (t_av, t_osc) = tail.thrust_parts(2.0);
    // 2 Hz at 7 ms: 71.43 steps a period, never a whole number of them
    let dt = 0.007;
    // windows of 0.99, 6.3 and 14.01 periods
    for steps in [71, 450, 1001] {
        let (_, mean_x) = tail_left_beating(set, dt, steps);
        // |Σ sin(φ0 + k·2π f dt)| ≤ 1 / sin(π f dt) over any n samples
        let bound = t_osc / (steps as f64 * (std::f64::consts::PI * 2.0 * dt).sin());
        let error = (mean_x - t_av).abs();
        assert!(
            error <= bound * (1.0 + 1e-9),
            "{steps} steps: |{mean_x} − {t_av}| > {bound}"
        );
        // not exact: the window is no whole number of periods
        assert!(error > 1e-9 * t_av, "{steps} steps: {error}");
    }
}

#[test]
fn a_change_of_frequency_keeps_the_thrust_continuous() {
    // the tail-left fin's frequency ramps at 4 Hz/s instead of jumping
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/cyberseal.ron");
    let text = std::fs::read_to_string(&path)
        .expect("vehicle file")
        .replacen(
            "frequency_range: (0.0, 4.0),",
            "frequency_range: (0.0, 4.0), frequency_response: (rate_limit: 4.0),",
            1,
        );
    let v = vehicle_from_str(&path, &text, &[]).unwrap_or_else(|e| panic!("{e}"));
    let set = &v.actuators;
    let (i, tail) = fin(set, "tail_left");
    let dt = 0.005;
    let mut st = set.initial_state();
    let c = commands(set, 2.0, [0.0; 4], [1.0, 0.0, 0.0, 0.0]);
    run(set, &mut st, &c, dt, 200); // at 2 Hz
    let mut prev = tail.thrust(&st.acting[set.state_range(i)]);
    let mut largest_jump: f64 = 0.0;
    let c = commands(set, 3.0, [0.0; 4], [1.0, 0.0, 0.0, 0.0]);
    for _ in 0..200 {
        set.actuate(&c, &mut st, dt, |_| true);
        let t = tail.thrust(&st.acting[set.state_range(i)]);
        largest_jump = largest_jump.max((t - prev).abs());
        prev = t;
    }
    assert_eq!(st.state[set.state_range(i)][1], 3.0, "reached 3 Hz");
    // the fastest T moves: 2π f T_osc (the sinusoid) plus |dT/df| ḟ (the table) at 3 Hz;
    // a phase restarted at the new frequency would jump by up to 2 T_osc
    let (a2, o2) = tail.thrust_parts(2.0);
    let (a3, o3) = tail.thrust_parts(3.0);
    let bound = (2.0 * PI * 3.0 * o3 + ((a3 - a2) + (o3 - o2)) * 4.0) * dt * 1.05;
    assert!(
        largest_jump < bound,
        "jump {largest_jump} N against a smooth bound {bound} N"
    );
}

#[test]
fn the_phase_runs_on_through_a_jump_in_frequency() {
    let v = cyberseal();
    let set = &v.actuators;
    let (i, _) = fin(set, "tail_left");
    let dt = 0.01;
    let mut st = set.initial_state();
    let phase = |st: &ActuatorState| st.state[set.state_range(i)][3];
    run(
        set,
        &mut st,
        &commands(set, 2.0, [0.0; 4], [1.0; 4]),
        dt,
        37,
    );
    let before = phase(&st);
    // the file's frequency response is ideal: 3 Hz over the whole next step
    run(set, &mut st, &commands(set, 3.0, [0.0; 4], [1.0; 4]), dt, 1);
    let turned = (phase(&st) - before).rem_euclid(2.0 * PI);
    close(turned, 2.0 * PI * 3.0 * dt, "φ advances by 2π f dt");
}

#[test]
fn the_counter_phased_tail_pair_cancels_its_oscillation() {
    let v = cyberseal();
    let set = &v.actuators;
    let (_, tail) = fin(set, "tail_left");
    let (t_av, _) = tail.thrust_parts(2.0);
    let mut st = set.initial_state();
    let c = commands(set, 2.0, [0.0; 4], [1.0, 1.0, 0.0, 0.0]);
    let taus = run(set, &mut st, &c, 0.01, 120);
    for (k, tau) in taus.iter().enumerate().skip(2) {
        assert!(
            (tau[0] - 2.0 * t_av).abs() < 1e-12,
            "step {k}: X {}",
            tau[0]
        );
        close(tau[1], 0.0, "no side force");
    }
    // their r2 arms leave the oscillating parts: N = r2 (T_tl − T_tp) = 2 r2 T_osc sin φ, a
    // wag at the beat frequency that averages to nothing over a period (50 steps)
    let (_, t_osc) = tail.thrust_parts(2.0);
    let n_max = taus.iter().map(|t| t[5].abs()).fold(0.0, f64::max);
    assert!(n_max > 0.99 * 2.0 * R2 * t_osc && n_max <= 2.0 * R2 * t_osc + 1e-15);
    let mean_n = taus[20..70].iter().map(|t| t[5]).sum::<f64>() / 50.0;
    assert!(mean_n.abs() < 1e-12, "mean N {mean_n}");
}

#[test]
fn the_table_is_interpolated_linearly() {
    let v = cyberseal();
    let (_, tail) = fin(&v.actuators, "tail_left");
    let rows = &tail.spec.thrust_table;
    let (f0, a0, o0) = rows[1];
    let (f1, a1, o1) = rows[2];
    let f = f0 + 0.3 * (f1 - f0);
    let (a, o) = tail.thrust_parts(f);
    assert!((a - (a0 + 0.3 * (a1 - a0))).abs() < 1e-15);
    assert!((o - (o0 + 0.3 * (o1 - o0))).abs() < 1e-15);
    // at the rows themselves
    assert_eq!(tail.thrust_parts(f1), (a1, o1));
}

/// τ of one fin with the thrust T and inclination δ held [N, N·m].
fn tau_at(v: &VehicleModel, name: &str, delta: f64, thrust_phase: f64) -> (f64, Vector6<f64>) {
    let set = &v.actuators;
    let (i, f) = fin(set, name);
    let still = Still::new();
    // state: δ, f = 2 Hz, on, phase
    let x = [delta, 2.0, 1.0, thrust_phase];
    let t = f.thrust(&x);
    let tau = set.actuators[i].tau(&x, &still.ctx());
    (t, tau)
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < 1e-12, "{what}: {a} vs {b}");
}

#[test]
fn tail_fins_follow_eqs_9_to_14() {
    let v = cyberseal();
    for beta in [FRAC_PI_4, -0.3, 0.2617993877991494] {
        // left tail fin, eqs. 9–11
        let (t, tau) = tau_at(&v, "tail_left", beta, 0.4);
        close(tau[0], t * beta.cos(), "X_tl (9)");
        close(tau[1], t * beta.sin(), "Y_tl (10)");
        close(tau[5], t * (R2 * beta.cos() - R1 * beta.sin()), "N_tl (11)");
        close(tau[2], 0.0, "Z_tl");
        close(tau[3], 0.0, "K_tl");
        close(tau[4], 0.0, "M_tl");
        // right tail fin, eqs. 12–14, its moment subtracted in eq. 8
        let (t, tau) = tau_at(&v, "tail_right", beta, 0.4);
        close(tau[0], t * beta.cos(), "X_tp (12)");
        close(tau[1], t * beta.sin(), "Y_tp (13)");
        close(
            -tau[5],
            t * (R2 * beta.cos() + R1 * beta.sin()),
            "N_tp (14)",
        );
    }
}

#[test]
fn side_fins_follow_eqs_15_to_18_and_roll_only_when_inclined_unlike() {
    let v = cyberseal();
    for alpha in [0.5, -0.2, 0.0] {
        let (t, tau) = tau_at(&v, "side_left", alpha, 1.1);
        close(tau[0], t * alpha.cos(), "X_l (15)");
        close(tau[2], -t * alpha.sin(), "Z_l (16)");
        close(tau[4], R3 * t * alpha.sin(), "M_l (17)");
        close(tau[5], R4 * t * alpha.cos(), "N_l (18)");
        close(tau[1], 0.0, "Y_l");
        // the right one: the same X, Z, M; N of the other sign (eq. 8's − N_p)
        let (tp, taup) = tau_at(&v, "side_right", alpha, 1.1);
        close(taup[0], tp * alpha.cos(), "X_p");
        close(taup[2], -tp * alpha.sin(), "Z_p");
        close(taup[4], R3 * tp * alpha.sin(), "M_p");
        close(-taup[5], R4 * tp * alpha.cos(), "N_p");
        // eq. 6: K = 0 when both are inclined alike ...
        close(tau[3] + taup[3], 0.0, "K (6)");
    }
    // ... but not otherwise: K = r4 (T_l sin α_l − T_p sin α_p)
    let (tl, l) = tau_at(&v, "side_left", 0.5, 1.1);
    let (tp, p) = tau_at(&v, "side_right", -0.2, 1.1);
    close(
        l[3] + p[3],
        R4 * (tl * 0.5f64.sin() - tp * (-0.2f64).sin()),
        "K with α_l ≠ α_p",
    );
    // α > 0 lifts the thrust and pitches the nose up (M > 0) for a fin ahead of the CG
    assert!(l[2] < 0.0 && l[4] > 0.0, "{l:?}");
}

#[test]
fn a_tail_fin_swung_to_port_turns_the_vehicle_to_port() {
    let v = cyberseal();
    // β = +45°: the thrust to starboard, the blade (and its wake) to port
    let (t, tau) = tau_at(&v, "tail_left", FRAC_PI_4, 0.0);
    assert!(t > 0.0);
    assert!(tau[1] > 0.0, "pushes the stern to starboard: Y {}", tau[1]);
    assert!(tau[5] < 0.0, "the bow swings to port: N {}", tau[5]);
    // −0.0672 T for r1 = 0.11, r2 = 0.015 m (the module's worked example)
    close(tau[5] / t, (R2 - R1) * FRAC_PI_4.sin(), "N / T");
    // seed case 1 as a whole (the right fin straight): N = T (r2 cos45 − r1 sin45 − r2)
    let (tr, right) = tau_at(&v, "tail_right", 0.0, PI);
    close(tr, t, "the pair at the same thrust");
    close(
        tau[5] + right[5],
        t * (R2 * FRAC_PI_4.cos() - R1 * FRAC_PI_4.sin() - R2),
        "case 1's N",
    );
}

#[test]
fn a_fin_out_of_the_water_pushes_nothing() {
    let v = cyberseal();
    let (i, f) = fin(&v.actuators, "tail_left");
    let mut still = Still::new();
    still.nu[0] = 0.3;
    let x = [0.2, 2.0, 1.0, 0.7];
    let mut ctx = still.ctx();
    ctx.submerged = 0.0;
    assert_eq!(v.actuators.actuators[i].tau(&x, &ctx), Vector6::zeros());
    assert!(f.thrust(&x) > 0.0);
}

#[test]
fn the_step_must_resolve_the_fastest_beat() {
    let v = cyberseal();
    let (max, why) = v.actuators.max_step().expect("fins limit the step");
    // 4 Hz at 20 steps a period
    close(max, 1.0 / 80.0, "max step");
    assert!(why.contains("4 Hz") && why.contains("20 steps"), "{why}");
}
