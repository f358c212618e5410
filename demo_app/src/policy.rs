//! A trained policy flying the demo's vehicle, and who flies it. `--policy FILE.onnx` (or a
//! played scenario's `policy`) gives a vehicle that fits the policy's contract a
//! [`PolicyPilot`] (`hydro_scenario::policy`, the headless runner's), engaged at the start;
//! `M` hands control on: keyboard → autopilot (the depth and heading holds) → policy →
//! keyboard. While the policy flies, the autopilot's loops on its channels let go (a depth
//! policy and the heading hold fly together), `PageUp`/`PageDown` move a depth policy's target,
//! and a key on one of its fins hands those fins back to the keyboard.

use std::path::Path;
use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::model_state;
use bevy_hydrodynamics::model::control::autopilot::Target;
use bevy_hydrodynamics::plugins::control::run_autopilots;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;
use hydro_scenario::policy::{OnnxPolicy, PolicyError, PolicyPilot};
use hydro_scenario::scenario::LoadedScenario;
use hydro_scenario::tasks::Goal;

use crate::autopilot::{DEPTH_STEP, fin_autopilot_spec};
use crate::key_bindings::{Action, held, pressed};
use crate::options::StartPlan;
use crate::simulation::{DemoVehicle, Pilot, PilotMode};

/// The policy the demo flies.
#[derive(Clone, Debug)]
pub struct DemoPolicy {
    /// The policy, loaded and its contract checked against its task.
    pub policy: Arc<OnnxPolicy>,
    /// What it aims at: a played scenario's goal; none, a depth policy holds the depth the
    /// vehicle starts at (PageUp/PageDown move it), a station policy the start.
    pub goal: Option<Goal>,
}

impl DemoPolicy {
    /// `--policy FILE` (loaded here: a bad file is an error before any window opens), else the
    /// played scenario's policy with its goal.
    pub fn of(
        file: Option<&Path>,
        scenario: Option<&LoadedScenario>,
    ) -> Result<Option<Self>, PolicyError> {
        let from_scenario = scenario.and_then(|s| s.policy.as_ref()).map(|p| &p.pilot);
        match (file, from_scenario) {
            (Some(file), pilot) => {
                let policy = Arc::new(OnnxPolicy::load(file)?);
                // the scenario's goal where it is one of this policy's task
                let goal = pilot
                    .map(|p| p.goal())
                    .filter(|g| g.task() == policy.task());
                Ok(Some(Self { policy, goal }))
            }
            (None, Some(pilot)) => Ok(Some(Self {
                policy: pilot.policy().clone(),
                goal: Some(pilot.goal()),
            })),
            (None, None) => Ok(None),
        }
    }
}

/// Why the vehicle flown now cannot fly the policy, if it cannot (another vehicle, after
/// `Tab`): the HUD shows it.
#[derive(Resource, Clone, Debug, Default)]
pub struct PolicyStatus {
    /// The contract's misfit, naming the file and field.
    pub unfit: Option<String>,
}

/// The policy on the demo's vehicle, and the `M` handover. Needs [`StartPlan`].
pub struct DemoPolicyPlugin;

impl Plugin for DemoPolicyPlugin {
    fn build(&self, app: &mut App) {
        // attached before the first fixed step after the vehicle is placed (in `Update`): the
        // frame's fixed steps run between `PreUpdate` and `Update`
        app.init_resource::<PolicyStatus>()
            .add_systems(PreUpdate, attach_policy)
            .add_systems(Update, handover_keys)
            .add_systems(
                FixedUpdate,
                release_holds
                    .in_set(HydroSystems::Control)
                    .before(run_autopilots),
            );
    }
}

/// The goal a policy aims at from a vehicle at `eta` when none is given: its depth, its
/// station; a waypoint task needs its points.
fn goal_at(policy: &OnnxPolicy, eta: &nalgebra::Vector6<f64>) -> Option<Goal> {
    use hydro_scenario::tasks::TaskKind as K;
    match policy.task() {
        K::RemusDepth => Some(Goal::Depth { target: eta[2] }),
        K::RovStation => Some(Goal::station_at(eta)),
        K::RemusWaypoints => None,
    }
}

/// Gives a vehicle just placed the policy's pilot, engaged, where it fits its contract.
fn attach_policy(
    mut commands: Commands,
    plan: Res<StartPlan>,
    mut status: ResMut<PolicyStatus>,
    placed: Query<(Entity, &HydroBody, &Transform, &Velocity), Added<DemoVehicle>>,
) {
    let Some(demo) = &plan.policy else { return };
    for (entity, body, transform, velocity) in &placed {
        // where it is placed (its HydroState is read at the first step)
        let (_, eta, _) = model_state(&body.model.r_g, transform, velocity);
        let Some(goal) = demo.goal.or_else(|| goal_at(&demo.policy, &eta)) else {
            status.unfit = Some(format!(
                "{}: {} needs its waypoints: play a scenario with `policy.goal`",
                demo.policy.path().display(),
                demo.policy.task().id()
            ));
            continue;
        };
        match PolicyPilot::new(demo.policy.clone(), &body.model, goal, plan.dt) {
            Ok(pilot) => {
                commands.entity(entity).insert(pilot);
                status.unfit = None;
            }
            Err(e) => status.unfit = Some(e.to_string()),
        }
    }
}

/// Who flies the vehicle now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flying {
    /// The keyboard (or a played scenario's schedule).
    Keyboard,
    /// The autopilot's holds.
    Autopilot,
    /// The policy.
    Policy,
}

/// Who flies: the policy while engaged, the autopilot while a hold is on, else the keyboard.
pub fn flying(autopilot: Option<&Autopilot>, policy: Option<&PolicyPilot>) -> Flying {
    let holds =
        autopilot.is_some_and(|a| a.setpoints.depth.is_some() || a.setpoints.heading.is_some());
    match (policy.is_some_and(|p| p.engaged), holds) {
        (true, _) => Flying::Policy,
        (false, true) => Flying::Autopilot,
        (false, false) => Flying::Keyboard,
    }
}

/// Who `M` hands control to from `now`: keyboard → autopilot → policy → keyboard, skipping
/// one the vehicle lacks (`has_autopilot`: holds it has or can have; `has_policy`: a pilot).
pub fn next_flying(now: Flying, has_autopilot: bool, has_policy: bool) -> Flying {
    let order = [Flying::Keyboard, Flying::Autopilot, Flying::Policy];
    let at = order.iter().position(|f| *f == now).unwrap_or(0);
    (1..=3)
        .map(|k| order[(at + k) % 3])
        .find(|f| match f {
            Flying::Keyboard => true,
            Flying::Autopilot => has_autopilot,
            Flying::Policy => has_policy,
        })
        .unwrap_or(Flying::Keyboard)
}

/// What the handover keys read and change of the vehicle.
type HandoverQuery<'a> = (
    Entity,
    &'a HydroBody,
    &'a HydroState,
    Option<&'a mut Autopilot>,
    Option<&'a mut PolicyPilot>,
);

/// `M` hands control on ([`next_flying`]); while the policy flies, `PageUp`/`PageDown` move a
/// depth policy's target and a key on its fins lets go of it. (No keyboard in the headless
/// demo app: nothing to do there.)
fn handover_keys(
    keys: Option<Res<ButtonInput<KeyCode>>>,
    mut commands: Commands,
    mut pilot: ResMut<Pilot>,
    mut vehicles: Query<HandoverQuery, With<DemoVehicle>>,
) {
    let Some(keys) = keys else { return };
    for (entity, body, state, mut autopilot, mut policy) in &mut vehicles {
        if let Some(p) = policy.as_deref_mut().filter(|p| p.engaged) {
            let fins = held(&keys, Action::PlanesDive) || held(&keys, Action::PlanesClimb);
            if fins {
                p.engaged = false;
            }
            for (action, dz) in [
                (Action::Deeper, DEPTH_STEP),
                (Action::Shallower, -DEPTH_STEP),
            ] {
                if let (true, Goal::Depth { target }) = (pressed(&keys, action), p.goal()) {
                    let _ = p.set_goal(Goal::Depth {
                        target: (target + dz).max(0.5),
                    });
                }
            }
        }
        if !pressed(&keys, Action::Handover) {
            continue;
        }
        let can_hold = autopilot.is_some() || fin_autopilot_spec(&body.model).is_some();
        let now = flying(autopilot.as_deref(), policy.as_deref());
        let next = next_flying(now, can_hold, policy.is_some());
        hand_to(
            next,
            (entity, body, state),
            &mut commands,
            &mut pilot,
            autopilot.as_deref_mut(),
            policy.as_deref_mut(),
        );
    }
}

/// Gives control to `next`: the policy engaged or not, the holds on (at the depth and heading
/// now, an autopilot given to a vehicle with fins that has none) or off, the keyboard's held
/// inputs in charge of the rest.
fn hand_to(
    next: Flying,
    (entity, body, state): (Entity, &HydroBody, &HydroState),
    commands: &mut Commands,
    pilot: &mut Pilot,
    autopilot: Option<&mut Autopilot>,
    policy: Option<&mut PolicyPilot>,
) {
    if let Some(p) = policy {
        p.engaged = next == Flying::Policy;
    }
    if pilot.mode == PilotMode::Scenario && next != Flying::Policy {
        pilot.mode = PilotMode::Manual;
    }
    let holds = next != Flying::Keyboard;
    let engage = |a: &mut Autopilot| {
        let (lo, hi) = a.pilot.limits.depth;
        a.setpoints.depth = holds.then(|| state.eta[2].clamp(lo, hi));
        a.setpoints.heading = holds.then_some(state.eta[5]);
    };
    match autopilot {
        Some(a) => engage(a),
        None if holds => {
            let made =
                fin_autopilot_spec(&body.model).and_then(|s| Autopilot::new(&s, &body.model).ok());
            if let Some(mut a) = made {
                engage(&mut a);
                commands.entity(entity).insert(a);
            }
        }
        None => {}
    }
}

/// While the policy flies, the autopilot's loops that command one of its channels let go
/// (their set-points cleared): the policy's action is the command, as in its environment.
fn release_holds(mut vehicles: Query<(&PolicyPilot, &mut Autopilot), With<DemoVehicle>>) {
    for (policy, mut a) in &mut vehicles {
        if !policy.engaged {
            continue;
        }
        let ours = |t: &Target| matches!(t, Target::Channel(c) if policy.channels().contains(c));
        if a.pilot.depth.as_ref().is_some_and(|l| ours(&l.target)) && a.setpoints.depth.is_some() {
            a.setpoints.depth = None;
        }
        if a.pilot.heading.as_ref().is_some_and(|l| ours(&l.target))
            && a.setpoints.heading.is_some()
        {
            a.setpoints.heading = None;
        }
    }
}

/// The HUD's line of who flies: the policy with its target, its last action and its return;
/// the autopilot; the keyboard or the scenario's schedule.
pub fn flying_line(
    mode: PilotMode,
    autopilot: Option<&Autopilot>,
    policy: Option<&PolicyPilot>,
) -> String {
    match (flying(autopilot, policy), policy) {
        (Flying::Policy, Some(p)) => {
            let file = p
                .policy()
                .path()
                .file_name()
                .map_or("?".into(), |f| f.to_string_lossy().into_owned());
            let goal = match p.goal() {
                Goal::Depth { target } => format!(" → {target:.1} m"),
                _ => String::new(),
            };
            let names = &p.policy().contract().action.channels;
            let action: Vec<String> = (names.iter().zip(p.action()))
                .map(|(n, a)| format!("{n} {a:+.2}"))
                .collect();
            let fault = p
                .fault()
                .map_or(String::new(), |f| format!("   STOPPED: {f}"));
            format!(
                "flying: policy {file}{goal}   action {}   return {:.1}{fault}",
                action.join(", "),
                p.rewards().1
            )
        }
        (Flying::Autopilot, _) => "flying: autopilot".into(),
        _ => match mode {
            PilotMode::Manual => "flying: keyboard".into(),
            PilotMode::Scenario => "flying: scenario schedule".into(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m_hands_control_round_keyboard_autopilot_policy() {
        use Flying::*;
        assert_eq!(next_flying(Keyboard, true, true), Autopilot);
        assert_eq!(next_flying(Autopilot, true, true), Policy);
        assert_eq!(next_flying(Policy, true, true), Keyboard);
        // a vehicle without holds, or without a policy, skips it
        assert_eq!(next_flying(Keyboard, false, true), Policy);
        assert_eq!(next_flying(Autopilot, true, false), Keyboard);
        assert_eq!(next_flying(Keyboard, false, false), Keyboard);
    }
}
