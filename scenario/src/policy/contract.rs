//! A policy's contract: what an exported policy says it was trained on, carried in its ONNX
//! file's metadata under [`CONTRACT_KEY`] as JSON (`bevy_hydro.onnx` in Python writes it), and
//! its checks against the task and against the vehicle that is to fly it.

use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::plugins::sensor_suite::SensorsSpec;
use serde::{Deserialize, Serialize};

use crate::tasks::envs::TaskEnvs;
use crate::tasks::{OBSERVATION_BOUND, TaskKind};

/// Whether a scenario's `sensors` hold the sensor `name` (`depth`, `compass`, `imu`, `dvl`,
/// `gps`).
pub fn suite_has(sensors: Option<&SensorsSpec>, name: &str) -> bool {
    let Some(s) = sensors else {
        return false;
    };
    match name {
        "depth" => s.depth.is_some(),
        "compass" => s.compass.is_some(),
        "imu" => s.imu.is_some(),
        "dvl" => s.dvl.is_some(),
        "gps" => s.gps.is_some(),
        _ => false,
    }
}

/// The metadata key of the contract in an ONNX file.
pub const CONTRACT_KEY: &str = "bevy_hydro.contract";

/// The contract's format version this crate reads.
pub const CONTRACT_VERSION: u32 = 1;

/// What a policy was trained on (module docs).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contract {
    /// The format's version ([`CONTRACT_VERSION`]).
    pub version: u32,
    /// The environment it was trained in (`BevyHydro/RemusDepth-v0`).
    pub env_id: String,
    /// Its input.
    pub observation: ObservationContract,
    /// Its output.
    pub action: ActionContract,
    /// Seconds between two actions \[s\]: the environment's step, an action held over it.
    pub control_period: f64,
    /// The physics step it was trained with \[s\].
    pub dt: f64,
    /// How it was made (the training command and its seed), for people.
    #[serde(default)]
    pub trained_by: Option<String>,
}

/// The observation a policy takes: `f32` values in this order, each clip(scale × quantity +
/// offset, ±bound) ([`TaskKind::observation_scaling`]).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObservationContract {
    /// The values' names ([`TaskKind::observation_names`]).
    pub names: Vec<String>,
    /// Each value's scale.
    pub scale: Vec<f64>,
    /// Each value's offset.
    pub offset: Vec<f64>,
    /// The bound the values are clipped to.
    pub bound: f64,
    /// The sensors whose readings it was trained on (`depth`; none: the truth).
    #[serde(default)]
    pub sensors: Vec<String>,
}

/// The action a policy gives: one value in [−1, 1] per channel, −1 the channel's `low` and +1
/// its `high`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ActionContract {
    /// The channels commanded, in the action's order.
    pub channels: Vec<String>,
    /// Each channel's command at −1, in its unit.
    pub low: Vec<f64>,
    /// Each channel's command at +1, in its unit.
    pub high: Vec<f64>,
}

/// A contract field that does not fit, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Misfit {
    /// The field, in the contract (`action.channels[0]`) or, with `in_scenario`, in the
    /// scenario that is to fly it (`sensors.depth`, `dt`).
    pub field: String,
    /// Whether `field` is the scenario's (what it gives the policy) rather than the contract's.
    pub in_scenario: bool,
    /// What is wrong.
    pub message: String,
}

fn misfit(field: impl Into<String>, message: String) -> Misfit {
    Misfit {
        field: field.into(),
        in_scenario: false,
        message,
    }
}

/// A misfit of the scenario's `field`.
fn scenario_misfit(field: impl Into<String>, message: String) -> Misfit {
    Misfit {
        in_scenario: true,
        ..misfit(field, message)
    }
}

/// Whether two numbers agree to 10⁻⁹ of their size (the JSON's round trip is exact; this
/// allows a contract written by hand).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

impl Contract {
    /// What a policy trained in `envs` is trained on: its task's observation and channels
    /// (their ranges the scenario's vehicle's), the sensors its scenario feeds the
    /// observation, its control period (frame skip × dt) and step.
    pub fn of_envs(envs: &TaskEnvs) -> Self {
        let kind = envs.kind();
        let vehicle = envs.vehicle();
        let set = &vehicle.actuators;
        let channel = |name: &&str| set.channel(name).map(|c| &set.channels[c]);
        let channels: Vec<_> = kind.channels().iter().filter_map(channel).collect();
        let scaling = kind.observation_scaling();
        let has = |name: &&&str| envs.has_sensor(name);
        Self {
            version: CONTRACT_VERSION,
            env_id: format!("BevyHydro/{}", kind.id()),
            observation: ObservationContract {
                names: kind
                    .observation_names()
                    .iter()
                    .map(|n| n.to_string())
                    .collect(),
                scale: scaling.iter().map(|s| s.0).collect(),
                offset: scaling.iter().map(|s| s.1).collect(),
                bound: OBSERVATION_BOUND as f64,
                sensors: (kind.observation_sensors().iter().filter(has))
                    .map(|n| n.to_string())
                    .collect(),
            },
            action: ActionContract {
                channels: kind.channels().iter().map(|c| c.to_string()).collect(),
                low: channels.iter().map(|c| c.min).collect(),
                high: channels.iter().map(|c| c.max).collect(),
            },
            control_period: kind.frame_skip() as f64 * envs.dt(),
            dt: envs.dt(),
            trained_by: None,
        }
    }

    /// Its JSON, as an ONNX file's metadata carries it.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Reads one from its JSON.
    pub fn from_json(text: &str) -> Result<Self, Misfit> {
        let mut de = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            misfit(field, e.into_inner().to_string())
        })
    }

    /// Its task, checked: a known environment, this format's version, the task's observation
    /// (names, order, scaling, bound) and channels, a positive control period and step.
    pub fn task(&self) -> Result<TaskKind, Misfit> {
        if self.version != CONTRACT_VERSION {
            return Err(misfit(
                "version",
                format!(
                    "{}: this build reads contracts of version {CONTRACT_VERSION}",
                    self.version
                ),
            ));
        }
        let kind = TaskKind::from_id(&self.env_id).map_err(|e| misfit("env_id", e))?;
        let o = &self.observation;
        let names: Vec<&str> = o.names.iter().map(String::as_str).collect();
        if names != kind.observation_names() {
            return Err(misfit(
                "observation.names",
                format!(
                    "{names:?}: the observation of {} is {:?}",
                    kind.id(),
                    kind.observation_names()
                ),
            ));
        }
        let scaling = kind.observation_scaling();
        for (field, values, pick) in [
            ("observation.scale", &o.scale, 0),
            ("observation.offset", &o.offset, 1),
        ] {
            let theirs: Vec<f64> = scaling.iter().map(|s| [s.0, s.1][pick]).collect();
            let fits = values.len() == theirs.len()
                && values.iter().zip(&theirs).all(|(a, b)| close(*a, *b));
            if !fits {
                return Err(misfit(
                    field,
                    format!(
                        "{values:?}: {} scales its observation by {theirs:?}",
                        kind.id()
                    ),
                ));
            }
        }
        if !close(o.bound, OBSERVATION_BOUND as f64) {
            return Err(misfit(
                "observation.bound",
                format!(
                    "{}: the observations are clipped to ±{OBSERVATION_BOUND}",
                    o.bound
                ),
            ));
        }
        let channels: Vec<&str> = self.action.channels.iter().map(String::as_str).collect();
        if channels != kind.channels() {
            return Err(misfit(
                "action.channels",
                format!("{channels:?}: {} commands {:?}", kind.id(), kind.channels()),
            ));
        }
        for (field, values) in [
            ("action.low", &self.action.low),
            ("action.high", &self.action.high),
        ] {
            if values.len() != channels.len() {
                return Err(misfit(
                    field,
                    format!(
                        "{} values for the {} channels",
                        values.len(),
                        channels.len()
                    ),
                ));
            }
        }
        for (field, v) in [("control_period", self.control_period), ("dt", self.dt)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(misfit(field, format!("{v} s: must be positive")));
            }
        }
        Ok(kind)
    }

    /// Checks that `vehicle` can fly it: each channel there, with the range it was trained
    /// with; returns the channels' indices among the vehicle's.
    pub fn channels_of(&self, vehicle: &VehicleModel) -> Result<Vec<usize>, Misfit> {
        let a = &self.action;
        let set = &vehicle.actuators;
        let mut out = Vec::with_capacity(a.channels.len());
        for (k, name) in a.channels.iter().enumerate() {
            let field = format!("action.channels[{k}]");
            let Some(c) = set.channel(name) else {
                return Err(misfit(field, vehicle.unknown_channel(name)));
            };
            let ch = &set.channels[c];
            let (Some(&low), Some(&high)) = (a.low.get(k), a.high.get(k)) else {
                return Err(misfit(
                    field,
                    format!("`{name}` has no range in the contract"),
                ));
            };
            if !(close(ch.min, low) && close(ch.max, high)) {
                return Err(misfit(
                    field,
                    format!(
                        "`{name}` was trained on the range ({low:?}, {high:?}) {}; the vehicle `{}` has ({:?}, {:?})",
                        ch.unit, vehicle.spec.name, ch.min, ch.max
                    ),
                ));
            }
            out.push(c);
        }
        Ok(out)
    }

    /// Checks the sensors the observation reads: those it was trained on must be the ones the
    /// scenario has (`has(name)`) among those its task reads. Returns the scenario field to
    /// blame with the message.
    pub fn check_sensors(&self, kind: TaskKind, has: impl Fn(&str) -> bool) -> Result<(), Misfit> {
        for name in &self.observation.sensors {
            if !kind.observation_sensors().contains(&name.as_str()) {
                return Err(misfit(
                    "observation.sensors",
                    format!(
                        "`{name}`: the observation of {} reads {:?}",
                        kind.id(),
                        kind.observation_sensors()
                    ),
                ));
            }
        }
        for &name in kind.observation_sensors() {
            let trained = self.observation.sensors.iter().any(|s| s == name);
            match (trained, has(name)) {
                (true, false) => {
                    return Err(scenario_misfit(
                        format!("sensors.{name}"),
                        format!(
                            "the policy's observation reads the {name} sensor, which the scenario does not have: add `sensors: ({name}: (…))`"
                        ),
                    ));
                }
                (false, true) => {
                    return Err(scenario_misfit(
                        format!("sensors.{name}"),
                        format!(
                            "the policy was trained on the true {name}, and the scenario's {name} sensor would feed it its readings: remove `sensors.{name}` or export a policy trained with it"
                        ),
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The control period in physics steps of `dt` \[s\], the step of the world that is to fly
    /// it: the step it was trained with (to 10⁻⁹: another step flies other numerics), and the
    /// period a whole number of them.
    pub fn period_steps(&self, dt: f64) -> Result<u64, Misfit> {
        if !close(self.dt, dt) {
            return Err(scenario_misfit(
                "dt",
                format!(
                    "{dt:?} s: the policy was trained with steps of {:?} s (acting every {:?} s); fly it with that step",
                    self.dt, self.control_period
                ),
            ));
        }
        let steps = self.control_period / dt;
        let whole = steps.round();
        if whole < 1.0 || (steps - whole).abs() > 1e-9 * steps.max(1.0) {
            return Err(misfit(
                "control_period",
                format!(
                    "{:?} s is not a whole number of the steps of {dt:?} s",
                    self.control_period
                ),
            ));
        }
        Ok(whole as u64)
    }
}
