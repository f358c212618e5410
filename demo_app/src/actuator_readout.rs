//! What the HUD says about the actuators, as text: each channel's command against its range
//! and each actuator's actual state and reported figures (shaft speed and thrust, deflection,
//! ballast volume, mass position), and the allocation's desired and unmet forces. Generic over
//! the channels: the names, ranges and units come from the vehicle's actuators.

use bevy_hydrodynamics::model::{ActuatorState, VehicleModel};
use bevy_hydrodynamics::prelude::Allocation;

/// One actuator's line in the HUD.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorLine {
    /// The channel's (and actuator's) name.
    pub name: String,
    /// The actuator's kind (`thruster`, `control surface`, …).
    pub kind: &'static str,
    /// Where the command stands in its range, 0 at the low end, 1 at the high end.
    pub fraction: f32,
    /// The command in force, with its unit (`+25.0 rev/s`, `+10.0°`).
    pub command: String,
    /// Whether the command asked for was outside the range (and clamped).
    pub clamped: bool,
    /// The actual state and its figures: `n +24.1 rev/s  thrust 3.74 N  torque -0.53 N·m`.
    pub state: String,
}

/// A value in its unit as the HUD writes it: angles in degrees, volumes in litres.
pub fn with_unit(value: f64, unit: &str) -> String {
    match unit {
        "rad" => format!("{:+.1}°", value.to_degrees()),
        "m³" => format!("{:+.3} L", 1000.0 * value),
        "m" => format!("{:+.3} m", value),
        // small forces (a fin's tenths of a newton) with three decimals
        "N" | "N·m" if value.abs() < 1.0 => format!("{value:+.3} {unit}"),
        "" => format!("{value:+.2}"),
        _ => format!("{value:+.1} {unit}"),
    }
}

/// The unit of a reported figure, by its name (`propeller.thrust` → N).
pub fn output_unit(name: &str) -> &'static str {
    match name.rsplit('.').next().unwrap_or(name) {
        "thrust" | "net_buoyancy" | "force" => "N",
        "torque" | "moment" => "N·m",
        _ => "",
    }
}

/// Where `value` stands in `(lo, hi)`, from 0 to 1 (½ for an empty range).
fn fraction(value: f64, (lo, hi): (f64, f64)) -> f32 {
    if hi > lo {
        ((value - lo) / (hi - lo)).clamp(0.0, 1.0) as f32
    } else {
        0.5
    }
}

/// One line per channel of `model` in the state `states`: its command, the state variable
/// that follows it, and on an actuator's last channel its own state variables (a fin's phase)
/// and reported figures.
pub fn actuator_lines(model: &VehicleModel, states: &ActuatorState) -> Vec<ActuatorLine> {
    let set = &model.actuators;
    let names = set.output_names();
    let state_names = set.state_names();
    let mut lines = Vec::new();
    for (i, a) in set.actuators.iter().enumerate() {
        let channels = set.channel_range(i);
        let states_of = set.state_range(i);
        for k in channels.clone() {
            let ch = &set.channels[k];
            let x = set.follower(k);
            let command = states.commands.get(k).copied().unwrap_or(0.0);
            let short = |name: &str| name.rsplit('.').next().unwrap_or(name).to_string();
            let state = states.state.get(x).copied().unwrap_or(0.0);
            let mut text = format!("{} {}", short(&state_names[x]), with_unit(state, ch.unit));
            if k + 1 == channels.end {
                // the actuator's own variables (beyond those following a channel), then its
                // figures
                let own = states_of.start + channels.len()..states_of.end;
                let values = states.state.get(own.clone()).unwrap_or(&[]);
                for (name, v) in state_names[own].iter().zip(values) {
                    text.push_str(&format!("  {} {v:.2}", short(name)));
                }
                for o in set.output_range(i) {
                    let (Some(name), Some(v)) = (names.get(o), states.outputs.get(o)) else {
                        continue;
                    };
                    text.push_str(&format!(
                        "  {} {}",
                        short(name),
                        with_unit(*v, output_unit(name))
                    ));
                }
            }
            lines.push(ActuatorLine {
                name: ch.name.clone(),
                kind: a.kind(),
                fraction: fraction(command, (ch.min, ch.max)),
                command: with_unit(command, ch.unit),
                clamped: states.clamped.get(k).copied().unwrap_or(false),
                state: text,
            });
        }
    }
    lines
}

/// The allocation's line: the desired forces on its DOFs, what could not be met, and whether
/// a thruster is at its limit.
pub fn allocation_line(model: &VehicleModel, allocation: &Allocation) -> Option<String> {
    let allocator = model.allocator.as_ref()?;
    if !allocation.enabled {
        return Some("allocation: off (thrusters on their channels)".into());
    }
    let names = ["X", "Y", "Z", "K", "M", "N"];
    let part = |v: &bevy_hydrodynamics::nalgebra::Vector6<f64>| {
        allocator
            .dofs
            .iter()
            .map(|d| format!("{} {:+.1}", names[d.index()], v[d.index()]))
            .collect::<Vec<_>>()
            .join("  ")
    };
    let mut text = format!("τ wanted  {}", part(&allocation.tau));
    if allocation.saturated {
        text.push_str(&format!("\nsaturated, unmet  {}", part(&allocation.unmet)));
    }
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::options::shipped_vehicle as vehicle;

    #[test]
    fn every_channel_has_its_line_with_command_state_and_figures() {
        for name in [
            "remus100.ron",
            "rrc_rov.ron",
            "x4_auv_sphere.ron",
            "hybrid_auv.ron",
            "cyberseal.ron",
        ] {
            let model = vehicle(name);
            let set = &model.actuators;
            let mut states = set.initial_state();
            let lines = actuator_lines(&model, &states);
            assert_eq!(lines.len(), set.channels.len(), "{name}");
            // top of the range: the bar is full, and the state is written in its unit
            for (k, ch) in set.channels.iter().enumerate() {
                states.commands[k] = ch.max;
                states.state[set.follower(k)] = ch.max;
            }
            states.outputs = (0..states.outputs.len()).map(|k| k as f64 + 0.5).collect();
            let lines = actuator_lines(&model, &states);
            for (k, line) in lines.iter().enumerate() {
                assert_eq!(line.name, set.channels[k].name, "{name}");
                assert_eq!(line.fraction, 1.0, "{name}: {line:?}");
                let state = &set.state_names()[set.follower(k)];
                let short = state.rsplit('.').next().expect("name");
                assert!(line.state.starts_with(short), "{line:?}");
            }
            // each actuator's figures (thrust, …) on its last channel's line
            for i in 0..set.actuators.len() {
                let last = &lines[set.channel_range(i).end - 1];
                for o in set.output_range(i) {
                    let short = set.output_names()[o].rsplit('.').next().expect("name");
                    assert!(last.state.contains(short), "{name}: {last:?}");
                }
            }
        }
    }

    #[test]
    fn a_fin_shows_its_frequency_inclination_and_thrust() {
        let model = vehicle("cyberseal.ron");
        let set = &model.actuators;
        let mut states = set.initial_state();
        let i = set.actuator("tail_left").expect("fin");
        let x = set.state_range(i).start;
        states.state[x] = 45f64.to_radians();
        states.state[x + 1] = 2.0;
        states.outputs[set.output_range(i).start] = 0.07;
        let lines = actuator_lines(&model, &states);
        let line = |name: &str| {
            lines
                .iter()
                .find(|l| l.name == name)
                .unwrap_or_else(|| panic!("{name}"))
        };
        assert!(
            line("tail_left_inclination")
                .state
                .starts_with("delta +45.0°")
        );
        assert!(line("tail_left_frequency").state.starts_with("f +2.0 Hz"));
        let on = &line("tail_left_on").state;
        assert!(
            on.contains("phase") && on.contains("thrust +0.070 N"),
            "{on}"
        );
    }

    #[test]
    fn remus_lines_read_in_its_units() {
        let model = vehicle("remus100.ron");
        let mut states = model.actuators.initial_state();
        let p = model.actuators.channel("propeller").expect("propeller");
        let r = model.actuators.channel("rudder").expect("rudder");
        states.commands[p] = 25.0;
        states.state[p] = 12.5;
        states.commands[r] = 10f64.to_radians();
        states.clamped[r] = true;
        let lines = actuator_lines(&model, &states);
        let ch_max = model.actuators.channels[r].max;
        assert_eq!(lines[p].command, "+25.0 rev/s");
        assert!(
            lines[p].state.starts_with("n +12.5 rev/s"),
            "{:?}",
            lines[p]
        );
        assert_eq!(lines[r].command, "+10.0°");
        assert!(lines[r].clamped);
        assert!(
            (lines[r].fraction - (0.5 + 0.5 * 10f64.to_radians() / ch_max) as f32).abs() < 1e-6
        );
    }

    #[test]
    fn the_allocation_line_names_its_dofs() {
        let model = vehicle("rrc_rov.ron");
        let mut a = Allocation {
            enabled: true,
            ..Default::default()
        };
        a.tau[0] = 50.0;
        let text = allocation_line(&model, &a).expect("a line");
        assert!(
            text.contains("X +50.0") && text.contains("Z ") && text.contains("N "),
            "{text}"
        );
        assert!(!text.contains("M "), "{text}");
        assert!(allocation_line(&vehicle("remus100.ron"), &a).is_none());
    }
}
