//! Vehicles flown by policies trained in Python: an ONNX file exported by `bevy_hydro.onnx`
//! (a numpy linear policy, or Stable-Baselines3 PPO's deterministic actor) carries its contract
//! (the environment, the observation's names, order and scaling, the action's channels and
//! ranges, the control period) in its metadata; [`OnnxPolicy`] reads it with tract (pure Rust)
//! and [`PolicyPilot`] flies a vehicle by it in
//! [`HydroSystems::Control`](bevy_hydrodynamics::HydroSystems::Control), computing the
//! observation with the code the Python environments use ([`crate::tasks`]) and holding each
//! action over its control period, as the environment does.
//!
//! In a game: load the file once, give each body a pilot, add [`PolicyPlugin`] beside
//! `HydroPlugins` (the scenario runner's app has it):
//!
//! ```no_run
//! use std::path::Path;
//! use std::sync::Arc;
//! use hydro_scenario::policy::{OnnxPolicy, PolicyPilot, PolicyPlugin};
//! use hydro_scenario::tasks::Goal;
//!
//! let policy = Arc::new(OnnxPolicy::load(Path::new("assets/policies/remus_depth.onnx"))?);
//! let remus = bevy_hydrodynamics::files::load_vehicle(Path::new("assets/vehicles/remus100.ron"), &[])?;
//! // the contract checked against the vehicle: its channels and their ranges, a control period
//! // of whole fixed steps of 0.01 s, a goal of the policy's task
//! let pilot = PolicyPilot::new(policy, &remus, Goal::Depth { target: 15.0 }, 0.01)?;
//! // app.add_plugins(PolicyPlugin::default()); commands.entity(body).insert(pilot);
//! # let _ = (pilot, PolicyPlugin::default());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A scenario's `policy: (file: "…", goal: Depth(target: 15.0))` puts one on its vehicle, so
//! that `hydro-headless run`, sweeps and a scenario's expectations evaluate a policy. The
//! loading and flying are the crate's `policy` feature (tract); without it a scenario naming a
//! policy is refused at load, naming the feature. The contract ([`Contract`], what an
//! environment's policies are trained on: [`Contract::of_envs`]) is always here.

mod contract;
#[cfg(feature = "policy")]
mod onnx;
#[cfg(feature = "policy")]
mod pilot;

pub use contract::{
    ActionContract, CONTRACT_KEY, CONTRACT_VERSION, Contract, Misfit, ObservationContract,
    suite_has,
};
#[cfg(feature = "policy")]
pub use onnx::{OnnxPolicy, PolicyError};
#[cfg(feature = "policy")]
pub use pilot::{LoadedPolicy, PolicyPilot, PolicyPlugin, fly_policies};
/// tract's ONNX front end, for callers working with a policy's graph or its protobuf
/// (`tract_onnx::pb::ModelProto`).
#[cfg(feature = "policy")]
pub use tract_onnx;

#[cfg(not(feature = "policy"))]
mod absent {
    use std::path::Path;

    use bevy::prelude::EntityCommands;
    use bevy_hydrodynamics::model::{SpecError, VehicleModel};
    use bevy_hydrodynamics::prelude::Controller;

    use crate::scenario::{LoadedAutopilot, Scenario, bad};

    /// A scenario's policy; this build has none (the `policy` feature is off), so no value of
    /// it exists.
    #[derive(Clone, Debug)]
    pub enum LoadedPolicy {}

    impl LoadedPolicy {
        /// Refuses a scenario's policy: this build reads no ONNX file.
        pub fn resolve(
            scenario: &Scenario,
            _path: &Path,
            _vehicle: &VehicleModel,
            _autopilot: Option<&LoadedAutopilot>,
        ) -> Result<Option<Self>, SpecError> {
            match scenario.policy {
                Some(_) => Err(bad(
                    "policy",
                    "this build flies no policies: build hydro_scenario with its `policy` feature (tract)".into(),
                )),
                None => Ok(None),
            }
        }
    }

    impl Controller for LoadedPolicy {
        fn insert(&self, _entity: &mut EntityCommands, _vehicle: &VehicleModel) {
            match *self {}
        }
    }
}

#[cfg(not(feature = "policy"))]
pub use absent::LoadedPolicy;
