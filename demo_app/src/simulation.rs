//! The demo's physics: the same Rapier + hydrodynamics set-up as `hydro-headless`
//! ([`hydro_headless::app::add_physics`]), the vehicle spawned from the current file, the
//! commands (keyboard or a scenario's schedule), the simulation clock and the telemetry.

use std::collections::VecDeque;
use std::sync::Arc;

use bevy::prelude::*;
use bevy_hydrodynamics::frames::model_state;
use bevy_hydrodynamics::model::math::euler_zyx;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::{PhysicsSet, Velocity};
use hydro_headless::record::Row;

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
    /// The keyboard: the held [`Pilot::commanded`] values.
    Manual,
    /// The scenario's input schedule, at the simulation time.
    Scenario,
}

/// The commands for the next steps.
#[derive(Resource, Clone, Debug)]
pub struct Pilot {
    /// Who sets them.
    pub mode: PilotMode,
    /// The held commands in manual mode (already clamped to the vehicle's limits).
    pub commanded: ControlInputs,
}

/// Steps run since the vehicle was placed; simulation time is `steps × dt`.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct SimClock {
    /// Fixed steps run.
    pub steps: u64,
    /// The step [s].
    pub dt: f64,
}

impl SimClock {
    /// Simulation time [s].
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

/// How long the live history is [s].
pub const HISTORY_SECONDS: f64 = 60.0;
/// Time between the live history's samples [s] (600 points a minute for the plots).
pub const HISTORY_SPACING: f64 = 0.1;

/// The latest state and the last minute of it.
#[derive(Resource, Default, Debug)]
pub struct Telemetry {
    /// The state after the latest step (or at placement).
    pub latest: Option<Row>,
    /// (t [s], depth [m], heading [°]) every [`HISTORY_SPACING`] over the last
    /// [`HISTORY_SECONDS`]; the heading is unwrapped (continuous through north), so a turn
    /// shows as a slope, not a saw.
    pub history: VecDeque<[f64; 3]>,
    /// Every row since placement, kept only when `keep_all` is set (tests).
    pub all: Vec<Row>,
    /// Keep every row in `all`.
    pub keep_all: bool,
}

impl Telemetry {
    fn push(&mut self, row: Row) {
        if self.keep_all {
            self.all.push(row);
        }
        self.latest = Some(row);
        let last = self.history.back().copied();
        if last.is_some_and(|h| row.t - h[0] < HISTORY_SPACING - 1e-9) {
            return;
        }
        let mut heading = row.eta[5].to_degrees().rem_euclid(360.0);
        if let Some(last) = last {
            // the multiple of 360° closest to the previous sample
            heading += 360.0 * ((last[2] - heading) / 360.0).round();
        }
        self.history.push_back([row.t, row.eta[2], heading]);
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
        hydro_headless::app::add_physics(app, plan.dt, plan.environment);
        app.insert_resource(plan.settings)
            .insert_resource(Pilot {
                mode: if plan.scenario.is_some() {
                    PilotMode::Scenario
                } else {
                    PilotMode::Manual
                },
                commanded: plan.initial_controls,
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
            .add_systems(FixedUpdate, apply_commands)
            .add_systems(FixedPostUpdate, record_step.after(PhysicsSet::Writeback));
    }
}

/// The scheduled or held commands for the coming step.
pub fn commands_now(pilot: &Pilot, plan: &StartPlan, clock: &SimClock) -> ControlInputs {
    match (&pilot.mode, &plan.scenario) {
        (PilotMode::Scenario, Some(s)) => s.inputs_at(clock.time()),
        _ => pilot.commanded,
    }
}

fn apply_commands(
    pilot: Res<Pilot>,
    plan: Res<StartPlan>,
    clock: Res<SimClock>,
    mut vehicles: Query<&mut Controls, With<DemoVehicle>>,
) {
    let inputs = commands_now(&pilot, &plan, &clock);
    for mut controls in &mut vehicles {
        controls.0 = inputs;
    }
}

fn row_of(model: &VehicleModel, t: f64, transform: &Transform, velocity: &Velocity) -> Row {
    let (_, eta, nu) = model_state(&model.r_g, transform, velocity);
    Row {
        t,
        eta,
        nu,
        inputs: ControlInputs::default(),
    }
}

fn record_step(
    mut clock: ResMut<SimClock>,
    mut telemetry: ResMut<Telemetry>,
    vehicles: Query<(&HydroBody, &Transform, &Velocity, &Controls), With<DemoVehicle>>,
) {
    let Ok((body, transform, velocity, controls)) = vehicles.single() else {
        return;
    };
    clock.steps += 1;
    let mut row = row_of(&body.model, clock.time(), transform, velocity);
    row.inputs = controls.0;
    telemetry.push(row);
}

/// The state a reloaded vehicle carries on from: the old one's pose and velocity.
fn current_state(model: &VehicleModel, transform: &Transform, velocity: &Velocity) -> InitialState {
    let (attitude, eta, nu) = model_state(&model.r_g, transform, velocity);
    InitialState {
        position: eta.fixed_rows::<3>(0).into_owned(),
        attitude,
        nu,
    }
}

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
    existing: Query<(Entity, &DemoVehicle, &HydroBody, &Transform, &Velocity)>,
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
    let initial = match old {
        Some((_, _, body, transform, velocity)) if carry_on => {
            current_state(&body.model, transform, velocity)
        }
        _ => plan.initial,
    };
    for (entity, ..) in &existing {
        commands.entity(entity).despawn();
    }
    if !carry_on {
        *clock = SimClock {
            steps: 0,
            dt: plan.dt,
        };
        telemetry.clear();
        if status.diverged.take().is_some() {
            time.unpause();
        }
        pilot.mode = if plan.scenario.is_some() && current.index == plan.first_vehicle {
            PilotMode::Scenario
        } else {
            PilotMode::Manual
        };
        pilot.commanded = plan.initial_controls.clamped(&model.spec.limits);
        placed.write(VehiclePlaced);
    }
    spawn_vehicle(
        &mut commands,
        model,
        &initial,
        current.generation,
        &mut telemetry,
        &clock,
    );
}

fn spawn_vehicle(
    commands: &mut Commands,
    model: Arc<VehicleModel>,
    initial: &InitialState,
    generation: u64,
    telemetry: &mut Telemetry,
    clock: &SimClock,
) {
    let bundle = hydro_body_bundle(model.clone(), initial);
    commands.spawn((bundle, Controls::default(), DemoVehicle { generation }));
    if telemetry.latest.is_none() {
        let (phi, theta, psi) = euler_zyx(&initial.attitude);
        let mut eta = bevy_hydrodynamics::nalgebra::Vector6::zeros();
        eta.fixed_rows_mut::<3>(0).copy_from(&initial.position);
        eta[3] = phi;
        eta[4] = theta;
        eta[5] = psi;
        telemetry.push(Row {
            t: clock.time(),
            eta,
            nu: initial.nu,
            inputs: ControlInputs::default(),
        });
    }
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
    use bevy_hydrodynamics::nalgebra::Vector6;

    fn row(t: f64, depth: f64, psi: f64) -> Row {
        Row {
            t,
            eta: Vector6::new(0.0, 0.0, depth, 0.0, 0.0, psi),
            nu: Vector6::zeros(),
            inputs: ControlInputs::default(),
        }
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
        assert_eq!(telemetry.latest.map(|r| r.t), Some(90.0));
        assert!(telemetry.all.is_empty(), "rows kept only when asked");
    }
}
