//! The Rust side of one Python fleet: a [`FleetSimulation`] (every vehicle in one world,
//! colliding through Rapier) with the channels Python controls of each vehicle, free of any
//! Python type (so that it can be stepped with the GIL released).

use std::path::PathBuf;

use hydro_scenario::app::after_removals;
use hydro_scenario::fleet::{self, FleetMember, FleetSimulation, Loaded};
use hydro_scenario::sensor_telemetry;

use crate::core::{
    STATE_LEN, channel_ranges, check_values, controlled_channels, diverged_message,
    no_non_send_data, sensor_names, write_state,
};

/// A loaded fleet and what Python controls of each vehicle.
pub struct FleetCore {
    /// The simulation.
    pub sim: FleetSimulation,
    /// The scenario file.
    path: PathBuf,
    /// The constructor's overrides.
    base: Vec<String>,
    /// The channel names the constructor asked for (`None`: every channel of each vehicle).
    requested: Option<Vec<String>>,
    /// For each vehicle, the indices of its controlled channels.
    controlled: Vec<Vec<usize>>,
    /// Where each vehicle's values start in a flat action; the last entry is its length.
    offsets: Vec<usize>,
    /// Each vehicle's controlled channels' names.
    names: Vec<Vec<String>>,
    /// Every controlled channel's (lower, upper) limits, flat in the order of an action.
    limits: (Vec<f64>, Vec<f64>),
}

// SAFETY: as for `crate::core::Core`: a headless `App` is `!Send`/`!Sync` only for its runner
// and a sub-app's extract closure (neither used or present here), and `FleetCore::load`
// refuses a world holding `!Send` data. A `FleetCore` is only stepped through `&mut` and read
// through `&` without interior mutation.
unsafe impl Send for FleetCore {}
// SAFETY: as above; `&FleetCore` only reads the world.
unsafe impl Sync for FleetCore {}

impl FleetCore {
    /// Loads the fleet scenario with `overrides`; `controlled` names the channels Python
    /// commands on every vehicle (`None`: each vehicle's every channel).
    pub fn load(
        path: PathBuf,
        overrides: Vec<String>,
        controlled: Option<Vec<String>>,
    ) -> Result<Self, String> {
        let fleet = match fleet::load_any(&path, &overrides).map_err(|e| e.to_string())? {
            Loaded::Fleet(f) => *f,
            Loaded::One(_) => {
                return Err(format!(
                    "{}: the scenario holds one vehicle (it has no `fleet`); step it with Simulator",
                    path.display()
                ));
            }
        };
        let channels = fleet
            .members
            .iter()
            .map(|m| {
                controlled_channels(&m.loaded.vehicle, controlled.as_deref())
                    .map_err(|e| format!("vehicle `{}`: {e}", m.name))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut offsets = vec![0];
        let (mut names, mut limits) = (Vec::new(), (Vec::new(), Vec::new()));
        for (m, c) in fleet.members.iter().zip(&channels) {
            offsets.push(offsets[offsets.len() - 1] + c.len());
            let (n, lo, hi) = channel_ranges(&m.loaded.vehicle, c);
            names.push(n);
            limits.0.extend(lo);
            limits.1.extend(hi);
        }
        let sim = FleetSimulation::new(fleet);
        no_non_send_data(&sim.app)?;
        Ok(Self {
            sim,
            path,
            base: overrides,
            requested: controlled,
            controlled: channels,
            offsets,
            names,
            limits,
        })
    }

    /// Reloads the fleet with the constructor's overrides and `extra`.
    pub fn reset(&mut self, extra: &[String]) -> Result<(), String> {
        let mut overrides = self.base.clone();
        overrides.extend_from_slice(extra);
        let fresh = Self::load(self.path.clone(), overrides, self.requested.clone())?;
        if let Some(change) = self.layout_change(&fresh) {
            return Err(format!(
                "the overrides {extra:?} change the fleet's vehicles or channels ({change}); make a new FleetSimulator"
            ));
        }
        // all but the constructor's overrides anew (a vehicle override may change a limit)
        let base = std::mem::take(&mut self.base);
        *self = Self { base, ..fresh };
        Ok(())
    }

    /// How `fresh` lays out its actions and states otherwise than this fleet, if it does: a
    /// vehicle's name or its controlled channels' names (and so their number) at the same
    /// place, or the number of vehicles. The caller's arrays would still fit a layout with
    /// the same counts, but their rows and columns would mean other vehicles and channels.
    fn layout_change(&self, fresh: &Self) -> Option<String> {
        let (old, new) = (&self.sim.members, &fresh.sim.members);
        if old.len() != new.len() {
            return Some(format!("{} vehicles, not {}", new.len(), old.len()));
        }
        let rows = old.iter().zip(new).zip(self.names.iter().zip(&fresh.names));
        rows.enumerate().find_map(|(i, ((a, b), (ca, cb)))| {
            (a.name != b.name)
                .then(|| format!("vehicle {i} is `{}`, not `{}`", b.name, a.name))
                .or_else(|| {
                    (ca != cb)
                        .then(|| format!("vehicle {i} (`{}`) controls {cb:?}, not {ca:?}", a.name))
                })
        })
    }

    /// The number of vehicles.
    pub fn vehicle_count(&self) -> usize {
        self.sim.members.len()
    }

    /// Where each vehicle's values start in a flat action; the last entry is its length.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Each vehicle's controlled channels' names.
    pub fn channel_names(&self) -> &[Vec<String>] {
        &self.names
    }

    /// Every controlled channel's (lower, upper) limits, flat in the order of an action.
    pub fn limits(&self) -> &(Vec<f64>, Vec<f64>) {
        &self.limits
    }

    /// The number of controlled channels every vehicle has, if they all have the same.
    pub fn common_width(&self) -> Option<usize> {
        let w = self.controlled.first().map_or(0, Vec::len);
        self.controlled.iter().all(|c| c.len() == w).then_some(w)
    }

    /// Checks a flat action: each vehicle's values in turn, finite ([`check_values`]).
    pub fn check_action(&self, action: &[f64]) -> Result<(), String> {
        let total = self.offsets[self.vehicle_count()];
        if action.len() != total {
            return Err(format!(
                "an action has {} values; this fleet controls {total} channels over {} vehicles",
                action.len(),
                self.vehicle_count()
            ));
        }
        for (i, (m, names)) in self.sim.members.iter().zip(&self.names).enumerate() {
            let own = self.offsets[i]..self.offsets[i + 1];
            check_values(&action[own], names)
                .map_err(|e| format!("vehicle {i} (`{}`): {e}", m.name))?;
        }
        Ok(())
    }

    /// Runs `repeat` steps with the flat `action` on each running vehicle's controlled
    /// channels. A vehicle that diverges leaves the world (the others go on); returns which
    /// vehicles have diverged.
    pub fn step(&mut self, action: &[f64], repeat: usize) -> Vec<bool> {
        for _ in 0..repeat {
            let (controlled, offsets) = (&self.controlled, &self.offsets);
            self.sim.step_with(|i, commands| {
                let values = &action[offsets[i]..offsets[i + 1]];
                for (&k, &a) in controlled[i].iter().zip(values) {
                    commands[k] = a;
                }
            });
            self.stop_diverged();
        }
        self.sim
            .members
            .iter()
            .map(|m| m.diverged.is_some())
            .collect()
    }

    /// Stops the running vehicles the plugin found diverged in the last step.
    fn stop_diverged(&mut self) {
        let mut removed = false;
        for i in 0..self.vehicle_count() {
            if self.sim.members[i].diverged.is_some() {
                continue;
            }
            if let Some(d) = self.sim.plugin_divergence(i) {
                self.sim.stop(i, d);
                removed = true;
            }
        }
        if removed {
            after_removals(&mut self.sim.app);
        }
    }

    /// Why each vehicle diverged (`None`: it did not).
    pub fn diverged(&self) -> Vec<Option<String>> {
        let why = |m: &FleetMember| m.diverged.as_ref().map(diverged_message);
        self.sim.members.iter().map(why).collect()
    }

    /// Writes vehicle `i`'s η, ν into `out` (length [`STATE_LEN`]); NaN once it diverged.
    pub fn state(&self, i: usize, out: &mut [f64]) {
        if self.sim.members[i].diverged.is_some() {
            out[..STATE_LEN].fill(f64::NAN);
            return;
        }
        write_state(&self.sim.row(i), out);
    }

    /// Vehicle `i`'s sensor readings (NaN: none, or it diverged).
    pub fn sensors(&self, i: usize) -> Vec<f64> {
        let m = &self.sim.members[i];
        let Some(suite) = &m.loaded.scenario.sensors else {
            return Vec::new();
        };
        if self.sim.members[i].diverged.is_some() {
            return vec![f64::NAN; sensor_telemetry::columns(suite).len()];
        }
        sensor_telemetry::values(suite, self.sim.app.world(), m.entity)
    }

    /// Vehicle `i`'s sensor readings' names.
    pub fn sensor_columns(&self, i: usize) -> Vec<String> {
        sensor_names(self.sim.members[i].loaded.scenario.sensors.as_ref())
    }

    /// The fixed step \[s\].
    pub fn dt(&self) -> f64 {
        self.sim.scenario.dt
    }
}
