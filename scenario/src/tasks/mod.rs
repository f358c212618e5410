//! The training tasks of the gymnasium environments (`BevyHydro/…` in Python), in Rust: their
//! scenarios, actions, domain randomisation, episode draws, observations and rewards, once.
//! Python's environments ([`envs::TaskEnvs`] behind them) compute nothing of their own, and a
//! Bevy app flying a trained policy computes the same observation with the same code.
//!
//! Every task's action is its vehicle's controlled channels scaled to [−1, 1] (−1 a channel's
//! lower limit, +1 its upper: [`command`]); its observation is `f32`, clipped to
//! ±[`OBSERVATION_BOUND`]. The draws come from the sub-environment's own SplitMix64 stream, in
//! the order each task lists (seed `s` gives the same episode on any machine).

use std::f64::consts::PI;

use bevy_hydrodynamics::model::VehicleState;
use bevy_hydrodynamics::model::control::heading::wrap_angle;
use bevy_hydrodynamics::model::sensors::SplitMix64;
use bevy_hydrodynamics::model::vehicle_spec::VehicleSpec;
use bevy_hydrodynamics::plugins::sensor_suite::SensorSet;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

pub mod envs;

/// The bound of every observation's values: each is clipped to ±10.
pub const OBSERVATION_BOUND: f32 = 10.0;

/// The reward of a step in which the simulation diverged (NaN or runaway speed); the episode
/// terminates there.
pub const DIVERGED_REWARD: f64 = -100.0;

/// A registered training task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TaskKind {
    /// REMUS 100 holds a target depth 2–8 m from its start with its stern planes
    /// (`gym_remus_depth.ron`, `BevyHydro/RemusDepth-v0`).
    RemusDepth,
    /// REMUS 100 steers through three waypoints with its rudder, its depth held by the
    /// autopilot (`gym_remus_waypoints.ron`, `BevyHydro/RemusWaypoints-v0`).
    RemusWaypoints,
    /// The RRC ROV holds its start as a station in a current with its four thrusters
    /// (`gym_rov_station.ron`, `BevyHydro/RovStation-v0`).
    RovStation,
}

/// A vehicle-file value an episode scales by a uniform draw from `range`: a number, or every
/// number of a list (one factor for all).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaled {
    /// Its path in the vehicle file (an override's, `hydrodynamics.Coefficients.Mqq`).
    pub path: &'static str,
    /// The factor's range.
    pub range: (f64, f64),
}

/// What a task draws for each episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Randomisation {
    /// The horizontal current's speed \[m/s\] (its direction uniform over the compass).
    pub current: (f64, f64),
    /// The mass's factor.
    pub mass: (f64, f64),
    /// The buoyancy over the episode's weight (its mass × g).
    pub buoyancy: (f64, f64),
    /// One hydrodynamic coefficient (or set of them) scaled.
    pub coefficient: Scaled,
}

impl TaskKind {
    /// Every task, in the order of their ids.
    pub const ALL: [TaskKind; 3] = [Self::RemusDepth, Self::RemusWaypoints, Self::RovStation];

    /// Its id under the `BevyHydro` namespace.
    pub fn id(self) -> &'static str {
        match self {
            Self::RemusDepth => "RemusDepth-v0",
            Self::RemusWaypoints => "RemusWaypoints-v0",
            Self::RovStation => "RovStation-v0",
        }
    }

    /// The task of an id (with or without `BevyHydro/`); an unknown one names those there are.
    pub fn from_id(id: &str) -> Result<Self, String> {
        let bare = id.strip_prefix("BevyHydro/").unwrap_or(id);
        Self::ALL
            .into_iter()
            .find(|k| k.id() == bare)
            .ok_or_else(|| {
                let ids: Vec<_> = Self::ALL.iter().map(|k| k.id()).collect();
                format!("no task `{id}`; the tasks are {}", ids.join(", "))
            })
    }

    /// Its scenario, in `assets/scenarios/`.
    pub fn scenario(self) -> &'static str {
        match self {
            Self::RemusDepth => "gym_remus_depth.ron",
            Self::RemusWaypoints => "gym_remus_waypoints.ron",
            Self::RovStation => "gym_rov_station.ron",
        }
    }

    /// The channels an action commands, in its order.
    pub fn channels(self) -> &'static [&'static str] {
        match self {
            Self::RemusDepth => &["stern_plane"],
            Self::RemusWaypoints => &["rudder"],
            Self::RovStation => &[
                "lateral_port",
                "lateral_starboard",
                "vertical_fore",
                "vertical_aft",
            ],
        }
    }

    /// Physics steps per environment step (0.01 s each: an environment step of 0.1 s).
    pub fn frame_skip(self) -> u32 {
        10
    }

    /// Environment steps before an episode is truncated.
    pub fn max_steps(self) -> u32 {
        match self {
            Self::RemusDepth => 200,
            Self::RemusWaypoints => 600,
            Self::RovStation => 300,
        }
    }

    /// The observation's values, in order, with their scaling.
    pub fn observation_names(self) -> &'static [&'static str] {
        match self {
            Self::RemusDepth => &[
                "depth_error_m",
                "10_theta_rad",
                "10_q_rad_s",
                "10_w_m_s",
                "u_minus_1.5_m_s",
            ],
            Self::RemusWaypoints => &[
                "distance_over_50_m",
                "sin_bearing",
                "cos_bearing",
                "r_rad_s",
                "v_m_s",
                "waypoints_left_over_3",
            ],
            Self::RovStation => &[
                "station_forward_m",
                "station_starboard_m",
                "station_below_m",
                "heading_error_rad",
                "u_m_s",
                "v_m_s",
                "w_m_s",
                "r_rad_s",
            ],
        }
    }

    /// How many values an observation has.
    pub fn observation_len(self) -> usize {
        self.observation_names().len()
    }

    /// Each observation value's scale and offset, in [`Self::observation_names`] order: value
    /// = clip(scale × quantity + offset, ±[`OBSERVATION_BOUND`]), the quantities in SI units
    /// (depth: z − z_d, θ, q, w, u; waypoints: distance, sin and cos of the bearing, r, v, the
    /// waypoints left; station: forward, starboard, below, heading error, u, v, w, r).
    pub fn observation_scaling(self) -> &'static [(f64, f64)] {
        match self {
            Self::RemusDepth => &[
                (1.0, 0.0),
                (10.0, 0.0),
                (10.0, 0.0),
                (10.0, 0.0),
                (1.0, -1.5),
            ],
            Self::RemusWaypoints => &[
                (0.02, 0.0),
                (1.0, 0.0),
                (1.0, 0.0),
                (1.0, 0.0),
                (1.0, 0.0),
                (1.0 / 3.0, 0.0),
            ],
            Self::RovStation => &[(1.0, 0.0); 8],
        }
    }

    /// The sensors its observation reads where the scenario has them (`depth`: the depth error
    /// is the pressure sensor's reading, the truth without one).
    pub fn observation_sensors(self) -> &'static [&'static str] {
        match self {
            Self::RemusDepth => &["depth"],
            Self::RemusWaypoints | Self::RovStation => &[],
        }
    }

    /// What each episode draws, in this order: the current, the mass, the buoyancy, the
    /// coefficient.
    pub fn randomisation(self) -> Randomisation {
        match self {
            Self::RemusDepth => Randomisation {
                current: (0.0, 0.2),
                mass: (0.97, 1.03),
                buoyancy: (1.0, 1.03),
                coefficient: Scaled {
                    path: "hydrodynamics.Coefficients.Mqq",
                    range: (0.8, 1.2),
                },
            },
            Self::RemusWaypoints => Randomisation {
                current: (0.0, 0.2),
                mass: (0.97, 1.03),
                buoyancy: (1.0, 1.03),
                coefficient: Scaled {
                    path: "hydrodynamics.Coefficients.Nrr",
                    range: (0.8, 1.2),
                },
            },
            Self::RovStation => Randomisation {
                current: (0.2, 0.4),
                mass: (0.95, 1.05),
                buoyancy: (0.99, 1.01),
                coefficient: Scaled {
                    path: "hydrodynamics.Physical.quadratic_damping",
                    range: (0.8, 1.2),
                },
            },
        }
    }
}

/// A uniform draw from `[lo, hi)` (SplitMix64's (0, 1] turned over).
fn uniform(rng: &mut SplitMix64, (lo, hi): (f64, f64)) -> f64 {
    lo + (1.0 - rng.uniform()) * (hi - lo)
}

/// An episode's draw of the vehicle and the water.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// Overrides of the vehicle file (`rigid_body.mass=31.2`).
    pub vehicle: Vec<String>,
    /// The current, earth NED \[m/s\].
    pub current: [f64; 3],
}

impl Randomisation {
    /// An episode's draw for the vehicle `nominal` (the scenario's) in water of gravity `g`
    /// \[m/s²\]; the field and why where the coefficient's path holds no number there.
    pub fn draw(
        &self,
        rng: &mut SplitMix64,
        nominal: &VehicleSpec,
        g: f64,
    ) -> Result<Draw, String> {
        let speed = uniform(rng, self.current);
        let heading = uniform(rng, (-PI, PI));
        let mass = nominal.rigid_body.mass * uniform(rng, self.mass);
        let buoyancy = mass * g * uniform(rng, self.buoyancy);
        let factor = uniform(rng, self.coefficient.range);
        let scaled = scale_value(nominal, self.coefficient.path, factor)?;
        Ok(Draw {
            vehicle: vec![
                format!("rigid_body.mass={mass:?}"),
                format!("buoyancy.force={buoyancy:?}"),
                format!("{}={scaled}", self.coefficient.path),
            ],
            current: [speed * heading.cos(), speed * heading.sin(), 0.0],
        })
    }
}

/// The value at `path` of `spec` (a number or a list of numbers) times `factor`, written as an
/// override's value.
fn scale_value(spec: &VehicleSpec, path: &str, factor: f64) -> Result<String, String> {
    let tree = serde_json::to_value(spec).map_err(|e| e.to_string())?;
    let pointer = format!("/{}", path.replace('.', "/"));
    let missing = || format!("`{path}`: the vehicle `{}` has no number there", spec.name);
    let value = tree.pointer(&pointer).ok_or_else(missing)?;
    let scale = |v: &serde_json::Value| v.as_f64().map(|x| format!("{:?}", x * factor));
    match value {
        serde_json::Value::Array(items) => {
            let parts: Option<Vec<String>> = items.iter().map(scale).collect();
            Ok(format!("[{}]", parts.ok_or_else(missing)?.join(", ")))
        }
        v => scale(v).ok_or_else(missing),
    }
}

/// The channels' commands for an action in [−1, 1]: `low + (a + 1)/2 (high − low)`.
pub fn command(action: f64, low: f64, high: f64) -> f64 {
    low + (action + 1.0) * 0.5 * (high - low)
}

/// An episode's task: what it was drawn to reach and how far it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Episode {
    /// Holding a depth.
    Depth {
        /// The target depth \[m\].
        target: f64,
    },
    /// Flying through waypoints.
    Waypoints {
        /// The waypoints (north, east) \[m\].
        points: [[f64; 2]; 3],
        /// The waypoint flown to (3: all reached).
        index: usize,
        /// The distance to it at the last step \[m\].
        distance: f64,
    },
    /// Holding a station.
    Station {
        /// North, east, depth \[m\] and heading \[rad\] to hold.
        station: [f64; 4],
    },
}

/// Within this distance \[m\] a waypoint is reached.
pub const WAYPOINT_ACCEPTANCE: f64 = 5.0;

/// What an episode aims at, as a scenario flying a policy writes it (`policy: (…, goal:
/// Depth(target: 15.0))`): the part of an [`Episode`] that is drawn, not what it has done.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum Goal {
    /// The depth to hold \[m\] (`RemusDepth-v0`).
    Depth {
        /// The target depth \[m\].
        target: f64,
    },
    /// The waypoints to fly through, (north, east) \[m\] (`RemusWaypoints-v0`).
    Waypoints {
        /// The waypoints, in order.
        points: [[f64; 2]; 3],
    },
    /// The station to hold: north, east, depth \[m\] and heading \[rad\] (`RovStation-v0`).
    Station {
        /// North, east, depth, heading.
        station: [f64; 4],
    },
}

impl Goal {
    /// The station at `eta`: its position and heading (a station episode's goal, the start).
    pub fn station_at(eta: &Vector6<f64>) -> Self {
        Self::Station {
            station: [eta[0], eta[1], eta[2], eta[5]],
        }
    }

    /// The task whose episodes have goals of this kind.
    pub fn task(&self) -> TaskKind {
        match self {
            Self::Depth { .. } => TaskKind::RemusDepth,
            Self::Waypoints { .. } => TaskKind::RemusWaypoints,
            Self::Station { .. } => TaskKind::RovStation,
        }
    }

    /// Its numbers, each finite, or the first that is not (its index among them).
    pub fn check(&self) -> Result<(), String> {
        let values: Vec<f64> = match self {
            Self::Depth { target } => vec![*target],
            Self::Waypoints { points } => points.iter().flatten().copied().collect(),
            Self::Station { station } => station.to_vec(),
        };
        match values.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(format!(
                "value {k} of the goal, {}, is not a finite number",
                values[k]
            )),
            None => Ok(()),
        }
    }

    /// The episode of this goal for a vehicle starting at `eta` (the first waypoint's
    /// distance measured from it, as [`TaskKind::start`] does).
    pub fn episode(&self, eta: &Vector6<f64>) -> Episode {
        match *self {
            Self::Depth { target } => Episode::Depth { target },
            Self::Waypoints { points } => Episode::Waypoints {
                points,
                index: 0,
                distance: waypoint(&points, 0, eta).0,
            },
            Self::Station { station } => Episode::Station { station },
        }
    }

    /// The goal as a scenario override's value, JSON (`policy.goal={"Depth":{"target":15.0}}`),
    /// every number to the bit.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

impl Episode {
    /// What it aims at.
    pub fn goal(&self) -> Goal {
        match *self {
            Self::Depth { target } => Goal::Depth { target },
            Self::Waypoints { points, .. } => Goal::Waypoints { points },
            Self::Station { station } => Goal::Station { station },
        }
    }
}

/// The depth sensor's last reading in `sensors` \[m\], if it has one.
pub fn depth_reading(sensors: Option<&SensorSet>) -> Option<f64> {
    sensors.and_then(|s| s.depth.as_ref()?.reading)
}

impl TaskKind {
    /// An episode's task drawn from `rng`, the vehicle at `start`: the target depth 2–8 m
    /// above or below it; three waypoints on 40–70 m legs, each turning up to 90° from the
    /// last (the first from the start's heading); the start itself as the station.
    pub fn start(self, rng: &mut SplitMix64, start: &VehicleState) -> Episode {
        let eta = start.eta();
        match self {
            Self::RemusDepth => {
                let sign = if rng.uniform() <= 0.5 { -1.0 } else { 1.0 };
                Episode::Depth {
                    target: eta[2] + sign * uniform(rng, (2.0, 8.0)),
                }
            }
            Self::RemusWaypoints => {
                let (mut x, mut y, mut course) = (eta[0], eta[1], eta[5]);
                let mut points = [[0.0; 2]; 3];
                for p in &mut points {
                    course += uniform(rng, (-PI / 2.0, PI / 2.0));
                    let leg = uniform(rng, (40.0, 70.0));
                    (x, y) = (x + leg * course.cos(), y + leg * course.sin());
                    *p = [x, y];
                }
                Episode::Waypoints {
                    points,
                    index: 0,
                    distance: waypoint(&points, 0, &eta).0,
                }
            }
            Self::RovStation => Goal::station_at(&eta).episode(&eta),
        }
    }
}

/// The distance \[m\] and bearing relative to the heading \[rad\] to waypoint `index` of
/// `points` (the last once all are reached).
fn waypoint(points: &[[f64; 2]; 3], index: usize, eta: &Vector6<f64>) -> (f64, f64) {
    let [wx, wy] = points[index.min(points.len() - 1)];
    let (dx, dy) = (wx - eta[0], wy - eta[1]);
    (dx.hypot(dy), wrap_angle(dy.atan2(dx) - eta[5]))
}

/// The station in body axes (forward, starboard, below) \[m\] and the heading error \[rad\].
fn station_errors(station: &[f64; 4], eta: &Vector6<f64>) -> [f64; 4] {
    let [n, e, z, psi] = *station;
    let (dx, dy, dz) = (n - eta[0], e - eta[1], z - eta[2]);
    let (s, c) = eta[5].sin_cos();
    [
        c * dx + s * dy,
        -s * dx + c * dy,
        dz,
        wrap_angle(psi - eta[5]),
    ]
}

/// `values` as an observation: `f32`, each clipped to ±[`OBSERVATION_BOUND`].
fn clipped(values: &[f64], out: &mut [f32]) {
    for (o, &v) in out.iter_mut().zip(values) {
        *o = (v as f32).clamp(-OBSERVATION_BOUND, OBSERVATION_BOUND);
    }
}

impl Episode {
    /// The observation ([`TaskKind::observation_names`]) of a vehicle at `eta` moving at `nu`
    /// (as [`VehicleState::eta`] and the body's `HydroState` give them) with the depth sensor's
    /// last reading `depth` (\[m\], `None` without one or before its first), into `out`:
    /// - depth: the depth error as the pressure sensor reads it (the truth without a reading),
    ///   10 θ, 10 q, 10 w, u − 1.5 (scaled so that a good linear policy has gains of order
    ///   one);
    /// - waypoints: the distance to the waypoint / 50 m, sin and cos of its bearing relative
    ///   to the heading, r, v, the waypoints left / 3;
    /// - station: the station in body axes, the heading error, u, v, w, r.
    ///
    /// [`TaskKind::observation_scaling`] gives the scale and offset of each.
    pub fn observe(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        depth: Option<f64>,
        out: &mut [f32],
    ) {
        match self {
            Episode::Depth { target } => {
                let z = depth.filter(|z| z.is_finite()).unwrap_or(eta[2]);
                let v = [
                    z - target,
                    10.0 * eta[4],
                    10.0 * nu[4],
                    10.0 * nu[2],
                    nu[0] - 1.5,
                ];
                clipped(&v, out);
            }
            Episode::Waypoints { points, index, .. } => {
                let (d, b) = waypoint(points, *index, eta);
                let left = points.len().saturating_sub(*index) as f64 / 3.0;
                clipped(&[d / 50.0, b.sin(), b.cos(), nu[5], nu[1], left], out);
            }
            Episode::Station { station } => {
                let [fx, fy, dz, dpsi] = station_errors(station, eta);
                clipped(&[fx, fy, dz, dpsi, nu[0], nu[1], nu[2], nu[5]], out);
            }
        }
    }

    /// The step's reward and whether the task ended, from the state the step ended in and the
    /// commands it flew (`high` the channels' upper limits, which scale them):
    /// - depth: −((z − z_d)² + 2 θ²)/10 − 0.01 a²; ended when |z − z_d| > 15 m;
    /// - waypoints: the distance gained towards the waypoint \[m\] − 0.01 a², +10 on reaching
    ///   it (within [`WAYPOINT_ACCEPTANCE`]); ended with the last reached;
    /// - station: −(horizontal distance² + depth error² + heading error²) − 0.001 |a|²;
    ///   ended beyond 10 m from it.
    pub fn reward(&mut self, eta: &Vector6<f64>, commands: &[f64], high: &[f64]) -> (f64, bool) {
        let effort: f64 = commands
            .iter()
            .zip(high)
            .map(|(c, h)| (c / h) * (c / h))
            .sum();
        match self {
            Episode::Depth { target } => {
                let e = eta[2] - *target;
                let reward = -(e * e + 2.0 * eta[4] * eta[4]) / 10.0 - 0.01 * effort;
                (reward, e.abs() > 15.0)
            }
            Episode::Waypoints {
                points,
                index,
                distance,
            } => {
                let mut d = waypoint(points, *index, eta).0;
                let mut reward = *distance - d - 0.01 * effort;
                // once all are reached (a caller stepping on past the end) none pays again
                if d < WAYPOINT_ACCEPTANCE && *index < points.len() {
                    reward += 10.0;
                    *index += 1;
                    if *index < points.len() {
                        d = waypoint(points, *index, eta).0;
                    }
                }
                *distance = d;
                (reward, *index >= points.len())
            }
            Episode::Station { station } => {
                let [fx, fy, dz, dpsi] = station_errors(station, eta);
                let reward = -(fx * fx + fy * fy + dz * dz + dpsi * dpsi) - 0.001 * effort;
                (reward, fx.hypot(fy) > 10.0)
            }
        }
    }
}

#[cfg(test)]
mod tests;
