//! Many sub-environments of one task on one [`Arena`]: what Python's gymnasium environments
//! step (one sub-environment for `gym.make`, `n` for the vector environment), with the actions,
//! observations, rewards, domain randomisation and autoreset in Rust, free of any Python type
//! (so it steps with the GIL released) and of any per-step allocation.
//!
//! Sub-environment `i` has its own SplitMix64 stream (seed `s + i` after `reset(seed = s)`, as
//! gymnasium's vector environments seed theirs), its own vehicle (a copy of the scenario's with
//! the episode's draw: [`super::Randomisation`]) and its own water (the drawn current).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use bevy_hydrodynamics::files::vehicle_with_overrides;
use bevy_hydrodynamics::model::sensors::SplitMix64;
use bevy_hydrodynamics::model::{ActuatorState, VehicleModel, VehicleState};

use super::{DIVERGED_REWARD, Episode, TaskKind, command, depth_reading};
use bevy_hydrodynamics::plugins::sensor_suite::{SensorSet, SensorsSpec};

use crate::arena::Arena;
use crate::policy::suite_has;
use crate::scenario::{self, LoadedScenario};

/// When a finished sub-environment starts its next episode (gymnasium 1.x's
/// `AutoresetMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Autoreset {
    /// At the next step, which returns the new episode's first observation with reward 0 and
    /// ignores that sub-environment's action (gymnasium's default).
    NextStep,
    /// In the step that finished it: the step returns the new episode's first observation, and
    /// the last one of the finished episode goes to `final_obs`.
    SameStep,
    /// Never on its own: the caller resets it ([`TaskEnvs::reset`] with a mask).
    Disabled,
}

impl Autoreset {
    /// The mode of one of gymnasium's names for it (`next_step`, `NextStep`,
    /// `AutoresetMode.NEXT_STEP`: case and underscores aside).
    pub fn from_name(name: &str) -> Result<Self, String> {
        let bare = name.rsplit('.').next().unwrap_or(name);
        let key: String = bare
            .chars()
            .filter(|c| *c != '_')
            .collect::<String>()
            .to_ascii_lowercase();
        match key.as_str() {
            "nextstep" => Ok(Self::NextStep),
            "samestep" => Ok(Self::SameStep),
            "disabled" => Ok(Self::Disabled),
            _ => Err(format!(
                "autoreset mode `{name}`: the modes are next_step, same_step and disabled"
            )),
        }
    }
}

/// What one sub-environment holds besides its vehicle in the arena.
#[derive(Clone, Debug)]
struct Sub {
    rng: SplitMix64,
    episode: Episode,
    /// Environment steps in this episode.
    steps: u32,
    /// Its episode ended at the last step (it restarts at the next, under `NextStep`).
    done: bool,
    /// The vehicle overrides the episode was drawn with.
    overrides: Vec<String>,
    /// The seed its sensors' noise was drawn from, where it was drawn.
    sensor_seed: Option<u64>,
}

/// Where a step writes: one row per sub-environment.
pub struct StepOut<'a> {
    /// Observations, `n × observation_len`.
    pub obs: &'a mut [f32],
    /// Rewards.
    pub rewards: &'a mut [f64],
    /// Whether the task ended (success, failure or divergence).
    pub terminated: &'a mut [bool],
    /// Whether the episode ran out of steps.
    pub truncated: &'a mut [bool],
    /// Under `SameStep`: the last observation of each episode that ended in this step
    /// (`n × observation_len`; rows of the others untouched).
    pub final_obs: &'a mut [f32],
    /// Under `SameStep`: which sub-environments ended an episode in this step (and began the
    /// next).
    pub finished: &'a mut [bool],
}

/// Bytes one sub-environment is counted at before any is made: a vehicle of the arena takes
/// about 1.4 kB (10,000 REMUS in 19.9 MB, `scenario/examples/arena_steps.rs`) and its
/// randomised model some kilobytes more; 16 kB bounds both (1024 sub-environments of
/// `RemusDepth-v0` measured in `python/README.md`).
pub const BYTES_PER_ENVIRONMENT: usize = 16 * 1024;

/// The scenario a task loads from, with the constructor's overrides.
struct Source {
    path: PathBuf,
    overrides: Vec<String>,
    loaded: LoadedScenario,
    start: VehicleState,
    /// The controlled channels' indices among the vehicle's.
    controlled: Vec<usize>,
}

impl Source {
    /// An arena of `n` copies of the scenario's vehicle, each with the task's channels its
    /// caller's (the schedule gives the others).
    fn arena(&self, n: usize) -> Result<Arena, String> {
        let mut arena = Arena::from_scenario(&self.loaded, n).map_err(|e| e.to_string())?;
        for i in 0..n {
            arena.control(i, &self.controlled);
        }
        Ok(arena)
    }

    fn load(kind: TaskKind, path: &Path, overrides: Vec<String>) -> Result<Self, String> {
        let loaded = scenario::load(path, &overrides).map_err(|e| e.to_string())?;
        let vehicle = &loaded.vehicle;
        let controlled = (kind.channels().iter())
            .map(|n| {
                vehicle.actuators.channel(n).ok_or_else(|| {
                    format!(
                        "{}: {} (the task {} commands it)",
                        path.display(),
                        vehicle.unknown_channel(n),
                        kind.id()
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let init = loaded.scenario.initial_state();
        Ok(Self {
            path: path.to_path_buf(),
            overrides,
            start: VehicleState::new(init.position, init.attitude, init.nu),
            controlled,
            loaded,
        })
    }
}

/// `n` sub-environments of one task stepped together on an arena (module docs).
pub struct TaskEnvs {
    kind: TaskKind,
    source: Source,
    arena: Arena,
    subs: Vec<Sub>,
    randomize: bool,
    mode: Autoreset,
    /// Environment steps before an episode is truncated.
    max_steps: u32,
    /// The controlled channels' limits of each sub-environment, `n × channels`.
    low: Vec<f64>,
    high: Vec<f64>,
    /// Each sub-environment restarted at the start of this step (`NextStep`).
    fresh: Vec<bool>,
    /// The step's commands of each sub-environment, `n × channels` (the rewards' effort).
    commands: Vec<f64>,
}

impl TaskEnvs {
    /// `n` sub-environments of `kind` from its scenario at `path` with `overrides`
    /// (`integrator=SemiImplicitEuler`), drawing each episode's vehicle and water when
    /// `randomize`, autoreset by `mode`; each starts its first episode from seed `i`
    /// (reset to reseed). Refused, with the figure, where `n` sub-environments would not fit
    /// the memory this machine has available, before anything is allocated.
    pub fn new(
        kind: TaskKind,
        path: &Path,
        n: usize,
        overrides: Vec<String>,
        randomize: bool,
        mode: Autoreset,
    ) -> Result<Self, String> {
        if n == 0 {
            return Err("the number of environments must be at least 1".into());
        }
        check_memory(n)?;
        let source = Source::load(kind, path, overrides)?;
        let arena = source.arena(n)?;
        let width = source.controlled.len();
        let sub = Sub {
            rng: SplitMix64::new(0),
            episode: Episode::Depth { target: 0.0 },
            steps: 0,
            done: false,
            overrides: Vec::new(),
            sensor_seed: None,
        };
        let mut envs = Self {
            kind,
            source,
            arena,
            subs: vec![sub; n],
            randomize,
            mode,
            max_steps: kind.max_steps(),
            low: vec![0.0; n * width],
            high: vec![0.0; n * width],
            fresh: vec![false; n],
            commands: vec![0.0; n * width],
        };
        let mut obs = vec![0.0; n * kind.observation_len()];
        envs.reset(Some(0), None, &mut obs)?;
        Ok(envs)
    }

    /// Truncates episodes after `steps` environment steps instead of the task's
    /// [`TaskKind::max_steps`] (gymnasium's `max_episode_steps`).
    pub fn with_max_steps(mut self, steps: u32) -> Self {
        self.max_steps = steps;
        self
    }

    /// Environment steps before an episode is truncated.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// The task.
    pub fn kind(&self) -> TaskKind {
        self.kind
    }

    /// How many sub-environments.
    pub fn len(&self) -> usize {
        self.subs.len()
    }

    /// Whether there are none (never: at least one is made).
    pub fn is_empty(&self) -> bool {
        self.subs.is_empty()
    }

    /// Values per action.
    pub fn width(&self) -> usize {
        self.source.controlled.len()
    }

    /// The autoreset mode.
    pub fn mode(&self) -> Autoreset {
        self.mode
    }

    /// The arena the sub-environments fly in (vehicle `i` is sub-environment `i`).
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The scenario file.
    pub fn path(&self) -> &Path {
        &self.source.path
    }

    /// The fixed physics step \[s\].
    pub fn dt(&self) -> f64 {
        self.source.loaded.scenario.dt
    }

    /// Sub-environment `i`'s controlled channels' lower and upper limits (its episode's
    /// vehicle's), in their units.
    pub fn limits(&self, i: usize) -> (&[f64], &[f64]) {
        let w = self.width();
        (
            &self.low[i * w..(i + 1) * w],
            &self.high[i * w..(i + 1) * w],
        )
    }

    /// What sub-environment `i`'s episode was drawn with, as scenario overrides
    /// (`vehicle.rigid_body.mass=…`, `environment.current=[…]`, `sensors.seed=…`): loaded with
    /// them, the scenario flies the episode through Bevy to the bit.
    pub fn episode_overrides(&self, i: usize) -> Vec<String> {
        let sub = &self.subs[i];
        let mut out: Vec<String> = sub
            .overrides
            .iter()
            .map(|o| format!("vehicle.{o}"))
            .collect();
        let c = self.arena.environment(i).current;
        out.push(format!(
            "environment.current=[{:?}, {:?}, {:?}]",
            c[0], c[1], c[2]
        ));
        if let Some(seed) = sub.sensor_seed {
            out.push(format!("sensors.seed={seed}"));
        }
        out
    }

    /// Sub-environment `i`'s episode: its task and how far it is.
    pub fn episode(&self, i: usize) -> &Episode {
        &self.subs[i].episode
    }

    /// Environment steps sub-environment `i` took in its episode.
    pub fn episode_steps(&self, i: usize) -> u32 {
        self.subs[i].steps
    }

    /// Starts a new episode in every sub-environment (as [`Self::reset`] without a mask) with
    /// `extra` added to the constructor's overrides, for this episode and every one after it
    /// (a later call's replace them). The scenario is loaded once and the arena built anew
    /// from it, so that any override holds: a step, an integrator, the water, the divergence
    /// limits. Refused, and nothing changed, where they take away a channel the task commands
    /// or make the scenario one the arena does not run.
    pub fn reset_overriding(
        &mut self,
        extra: &[String],
        seed: Option<u64>,
        obs: &mut [f32],
    ) -> Result<(), String> {
        let unfit = |e: String| format!("the overrides {extra:?} do not fit this environment: {e}");
        let mut overrides = self.source.overrides.clone();
        overrides.extend_from_slice(extra);
        let fresh = Source::load(self.kind, &self.source.path, overrides).map_err(unfit)?;
        self.arena = fresh.arena(self.len()).map_err(unfit)?;
        self.source = Source {
            overrides: std::mem::take(&mut self.source.overrides),
            ..fresh
        };
        self.reset(seed, None, obs)
    }

    /// Starts a new episode in every sub-environment `mask` selects (all without one; a mask
    /// has one value per sub-environment), each from seed `seed + i` when a seed is given (its
    /// stream goes on otherwise), and writes every sub-environment's observation into its row
    /// of `obs` (`n × observation_len`): the new episodes' first, the others' current.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        mask: Option<&[bool]>,
        obs: &mut [f32],
    ) -> Result<(), String> {
        let m = self.kind.observation_len();
        if let Some(mask) = mask
            && mask.len() != self.len()
        {
            return Err(format!(
                "a reset mask of {} values for {} environments",
                mask.len(),
                self.len()
            ));
        }
        for i in 0..self.len() {
            if mask.is_none_or(|mask| mask[i]) {
                if let Some(s) = seed {
                    self.subs[i].rng = SplitMix64::new(stream_seed(s.wrapping_add(i as u64)));
                }
                self.start_episode(i)?;
            }
            self.observe(i, &mut obs[i * m..(i + 1) * m]);
        }
        Ok(())
    }

    /// Sub-environment `i`'s next episode: its draw, its vehicle restarted, its task drawn.
    fn start_episode(&mut self, i: usize) -> Result<(), String> {
        let source = &self.source;
        let nominal = &source.loaded.vehicle;
        let env = source.loaded.scenario.environment;
        let sub = &mut self.subs[i];
        let (model, current, overrides) = if self.randomize {
            let draw = (self.kind.randomisation())
                .draw(&mut sub.rng, &nominal.spec, env.gravity)
                .map_err(|e| format!("{}: {e}", source.loaded.vehicle_path.display()))?;
            let path = &source.loaded.vehicle_path;
            let model = vehicle_with_overrides(path, "", nominal.spec.clone(), &draw.vehicle)
                .map_err(|e| e.to_string())?;
            (Arc::new(model), draw.current, draw.vehicle)
        } else {
            (nominal.clone(), env.current, Vec::new())
        };
        let actuators = initial_actuators(&source.loaded, &model)?;
        let w = source.controlled.len();
        for (k, &c) in source.controlled.iter().enumerate() {
            let channel = &model.actuators.channels[c];
            self.low[i * w + k] = channel.min;
            self.high[i * w + k] = channel.max;
        }
        self.arena
            .restart(i, model, source.start, actuators)
            .map_err(|e| e.to_string())?;
        self.arena.environment_mut(i).current = current;
        // the sensors' noise drawn anew each randomised episode (the scenario's seed else)
        sub.sensor_seed = None;
        if let (true, Some(suite)) = (self.randomize, &source.loaded.scenario.sensors) {
            let seed = sub.rng.next_u64();
            let suite = SensorsSpec {
                seed,
                ..suite.clone()
            };
            if let (Some(sensors), Ok(fresh)) =
                (self.arena.sensors_mut(i), SensorSet::of_suite(&suite))
            {
                *sensors = fresh;
                sub.sensor_seed = Some(seed);
            }
        }
        sub.episode = self.kind.start(&mut sub.rng, &source.start);
        sub.steps = 0;
        sub.done = false;
        sub.overrides = overrides;
        Ok(())
    }

    /// Sub-environment `i`'s observation now into `out`.
    fn observe(&self, i: usize, out: &mut [f32]) {
        let state = &self.arena.states()[i];
        let depth = depth_reading(self.arena.sensors(i));
        (self.subs[i].episode).observe(&state.eta(), &state.nu, depth, out);
    }

    /// One environment step of every sub-environment: `actions` (`n × width`, each in
    /// [−1, 1], checked by the caller: [`check_actions`]) scaled onto the channels, the
    /// task's physics steps, then the observations, rewards and ends into `out`, the finished
    /// sub-environments restarted as the mode says.
    pub fn step(&mut self, actions: &[f64], mut out: StepOut) -> Result<(), String> {
        let (w, m) = (self.width(), self.kind.observation_len());
        for i in 0..self.len() {
            let restart = self.subs[i].done && self.mode == Autoreset::NextStep;
            if restart {
                self.start_episode(i)?;
            }
            self.fresh[i] = restart;
            self.arena.hold(i, restart);
            for k in 0..w {
                let (lo, hi) = (self.low[i * w + k], self.high[i * w + k]);
                self.commands[i * w + k] = command(actions[i * w + k], lo, hi);
            }
        }
        for _ in 0..self.kind.frame_skip() {
            // before each physics step, as the runner writes them (an autopilot loop that
            // flew one of them and let go leaves it to the action again)
            for i in 0..self.len() {
                let commands = self.arena.commands_mut(i);
                for (k, &c) in self.source.controlled.iter().enumerate() {
                    commands[c] = self.commands[i * w + k];
                }
            }
            self.arena.step();
        }
        out.finished.fill(false);
        for i in 0..self.len() {
            let row = i * m..(i + 1) * m;
            self.arena.hold(i, false);
            (out.terminated[i], out.truncated[i]) = (false, false);
            if self.fresh[i] {
                out.rewards[i] = 0.0;
                self.observe(i, &mut out.obs[row]);
                continue;
            }
            self.finish_step(i, &mut out, row)?;
        }
        Ok(())
    }

    /// Sub-environment `i`'s reward, ends and observation after a step with its commands; a
    /// restart in the same step under `SameStep`.
    fn finish_step(
        &mut self,
        i: usize,
        out: &mut StepOut,
        row: std::ops::Range<usize>,
    ) -> Result<(), String> {
        let w = self.width();
        let commands = &self.commands[i * w..(i + 1) * w];
        let sub = &mut self.subs[i];
        sub.steps += 1;
        if self.arena.diverged(i).is_some() {
            out.rewards[i] = DIVERGED_REWARD;
            out.terminated[i] = true;
            out.obs[row.clone()].fill(0.0);
        } else {
            let state = &self.arena.states()[i];
            let eta = state.eta();
            let high = &self.high[i * w..(i + 1) * w];
            let (reward, ended) = sub.episode.reward(&eta, commands, high);
            out.rewards[i] = reward;
            out.terminated[i] = ended;
            out.truncated[i] = !ended && sub.steps >= self.max_steps;
            let depth = depth_reading(self.arena.sensors(i));
            (sub.episode).observe(&eta, &state.nu, depth, &mut out.obs[row.clone()]);
        }
        let done = out.terminated[i] || out.truncated[i];
        self.subs[i].done = done;
        if done && self.mode == Autoreset::SameStep {
            out.final_obs[row.clone()].copy_from_slice(&out.obs[row.clone()]);
            out.finished[i] = true;
            self.start_episode(i)?;
            self.observe(i, &mut out.obs[row]);
        }
        Ok(())
    }

    /// Why sub-environment `i`'s vehicle diverged in its episode, if it did, and when (its
    /// physics steps into the episode).
    pub fn diverged(&self, i: usize) -> Option<String> {
        self.arena.diverged(i).map(|d| {
            let steps = self.arena.steps_of(i);
            format!(
                "{}: diverged at physics step {} of its episode: {}",
                self.source.loaded.vehicle.spec.name,
                steps + 1,
                d.reason
            )
        })
    }

    /// Whether the scenario has the sensor `name` (`depth`, `compass`, `imu`, `dvl`, `gps`).
    pub fn has_sensor(&self, name: &str) -> bool {
        suite_has(self.source.loaded.scenario.sensors.as_ref(), name)
    }

    /// The vehicle of the scenario (the nominal one, before any draw).
    pub fn vehicle(&self) -> &Arc<VehicleModel> {
        &self.source.loaded.vehicle
    }
}

/// The actuators' initial state of `model` as the scenario gives it.
fn initial_actuators(
    loaded: &LoadedScenario,
    model: &VehicleModel,
) -> Result<ActuatorState, String> {
    (loaded.scenario.initial_actuators(model))
        .map_err(|e| format!("{}: {e}", loaded.path.display()))
}

/// The stream of seed `s`: SplitMix64's first output of it (neighbouring seeds give unrelated
/// streams).
fn stream_seed(s: u64) -> u64 {
    SplitMix64::new(s).next_u64()
}

/// Checks a flat array of actions: `n × width` values, each a finite number in [−1, 1] (a
/// rounding's 10⁻⁶ past it allowed, then clipped); the first bad one named with its
/// sub-environment.
pub fn check_actions(actions: &mut [f64], n: usize, width: usize) -> Result<(), String> {
    if actions.len() != n * width {
        return Err(format!(
            "{} action values; expected {n} × {width} (environments × channels)",
            actions.len()
        ));
    }
    for (k, a) in actions.iter_mut().enumerate() {
        if !(a.is_finite() && a.abs() <= 1.0 + 1e-6) {
            return Err(format!(
                "environment {}: action[{}] = {a} is outside [-1, 1]",
                k / width.max(1),
                k % width.max(1)
            ));
        }
        *a = a.clamp(-1.0, 1.0);
    }
    Ok(())
}

/// Refuses `n` sub-environments where they would need more memory than this machine has
/// available (Linux's `MemAvailable`; unchecked where it cannot be read), with the figures.
fn check_memory(n: usize) -> Result<(), String> {
    let need = (n as u128) * BYTES_PER_ENVIRONMENT as u128;
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
            let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kb * 1024)
        });
    let too_many = n > isize::MAX as usize / BYTES_PER_ENVIRONMENT;
    match available {
        Some(have) if need > have => Err(format!(
            "{n} environments need about {} of memory ({} kB each); this machine has {} available",
            bytes(need),
            BYTES_PER_ENVIRONMENT / 1024,
            bytes(have)
        )),
        _ if too_many => Err(format!(
            "{n} environments need about {} of memory, more than any machine can address",
            bytes(need)
        )),
        _ => Ok(()),
    }
}

/// A byte count in GB or MB.
fn bytes(b: u128) -> String {
    let gb = b as f64 / 1e9;
    if gb >= 1.0 {
        format!("{gb:.1} GB")
    } else {
        format!("{:.1} MB", b as f64 / 1e6)
    }
}
