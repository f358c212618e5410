//! The keys. [`BINDINGS`] is the one table: the help panel lists it and the handlers read it
//! ([`crate::keyboard`], [`crate::flight_keys`], [`crate::camera`]), so what the panel says is
//! what the keys do.

use bevy::prelude::*;

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    /// More shaft speed, or more surge force through the allocation.
    ThrottleUp,
    /// Less shaft speed (astern below 0), or less surge force.
    ThrottleDown,
    /// Rudder to turn to port (δr up), or a yaw moment to port (N down).
    RudderLeft,
    /// Rudder to turn to starboard (δr down), or a yaw moment to starboard (N up).
    RudderRight,
    /// Stern planes to pitch the nose down (δs up), or a heave force down (Z up) or a
    /// nose-down pitch moment (M down).
    PlanesDive,
    /// Stern planes to pitch the nose up (δs down), or a heave force up or a nose-up moment.
    PlanesClimb,
    /// More ballast volume.
    BallastUp,
    /// Less ballast volume.
    BallastDown,
    /// Moving mass forward (+ along its axis).
    MassForward,
    /// Moving mass aft (− along its axis).
    MassAft,
    /// Oscillating fins on or off.
    FinsToggle,
    /// Every command to neutral, every force to zero.
    Centre,
    /// Depth hold on or off.
    DepthHold,
    /// Depth set-point deeper.
    Deeper,
    /// Depth set-point shallower.
    Shallower,
    /// Heading hold on or off.
    HeadingHold,
    /// Heading set-point to port.
    HeadingLeft,
    /// Heading set-point to starboard.
    HeadingRight,
    /// Who flies next: keyboard, autopilot, policy.
    Handover,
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
    ThrottleUp [KeyW] "W" "throttle (shaft speed) up, or surge force ahead (hold)";
    ThrottleDown [KeyS] "S" "throttle down, below 0 astern, or surge force astern (hold)";
    RudderLeft [KeyA, ArrowLeft] "A / Left" "rudder, or yaw moment: turn to port (hold)";
    RudderRight [KeyD, ArrowRight] "D / Right" "rudder, or yaw moment: turn to starboard (hold)";
    PlanesDive [ArrowUp] "Up" "dive: stern planes or pitch moment nose down, or heave force down (hold)";
    PlanesClimb [ArrowDown] "Down" "climb: stern planes or pitch moment nose up, or heave force up (hold)";
    BallastUp [KeyB] "B" "ballast: more volume (hold)";
    BallastDown [KeyG] "G" "ballast: less volume (hold)";
    MassForward [KeyT] "T" "moving mass forward, + along its axis (hold)";
    MassAft [KeyY] "Y" "moving mass aft, − along its axis (hold)";
    FinsToggle [KeyF] "F" "oscillating fins on / off (W/S their frequency, A/D tail fins, Up/Down side fins)";
    Centre [KeyC] "C" "centre all: throttle, fins and forces to 0, ballast and mass to trim";
    DepthHold [KeyZ] "Z" "depth hold on / off (engages at the depth now)";
    Deeper [PageDown] "PageDown" "depth hold: set-point 1 m deeper";
    Shallower [PageUp] "PageUp" "depth hold: set-point 1 m shallower";
    HeadingHold [KeyX] "X" "heading hold on / off (engages at the heading now)";
    HeadingLeft [KeyQ] "Q" "heading hold: set-point 10° to port";
    HeadingRight [KeyE] "E" "heading hold: set-point 10° to starboard";
    Handover [KeyM] "M" "who flies: keyboard, autopilot, policy (with a policy)";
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

#[cfg(test)]
mod tests {
    use super::*;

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
}

#[cfg(test)]
mod readme {
    use super::BINDINGS;

    #[test]
    fn the_readme_lists_every_key_as_the_help_panel_does() {
        let readme = include_str!("../README.md");
        for b in BINDINGS {
            let row = format!("| `{}` | {} |", b.label, b.what);
            assert!(readme.contains(&row), "README lacks the row {row}");
        }
    }
}
