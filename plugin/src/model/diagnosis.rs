//! Which term of the equations of motion went non-finite or ran away, by name, for a divergence
//! report: each effect's τ (each actuator's on its own), the external force, C_RB(ν)ν and the
//! mass matrices. Only worked out once a step has gone wrong, so it costs nothing per step.

use nalgebra::Vector6;

use super::actuators::ActuatorContext;
use super::coriolis::c_rb_times;
use super::dynamics::{BodyState, Dynamics, current_body};

/// Every named term of the right-hand side `Σ τ − C_RB(ν)ν` at `state` [N, N·m].
pub fn terms(dynamics: &Dynamics, state: &BodyState) -> Vec<(String, Vector6<f64>)> {
    let (vehicle, env) = (dynamics.vehicle, dynamics.environment);
    let nu_r = state.nu - current_body(&state.attitude, env);
    let submersion = vehicle
        .slices
        .submersion(&state.attitude, state.depth, env.surface);
    let ctx = dynamics.context(state, &nu_r, &submersion);
    let actx = ActuatorContext {
        attitude: &state.attitude,
        nu_r: &nu_r,
        environment: env,
        submerged: submersion.fraction,
        depth: state.depth,
    };
    let set = &vehicle.actuators;
    let mut out = Vec::new();
    for effect in dynamics.effects {
        let Some(kind) = effect.actuator_kind() else {
            out.push((effect.name().to_string(), effect.tau(&ctx)));
            continue;
        };
        for &i in set.of_kind(kind).unwrap_or_default() {
            let a = &set.actuators[i];
            let x = &dynamics.actuation.acting[set.state_range(i)];
            out.push((format!("{} {}", a.name(), a.kind()), a.tau(x, &actx)));
        }
    }
    out.push(("external force".into(), dynamics.tau_external));
    let m_rb = dynamics
        .actuation
        .mass
        .as_ref()
        .map_or(&vehicle.m_rb, |m| &m.m_rb);
    out.push((
        "rigid-body Coriolis C_RB(ν)ν".into(),
        c_rb_times(m_rb, &state.nu),
    ));
    out
}

/// The term to blame for a step that went wrong from `state`, whose midpoint velocity was
/// `nu_mid`: a non-finite mass matrix, else the first non-finite term at the start or at the
/// midpoint, else the largest one at the midpoint.
pub fn culprit(dynamics: &Dynamics, state: &BodyState, nu_mid: &Vector6<f64>) -> String {
    let vehicle = dynamics.vehicle;
    let (m_rb, m_inv) = match &dynamics.actuation.mass {
        Some(m) => (&m.m_rb, &m.m_inv),
        None => (&vehicle.m_rb, &vehicle.m_inv),
    };
    if !m_rb.iter().chain(m_inv.iter()).all(|x| x.is_finite()) {
        return "the mass matrix (M_RB or (M_RB + M_A)⁻¹) is not finite".into();
    }
    if !state.nu.iter().all(|x| x.is_finite()) {
        return "the state ν is not finite".into();
    }
    let mid = BodyState {
        nu: *nu_mid,
        ..*state
    };
    let mut largest = Vec::new();
    for (at, s) in [("at the start", state), ("at the step's midpoint", &mid)] {
        if !s.nu.iter().all(|x| x.is_finite()) {
            continue;
        }
        let all = terms(dynamics, s);
        if let Some((name, tau)) = all.iter().find(|(_, t)| !t.iter().all(|x| x.is_finite())) {
            return format!("`{name}` is not finite {at}: τ = {:?}", tau.as_slice());
        }
        if let Some((name, tau)) = all.iter().max_by(|a, b| a.1.amax().total_cmp(&b.1.amax())) {
            largest.push(format!("`{name}` {at} (max |τ_i| = {:.3e})", tau.amax()));
        }
    }
    format!("the largest terms: {}", largest.join(", "))
}
