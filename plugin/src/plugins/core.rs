//! The core plugin: the system sets, state read-out, the solve and the hand-over to Rapier.

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;
use bevy_rapier3d::prelude::PhysicsSet;

use super::{contacts, floating_origin, systems};
use crate::components::*;

/// The chained steps of one hydrodynamic fixed step, placed before Rapier's
/// `PhysicsSet::SyncBackend` in the same schedule.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HydroSystems {
    /// Pose and velocity from Rapier → η, ν, ν_r in [`HydroState`].
    ReadState,
    /// Sensors measure from the state just read ([`crate::plugins::sensors`]).
    Sense,
    /// Controllers and user systems: set [`Controls`] (or [`Allocation`]) here.
    Control,
    /// Thrust allocation ([`Allocation`] → thruster commands) and the actuators' dynamics
    /// (shaft speed, servo, pump, moving mass) over the step → [`ActuatorStates`].
    Actuate,
    /// User effects: set [`ExternalGeneralizedForce`] here.
    Effects,
    /// ν̇ from the model and every registered effect.
    Solve,
    /// ν̇ → Rapier's `ExternalForce`.
    Apply,
    /// After Rapier's step (`PhysicsSet::Writeback`): a body in contact takes Rapier's state,
    /// and the f64 state is handed back to `Transform` and `Velocity`
    /// ([`crate::plugins::contacts`]).
    Contacts,
}

/// Sets, resources and systems shared by every effect. Part of [`crate::HydroPlugins`].
#[derive(Debug, Clone)]
pub struct HydroCorePlugin {
    /// The schedule the steps run in; must be Rapier's (default `FixedUpdate`).
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Default for HydroCorePlugin {
    fn default() -> Self {
        Self {
            schedule: FixedUpdate.intern(),
        }
    }
}

impl Plugin for HydroCorePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<WaterEnvironment>()
            .init_resource::<HydroSettings>()
            .init_resource::<HydroIntegrator>()
            .init_resource::<HydroStepCount>()
            .init_resource::<RapierParked>()
            .init_resource::<ParkInRapier>()
            .init_resource::<HydroEffects>()
            .init_resource::<FloatingOrigin>();
        // what an inspector or Bevy's remote protocol can read of a body and of the plugin
        app.register_type::<HydroBody>()
            .register_type::<Controls>()
            .register_type::<ActuatorStates>()
            .register_type::<Allocation>()
            .register_type::<ExternalGeneralizedForce>()
            .register_type::<HydroState>()
            .register_type::<EarthPose>()
            .register_type::<ContactForces>()
            .register_type::<Diverged>()
            .register_type::<WaterEnvironment>()
            .register_type::<HydroSettings>()
            .register_type::<HydroIntegrator>()
            .register_type::<HydroStepCount>()
            .register_type::<RapierParked>()
            .register_type::<ParkInRapier>()
            .register_type::<FloatingOrigin>();
        app.configure_sets(
            self.schedule,
            (
                HydroSystems::ReadState,
                HydroSystems::Sense,
                HydroSystems::Control,
                HydroSystems::Actuate,
                HydroSystems::Effects,
                HydroSystems::Solve,
                HydroSystems::Apply,
            )
                .chain()
                .before(PhysicsSet::SyncBackend),
        );
        app.configure_sets(
            self.schedule,
            HydroSystems::Contacts.after(PhysicsSet::Writeback),
        );
        app.add_systems(
            self.schedule,
            (
                (
                    systems::count_step,
                    floating_origin::recentre,
                    systems::read_state,
                )
                    .chain()
                    .in_set(HydroSystems::ReadState),
                systems::actuate.in_set(HydroSystems::Actuate),
                systems::solve.in_set(HydroSystems::Solve),
                (
                    crate::rapier::parking::decide_parking,
                    crate::rapier::wrench::apply,
                )
                    .chain()
                    .in_set(HydroSystems::Apply),
                (contacts::follow, systems::divergence::check_end_of_step)
                    .chain()
                    .in_set(HydroSystems::Contacts),
                crate::rapier::parking::prepare_rapier_bodies
                    .after(PhysicsSet::SyncBackend)
                    .before(PhysicsSet::StepSimulation),
            ),
        );
        app.add_systems(Startup, crate::rapier::timestep::warn_if_not_fixed);
    }
}
