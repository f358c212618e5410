//! The demo's physics: the same Rapier + hydrodynamics set-up as `hydro-headless`
//! ([`hydro_scenario::app::add_physics`]), the vehicle spawned from the current file, the
//! commands (keyboard or a scenario's schedule: one per channel, and a desired τ for a vehicle
//! flown through its thrust allocation), the simulation clock and the telemetry.

use std::collections::VecDeque;
use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::model_state;
use bevy_hydrodynamics::model::VehicleState;
use bevy_hydrodynamics::nalgebra::Vector6;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{PhysicsSet, Velocity};
use hydro_scenario::record::Row;
use hydro_scenario::simulation::{spawn_body, write_commands, write_tau};
use hydro_scenario::telemetry::autopilot_values;

use crate::flight_keys::FlightKeys;
use crate::inputs::{Inputs, held_at_start};
use crate::options::StartPlan;
use crate::vehicle_files::{CurrentVehicle, VehicleChange};

/// Marks the vehicle the demo flies.
#[derive(Component, Debug)]
pub struct DemoVehicle {
    /// The `CurrentVehicle` generation it was built from.
    pub generation: u64,
}

/// Who sets the vehicle's commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PilotMode {
    /// The keyboard: the held [`Pilot::held`] inputs.
    Manual,
    /// The scenario's input schedule, at the simulation time.
    Scenario,
}

/// The commands for the next steps.
#[derive(Resource, Clone, Debug)]
pub struct Pilot {
    /// Who sets them.
    pub mode: PilotMode,
    /// The held inputs in manual mode (clamped to the channels' ranges and the forces the
    /// thrusters can give).
    pub held: Inputs,
}

/// Steps run since the vehicle was placed; simulation time is `steps × dt`.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct SimClock {
    /// Fixed steps run.
    pub steps: u64,
    /// The step \[s\].
    pub dt: f64,
}

impl SimClock {
    /// Simulation time \[s\].
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

/// How long the live history is \[s\].
pub const HISTORY_SECONDS: f64 = 60.0;
/// Time between the live history's samples \[s\] (600 points a minute for the plots).
pub const HISTORY_SPACING: f64 = 0.1;

/// The latest state and the last minute of it.
#[derive(Resource, Default, Debug)]
pub struct Telemetry {
    /// The state after the latest step (or at placement).
    pub latest: Option<Row>,
    /// (t \[s\], depth \[m\], heading \[°\], depth set-point \[m\], heading set-point \[°\]) every
    /// [`HISTORY_SPACING`] over the last [`HISTORY_SECONDS`]; the heading is unwrapped
    /// (continuous through north), so a turn shows as a slope, not a saw, and its set-point
    /// is unwrapped next to it; a set-point is NaN while its hold is off.
    pub history: VecDeque<[f64; 5]>,
    /// Every row since placement, kept only when `keep_all` is set (tests).
    pub all: Vec<Row>,
    /// Keep every row in `all`.
    pub keep_all: bool,
}

impl Telemetry {
    fn push(&mut self, row: Row) {
        self.sample(&row);
        if self.keep_all {
            self.all.push(row.clone());
        }
        self.latest = Some(row);
    }

    fn sample(&mut self, row: &Row) {
        let last = self.history.back().copied();
        if last.is_some_and(|h| row.t - h[0] < HISTORY_SPACING - 1e-9) {
            return;
        }
        let mut heading = row.eta[5].to_degrees().rem_euclid(360.0);
        if let Some(last) = last {
            // the multiple of 360° closest to the previous sample
            heading += 360.0 * ((last[2] - heading) / 360.0).round();
        }
        let setpoint = |k: usize| row.autopilot.get(k).copied().unwrap_or(f64::NAN);
        let mut heading_sp = setpoint(1).to_degrees();
        heading_sp += 360.0 * ((heading - heading_sp) / 360.0).round();
        self.history
            .push_back([row.t, row.eta[2], heading, setpoint(0), heading_sp]);
        while self
            .history
            .front()
            .is_some_and(|h| h[0] < row.t - HISTORY_SECONDS)
        {
            self.history.pop_front();
        }
    }

    fn clear(&mut self) {
        self.latest = None;
        self.history.clear();
        self.all.clear();
    }
}

/// What went wrong in the simulation (a divergence), shown in the HUD.
#[derive(Resource, Default, Debug)]
pub struct SimStatus {
    /// The divergence message, naming the vehicle and the step.
    pub diverged: Option<String>,
}

/// Asks to put the vehicle back at the start (what `R` sends).
#[derive(Message, Clone, Copy, Debug, Default)]
pub struct ResetVehicle;

/// Sent when the vehicle has been (re)placed at the start: trails and plots start again.
#[derive(Message, Clone, Copy, Debug, Default)]
pub struct VehiclePlaced;

/// The physics, the vehicle's life cycle, the commands and the telemetry. Needs the plan
/// ([`StartPlan`]) as a resource and [`crate::vehicle_files::VehicleFilesPlugin`].
pub struct SimulationPlugin;

impl Plugin for SimulationPlugin {
    fn build(&self, app: &mut App) {
        let plan = app.world().resource::<StartPlan>().clone();
        hydro_scenario::app::add_physics(app, plan.dt, plan.environment);
        // the scene (trail, mission marks, particles) is drawn in absolute Bevy coordinates:
        // the world origin stays put (positions are f64 in the plugin whatever it does)
        app.insert_resource(FloatingOrigin {
            recentre_beyond: f64::INFINITY,
            ..default()
        });
        app.insert_resource(plan.settings)
            .insert_resource(Pilot {
                mode: if plan.scenario.is_some() {
                    PilotMode::Scenario
                } else {
                    PilotMode::Manual
                },
                held: Inputs::default(),
            })
            .insert_resource(SimClock {
                steps: 0,
                dt: plan.dt,
            })
            .init_resource::<Telemetry>()
            .init_resource::<SimStatus>()
            .add_message::<ResetVehicle>()
            .add_message::<VehiclePlaced>()
            .add_systems(Update, (place_vehicle, watch_divergence).chain())
            .add_systems(
                FixedUpdate,
                apply_commands
                    .in_set(HydroSystems::Control)
                    .before(hydro_scenario::policy::fly_policies)
                    .before(bevy_hydrodynamics::plugins::control::run_autopilots),
            )
            .add_systems(FixedPostUpdate, record_step.after(PhysicsSet::Writeback));
    }
}

/// The scheduled or held inputs for the coming step.
pub fn commands_now(pilot: &Pilot, plan: &StartPlan, clock: &SimClock) -> Inputs {
    match (&pilot.mode, &plan.scenario) {
        (PilotMode::Scenario, Some(s)) => {
            let t = clock.time();
            Inputs {
                commands: s.schedule.at(t).to_vec(),
                tau: s.schedule.allocation_at(t),
            }
        }
        _ => pilot.held.clone(),
    }
}

/// Writes the inputs into the vehicle's [`Controls`] and [`Allocation`] through the scenario
/// crate's writers, as every front end does: every command, then the desired τ (which switches
/// the allocation on) once there is one.
fn set_inputs(
    commands: &[f64],
    tau: Option<Vector6<f64>>,
    controls: &mut Controls,
    allocation: Option<Mut<Allocation>>,
) {
    write_commands(controls, commands, |_| {});
    if let (Some(tau), Some(mut a)) = (tau, allocation) {
        write_tau(&mut a, tau);
    }
}

fn apply_commands(
    pilot: Res<Pilot>,
    plan: Res<StartPlan>,
    clock: Res<SimClock>,
    mut vehicles: Query<(&mut Controls, Option<&mut Allocation>), With<DemoVehicle>>,
) {
    for (mut controls, allocation) in &mut vehicles {
        match (&pilot.mode, &plan.scenario) {
            (PilotMode::Scenario, Some(s)) => {
                let t = clock.time();
                let tau = s.schedule.allocation_at(t);
                set_inputs(s.schedule.at(t), tau, &mut controls, allocation);
            }
            _ => set_inputs(
                &pilot.held.commands,
                pilot.held.tau,
                &mut controls,
                allocation,
            ),
        }
    }
}

/// The demo vehicle's state after a step.
type RecordQuery<'a> = (
    &'a HydroBody,
    &'a EarthPose,
    &'a Transform,
    &'a Velocity,
    &'a ActuatorStates,
    Option<&'a Autopilot>,
);

fn record_step(
    mut clock: ResMut<SimClock>,
    mut telemetry: ResMut<Telemetry>,
    origin: Res<FloatingOrigin>,
    vehicles: Query<RecordQuery, With<DemoVehicle>>,
) {
    let Ok((body, pose, transform, velocity, actuators, autopilot)) = vehicles.single() else {
        return;
    };
    clock.steps += 1;
    let state = pose.state_or_read(transform, velocity, &body.model.r_g, &origin);
    let mut row = Row::of_state(clock.time(), state.eta(), state.nu, Some(actuators));
    if let Some(a) = autopilot {
        // the runner's autopilot columns (the history reads the holds' set-points)
        row.autopilot = autopilot_values(a);
    }
    telemetry.push(row);
}

/// The state a reloaded vehicle carries on from: the old one's pose and velocity.
fn current_state(
    r_g: &nalgebra::Vector3<f64>,
    transform: &Transform,
    velocity: &Velocity,
) -> InitialState {
    let (attitude, eta, nu) = model_state(r_g, transform, velocity);
    InitialState {
        position: eta.fixed_rows::<3>(0).into_owned(),
        attitude,
        nu,
    }
}

/// Where a freshly placed vehicle starts, its actuators then, and who flies it: the scenario's
/// start and schedule if the scenario flies it, else a free flight.
fn start_of(
    plan: &StartPlan,
    index: usize,
    model: &VehicleModel,
) -> (InitialState, ActuatorState, PilotMode) {
    match plan.scenario_for(index, model) {
        Some(s) => (
            s.scenario.initial_state(),
            s.initial_actuators.clone(),
            PilotMode::Scenario,
        ),
        None => {
            let (initial, actuators) = plan.free_start(model);
            (initial, actuators, PilotMode::Manual)
        }
    }
}

/// Whether two versions of a vehicle have the same command channels.
fn same_channels(a: &VehicleModel, b: &VehicleModel) -> bool {
    a.actuators.channel_names() == b.actuators.channel_names()
        && a.allocator.is_some() == b.allocator.is_some()
}

/// The demo's vehicle as it is now.
type ExistingVehicle<'a> = (
    Entity,
    &'a DemoVehicle,
    (&'a HydroBody, &'a RapierMass),
    &'a Transform,
    &'a Velocity,
    &'a ActuatorStates,
);

#[allow(clippy::too_many_arguments)]
fn place_vehicle(
    mut commands: Commands,
    current: Res<CurrentVehicle>,
    plan: Res<StartPlan>,
    mut reset: MessageReader<ResetVehicle>,
    mut placed: MessageWriter<VehiclePlaced>,
    mut pilot: ResMut<Pilot>,
    mut clock: ResMut<SimClock>,
    mut telemetry: ResMut<Telemetry>,
    mut status: ResMut<SimStatus>,
    mut time: ResMut<Time<Virtual>>,
    mut water: ResMut<WaterEnvironment>,
    existing: Query<ExistingVehicle>,
) {
    let reset = reset.read().count() > 0;
    let Some(model) = current.model.clone() else {
        for (entity, ..) in &existing {
            commands.entity(entity).despawn();
        }
        return;
    };
    let old = existing.iter().next();
    let up_to_date = old.is_some_and(|(_, v, ..)| v.generation == current.generation);
    if up_to_date && !reset {
        return;
    }
    // an edit carries on from the current state, unless that state has diverged
    let carry_on =
        !reset && current.change == Some(VehicleChange::Reloaded) && status.diverged.is_none();
    let (initial, actuators) = match old {
        Some((_, _, (body, held), transform, velocity, states)) if carry_on => {
            // Rapier's velocity is at the centre of mass it carries now (a shifted battery's)
            let state = current_state(&held.r_g(&body.model), transform, velocity);
            if same_channels(&body.model, &model) {
                (state, states.0.clone())
            } else {
                // other actuators: the new ones start afresh, flown from the keyboard
                let actuators = plan.free_start(&model).1;
                pilot.mode = PilotMode::Manual;
                pilot.held = held_at_start(&model, &actuators);
                (state, actuators)
            }
        }
        _ => {
            let (initial, actuators, mode) = start_of(&plan, current.index, &model);
            *clock = SimClock {
                steps: 0,
                dt: plan.dt,
            };
            telemetry.clear();
            if status.diverged.take().is_some() {
                time.unpause();
            }
            pilot.mode = mode;
            pilot.held = held_at_start(&model, &actuators);
            placed.write(VehiclePlaced);
            (initial, actuators)
        }
    };
    for (entity, ..) in &existing {
        commands.entity(entity).despawn();
    }
    if telemetry.latest.is_none() {
        telemetry.push(start_row(&initial, &actuators, clock.time()));
    }
    // a free flight is in the water the vehicle's file is given at (the CyberSeal's fresh
    // water: in the sea it would rise); a scenario's water is the scenario's
    let density = if plan.scenario_for(current.index, &model).is_some() {
        plan.environment.density
    } else {
        model.reference_density
    };
    water.0.density = density;
    spawn_vehicle(
        &mut commands,
        model,
        &initial,
        actuators,
        current.generation,
        density,
    );
}

/// The telemetry row at a vehicle's placement.
fn start_row(initial: &InitialState, actuators: &ActuatorState, t: f64) -> Row {
    let state = VehicleState::new(initial.position, initial.attitude, initial.nu);
    Row::of_state(t, state.eta(), initial.nu, Some(actuators))
}

/// Spawns the vehicle through the scenario crate, as the headless runner does
/// ([`spawn_body`]), with the demo's marker and its flight keys.
fn spawn_vehicle(
    commands: &mut Commands,
    model: Arc<VehicleModel>,
    initial: &InitialState,
    actuators: ActuatorState,
    generation: u64,
    density: f64,
) {
    let keys = FlightKeys::for_model(&model, density);
    spawn_body(commands, model, initial, actuators).insert((DemoVehicle { generation }, keys));
}

/// The demo's vehicle, in the frame it was found to diverge.
type NewlyDiverged = (With<DemoVehicle>, Added<Diverged>);

fn watch_divergence(
    vehicles: Query<(&HydroBody, &Diverged), NewlyDiverged>,
    clock: Res<SimClock>,
    mut status: ResMut<SimStatus>,
    mut time: ResMut<Time<Virtual>>,
) {
    for (body, d) in &vehicles {
        let message = format!(
            "{} diverged at step {} (t = {:.2} s): {}. Simulation paused; press R to reset.",
            body.model.spec.name,
            clock.steps,
            clock.time(),
            d.reason
        );
        error!("{message}");
        status.diverged = Some(message);
        time.pause();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, depth: f64, psi: f64) -> Row {
        Row {
            t,
            eta: Vector6::new(0.0, 0.0, depth, 0.0, 0.0, psi),
            nu: Vector6::zeros(),
            commands: Vec::new(),
            actuators: Vec::new(),
            autopilot: Vec::new(),
        }
    }

    #[test]
    fn the_history_keeps_the_set_points_with_the_heading_unwrapped_next_to_the_heading() {
        let mut telemetry = Telemetry::default();
        telemetry.push(row(0.0, 10.0, 0.0));
        // one turn and a bit to starboard (unwrapped 370°), the set-point at 15° (wrapped)
        let mut held = row(0.1, 10.2, 10f64.to_radians());
        held.autopilot = vec![12.0, 15f64.to_radians()];
        telemetry.history.back_mut().expect("a sample")[2] = 360.0;
        telemetry.push(held);
        let h = telemetry.history.back().expect("a sample");
        assert!((h[2] - 370.0).abs() < 1e-9, "heading {}", h[2]);
        assert_eq!(h[3], 12.0);
        assert!((h[4] - 375.0).abs() < 1e-9, "set-point {}", h[4]);
        assert!(telemetry.history[0][3].is_nan() && telemetry.history[0][4].is_nan());
    }

    #[test]
    fn the_history_keeps_a_minute_sampled_every_tenth_of_a_second_with_heading_unwrapped() {
        let mut telemetry = Telemetry::default();
        // 90 s at 100 steps/s, turning at 12°/s through north several times
        for k in 0..=9000 {
            let t = k as f64 * 0.01;
            let psi = (12.0 * t).to_radians();
            let wrapped = psi.sin().atan2(psi.cos());
            telemetry.push(row(t, 10.0 + t, wrapped));
        }
        let h = &telemetry.history;
        assert_eq!(h.len(), 601, "60 s every 0.1 s, both ends");
        assert!((h[0][0] - 30.0).abs() < 1e-9 && (h[600][0] - 90.0).abs() < 1e-9);
        for pair in h.iter().collect::<Vec<_>>().windows(2) {
            let step = pair[1][2] - pair[0][2];
            assert!((step - 1.2).abs() < 1e-6, "continuous heading: {step}°");
        }
        assert_eq!(telemetry.latest.as_ref().map(|r| r.t), Some(90.0));
        assert!(telemetry.all.is_empty(), "rows kept only when asked");
    }
}
