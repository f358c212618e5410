//! [`PolicyPilot`]: a policy flying a vehicle in Bevy, and a scenario's policy resolved
//! ([`LoadedPolicy`]).

use std::path::Path;
use std::sync::Arc;

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::ecs::world::EntityRef;
use bevy::prelude::*;
use bevy_hydrodynamics::model::control::autopilot::{Autopilot, Target};
use bevy_hydrodynamics::model::{SpecError, VehicleModel};
use bevy_hydrodynamics::plugins::control::run_autopilots;
use bevy_hydrodynamics::plugins::sensors::DepthSensor;
use bevy_hydrodynamics::prelude::*;
use nalgebra::Vector6;

use super::{OnnxPolicy, PolicyError, suite_has};
use crate::scenario::{LoadedAutopilot, Scenario, bad};
use crate::tasks::{Episode, Goal, command};

/// A trained policy flying a vehicle: every control period (the contract's, a whole number of
/// fixed steps) it observes the body as its task's environment does, acts, and scales the
/// action onto its channels; every step it writes those commands into [`Controls`] (in
/// `HydroSystems::Control`, before the autopilot, as the environment writes its action before
/// the autopilot flies), holding them between its actions.
///
/// What it observes, so that a vehicle flies as in its environment to the bit: at the start
/// of a period, the state the step begins from (the last step's end) and the depth sensor's
/// reading from the period's last step (the environment reads its sensors as they stood after
/// the period's physics steps, measured at the start of the last one); the first action reads
/// no sensor (the truth), as an episode's first observation does.
#[derive(Component, Clone, Debug)]
pub struct PolicyPilot {
    policy: Arc<OnnxPolicy>,
    goal: Goal,
    /// The channels' indices among the vehicle's, and their ranges.
    channels: Vec<usize>,
    low: Vec<f64>,
    high: Vec<f64>,
    /// Fixed steps per action.
    period: u64,
    /// Whether it flies: while not, it leaves its channels alone (a keyboard, an autopilot
    /// flies them), and engaged again it starts a new episode and acts at once.
    pub engaged: bool,
    steps: u64,
    episode: Option<Episode>,
    sensed_depth: Option<f64>,
    observation: Vec<f32>,
    action: Vec<f32>,
    commands: Vec<f64>,
    reward: f64,
    total: f64,
    ended: bool,
    fault: Option<String>,
    missing_sensor: Option<String>,
}

impl PolicyPilot {
    /// `policy` flying a vehicle of `vehicle` towards `goal` in fixed steps of `dt` \[s\]: the
    /// contract's channels must be the vehicle's with the same ranges, its control period a
    /// whole number of steps, the goal its task's.
    pub fn new(
        policy: Arc<OnnxPolicy>,
        vehicle: &VehicleModel,
        goal: Goal,
        dt: f64,
    ) -> Result<Self, PolicyError> {
        let path = policy.path().to_path_buf();
        let misfit = |m| PolicyError::misfit(&path, m);
        let contract = policy.contract();
        let channels = contract.channels_of(vehicle).map_err(misfit)?;
        let period = contract.period_steps(dt).map_err(misfit)?;
        let task = policy.task();
        let wrong = |message: String| PolicyError {
            path: path.clone(),
            field: Some("goal".into()),
            in_scenario: false,
            message,
        };
        if goal.task() != task {
            return Err(wrong(format!(
                "{goal:?} is a goal of {}; the policy flies {}",
                goal.task().id(),
                task.id()
            )));
        }
        goal.check().map_err(wrong)?;
        let set = &vehicle.actuators;
        let (low, high) = channels
            .iter()
            .map(|&c| (set.channels[c].min, set.channels[c].max))
            .unzip();
        Ok(Self {
            goal,
            low,
            high,
            period,
            engaged: true,
            steps: 0,
            episode: None,
            sensed_depth: None,
            observation: vec![0.0; task.observation_len()],
            action: vec![0.0; channels.len()],
            commands: vec![0.0; channels.len()],
            channels,
            reward: 0.0,
            total: 0.0,
            ended: false,
            fault: None,
            missing_sensor: None,
            policy,
        })
    }

    /// The policy.
    pub fn policy(&self) -> &Arc<OnnxPolicy> {
        &self.policy
    }

    /// What it aims at.
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// Aims it at `goal` (its task's: refused, and nothing changed, otherwise): a new episode
    /// starts at its next action (its return from 0), as an environment's reset would.
    pub fn set_goal(&mut self, goal: Goal) -> Result<(), String> {
        let task = self.policy.task();
        if goal.task() != task {
            return Err(format!("{goal:?} is not a goal of {}", task.id()));
        }
        goal.check()?;
        self.goal = goal;
        (self.steps, self.episode, self.sensed_depth) = (0, None, None);
        self.fault = None;
        Ok(())
    }

    /// The vehicle's channels it commands (their indices in [`Controls`]), in its action's
    /// order.
    pub fn channels(&self) -> &[usize] {
        &self.channels
    }

    /// The last observation it acted on.
    pub fn observation(&self) -> &[f32] {
        &self.observation
    }

    /// Its last action, each value in [−1, 1] (0 before the first).
    pub fn action(&self) -> &[f32] {
        &self.action
    }

    /// The commands it holds, in its channels' units.
    pub fn commands(&self) -> &[f64] {
        &self.commands
    }

    /// The task's reward of its last full period (0 before one), and their sum this episode
    /// until the task ended (the environment's return, less the last period's, which the next
    /// action would pay).
    pub fn rewards(&self) -> (f64, f64) {
        (self.reward, self.total)
    }

    /// Whether its task ended this episode (as the environment terminates it: the depth lost
    /// by more than 15 m, the last waypoint reached, the station lost by 10 m); it flies on,
    /// and its return stops there.
    pub fn ended(&self) -> bool {
        self.ended
    }

    /// Why it stopped acting (an action not a finite number, an inference error, a body
    /// without its channels), if it did: it then holds its last commands, until it is
    /// disengaged or given a goal.
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    /// A sensor its contract reads that the body does not carry, if so: the observation then
    /// takes the truth in its place ([`fly_policies`] says so once in the log).
    pub fn missing_sensor(&self) -> Option<&str> {
        self.missing_sensor.as_deref()
    }

    /// Notes whether the body carries a depth sensor, for a contract that reads one.
    fn note_sensors(&mut self, has_depth: bool) {
        let reads = self
            .policy
            .contract()
            .observation
            .sensors
            .iter()
            .any(|s| s == "depth");
        if reads && !has_depth && self.missing_sensor.is_none() {
            let note = format!(
                "{}: trained on the depth sensor's readings, the body has none: it observes the true depth",
                self.policy.path().display()
            );
            warn!("{note}");
            self.missing_sensor = Some(note);
        }
    }

    /// One fixed step at `eta`, `nu` (the body's state this step) with the depth sensor's
    /// reading now (\[m\], if any): acts at a period's start, then writes its commands into
    /// `controls` (the vehicle's channels in order).
    pub fn fly(
        &mut self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        depth: Option<f64>,
        controls: &mut [f64],
    ) {
        if !self.engaged {
            (self.steps, self.episode, self.sensed_depth) = (0, None, None);
            self.fault = None;
            return;
        }
        if let Some(&c) = self.channels.iter().find(|&&c| c >= controls.len()) {
            if self.fault.is_none() {
                let f = format!(
                    "{}: the body has {} channels, not the vehicle's it was made for (channel {c})",
                    self.policy.path().display(),
                    controls.len()
                );
                error!("{f}");
                self.fault = Some(f);
            }
            return;
        }
        if self.steps == 0 {
            for (k, &c) in self.channels.iter().enumerate() {
                self.commands[k] = controls[c];
            }
        }
        if self.steps.is_multiple_of(self.period) {
            self.act(eta, nu);
        }
        for (k, &c) in self.channels.iter().enumerate() {
            controls[c] = self.commands[k];
        }
        if (self.steps + 1).is_multiple_of(self.period) {
            self.sensed_depth = depth;
        }
        self.steps += 1;
    }

    /// A period's start: the last period's reward, the observation, the action and the
    /// commands.
    fn act(&mut self, eta: &Vector6<f64>, nu: &Vector6<f64>) {
        let episode = match &mut self.episode {
            Some(episode) => {
                // the reward of the period just flown, as the environment pays it, until the
                // task ends
                if !self.ended {
                    let (reward, ended) = episode.reward(eta, &self.commands, &self.high);
                    self.reward = reward;
                    self.total += reward;
                    self.ended = ended;
                }
                episode
            }
            None => {
                (self.reward, self.total, self.ended) = (0.0, 0.0, false);
                self.episode.insert(self.goal.episode(eta))
            }
        };
        episode.observe(eta, nu, self.sensed_depth, &mut self.observation);
        if self.fault.is_some() {
            return;
        }
        let mut action = vec![0.0f32; self.action.len()];
        let acted = self.policy.act(&self.observation, &mut action);
        let fault = match acted {
            Err(e) => Some(e.to_string()),
            Ok(()) if action.iter().any(|a| !a.is_finite()) => Some(format!(
                "{}: the action {action:?} for the observation {:?} is not finite",
                self.policy.path().display(),
                self.observation
            )),
            Ok(()) => None,
        };
        if let Some(f) = fault {
            error!("{f}: the policy stops acting and holds its last commands");
            self.fault = Some(f);
            return;
        }
        for (k, a) in action.iter().enumerate() {
            let a = a.clamp(-1.0, 1.0);
            self.action[k] = a;
            self.commands[k] = command(a as f64, self.low[k], self.high[k]);
        }
    }
}

/// Flies every [`PolicyPilot`] ([`PolicyPilot::fly`]); a diverged body is left alone.
pub fn fly_policies(
    mut bodies: Query<
        (
            &HydroState,
            &mut PolicyPilot,
            &mut Controls,
            Option<&DepthSensor>,
        ),
        Without<Diverged>,
    >,
) {
    for (state, mut pilot, mut controls, depth) in &mut bodies {
        pilot.note_sensors(depth.is_some());
        let depth = depth.and_then(|d| d.reading);
        pilot.fly(&state.eta, &state.nu, depth, &mut controls.values);
    }
}

/// Runs every [`PolicyPilot`] in `HydroSystems::Control`, before the autopilot. The scenario
/// runner's app has it (the `policy` feature); a game adds it beside `HydroPlugins`.
#[derive(Debug, Clone)]
pub struct PolicyPlugin {
    /// The schedule the hydrodynamics run in.
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Default for PolicyPlugin {
    fn default() -> Self {
        Self {
            schedule: FixedUpdate.intern(),
        }
    }
}

impl Plugin for PolicyPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            self.schedule,
            fly_policies
                .in_set(HydroSystems::Control)
                .before(run_autopilots),
        );
    }
}

/// A scenario's policy, loaded and checked against its vehicle and sensors: the pilot each
/// spawn puts on the body.
#[derive(Clone, Debug)]
pub struct LoadedPolicy {
    /// The pilot as it starts.
    pub pilot: PolicyPilot,
}

impl LoadedPolicy {
    /// The scenario's `policy`, if it has one, from its file (relative to the scenario at
    /// `path`): the contract checked against the vehicle, the scenario's sensors and step; the
    /// goal its task's (a station's default, the start). The scenario's field at fault
    /// (`policy.file`, `policy.goal`, `sensors.depth`) with the ONNX file and the contract's.
    pub fn resolve(
        scenario: &Scenario,
        path: &Path,
        vehicle: &VehicleModel,
        autopilot: Option<&LoadedAutopilot>,
    ) -> Result<Option<Self>, SpecError> {
        let Some(spec) = &scenario.policy else {
            return Ok(None);
        };
        let file = path.parent().unwrap_or(Path::new(".")).join(&spec.file);
        // the scenario's field at fault: its sensors, its goal, or the file (with the
        // contract's field)
        let at = |e: PolicyError| match (e.field.as_deref(), e.in_scenario) {
            (Some(f), true) => bad(f, format!("{}: {}", e.path.display(), e.message)),
            (Some("goal"), _) => bad(
                "policy.goal",
                format!("{}: {}", e.path.display(), e.message),
            ),
            _ => bad("policy.file", e.to_string()),
        };
        let policy = Arc::new(OnnxPolicy::load(&file).map_err(at)?);
        let task = policy.task();
        let goal = match spec.goal {
            Some(goal) => goal,
            None => default_goal(scenario, task)
                .map_err(|m| bad("policy.goal", format!("{}: {m}", file.display())))?,
        };
        let pilot = PolicyPilot::new(policy, vehicle, goal, scenario.dt).map_err(at)?;
        let has = |name: &str| suite_has(scenario.sensors.as_ref(), name);
        (pilot.policy.contract().check_sensors(task, has))
            .map_err(|m| at(PolicyError::misfit(&file, m)))?;
        if let Some(a) = autopilot {
            refuse_shared_channels(&a.pilot, &pilot, vehicle, &file)?;
        }
        Ok(Some(Self { pilot }))
    }
}

/// Refuses an autopilot loop that commands one of the policy's channels (it flies after the
/// policy and would overwrite its action), naming the loop's output.
fn refuse_shared_channels(
    autopilot: &Autopilot,
    pilot: &PolicyPilot,
    vehicle: &VehicleModel,
    file: &Path,
) -> Result<(), SpecError> {
    let loops = [
        ("depth", autopilot.depth.as_ref().map(|l| l.target)),
        ("heading", autopilot.heading.as_ref().map(|l| l.target)),
        ("speed", autopilot.speed.as_ref().map(|l| l.target)),
        ("glider", autopilot.glider.as_ref().map(|l| l.target)),
    ];
    for (name, target) in loops {
        if let Some(Target::Channel(c)) = target
            && pilot.channels.contains(&c)
        {
            return Err(bad(
                &format!("autopilot.controllers.{name}.output"),
                format!(
                    "the {name} loop commands `{}`, which the policy {} flies: give the loop another channel, or leave it out",
                    vehicle.actuators.channels[c].name,
                    file.display()
                ),
            ));
        }
    }
    Ok(())
}

/// A task's goal where the scenario gives none: a station's is the start; the others must
/// be given.
fn default_goal(scenario: &Scenario, task: crate::tasks::TaskKind) -> Result<Goal, String> {
    use crate::tasks::TaskKind as K;
    let init = scenario.initial_state();
    let eta =
        bevy_hydrodynamics::model::VehicleState::new(init.position, init.attitude, init.nu).eta();
    match task {
        K::RovStation => Ok(Goal::station_at(&eta)),
        K::RemusDepth => Err(format!(
            "{} needs a goal: `goal: Depth(target: …)` (the depth to hold, m)",
            task.id()
        )),
        K::RemusWaypoints => Err(format!(
            "{} needs a goal: `goal: Waypoints(points: ((north, east), (…), (…)))` (m)",
            task.id()
        )),
    }
}

impl Controller for LoadedPolicy {
    fn insert(&self, entity: &mut EntityCommands, _vehicle: &VehicleModel) {
        entity.insert(self.pilot.clone());
    }

    /// `policy.action.<channel>` (in [−1, 1]; NaN while it is disengaged) for each channel,
    /// `policy.reward` (the last period's), `policy.return` (the episode's so far) and
    /// `policy.ended` (1 once its task ended, else 0).
    fn columns(&self) -> Vec<String> {
        let channels = &self.pilot.policy.contract().action.channels;
        let actions = channels.iter().map(|c| format!("policy.action.{c}"));
        let rest = ["policy.reward", "policy.return", "policy.ended"].map(String::from);
        actions.chain(rest).collect()
    }

    fn read(&self, body: EntityRef, out: &mut Vec<f64>) {
        let width = self.pilot.action.len() + 3;
        match body.get::<PolicyPilot>().filter(|p| p.engaged) {
            Some(p) => {
                out.extend(p.action.iter().map(|&a| a as f64));
                out.extend([p.reward, p.total, p.ended as u8 as f64]);
            }
            None => out.extend(std::iter::repeat_n(f64::NAN, width)),
        }
    }
}
