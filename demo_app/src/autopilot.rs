//! Depth and heading hold in the demo. A free flight of a vehicle with a rudder and stern planes
//! starts with both engaged at its start depth and heading (the bare REMUS is not straight-line
//! stable: without them it noses down into a spiral within 20 s); a scenario with an
//! `autopilot` section flies its controllers, set-points and mission as `hydro-headless` does.
//! `Z`/`X` toggle the holds, `PageUp`/`PageDown` move the depth set-point, `Q`/`E` the heading
//! set-point; steering the fins by hand (the plane or rudder keys) lets go of that hold.

use bevy::prelude::*;
use bevy_hydrodynamics::frames::model_state;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::model::control::autopilot::{DepthLoopSpec, HeadingLoopSpec, Output};
use bevy_hydrodynamics::model::control::{
    AutopilotSpec, DepthPitchGains, HeadingGains, PidGains, wrap_angle,
};
use bevy_hydrodynamics::plugins::control::run_autopilots;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;

use crate::keyboard::{Action, held, pressed};
use crate::options::StartPlan;
use crate::simulation::{DemoVehicle, Pilot, PilotMode, SimClock};

/// Depth set-point step of `PageUp`/`PageDown` [m].
pub const DEPTH_STEP: f64 = 1.0;
/// Heading set-point step of `Q`/`E` [rad] (10°).
pub const HEADING_STEP: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The holds the demo gives a vehicle with a `rudder` and a `stern_plane` channel: the gains
/// of `assets/scenarios/remus_depth_step_1m.ron` (seed 001 Table 4.4 case 5 for the pitch loop,
/// γ = −0.4 rad/m with a small depth integral, |θ_d| ≤ 20°; a rudder PID turning at most
/// 0.1 rad/s), fins limited to their channels' ranges. `None` for other vehicles.
pub fn fin_autopilot_spec(model: &VehicleModel) -> Option<AutopilotSpec> {
    let set = &model.actuators;
    let range = |name: &str| {
        set.channel(name)
            .map(|k| (set.channels[k].min, set.channels[k].max))
    };
    let (planes, rudder) = (range("stern_plane")?, range("rudder")?);
    Some(AutopilotSpec {
        depth: Some(DepthLoopSpec {
            output: Output::Channel("stern_plane".into()),
            gains: DepthPitchGains {
                depth: PidGains::pid(-0.4, -0.01, 0.0, f64::INFINITY),
                max_pitch: 0.35,
                pitch: PidGains::pid(-8.729, -4.398, -3.965, 13.51).with_limits(planes.0, planes.1),
            },
            limits: (0.5, f64::INFINITY),
        }),
        heading: Some(HeadingLoopSpec {
            output: Output::Channel("rudder".into()),
            gains: HeadingGains {
                pid: PidGains::pid(-1.0, -0.05, -1.0, 20.0).with_limits(rudder.0, rudder.1),
                max_turn_rate: 0.1,
            },
        }),
        ..AutopilotSpec::default()
    })
}

/// The HUD's line for an autopilot: each hold with its set-point, or `off`.
pub fn autopilot_line(a: &Autopilot) -> String {
    let depth = match (&a.pilot.depth, a.setpoints.depth) {
        (None, _) => None,
        (Some(_), Some(z)) => Some(format!("depth hold {z:.1} m")),
        (Some(_), None) => Some("depth hold off".into()),
    };
    let heading = match (&a.pilot.heading, a.setpoints.heading) {
        (None, _) => None,
        (Some(_), Some(psi)) => Some(format!(
            "heading hold {:.0}°",
            psi.to_degrees().rem_euclid(360.0)
        )),
        (Some(_), None) => Some("heading hold off".into()),
    };
    let mut parts: Vec<String> = depth.into_iter().chain(heading).collect();
    if let Some(g) = &a.guidance {
        parts.push(format!(
            "mission: waypoint {}, cross-track {:+.2} m",
            g.target, g.cross_track
        ));
    }
    parts.join("   ")
}

/// The demo's autopilot: engaged at a vehicle's start, its keys, a scenario's set-points.
pub struct DemoAutopilotPlugin;

impl Plugin for DemoAutopilotPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Update, (engage_at_start, autopilot_keys))
            .add_systems(
                FixedUpdate,
                follow_schedule
                    .in_set(HydroSystems::Control)
                    .before(run_autopilots),
            );
    }
}

/// A vehicle just placed.
type NewVehicle<'a> = (Entity, &'a HydroBody, &'a Transform, &'a Velocity);

/// Gives a vehicle just placed its autopilot: the scenario's, when a scenario with one is
/// played; else the fin holds, engaged at the vehicle's depth and heading now.
fn engage_at_start(
    mut commands: Commands,
    plan: Res<StartPlan>,
    pilot: Res<Pilot>,
    placed: Query<NewVehicle, (Added<DemoVehicle>, Without<Autopilot>)>,
) {
    for (entity, body, transform, velocity) in &placed {
        let scenario = plan.scenario.as_ref().and_then(|s| s.autopilot.as_ref());
        let autopilot = match (pilot.mode, scenario) {
            (PilotMode::Scenario, Some(a)) => Autopilot {
                pilot: a.pilot.clone(),
                mission: a.mission.clone(),
                ..Autopilot::default()
            },
            (PilotMode::Scenario, None) => continue,
            (PilotMode::Manual, _) => {
                let Some(spec) = fin_autopilot_spec(&body.model) else {
                    continue;
                };
                let Ok(mut a) = Autopilot::new(&spec, &body.model) else {
                    continue;
                };
                let (_, eta, _) = model_state(&body.model.r_g, transform, velocity);
                a.setpoints.depth = Some(eta[2].max(a.pilot.limits.depth.0));
                a.setpoints.heading = Some(eta[5]);
                a
            }
        };
        commands.entity(entity).insert(autopilot);
    }
}

/// A played scenario's set-points at the simulation time (its mission sets the rest).
fn follow_schedule(
    plan: Res<StartPlan>,
    pilot: Res<Pilot>,
    clock: Res<SimClock>,
    mut vehicles: Query<&mut Autopilot, With<DemoVehicle>>,
) {
    let Some(loaded) = plan.scenario.as_ref().and_then(|s| s.autopilot.as_ref()) else {
        return;
    };
    if pilot.mode != PilotMode::Scenario {
        return;
    }
    for mut a in &mut vehicles {
        a.setpoints = loaded.schedule.at(clock.time());
    }
}

/// What the vehicle's autopilot reads of it for a hold engaged by key.
type HoldQuery<'a> = (&'a mut Autopilot, &'a HydroState);

/// `Z`/`X` toggle the holds (engaging at the depth or heading now), `PageUp`/`PageDown` and
/// `Q`/`E` move their set-points; a fin key held lets go of its hold.
/// (No keyboard in the headless demo app: nothing to do there.)
fn autopilot_keys(
    keys: Option<Res<ButtonInput<KeyCode>>>,
    mut vehicles: Query<HoldQuery, With<DemoVehicle>>,
) {
    let Some(keys) = keys else { return };
    for (mut a, state) in &mut vehicles {
        let a = &mut *a;
        let (lo, hi) = a.pilot.limits.depth;
        if a.pilot.depth.is_some() {
            let sp = &mut a.setpoints.depth;
            if pressed(&keys, Action::DepthHold) {
                *sp = match sp {
                    Some(_) => None,
                    None => Some(state.eta[2].clamp(lo, hi)),
                };
            }
            for (action, dz) in [
                (Action::Deeper, DEPTH_STEP),
                (Action::Shallower, -DEPTH_STEP),
            ] {
                if pressed(&keys, action) {
                    let z = sp.unwrap_or(state.eta[2]) + dz;
                    *sp = Some(z.clamp(lo, hi));
                }
            }
            if held(&keys, Action::PlanesDive) || held(&keys, Action::PlanesClimb) {
                *sp = None;
            }
        }
        if a.pilot.heading.is_some() && a.mission.is_none() {
            let sp = &mut a.setpoints.heading;
            if pressed(&keys, Action::HeadingHold) {
                *sp = match sp {
                    Some(_) => None,
                    None => Some(state.eta[5]),
                };
            }
            for (action, d) in [
                (Action::HeadingRight, HEADING_STEP),
                (Action::HeadingLeft, -HEADING_STEP),
            ] {
                if pressed(&keys, action) {
                    *sp = Some(wrap_angle(sp.unwrap_or(state.eta[5]) + d));
                }
            }
            if held(&keys, Action::RudderLeft) || held(&keys, Action::RudderRight) {
                *sp = None;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn vehicle(file: &str) -> VehicleModel {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../assets/vehicles")
            .join(file);
        bevy_hydrodynamics::files::load_vehicle(&path, &[]).expect("vehicle")
    }

    #[test]
    fn fin_vehicles_get_depth_and_heading_holds_and_others_none() {
        let remus = vehicle("remus100.ron");
        let spec = fin_autopilot_spec(&remus).expect("REMUS has fins");
        let mut a = Autopilot::new(&spec, &remus).expect("resolves");
        assert_eq!(autopilot_line(&a), "depth hold off   heading hold off");
        a.setpoints.depth = Some(12.0);
        a.setpoints.heading = Some(-std::f64::consts::FRAC_PI_2);
        assert_eq!(autopilot_line(&a), "depth hold 12.0 m   heading hold 270°");
        assert!(fin_autopilot_spec(&vehicle("rrc_rov.ron")).is_none());
    }
}
