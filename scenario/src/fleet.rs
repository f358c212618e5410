//! Many vehicles in one world: a scenario's `fleet` (vehicles one by one, grids, random spreads
//! from a seed) loaded and checked (names unique, no two hulls overlapping at the start). The
//! vehicles are stepped together in one Bevy app ([`crate::simulation::Simulation::fleet`]),
//! where they collide with each other and the seabed through Rapier, and run to the end by the
//! same loop as one vehicle ([`crate::run::run_fleet_to_dir`]), one folder per vehicle.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::scenario::{FleetSpec, GridSpec, MAX_VEHICLES, MemberSpec, SpreadSpec};
use crate::scenario::{
    InitialSpec, LoadedScenario, Scenario, VehicleCache, bad, parse_scenario, resolve,
    split_overrides,
};
use bevy::prelude::*;
use bevy_hydrodynamics::files::{self, FileError};
use bevy_hydrodynamics::frames::{attitude_to_bevy, ned_to_bevy};
use bevy_hydrodynamics::model::SpecError;
use bevy_hydrodynamics::model::sensors::noise::SplitMix64;
use bevy_hydrodynamics::spawn::hull_collider;
use bevy_rapier3d::parry::bounding_volume::BoundingVolume;
use bevy_rapier3d::parry::math::Pose;

/// The grid (rows, columns) of the benchmarks' fleet of `n` vehicles (`benches/fleet.rs`,
/// `examples/fleet_steps.rs`): 1 × 1, 10 × 10 for 100, and 25 × 40 (1000) for any other `n`.
pub fn bench_grid_shape(n: usize) -> (u32, u32) {
    match n {
        1 => (1, 1),
        100 => (10, 10),
        _ => (25, 40),
    }
}

/// The overrides that make `assets/scenarios/remus_fleet.ron` the fleet of the benchmarks
/// (`benches/fleet.rs`, `examples/fleet_steps.rs`): `rows` × `columns` REMUS 20 m apart, all
/// turning the same circle, so that they never touch (the scenario's pair left out), run long.
pub fn bench_grid_overrides(rows: u32, columns: u32) -> Vec<String> {
    vec![
        "fleet.vehicles=[]".to_string(),
        format!("fleet.grids[0].count=[{rows},{columns}]"),
        "fleet.grids[0].spacing=[20.0,20.0]".to_string(),
        "duration=100000".to_string(),
    ]
}

/// A member of a fleet before its vehicle is loaded.
struct Planned {
    name: String,
    /// Where the file gives it (`fleet.vehicles[2]`, `fleet.grids[0].each`).
    at: String,
    /// The field that places it (`fleet.vehicles[2].initial.position`, `fleet.grids[0].spacing`).
    placed_by: String,
    spec: MemberSpec,
}

impl Planned {
    /// A vehicle of the pattern at `field` (`fleet.grids[0]`): `each` named `{name}_{index}`,
    /// starting at `initial`, placed by the pattern's field `placed_by`.
    fn of_pattern(
        each: &MemberSpec,
        field: &str,
        index: String,
        placed_by: &str,
        initial: InitialSpec,
    ) -> Self {
        Self {
            name: format!("{}_{index}", each.name),
            at: format!("{field}.each"),
            placed_by: format!("{field}.{placed_by}"),
            spec: MemberSpec {
                initial: Some(initial),
                ..each.clone()
            },
        }
    }
}

/// Checks that `values` are finite, naming `field`.
fn finite(field: &str, values: &[f64]) -> Result<(), SpecError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(bad(
            &format!("{field}[{i}]"),
            format!("{} is not a finite number", values[i]),
        )),
        None => Ok(()),
    }
}

impl FleetSpec {
    /// Every vehicle of the fleet, patterns expanded, in file order: `vehicles`, then `grids`,
    /// then `spreads`.
    fn expand(&self, base: &Scenario) -> Result<Vec<Planned>, SpecError> {
        let initial = |m: &MemberSpec| m.initial.clone().unwrap_or_else(|| base.initial.clone());
        let mut total = self.vehicles.len() as u64;
        for g in &self.grids {
            total += g.count.0 as u64 * g.count.1 as u64;
        }
        for s in &self.spreads {
            total += s.count as u64;
        }
        if total == 0 || total > MAX_VEHICLES as u64 {
            return Err(bad(
                "fleet",
                format!(
                    "{total} vehicles: a fleet holds from 1 to {MAX_VEHICLES} (in `vehicles`, `grids` and `spreads`)"
                ),
            ));
        }
        let mut out = Vec::new();
        for (i, m) in self.vehicles.iter().enumerate() {
            out.push(Planned {
                name: m.name.clone(),
                at: format!("fleet.vehicles[{i}]"),
                placed_by: format!("fleet.vehicles[{i}].initial.position"),
                spec: MemberSpec {
                    initial: Some(initial(m)),
                    ..m.clone()
                },
            });
        }
        for (k, g) in self.grids.iter().enumerate() {
            let field = format!("fleet.grids[{k}]");
            finite(&format!("{field}.spacing"), &[g.spacing.0, g.spacing.1])?;
            let first = initial(&g.each);
            for i in 0..g.count.0 {
                for j in 0..g.count.1 {
                    let mut init = first.clone();
                    init.position[0] += i as f64 * g.spacing.0;
                    init.position[1] += j as f64 * g.spacing.1;
                    out.push(Planned::of_pattern(
                        &g.each,
                        &field,
                        format!("{i}_{j}"),
                        "spacing",
                        init,
                    ));
                }
            }
        }
        for (k, s) in self.spreads.iter().enumerate() {
            let field = format!("fleet.spreads[{k}]");
            finite(&format!("{field}.min"), &s.min)?;
            finite(&format!("{field}.max"), &s.max)?;
            if let Some(i) = (0..3).find(|&i| s.min[i] > s.max[i]) {
                return Err(bad(
                    &format!("{field}.max[{i}]"),
                    format!("{} m is below min[{i}] = {} m", s.max[i], s.min[i]),
                ));
            }
            if let Some((lo, hi)) = s.yaw {
                finite(&format!("{field}.yaw"), &[lo, hi])?;
            }
            let mut rng = SplitMix64::new(s.seed);
            let first = initial(&s.each);
            for n in 0..s.count {
                let mut init = first.clone();
                for i in 0..3 {
                    init.position[i] = s.min[i] + rng.uniform() * (s.max[i] - s.min[i]);
                }
                if let Some((lo, hi)) = s.yaw {
                    init.attitude[2] = lo + rng.uniform() * (hi - lo);
                }
                out.push(Planned::of_pattern(
                    &s.each,
                    &field,
                    n.to_string(),
                    "seed",
                    init,
                ));
            }
        }
        check_names(&out)?;
        Ok(out)
    }
}

/// Names are valid folder names and unique.
fn check_names(planned: &[Planned]) -> Result<(), SpecError> {
    let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
    for p in planned {
        let ok = !p.name.is_empty()
            && p.name.len() <= 100
            && !p.name.starts_with('.')
            && p.name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
        if !ok {
            return Err(bad(
                &format!("{}.name", p.at),
                format!(
                    "`{}`: a vehicle's name is 1 to 100 letters, digits, `_`, `-` or `.` (not first); it names its output folder",
                    p.name.escape_debug()
                ),
            ));
        }
        if let Some(first) = seen.insert(&p.name, &p.at) {
            return Err(bad(
                &format!("{}.name", p.at),
                format!(
                    "`{}` is already the name of a vehicle (at {first}): vehicle names must be unique",
                    p.name
                ),
            ));
        }
    }
    Ok(())
}

/// A member's scenario: the fleet's scenario with what the member gives over it.
fn member_scenario(base: &Scenario, m: &MemberSpec) -> Scenario {
    let mut s = base.clone();
    if let Some(v) = &m.vehicle {
        s.vehicle = v.clone();
    }
    s.vehicle_overrides
        .extend(m.vehicle_overrides.iter().cloned());
    if let Some(i) = &m.initial {
        s.initial = i.clone();
    }
    if let Some(i) = &m.inputs {
        s.inputs = i.clone();
    }
    if let Some(a) = &m.autopilot {
        s.autopilot = Some(a.clone());
    }
    s
}

/// One vehicle of a loaded fleet.
#[derive(Clone, Debug)]
pub struct LoadedMember {
    /// Its name in the fleet.
    pub name: String,
    /// Its scenario, resolved (the fleet's with the member's changes; no `fleet`).
    pub loaded: LoadedScenario,
}

/// A fleet scenario, loaded and checked.
#[derive(Clone, Debug)]
pub struct LoadedFleet {
    /// The scenario file.
    pub path: PathBuf,
    /// What it says (after overrides), `fleet` taken out.
    pub scenario: Scenario,
    /// The vehicles, in file order.
    pub members: Vec<LoadedMember>,
}

/// A scenario of one vehicle or of a fleet.
#[derive(Clone, Debug)]
pub enum Loaded {
    /// No `fleet`: one vehicle.
    One(Box<LoadedScenario>),
    /// A `fleet`.
    Fleet(Box<LoadedFleet>),
}

/// Loads a scenario of one vehicle ([`crate::scenario::load`]) or of a fleet. `overrides`
/// as there: a path starting with `vehicle.` goes to every vehicle's file.
pub fn load_any(path: &Path, overrides: &[String]) -> Result<Loaded, FileError> {
    let text = files::read_text(path)?;
    let (for_vehicle, for_scenario) = split_overrides(overrides);
    let mut scenario = parse_scenario(path, &text, &for_scenario)?;
    let invalid = |e| FileError::invalid(path, &text, e);
    scenario.validate().map_err(invalid)?;
    let mut cache = VehicleCache::new();
    let Some(fleet) = scenario.fleet.take() else {
        let one = resolve(path, &text, scenario, &for_vehicle, &mut cache, &|e| e)?;
        return Ok(Loaded::One(Box::new(one)));
    };
    let planned = fleet.expand(&scenario).map_err(invalid)?;
    let mut members = Vec::with_capacity(planned.len());
    for p in &planned {
        let own = |e: SpecError| {
            let field = if ["initial", "inputs", "autopilot"]
                .iter()
                .any(|f| e.field.starts_with(f))
            {
                format!("{}.{}", p.at, e.field)
            } else {
                e.field
            };
            SpecError {
                field,
                message: format!("vehicle `{}`: {}", p.name, e.message),
            }
        };
        let s = member_scenario(&scenario, &p.spec);
        s.validate().map_err(|e| invalid(own(e)))?;
        let loaded = resolve(path, &text, s, &for_vehicle, &mut cache, &own)?;
        members.push(LoadedMember {
            name: p.name.clone(),
            loaded,
        });
    }
    if let Some((a, b)) = first_overlap(&members) {
        let at = |m: &LoadedMember| {
            let [n, e, d] = m.loaded.scenario.initial.position;
            format!("`{}` at ({n}, {e}, {d}) m", m.name)
        };
        return Err(invalid(bad(
            &planned[b].placed_by,
            format!(
                "vehicle {} starts inside vehicle {}: their hulls overlap at t = 0; place them apart",
                at(&members[b]),
                at(&members[a])
            ),
        )));
    }
    Ok(Loaded::Fleet(Box::new(LoadedFleet {
        path: path.to_path_buf(),
        scenario,
        members,
    })))
}

/// The first two members (a before b in the fleet) whose hull colliders overlap at their
/// initial poses, if any: a sweep along north over their bounding boxes, then Parry's exact
/// test.
fn first_overlap(members: &[LoadedMember]) -> Option<(usize, usize)> {
    let placed: Vec<_> = members
        .iter()
        .map(|m| {
            let init = m.loaded.scenario.initial_state();
            let pose = Pose::from_parts(
                ned_to_bevy(&init.position),
                attitude_to_bevy(&init.attitude),
            );
            let collider = hull_collider(&m.loaded.vehicle);
            let aabb = collider.raw.compute_aabb(&pose);
            (collider, pose, aabb)
        })
        .collect();
    let mut order: Vec<usize> = (0..placed.len()).collect();
    order.sort_by(|&a, &b| placed[a].2.mins.x.total_cmp(&placed[b].2.mins.x));
    let mut active: Vec<usize> = Vec::new();
    let mut found: Option<(usize, usize)> = None;
    for &k in &order {
        let (ck, pk, bk) = &placed[k];
        active.retain(|&a| placed[a].2.maxs.x >= bk.mins.x);
        for &a in &active {
            let (ca, pa, ba) = &placed[a];
            let touching = ba.intersects(bk)
                && bevy_rapier3d::parry::query::intersection_test(pa, &*ca.raw, pk, &*ck.raw)
                    .unwrap_or(true);
            let pair = (a.min(k), a.max(k));
            if touching && found.is_none_or(|f| (pair.1, pair.0) < (f.1, f.0)) {
                found = Some(pair);
            }
        }
        active.push(k);
    }
    found
}
