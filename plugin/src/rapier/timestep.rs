//! Rapier's timestep modes: the step Rapier takes per update, how it steps one body, which
//! modes the hydrodynamics can serve exactly.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use bevy_rapier3d::rapier::dynamics::IntegrationParameters;

use crate::rapier::stepping::RapierStepping;

/// The step Rapier integrates per update \[s\] and its pipeline steps per update, as
/// bevy_rapier 0.36 computes them (`RapierContextSimulation::step_simulation`, in f32).
/// `Interpolated` runs a varying number of steps per update and cannot be served exactly
/// ([`timestep_support`]): this is one of them, dt·time_scale.
pub(crate) fn rapier_step(mode: Option<&TimestepMode>, time: &Time) -> (f64, usize) {
    match mode {
        Some(TimestepMode::Fixed { dt, substeps }) => (*dt as f64, *substeps),
        Some(TimestepMode::Variable {
            max_dt,
            time_scale,
            substeps,
        }) => (
            (time.delta_secs() * time_scale).min(*max_dt) as f64,
            *substeps,
        ),
        Some(TimestepMode::Interpolated {
            dt,
            time_scale,
            substeps,
        }) => ((dt * time_scale) as f64, *substeps),
        None => (time.delta_secs_f64(), 1),
    }
}

/// The step Rapier integrates this update \[s\] ([`rapier_step`]'s).
pub(crate) fn step_length(mode: Option<&TimestepMode>, time: &Time) -> f64 {
    rapier_step(mode, time).0
}

/// How Rapier steps one body this update: the timestep mode's step and pipeline steps, and the
/// solver substeps of the body's own context (`num_solver_iterations`) plus its
/// `AdditionalSolverIterations`. (A body in contact with a dynamic body that has more
/// additional iterations shares that body's count in Rapier; that is not seen here.)
pub(crate) fn body_stepping(
    mode: Option<&TimestepMode>,
    time: &Time,
    context: Option<&RapierContextSimulation>,
    extra: Option<&AdditionalSolverIterations>,
) -> RapierStepping {
    let (dt, pipeline_steps) = rapier_step(mode, time);
    let solver = context.map_or(
        IntegrationParameters::default().num_solver_iterations,
        |c| c.integration_parameters.num_solver_iterations,
    );
    RapierStepping {
        dt,
        pipeline_steps,
        solver_substeps: solver + extra.map_or(0, |e| e.0),
    }
}

/// The Rapier contexts: the one a body links to, or the default one (a body not yet created in
/// Rapier joins it in this step).
#[derive(SystemParam)]
pub struct Contexts<'w, 's> {
    all: Query<'w, 's, &'static RapierContextSimulation>,
    default: Query<'w, 's, &'static RapierContextSimulation, With<DefaultRapierContext>>,
}

impl Contexts<'_, '_> {
    pub(crate) fn of(
        &self,
        link: Option<&RapierContextEntityLink>,
    ) -> Option<&RapierContextSimulation> {
        link.and_then(|l| self.all.get(l.0).ok())
            .or_else(|| self.default.iter().next())
    }
}

/// Whether the hydrodynamics can hand Rapier exact forces in this timestep mode: `Fixed` (any
/// number of substeps) and `Variable` (its clamped, scaled step) can; `Interpolated` cannot,
/// since Rapier then runs 0, 1 or several steps per update with the force computed for one.
pub fn timestep_support(mode: &TimestepMode) -> Result<(), String> {
    match mode {
        TimestepMode::Fixed { .. } | TimestepMode::Variable { .. } => Ok(()),
        TimestepMode::Interpolated { .. } => Err(format!(
            "bevy_hydrodynamics: Rapier's TimestepMode is {mode:?}, which runs a varying number of physics steps per update, each with the force the hydrodynamics computed for one step of dt·time_scale: the motion is not the model's. Use TimestepMode::Fixed {{ dt, substeps }} with Rapier and the hydrodynamics in the fixed schedule (RapierPhysicsPlugin::in_fixed_schedule(), Time::<Fixed> at the same dt)"
        )),
    }
}

/// At start-up: an error for a timestep mode the hydrodynamics cannot serve exactly
/// ([`timestep_support`]), a warning for a variable step (exact, but not reproducible).
pub fn warn_if_not_fixed(mode: Option<Res<TimestepMode>>) {
    let Some(mode) = mode else { return };
    if let Err(message) = timestep_support(&mode) {
        error!("{message}");
    } else if !matches!(*mode, TimestepMode::Fixed { .. }) {
        warn!(
            "bevy_hydrodynamics: Rapier's TimestepMode is {mode:?}; use TimestepMode::Fixed with the hydrodynamics in the fixed schedule for deterministic steps"
        );
    }
}
