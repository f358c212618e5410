//! The keys. [`BINDINGS`] is the one table: the help panel lists it and the handlers read it,
//! so what the panel says is what the keys do.

use std::time::Duration;

use bevy::prelude::*;
use bevy_hydrodynamics::prelude::*;

use crate::options::StartPlan;
use crate::simulation::{Pilot, PilotMode, ResetVehicle, SimClock, commands_now};
use crate::vehicle_files::NextVehicle;

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    /// More propeller command.
    ThrottleUp,
    /// Less propeller command.
    ThrottleDown,
    /// Rudder to turn to port (δr up).
    RudderLeft,
    /// Rudder to turn to starboard (δr down).
    RudderRight,
    /// Stern planes to pitch the nose down (δs up).
    PlanesDive,
    /// Stern planes to pitch the nose up (δs down).
    PlanesClimb,
    /// Rudder, stern planes and throttle to zero.
    Centre,
    /// Pause or resume.
    Pause,
    /// One physics step while paused.
    Step,
    /// The vehicle back to the start.
    Reset,
    /// Halve-ish the time scale.
    Slower,
    /// Double-ish the time scale.
    Faster,
    /// Chase → orbit → free camera.
    Camera,
    /// Camera forward (free) / closer (orbit).
    CameraForward,
    /// Camera back (free) / farther (orbit).
    CameraBack,
    /// Camera left (free) / orbit left.
    CameraLeft,
    /// Camera right (free) / orbit right.
    CameraRight,
    /// Camera up (free) / orbit over.
    CameraUp,
    /// Camera down (free) / orbit under.
    CameraDown,
    /// The next vehicle file of the folder.
    NextVehicle,
    /// Show or hide the help panel.
    Help,
    /// Quit.
    Quit,
}

/// A key binding as the help panel shows it.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    /// What it does.
    pub action: Action,
    /// The keys that do it.
    pub keys: &'static [KeyCode],
    /// The keys as written in the panel.
    pub label: &'static str,
    /// What it does, in words.
    pub what: &'static str,
}

macro_rules! bindings {
    ($($action:ident [$($key:ident),+] $label:literal $what:literal;)+) => {
        /// Every key of the demo.
        pub const BINDINGS: &[Binding] = &[$(Binding {
            action: Action::$action,
            keys: &[$(KeyCode::$key),+],
            label: $label,
            what: $what,
        }),+];
    };
}

bindings! {
    ThrottleUp [KeyW] "W" "throttle up (hold)";
    ThrottleDown [KeyS] "S" "throttle down (hold; below 0 is astern)";
    RudderLeft [KeyA, ArrowLeft] "A / Left" "rudder: turn to port (hold)";
    RudderRight [KeyD, ArrowRight] "D / Right" "rudder: turn to starboard (hold)";
    PlanesDive [ArrowUp] "Up" "stern planes: nose down, dive (hold)";
    PlanesClimb [ArrowDown] "Down" "stern planes: nose up, climb (hold)";
    Centre [KeyC] "C" "centre all: rudder, planes and throttle to 0";
    Pause [Space, KeyP] "Space / P" "pause / resume";
    Step [Period, KeyN] ". / N" "one physics step (while paused)";
    Reset [KeyR] "R" "reset the vehicle to the start";
    Slower [BracketLeft, Minus] "[ / -" "slower time";
    Faster [BracketRight, Equal] "] / =" "faster time";
    Camera [KeyV] "V" "camera: chase, orbit, free";
    CameraForward [KeyI] "I" "camera forward (free) / closer (orbit)";
    CameraBack [KeyK] "K" "camera back (free) / farther (orbit)";
    CameraLeft [KeyJ] "J" "camera left (free) / orbit left";
    CameraRight [KeyL] "L" "camera right (free) / orbit right";
    CameraUp [KeyO] "O" "camera up (free) / orbit over";
    CameraDown [KeyU] "U" "camera down (free) / orbit under";
    NextVehicle [Tab] "Tab" "next vehicle file in the folder";
    Help [KeyH, F1] "H / F1" "show / hide this help";
    Quit [Escape] "Esc" "quit";
}

/// The keys bound to `action`.
pub fn keys_of(action: Action) -> &'static [KeyCode] {
    BINDINGS
        .iter()
        .find(|b| b.action == action)
        .map_or(&[], |b| b.keys)
}

/// Whether a key of `action` is held.
pub fn held(keys: &ButtonInput<KeyCode>, action: Action) -> bool {
    keys.any_pressed(keys_of(action).iter().copied())
}

/// Whether a key of `action` went down this frame.
pub fn pressed(keys: &ButtonInput<KeyCode>, action: Action) -> bool {
    keys.any_just_pressed(keys_of(action).iter().copied())
}

/// Fin rate while a key is held [rad/s].
pub const FIN_RATE: f64 = 0.35;
/// Throttle rate while a key is held [1/s].
pub const THROTTLE_RATE: f64 = 0.5;
/// The time scales `[` and `]` step through.
pub const TIME_SCALES: [f64; 8] = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

/// The most real time one frame may advance the simulation by, at time scale 1 [s]: software
/// rendering draws about 2 frames a second, and the simulation keeps to real time down to that.
pub const MAX_FRAME_SECONDS: f64 = 0.5;

/// Whether the help panel is shown (it is at start).
#[derive(Resource, Debug)]
pub struct HelpVisible(pub bool);

/// Keys → commands, time and messages.
pub struct KeyboardPlugin;

impl Plugin for KeyboardPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(HelpVisible(true))
            .add_systems(Startup, |mut time: ResMut<Time<Virtual>>| {
                time.set_max_delta(Duration::from_secs_f64(MAX_FRAME_SECONDS));
            })
            .add_systems(Update, (fly, control_time, other_keys));
    }
}

/// The commands after `dt` [s] of these keys, from `now`, clamped to `limits`.
pub fn steer(
    keys: &ButtonInput<KeyCode>,
    now: ControlInputs,
    limits: &bevy_hydrodynamics::model::vehicle::ControlLimits,
    dt: f64,
) -> ControlInputs {
    let axis =
        |plus: Action, minus: Action| (held(keys, plus) as i32 - held(keys, minus) as i32) as f64;
    let mut c = now;
    c.propeller += THROTTLE_RATE * dt * axis(Action::ThrottleUp, Action::ThrottleDown);
    c.rudder += FIN_RATE * dt * axis(Action::RudderLeft, Action::RudderRight);
    c.stern_plane += FIN_RATE * dt * axis(Action::PlanesDive, Action::PlanesClimb);
    if pressed(keys, Action::Centre) {
        c = ControlInputs::default();
    }
    c.clamped(limits)
}

const FLIGHT: [Action; 7] = [
    Action::ThrottleUp,
    Action::ThrottleDown,
    Action::RudderLeft,
    Action::RudderRight,
    Action::PlanesDive,
    Action::PlanesClimb,
    Action::Centre,
];

fn fly(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time<Real>>,
    plan: Res<StartPlan>,
    clock: Res<SimClock>,
    vehicles: Query<&HydroBody, With<crate::simulation::DemoVehicle>>,
    mut pilot: ResMut<Pilot>,
) {
    let Ok(body) = vehicles.single() else {
        return;
    };
    if !FLIGHT.iter().any(|a| held(&keys, *a) || pressed(&keys, *a)) {
        return;
    }
    // a flight key takes over from the scenario, from where its schedule stands
    let now = commands_now(&pilot, &plan, &clock);
    pilot.mode = PilotMode::Manual;
    pilot.commanded = steer(&keys, now, &body.model.spec.limits, time.delta_secs_f64());
}

/// The next time scale up (`faster`) or down from `now`.
pub fn next_time_scale(now: f64, faster: bool) -> f64 {
    let i = TIME_SCALES
        .iter()
        .position(|s| (s - now).abs() < 1e-9)
        .unwrap_or(4);
    let j = if faster {
        (i + 1).min(TIME_SCALES.len() - 1)
    } else {
        i.saturating_sub(1)
    };
    TIME_SCALES[j]
}

fn control_time(
    keys: Res<ButtonInput<KeyCode>>,
    mut virtual_time: ResMut<Time<Virtual>>,
    mut fixed: ResMut<Time<Fixed>>,
) {
    if pressed(&keys, Action::Pause) {
        if virtual_time.is_paused() {
            virtual_time.unpause();
        } else {
            virtual_time.pause();
        }
    }
    if pressed(&keys, Action::Step) && virtual_time.is_paused() {
        let step = fixed.timestep();
        fixed.accumulate_overstep(step);
    }
    for (action, faster) in [(Action::Slower, false), (Action::Faster, true)] {
        if pressed(&keys, action) {
            let scale = next_time_scale(virtual_time.relative_speed_f64(), faster);
            virtual_time.set_relative_speed_f64(scale);
            virtual_time.set_max_delta(Duration::from_secs_f64(MAX_FRAME_SECONDS * scale.max(1.0)));
        }
    }
}

fn other_keys(
    keys: Res<ButtonInput<KeyCode>>,
    mut help: ResMut<HelpVisible>,
    mut next: MessageWriter<NextVehicle>,
    mut reset: MessageWriter<ResetVehicle>,
    mut exit: MessageWriter<AppExit>,
) {
    if pressed(&keys, Action::Help) {
        help.0 = !help.0;
    }
    if pressed(&keys, Action::NextVehicle) {
        next.write(NextVehicle);
    }
    if pressed(&keys, Action::Reset) {
        reset.write(ResetVehicle);
    }
    if pressed(&keys, Action::Quit) {
        exit.write(AppExit::Success);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_hydrodynamics::model::vehicle::ControlLimits;

    #[test]
    fn no_key_does_two_things() {
        let mut seen = std::collections::HashMap::new();
        for b in BINDINGS {
            assert!(!b.keys.is_empty(), "{:?} has no key", b.action);
            for k in b.keys {
                if let Some(other) = seen.insert(*k, b.action) {
                    panic!("{k:?} is bound to {other:?} and {:?}", b.action);
                }
            }
        }
        let actions: std::collections::HashSet<_> = BINDINGS.iter().map(|b| b.action).collect();
        assert_eq!(actions.len(), BINDINGS.len(), "one line an action");
    }

    #[test]
    fn held_keys_move_the_controls_at_their_rate_within_the_limits() {
        let limits = ControlLimits {
            rudder: 0.2,
            stern_plane: 0.3,
            propeller: 1.0,
        };
        let mut keys = ButtonInput::<KeyCode>::default();
        keys.press(KeyCode::KeyA);
        keys.press(KeyCode::ArrowDown);
        keys.press(KeyCode::KeyW);
        let c = steer(&keys, ControlInputs::default(), &limits, 0.1);
        assert!(
            (c.rudder - FIN_RATE * 0.1).abs() < 1e-12,
            "port rudder is δr > 0"
        );
        assert!(
            (c.stern_plane + FIN_RATE * 0.1).abs() < 1e-12,
            "climb is δs < 0"
        );
        assert!((c.propeller - THROTTLE_RATE * 0.1).abs() < 1e-12);
        let c = steer(&keys, c, &limits, 100.0);
        assert_eq!(
            (c.rudder, c.stern_plane, c.propeller),
            (0.2, -0.3, 1.0),
            "clamped"
        );
        keys.clear();
        keys.press(KeyCode::KeyC);
        assert_eq!(
            steer(&keys, c, &limits, 0.1),
            ControlInputs::default(),
            "centred"
        );
    }

    #[test]
    fn time_scale_steps_and_stops_at_the_ends() {
        assert_eq!(next_time_scale(1.0, true), 2.0);
        assert_eq!(next_time_scale(1.0, false), 0.5);
        assert_eq!(next_time_scale(8.0, true), 8.0);
        assert_eq!(next_time_scale(0.05, false), 0.05);
    }
}

#[cfg(test)]
mod readme {
    use super::BINDINGS;

    #[test]
    fn the_readme_lists_every_key_as_the_help_panel_does() {
        let readme = include_str!("../../README.md");
        for b in BINDINGS {
            let row = format!("| `{}` | {} |", b.label, b.what);
            assert!(readme.contains(&row), "README lacks the row {row}");
        }
    }
}
