//! Depth and heading hold in the demo. A free flight of a vehicle with a rudder and stern planes
//! starts with both engaged at its start depth and heading (the bare REMUS is not straight-line
//! stable: without them it noses down into a spiral within 20 s); a scenario with an
//! `autopilot` section flies its controllers, set-points and mission as `hydro-headless` does.
//! `Z`/`X` toggle the holds, `PageUp`/`PageDown` move the depth set-point, `Q`/`E` the heading
//! set-point; steering the fins by hand (the plane or rudder keys) lets go of that hold.
//! A mission's waypoints are drawn in the scene: the path between them, each waypoint's
//! acceptance sphere, the one being steered to in a brighter colour.

use bevy::prelude::*;
use bevy_hydrodynamics::frames::{model_state, ned_to_bevy};
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::model::control::autopilot::{DepthLoopSpec, HeadingLoopSpec, Output};
use bevy_hydrodynamics::model::control::los::{LosGuidance, Waypoint};
use bevy_hydrodynamics::model::control::{
    AutopilotSpec, DepthPitchGains, HeadingGains, PidGains, wrap_angle,
};
use bevy_hydrodynamics::plugins::control::run_autopilots;
use bevy_hydrodynamics::prelude::*;
use bevy_rapier3d::prelude::Velocity;

use crate::key_bindings::{Action, held, pressed};
use crate::options::StartPlan;
use crate::simulation::{DemoVehicle, Pilot, PilotMode, SimClock};

/// Depth set-point step of `PageUp`/`PageDown` \[m\].
pub const DEPTH_STEP: f64 = 1.0;
/// Heading set-point step of `Q`/`E` \[rad\] (10°).
pub const HEADING_STEP: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The inner pitch PID of the demo's depth hold: seed 001 Table 4.4 case 5 (Kp −8.729,
/// Ki −4.398, Kd −3.965, N 13.51), except for the hybrid AUV, whose hull limit-cycles at ±40°
/// of pitch under those gains and takes those of `hybrid_depth_heading_hold.ron` (Kp −4,
/// Ki −1, Kd −3).
fn inner_pitch_gains(model: &VehicleModel) -> PidGains {
    if model.spec.name == "hybrid AUV" {
        PidGains::pid(-4.0, -1.0, -3.0, 13.51)
    } else {
        PidGains::pid(-8.729, -4.398, -3.965, 13.51)
    }
}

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
                pitch: inner_pitch_gains(model).with_limits(planes.0, planes.1),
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
        // engaged (and a scenario's sensors given) before the first fixed step after the
        // vehicle is placed (in `Update`): the frame's fixed steps run after `PreUpdate`
        app.add_systems(PreUpdate, engage_at_start)
            .add_systems(Update, autopilot_keys)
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
        let mut entity = commands.entity(entity);
        // a played scenario's sensors, autopilot or not (a policy reads the depth sensor)
        let sensors = plan
            .scenario
            .as_ref()
            .and_then(|s| s.scenario.sensors.clone());
        if let (PilotMode::Scenario, Some(sensors)) = (pilot.mode, sensors) {
            insert_sensors(&mut entity, &sensors);
        }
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
        entity.insert(autopilot);
    }
}

/// A waypoint's place in the scene.
fn waypoint_position(w: &Waypoint) -> Vec3 {
    ned_to_bevy(&nalgebra::Vector3::new(w.0, w.1, w.2))
}

/// Path and waypoint colours: the path, a waypoint ahead, the one being steered to, one passed.
const PATH: Color = Color::srgb(1.0, 0.85, 0.3);
const AHEAD: Color = Color::srgb(0.9, 0.6, 0.1);
const TARGET: Color = Color::srgb(1.0, 1.0, 0.4);
const PASSED: Color = Color::srgb(0.45, 0.45, 0.45);

/// The colour of waypoint `k` of a mission.
fn waypoint_colour(mission: &LosGuidance, k: usize) -> Color {
    match k.cmp(&mission.target) {
        std::cmp::Ordering::Less => PASSED,
        std::cmp::Ordering::Equal => TARGET,
        std::cmp::Ordering::Greater => AHEAD,
    }
}

/// Draws each flying mission: the path through its waypoints and each acceptance sphere, a
/// circle being tracked, a goto target with an arrow along its final heading (the last two at
/// the vehicle's depth: they have none) (with the HUD: the windowed demo only, which has
/// gizmos).
pub fn draw_missions(
    vehicles: Query<(&Autopilot, &HydroState), With<DemoVehicle>>,
    mut gizmos: Gizmos,
) {
    for (a, state) in &vehicles {
        let depth = state.eta[2];
        if let Some(c) = a.setpoints.circle {
            let centre = waypoint_position(&Waypoint(c.north, c.east, depth));
            // Bevy's circle lies in its isometry's XY plane: turned about X into the horizontal
            let flat = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
            gizmos.circle(Isometry3d::new(centre, flat), c.radius as f32, PATH);
        }
        if let Some(g) = a.setpoints.goto {
            let p = waypoint_position(&Waypoint(g.north, g.east, depth));
            let ahead = ned_to_bevy(&nalgebra::Vector3::new(
                g.heading.cos(),
                g.heading.sin(),
                0.0,
            ));
            gizmos.sphere(p, 0.25, TARGET);
            gizmos.arrow(p, p + 1.5 * ahead, TARGET);
        }
    }
    for mission in vehicles.iter().filter_map(|(a, _)| a.mission.as_ref()) {
        gizmos.linestrip(mission.waypoints.iter().map(waypoint_position), PATH);
        for (k, w) in mission.waypoints.iter().enumerate() {
            let radius = mission.gains.acceptance_radius as f32;
            gizmos.sphere(waypoint_position(w), radius, waypoint_colour(mission, k));
        }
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

    #[test]
    fn waypoints_passed_are_grey_the_target_bright_and_they_sit_where_ned_puts_them() {
        let gains = bevy_hydrodynamics::model::control::LosGains {
            lookahead: 10.0,
            acceptance_radius: 5.0,
        };
        let wps = vec![
            Waypoint(0.0, 0.0, 5.0),
            Waypoint(100.0, 0.0, 5.0),
            Waypoint(100.0, 50.0, 10.0),
        ];
        let mut mission = LosGuidance::new(wps, gains).expect("mission");
        mission.target = 1;
        let colours: Vec<Color> = (0..3).map(|k| waypoint_colour(&mission, k)).collect();
        assert_eq!(colours, vec![PASSED, TARGET, AHEAD]);
        // 100 m north, 50 m east, 10 m deep: Bevy (east, up, south) = (50, −10, −100)
        let p = waypoint_position(&mission.waypoints[2]);
        assert_eq!(p, Vec3::new(50.0, -10.0, -100.0));
    }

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
