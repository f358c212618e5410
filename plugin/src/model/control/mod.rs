//! Controllers: plain structs with explicit state, `update(setpoint, measured, dt) → command`,
//! no clock or ECS inside (the Bevy layer is [`crate::plugins::control`]).
//!
//! | controller | file | law |
//! |---|---|---|
//! | PID with derivative filter, anti-windup, output and rate limits, bumpless enable | [`pid`] | Åström & Hägglund 2006 ch. 3 |
//! | REMUS depth/pitch cascade | [`depth_pitch`] | seed 001 ch. 4, Prestero 2001 ch. 9 |
//! | heading autopilot with a turn-rate limit | [`heading`] | PID on the wrapped error |
//! | surge speed through the shaft speed | [`speed`] | feedforward + PID |
//! | a glider's yo-yo between two depths by its buoyancy engine | [`yo_yo`] | relay with hysteresis |
//! | station keeping in surge, heave and yaw (into a current) | [`station`] | PIDs on the heading-frame errors |
//! | seed 003's underactuated circle tracking (surge and yaw thrust, sway free) | [`tracking`] | seed 003 eqs 30–70 corrected; Lefeber et al. 2003 |
//! | go to a point with a final heading (surge and yaw thrust) | [`goto`] | Aicardi et al. 1995 |
//! | line-of-sight waypoint guidance with a depth profile | [`los`] | Fossen 2011 §10.3.2 |
//! | the linear depth-plane model the cascade is designed on | [`pitch_model`] | seed 001 eq 4.10–4.16 |
//! | depth + heading + speed loops composed, resolved to a vehicle's channels | [`autopilot`] | |
//! | rise time, settling time, overshoot of a step | [`step_response`] | as MATLAB's `stepinfo` |

pub mod autopilot;
pub mod depth_pitch;
pub mod goto;
pub mod heading;
pub mod los;
pub mod pid;
pub mod pitch_model;
pub mod speed;
pub mod station;
pub mod step_response;
pub mod tracking;
pub mod yo_yo;

pub use autopilot::{Autopilot, AutopilotSpec, Output, Setpoints, Target};
pub use depth_pitch::{DepthPitchCascade, DepthPitchGains};
pub use goto::{GotoController, GotoGains, GotoTarget};
pub use heading::{HeadingAutopilot, HeadingGains, wrap_angle};
pub use los::{LosCommand, LosGains, LosGuidance, Waypoint};
pub use pid::{AntiWindup, Pid, PidGains};
pub use speed::{SpeedController, SpeedGains};
pub use station::{Station, StationGains, StationKeeper};
pub use step_response::{StepFigures, step_figures, stepinfo};
pub use tracking::{Circle, PlanarModel, TrackingController, TrackingGains, TrackingModel};
pub use yo_yo::{YoYo, YoYoGains};
