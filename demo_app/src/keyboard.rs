//! What the keys do to the simulation, the clock and the vehicle files; the table of keys is
//! [`crate::key_bindings`]. What the flight keys move on the vehicle being flown (its channels,
//! or its allocation's forces) is [`crate::flight_keys`]'s choice.

use std::time::Duration;

use bevy::prelude::*;

use crate::flight_keys::FlightKeys;
use crate::key_bindings::{Action, pressed};
use crate::options::StartPlan;
use crate::simulation::{DemoVehicle, Pilot, PilotMode, ResetVehicle, SimClock, commands_now};
use crate::vehicle_files::NextVehicle;

/// The time scales `[` and `]` step through.
pub const TIME_SCALES: [f64; 8] = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

/// The most real time one frame may advance the simulation by, at time scale 1 \[s\]: software
/// rendering draws about 2 frames a second, and the simulation keeps to real time down to that.
pub const MAX_FRAME_SECONDS: f64 = 0.5;

/// Whether the help panel is shown (it is not at start: a one-line hint says `H` shows it).
#[derive(Resource, Debug)]
pub struct HelpVisible(pub bool);

/// Keys → commands, time and messages.
pub struct KeyboardPlugin;

impl Plugin for KeyboardPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(HelpVisible(false))
            .add_systems(Startup, |mut time: ResMut<Time<Virtual>>| {
                time.set_max_delta(Duration::from_secs_f64(MAX_FRAME_SECONDS));
            })
            .add_systems(Update, (fly, control_time, other_keys));
    }
}

fn fly(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time<Real>>,
    plan: Res<StartPlan>,
    clock: Res<SimClock>,
    vehicles: Query<&FlightKeys, With<DemoVehicle>>,
    mut pilot: ResMut<Pilot>,
) {
    let Ok(map) = vehicles.single() else {
        return;
    };
    if !map.any_key(&keys) {
        return;
    }
    // a flight key takes over from the scenario, from where its schedule stands
    let now = commands_now(&pilot, &plan, &clock);
    pilot.mode = PilotMode::Manual;
    pilot.held = map.steer(&keys, &now, time.delta_secs_f64());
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

    #[test]
    fn time_scale_steps_and_stops_at_the_ends() {
        assert_eq!(next_time_scale(1.0, true), 2.0);
        assert_eq!(next_time_scale(1.0, false), 0.5);
        assert_eq!(next_time_scale(8.0, true), 8.0);
        assert_eq!(next_time_scale(0.05, false), 0.05);
    }
}
