//! The divergence rule, stated once: a step whose state or acceleration is not finite, or
//! whose speeds pass [`HydroSettings`]' limits, marks its body [`Diverged`] (an error in the log
//! naming the vehicle and the step, no more force); what a per-body loop finds on several
//! threads is marked in the serial order (`Found`).

use std::sync::{Mutex, PoisonError};

use bevy::prelude::*;
use bevy_rapier3d::prelude::*;
use nalgebra::Vector6;

use crate::components::*;
use crate::model::dynamics::{StepAcceleration, VehicleState};
use crate::model::math::{ang, lin};
use crate::plugins::systems::each_body;

/// The divergences a per-body loop found (entity, name, reason), which may come from several
/// threads in any order; [`Found::mark`] marks them in the query's own order, the order a
/// serial loop finds them in, so that the commands, the log and so the world are the same
/// whatever the thread count.
#[derive(Default)]
pub(crate) struct Found(Mutex<Vec<(Entity, String, String)>>);

impl Found {
    /// Records that `entity` (named `who`) diverged, and why.
    pub(crate) fn push(&self, entity: Entity, who: String, reason: String) {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push((entity, who, reason));
    }

    /// Marks the bodies found ([`mark_diverged`]) in the order of `order` (the query's
    /// entities).
    pub(crate) fn mark(
        self,
        commands: &mut Commands,
        order: impl Iterator<Item = Entity>,
        step: u64,
    ) {
        let mut found = self.0.into_inner().unwrap_or_else(PoisonError::into_inner);
        if found.is_empty() {
            return;
        }
        for entity in order {
            if let Some(k) = found.iter().position(|d| d.0 == entity) {
                let (_, who, reason) = found.swap_remove(k);
                mark_diverged(commands, entity, &who, step, reason);
            }
        }
    }
}

/// Why a step counts as diverged, if it does: a state or acceleration that is not finite, or a
/// speed past the limits at the start of the step or at its end (checked before Rapier takes
/// the step, so the last step of a run is checked too).
pub fn divergence(
    start: &VehicleState,
    end: &VehicleState,
    step: &StepAcceleration,
    settings: &HydroSettings,
) -> Option<String> {
    let (nu, nu_dot, nu_mid) = (&start.nu, &step.nu_dot, &step.nu_mid);
    let finite = [nu.as_slice(), nu_dot.as_slice(), nu_mid.as_slice()]
        .iter()
        .all(|xs| all_finite(xs))
        && state_is_finite(end);
    if !finite {
        return Some(format!(
            "non-finite state: nu = {:?}, nu_dot = {:?}",
            nu.as_slice(),
            nu_dot.as_slice()
        ));
    }
    [(nu, ""), (&end.nu, " at the end of the step")]
        .into_iter()
        .find_map(|(state, when)| past_limits(state, when, settings))
}

/// Why the velocity `nu` counts as diverged, if it does: its linear or angular speed past
/// [`HydroSettings`]' limits (`when` says at which point of the step, for the message).
fn past_limits(nu: &Vector6<f64>, when: &str, settings: &HydroSettings) -> Option<String> {
    let (speed, spin) = (lin(nu).norm(), ang(nu).norm());
    if speed > settings.max_speed {
        return Some(format!(
            "speed {} m/s{when} exceeds the limit {} m/s",
            figure(speed),
            settings.max_speed
        ));
    }
    (spin > settings.max_angular_speed).then(|| {
        format!(
            "angular speed {} rad/s{when} exceeds the limit {} rad/s",
            figure(spin),
            settings.max_angular_speed
        )
    })
}

/// What the end-of-step check reads of each body.
type EndQuery<'a> = (Entity, &'a HydroBody, &'a EarthPose, Option<&'a Name>);

/// Contacts, last: the state each body ends the step in — the plugin's free end, its contact
/// solve's, or Rapier's where a movable body without hydrodynamics touched it — checked by the
/// same rule as the step's start and end in [`solve`](fn@crate::plugins::systems::solve): not finite, or
/// past the limits, marks the body diverged (`after Rapier's step: …`). Every front end (an
/// app, the scenario runner, Python) sees it as a [`Diverged`] component.
pub fn check_end_of_step(
    mut commands: Commands,
    settings: Res<HydroSettings>,
    count: Res<HydroStepCount>,
    mut bodies: Query<EndQuery, Without<Diverged>>,
) {
    let found = Found::default();
    each_body(&mut bodies, |(entity, body, pose, name)| {
        let Some(end) = pose.state else { return };
        if let Some(reason) = end_of_step(&end, &settings) {
            found.push(entity, body_name(name, body), reason);
        }
    });
    found.mark(&mut commands, bodies.iter().map(|b| b.0), count.0);
}

/// Why the state a body ends a step in, after its contacts, counts as diverged (not finite, or
/// past the limits), if it does: the rule of [`check_end_of_step`], for any front end.
pub fn end_of_step(end: &VehicleState, settings: &HydroSettings) -> Option<String> {
    let reason = if state_is_finite(end) {
        past_limits(&end.nu, "", settings)
    } else {
        Some(format!(
            "non-finite state: eta = {:?}, nu = {:?}",
            end.eta().as_slice(),
            end.nu.as_slice()
        ))
    };
    reason.map(|r| format!("after Rapier's step: {r}"))
}

/// Whether a state's position, attitude and velocity are all finite.
fn state_is_finite(s: &VehicleState) -> bool {
    [
        s.position.as_slice(),
        s.attitude.coords.as_slice(),
        s.nu.as_slice(),
    ]
    .iter()
    .all(|xs| all_finite(xs))
}

/// Whether every one of `xs` is finite, without a branch per value: `x · 0` is ±0 for a finite
/// x and NaN for ±∞ and NaN, so the sum of them all is zero exactly when every x is finite.
fn all_finite(xs: &[f64]) -> bool {
    xs.iter().fold(0.0, |sum, x| sum + x * 0.0) == 0.0
}

/// A figure for a message: three decimals, or three significant digits past a million.
pub(crate) fn figure(x: f64) -> String {
    if x.abs() < 1e6 {
        format!("{x:.3}")
    } else {
        format!("{x:.3e}")
    }
}

/// Marks a body diverged at `step` and takes its force off.
fn mark_diverged(commands: &mut Commands, entity: Entity, who: &str, step: u64, reason: String) {
    error!(
        "vehicle `{}` diverged at step {step}: {reason}",
        who.escape_debug()
    );
    commands
        .entity(entity)
        .insert((Diverged { step, reason }, ExternalForce::default()));
}

/// The name a divergence report gives a body: its `Name`, else its vehicle's.
pub(crate) fn body_name(name: Option<&Name>, body: &HydroBody) -> String {
    name.map(|n| n.to_string())
        .unwrap_or_else(|| body.model.spec.name.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `all_finite` agrees with `is_finite` on every value, the extremes included, wherever in
    /// the list a non-finite one sits.
    #[test]
    fn all_finite_agrees_with_is_finite() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
        ];
        assert!(all_finite(&finite));
        assert!(all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for at in 0..=finite.len() {
                let mut xs = finite.to_vec();
                xs.insert(at, bad);
                assert!(!all_finite(&xs), "{bad} at {at} in {xs:?}");
            }
        }
    }
}
