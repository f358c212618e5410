//! The command line, and what the demo starts with.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bevy::prelude::*;
use bevy_hydrodynamics::model::math::rzyx;
use bevy_hydrodynamics::nalgebra::{Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;
use clap::Parser;
use hydro_scenario::scenario::{self, LoadedScenario};

/// Command-line options of `hydro_demo`.
#[derive(Parser, Debug, Clone, Default)]
#[command(
    name = "hydro_demo",
    about = "Fly the vehicles of bevy_hydrodynamics in an underwater scene.",
    after_help = "Keys: press H in the window for the full list."
)]
pub struct DemoOptions {
    /// Vehicle file to fly (RON, as in assets/vehicles/). The other `.ron` files of its folder
    /// are the ones `Tab` cycles through. Default: assets/vehicles/remus100.ron.
    #[arg(long, value_name = "FILE", conflicts_with = "scenario")]
    pub vehicle: Option<PathBuf>,
    /// Scenario file to play (as for hydro-headless): its vehicle, start, water and input
    /// schedule. Any flight key takes over from the schedule.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// A trained policy (ONNX, exported by `bevy_hydro.onnx`) flying the vehicle from the
    /// start; `M` hands control between keyboard, autopilot and policy. A played scenario's
    /// `policy` is flown without it.
    #[arg(long, value_name = "FILE.onnx")]
    pub policy: Option<PathBuf>,
    /// Render `--frames` frames, save the last as this PNG and exit.
    #[arg(long, value_name = "PATH", value_parser = parse_png_path)]
    pub screenshot: Option<PathBuf>,
    /// Frames to render before the screenshot.
    #[arg(long, value_name = "N", default_value_t = 60, requires = "screenshot")]
    pub frames: u32,
    /// Window size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
}

fn parse_png_path(s: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(s);
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        Ok(path)
    } else {
        Err(format!(
            "`{s}`: a screenshot is saved as PNG; give a path ending in .png"
        ))
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let parse = |v: &str| {
        v.parse::<u32>()
            .ok()
            .filter(|v| (64..=8192).contains(v))
            .ok_or_else(|| format!("`{v}`: a size must be a whole number from 64 to 8192"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Why the demo cannot start (reported before any window opens).
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The scenario file is missing, malformed or invalid.
    #[error(transparent)]
    Scenario(#[from] FileError),
    /// The policy file is missing, corrupt or its contract is unknown.
    #[error(transparent)]
    Policy(#[from] hydro_scenario::policy::PolicyError),
    /// The vehicle file or folder does not exist.
    #[error("{path}: {message}")]
    Vehicle {
        /// The path given.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Everything the simulation starts from: which vehicle file, where, in what water, and the
/// scenario to play (if any).
#[derive(Resource, Clone, Debug)]
pub struct StartPlan {
    /// Folder of the vehicle files (the `vehicles://` asset source).
    pub vehicle_dir: PathBuf,
    /// The vehicle files of that folder (file names, sorted); `Tab` cycles through them.
    pub vehicle_files: Vec<String>,
    /// Index into `vehicle_files` of the vehicle to start with.
    pub first_vehicle: usize,
    /// `PATH=VALUE` overrides for the first vehicle (a scenario's `vehicle_overrides`).
    pub overrides: Vec<String>,
    /// Start pose and velocity. A vehicle the scenario does not fly starts here too, at rest
    /// unless it has every channel of `initial_commands` (see [`StartPlan::free_start`]).
    pub initial: InitialState,
    /// The water.
    pub environment: Environment,
    /// Fixed physics step \[s\].
    pub dt: f64,
    /// Divergence limits.
    pub settings: HydroSettings,
    /// The scenario whose input schedule is played, if one was given (with its vehicle as
    /// loaded, its actuators' initial state and its schedule resolved to the channels).
    pub scenario: Option<LoadedScenario>,
    /// Commands by channel name [the channels' units] held at the start of a free flight, and
    /// the actuators' state then (a shaft already turning): `{"propeller": 25.0}`. Clamped to
    /// each channel's range; a channel the vehicle lacks is left out.
    pub initial_commands: BTreeMap<String, f64>,
    /// Depth of the seabed \[m\], below the start.
    pub seabed_depth: f64,
    /// The policy flying the vehicle, if any ([`crate::policy`]).
    pub policy: Option<crate::policy::DemoPolicy>,
}

/// The folder of the workspace's `assets/` (the demo is run from the repository).
pub fn assets_dir() -> PathBuf {
    let from_manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    from_manifest
        .canonicalize()
        .unwrap_or_else(|_| PathBuf::from("assets"))
}

/// A vehicle file shipped in `assets/vehicles/`, loaded (for the unit tests).
#[cfg(test)]
pub(crate) fn shipped_vehicle(name: &str) -> bevy_hydrodynamics::model::VehicleModel {
    let path = assets_dir().join("vehicles").join(name);
    bevy_hydrodynamics::files::load_vehicle(&path, &[]).expect("vehicle file")
}

/// The `.ron` files of `dir`, sorted by name.
pub fn ron_files(dir: &Path) -> std::io::Result<Vec<String>> {
    let mut files: Vec<String> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "ron"))
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    files.sort();
    Ok(files)
}

/// Seabed this far below the start, and never shallower than [`MIN_SEABED_DEPTH`] \[m\].
const SEABED_BELOW_START: f64 = 30.0;
/// Shallowest seabed \[m\].
const MIN_SEABED_DEPTH: f64 = 40.0;

impl StartPlan {
    /// What `options` ask for. Scenario files are loaded and checked here, so a bad one is
    /// reported before the window opens; a bad vehicle file is not fatal (the demo shows the
    /// error and waits for the file to be mended).
    pub fn from_options(options: &DemoOptions) -> Result<Self, StartError> {
        let mut plan = match &options.scenario {
            Some(path) => Self::from_scenario(path)?,
            None => {
                let file = options
                    .vehicle
                    .clone()
                    .unwrap_or_else(|| assets_dir().join("vehicles/remus100.ron"));
                Self::from_vehicle(&file)?
            }
        };
        plan.policy =
            crate::policy::DemoPolicy::of(options.policy.as_deref(), plan.scenario.as_ref())?;
        Ok(plan)
    }

    fn locate(file: &Path) -> Result<(PathBuf, Vec<String>, usize), StartError> {
        let bad = |message: String| StartError::Vehicle {
            path: file.to_path_buf(),
            message,
        };
        if !file.is_file() {
            return Err(bad("no such vehicle file".into()));
        }
        let file = file
            .canonicalize()
            .map_err(|e| bad(format!("cannot resolve the path: {e}")))?;
        let dir = file
            .parent()
            .map(Path::to_path_buf)
            .ok_or_else(|| bad("the file has no folder".into()))?;
        let name = file
            .file_name()
            .and_then(|n| n.to_str())
            .map(str::to_string)
            .ok_or_else(|| bad("the file name is not valid UTF-8".into()))?;
        let mut files = ron_files(&dir).map_err(|e| bad(format!("cannot list its folder: {e}")))?;
        if !files.contains(&name) {
            files.push(name.clone());
            files.sort();
        }
        let index = files.iter().position(|f| *f == name).unwrap_or(0);
        Ok((dir, files, index))
    }

    /// A free flight of the vehicle in `file`: 12 m deep, heading north; a vehicle with a
    /// `propeller` channel is under way at 1.5 m/s with its shaft at [`CRUISE_SHAFT_SPEED`]
    /// (REMUS's 1500 rpm), any other starts at rest.
    pub fn from_vehicle(file: &Path) -> Result<Self, StartError> {
        let (vehicle_dir, vehicle_files, first_vehicle) = Self::locate(file)?;
        let depth = 12.0;
        Ok(Self {
            vehicle_dir,
            vehicle_files,
            first_vehicle,
            overrides: Vec::new(),
            initial: InitialState {
                position: Vector3::new(0.0, 0.0, depth),
                attitude: rzyx(0.0, 0.0, 0.0),
                nu: Vector6::new(1.5, 0.0, 0.0, 0.0, 0.0, 0.0),
            },
            environment: Environment::default(),
            dt: 0.01,
            settings: HydroSettings::default(),
            scenario: None,
            initial_commands: BTreeMap::from([("propeller".to_string(), CRUISE_SHAFT_SPEED)]),
            seabed_depth: (depth + SEABED_BELOW_START).max(MIN_SEABED_DEPTH),
            policy: None,
        })
    }

    /// A scenario played as the headless runner plays it.
    pub fn from_scenario(path: &Path) -> Result<Self, StartError> {
        let loaded = scenario::load(path, &[])?;
        let (vehicle_dir, vehicle_files, first_vehicle) = Self::locate(&loaded.vehicle_path)?;
        let s = loaded.scenario.clone();
        Ok(Self {
            vehicle_dir,
            vehicle_files,
            first_vehicle,
            overrides: s.vehicle_overrides.clone(),
            initial: s.initial_state(),
            environment: s.environment,
            dt: s.dt,
            settings: HydroSettings {
                max_speed: s.divergence.max_speed,
                max_angular_speed: s.divergence.max_angular_speed,
            },
            initial_commands: s.initial.actuators.clone(),
            seabed_depth: s
                .seabed
                .unwrap_or((s.initial.position[2] + SEABED_BELOW_START).max(MIN_SEABED_DEPTH)),
            policy: crate::policy::DemoPolicy::of(None, Some(&loaded))?,
            scenario: Some(loaded),
        })
    }

    /// The scenario's start for `model`, if the scenario flies it: the file it names is the
    /// one at `index`, and its channels are the ones the schedule was resolved to (an edit that
    /// changes the actuators ends the schedule).
    pub fn scenario_for(&self, index: usize, model: &VehicleModel) -> Option<&LoadedScenario> {
        self.scenario.as_ref().filter(|s| {
            index == self.first_vehicle
                && s.vehicle.actuators.channel_names() == model.actuators.channel_names()
        })
    }

    /// Where and how a vehicle the scenario does not fly starts: at [`Self::initial`], its
    /// actuators at their files' initial state with [`Self::initial_commands`] over them; under
    /// way only if it has every one of those channels (a vehicle without a propeller starts at
    /// rest).
    pub fn free_start(&self, model: &VehicleModel) -> (InitialState, ActuatorState) {
        let set = &model.actuators;
        let mut actuators = set.initial_state();
        let mut under_way = true;
        for (name, &value) in &self.initial_commands {
            let Some(k) = set.channel(name) else {
                under_way = false;
                continue;
            };
            let ch = &set.channels[k];
            let value = value.clamp(ch.min, ch.max);
            let x = set.follower(k);
            actuators.commands[k] = value;
            actuators.state[x] = value;
            actuators.acting[x] = value;
        }
        let mut initial = self.initial;
        if !under_way {
            initial.nu = Vector6::zeros();
        }
        (initial, actuators)
    }
}

/// The shaft speed a free flight starts with on a vehicle with a `propeller` \[rev/s\]: REMUS's
/// 1500 rpm (Prestero 2001), which holds its 1.5 m/s.
pub const CRUISE_SHAFT_SPEED: f64 = 25.0;
