//! Which flight key moves what, for each vehicle: its command channels or, for a vehicle
//! flown through its thrust allocation, the desired forces. Nothing here names a vehicle; the
//! choice follows from the actuators and the allocation its file declares:
//!
//! - an allocation: `W`/`S` surge force X, `A`/`D` yaw moment N, `Up`/`Down` heave force Z (or
//!   the pitch moment M when the allocation commands pitch and not heave), each within what
//!   its thrusters can give in that DOF alone;
//! - else a thruster named `propeller` (or the first one pushing along body x) on `W`/`S`,
//!   through its shaft-speed range;
//! - control surfaces: the rudder on `A`/`D`, the stern planes on `Up`/`Down`;
//! - a ballast on `B`/`G` (volume up/down), a moving mass on `T`/`Y` (+/− along its axis);
//! - oscillating fins (a fish-like vehicle): every fin's frequency together on `W`/`S`, the
//!   fins inclined in the horizontal plane (tail fins) together on `A`/`D` (`A`: thrust to
//!   starboard, which turns to port), those inclined in the vertical plane (side fins) on
//!   `Down`/`Up` (`Down`: thrust up, nose up), and every fin on or off with `F`.
//!
//! A held key moves its command at a rate that crosses the channel's reach (its largest
//! |limit|) in [`FULL_SCALE_SECONDS`]; the command stays where the key leaves it; `C` sets every
//! command to its neutral value and every force to zero.

use bevy::prelude::*;
use bevy_hydrodynamics::model::VehicleModel;
use bevy_hydrodynamics::model::actuators::{
    ActuatorKind, BallastSpec, Dof, MovingMassSpec, OscillatingFin,
};
use bevy_hydrodynamics::model::geometry::SurfaceInput;
use bevy_hydrodynamics::nalgebra::Vector6;

use crate::inputs::Inputs;
use crate::key_bindings::{Action, held, pressed};

/// Time a held key takes to move a command from 0 to its channel's reach \[s\].
pub const FULL_SCALE_SECONDS: f64 = 1.5;

/// What a pair of flight keys moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A command channel (its index).
    Channel(usize),
    /// One DOF of the allocation's desired τ.
    Force(Dof),
}

/// A pair of flight keys and what they move.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightAxis {
    /// The action whose key increases the value.
    pub increase: Action,
    /// The action whose key decreases it.
    pub decrease: Action,
    /// What it moves.
    pub target: Target,
    /// What it moves, in words (the channel's name, or the force's).
    pub name: String,
    /// The value's unit.
    pub unit: &'static str,
    /// Lowest and highest value [unit].
    pub range: (f64, f64),
    /// Rate while a key is held [unit/s].
    pub rate: f64,
    /// Further channels that take the same value (a pair of fins inclined together).
    pub also: Vec<usize>,
}

/// A vehicle's flight keys (on the demo's vehicle entity).
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct FlightKeys {
    /// The key pairs.
    pub axes: Vec<FlightAxis>,
    /// Whether the thrusters are flown through the allocation (the inputs carry a τ).
    pub allocation: bool,
    /// Each channel's neutral command (what `C` sets): 0 for thrusters and control surfaces,
    /// the file's initial state for the others (a ballast at its trim volume).
    pub neutral: Vec<f64>,
    /// Each channel's range (low, high).
    pub ranges: Vec<(f64, f64)>,
    /// Channels `F` switches between 0 and 1 together (oscillating fins' on/off).
    pub toggles: Vec<usize>,
}

/// The reach of a range, its largest |limit|.
fn reach((lo, hi): (f64, f64)) -> f64 {
    lo.abs().max(hi.abs())
}

fn channel_axis(model: &VehicleModel, k: usize, increase: Action, decrease: Action) -> FlightAxis {
    let ch = &model.actuators.channels[k];
    FlightAxis {
        increase,
        decrease,
        target: Target::Channel(k),
        name: ch.name.clone(),
        unit: ch.unit,
        range: (ch.min, ch.max),
        rate: reach((ch.min, ch.max)) / FULL_SCALE_SECONDS,
        also: Vec::new(),
    }
}

/// The oscillating fins' channels: (frequencies, inclinations in the horizontal plane,
/// inclinations in the vertical plane, on/off gates).
fn fin_channels(model: &VehicleModel) -> [Vec<usize>; 4] {
    let set = &model.actuators;
    let mut out: [Vec<usize>; 4] = Default::default();
    for (i, fin) in set.of_type::<OscillatingFin>() {
        // channels: inclination, frequency, on (fin_propulsion.rs)
        let c = set.channel_range(i).start;
        out[0].push(c + 1);
        if fin.axis.z.abs() > 0.9 {
            out[1].push(c);
        } else if fin.axis.y.abs() > 0.9 {
            out[2].push(c);
        }
        out[3].push(c + 2);
    }
    out
}

/// One axis moving every channel of `group` together.
fn group_axis(
    model: &VehicleModel,
    group: &[usize],
    (increase, decrease): (Action, Action),
) -> Option<FlightAxis> {
    let (&first, rest) = group.split_first()?;
    let mut axis = channel_axis(model, first, increase, decrease);
    axis.also = rest.to_vec();
    axis.name = format!("{} (+{} more)", axis.name, rest.len());
    Some(axis)
}

/// The largest force of each sign (low ≤ 0 ≤ high) the allocated thrusters give in `dof`
/// alone, by the unsaturated pseudo-inverse scaled until the first thruster reaches its
/// bollard limit in water of density ρ \[kg/m³\].
pub fn force_range(model: &VehicleModel, dof: Dof, density: f64) -> (f64, f64) {
    let Some(allocator) = &model.allocator else {
        return (0.0, 0.0);
    };
    let Some(j) = allocator.dofs.iter().position(|d| *d == dof) else {
        return (0.0, 0.0);
    };
    let pinv = allocator.pseudo_inverse(&vec![true; allocator.thrusters.len()]);
    let mut scale = [f64::INFINITY; 2];
    for (row, &i) in allocator.thrusters.iter().enumerate() {
        let Some(t) = model.actuators.actuators[i].as_thruster() else {
            continue;
        };
        let (lo, hi) = t.thrust_range(density);
        let per_unit = pinv[(row, j)];
        if per_unit.abs() < 1e-12 {
            continue;
        }
        for (s, sign) in scale.iter_mut().zip([1.0, -1.0]) {
            let f = sign * per_unit;
            let limit = if f > 0.0 { hi } else { lo };
            *s = s.min((limit / f).max(0.0));
        }
    }
    let finite = |s: f64| if s.is_finite() { s } else { 0.0 };
    (-finite(scale[1]), finite(scale[0]))
}

fn force_axis(model: &VehicleModel, dof: Dof, keys: (Action, Action), density: f64) -> FlightAxis {
    let (name, unit) = match dof {
        Dof::Surge => ("surge force X", "N"),
        Dof::Sway => ("sway force Y", "N"),
        Dof::Heave => ("heave force Z", "N"),
        Dof::Roll => ("roll moment K", "N·m"),
        Dof::Pitch => ("pitch moment M", "N·m"),
        Dof::Yaw => ("yaw moment N", "N·m"),
    };
    let range = force_range(model, dof, density);
    FlightAxis {
        increase: keys.0,
        decrease: keys.1,
        target: Target::Force(dof),
        name: name.into(),
        unit,
        range,
        rate: reach(range) / FULL_SCALE_SECONDS,
        also: Vec::new(),
    }
}

/// The allocation's key pairs: surge on W/S, yaw on D/A (N > 0 turns to starboard), heave
/// on Up/Down (Z > 0 is down), or pitch on Down/Up (M > 0 is nose up) without heave.
fn allocation_axes(model: &VehicleModel, density: f64) -> Vec<FlightAxis> {
    let Some(allocator) = &model.allocator else {
        return Vec::new();
    };
    let has = |d: Dof| allocator.dofs.contains(&d);
    let mut pairs = vec![
        (Dof::Surge, (Action::ThrottleUp, Action::ThrottleDown)),
        (Dof::Yaw, (Action::RudderRight, Action::RudderLeft)),
    ];
    if has(Dof::Heave) {
        pairs.push((Dof::Heave, (Action::PlanesDive, Action::PlanesClimb)));
    } else {
        pairs.push((Dof::Pitch, (Action::PlanesClimb, Action::PlanesDive)));
    }
    pairs
        .into_iter()
        .filter(|(d, _)| has(*d))
        .map(|(d, keys)| force_axis(model, d, keys, density))
        .collect()
}

/// The keys each channel the allocation does not drive gets, by its actuator's kind.
fn channel_keys(
    model: &VehicleModel,
    k: usize,
    throttle: Option<usize>,
) -> Option<(Action, Action)> {
    let set = &model.actuators;
    let a = &set.actuators[set.owner(k)];
    if Some(k) == throttle {
        return Some((Action::ThrottleUp, Action::ThrottleDown));
    }
    match (a.kind(), a.deflection(&a.initial_state())) {
        (_, Some((SurfaceInput::Rudder, _))) => Some((Action::RudderLeft, Action::RudderRight)),
        (_, Some((SurfaceInput::SternPlane, _))) => Some((Action::PlanesDive, Action::PlanesClimb)),
        (BallastSpec::KIND, _) => Some((Action::BallastUp, Action::BallastDown)),
        (MovingMassSpec::KIND, _) => Some((Action::MassForward, Action::MassAft)),
        _ => None,
    }
}

/// The thruster on the throttle keys when there is no allocation: the one named
/// `propeller`, else the first pushing along body x.
fn throttle_channel(model: &VehicleModel) -> Option<usize> {
    let thrusters: Vec<(usize, &str, f64)> = model
        .actuators
        .actuators
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            let k = model.actuators.channel_range(i).start;
            a.as_thruster().map(|t| (k, a.name(), t.direction.x))
        })
        .collect();
    thrusters
        .iter()
        .find(|(_, name, _)| *name == "propeller")
        .or_else(|| thrusters.iter().find(|(_, _, x)| x.abs() > 0.9))
        .map(|(k, ..)| *k)
}

impl FlightKeys {
    /// The keys of `model` in water of density ρ \[kg/m³\] (for the thrusters' force limits).
    pub fn for_model(model: &VehicleModel, density: f64) -> Self {
        let set = &model.actuators;
        let allocated: Vec<usize> = model.allocator.as_ref().map_or_else(Vec::new, |a| {
            a.thrusters
                .iter()
                .map(|&i| set.channel_range(i).start)
                .collect()
        });
        let mut axes = allocation_axes(model, density);
        let throttle = if model.allocator.is_some() {
            None
        } else {
            throttle_channel(model)
        };
        for k in (0..set.channels.len()).filter(|k| !allocated.contains(k)) {
            if let Some((up, down)) = channel_keys(model, k, throttle)
                && !axes.iter().any(|a| a.increase == up || a.decrease == up)
            {
                axes.push(channel_axis(model, k, up, down));
            }
        }
        let [frequencies, horizontal, vertical, toggles] = fin_channels(model);
        for (group, keys) in [
            (&frequencies, (Action::ThrottleUp, Action::ThrottleDown)),
            (&horizontal, (Action::RudderLeft, Action::RudderRight)),
            (&vertical, (Action::PlanesClimb, Action::PlanesDive)),
        ] {
            axes.extend(group_axis(model, group, keys));
        }
        let initial = set.initial_state();
        let neutral = (0..set.channels.len())
            .map(|k| {
                let ch = &set.channels[k];
                match set.actuators[set.owner(k)].kind() {
                    "thruster" | "control surface" => 0.0_f64.clamp(ch.min, ch.max),
                    _ => initial.commands[k],
                }
            })
            .collect();
        Self {
            axes,
            allocation: model.allocator.is_some(),
            neutral,
            ranges: set.channels.iter().map(|c| (c.min, c.max)).collect(),
            toggles,
        }
    }

    /// The axis a target is on.
    pub fn axis_of(&self, target: Target) -> Option<&FlightAxis> {
        self.axes.iter().find(|a| a.target == target)
    }

    /// Whether any flight key is held or went down.
    pub fn any_key(&self, keys: &ButtonInput<KeyCode>) -> bool {
        self.axes
            .iter()
            .flat_map(|a| [a.increase, a.decrease])
            .chain([Action::Centre, Action::FinsToggle])
            .any(|a| held(keys, a) || pressed(keys, a))
    }

    /// The inputs after `dt` \[s\] of these keys from `now`: every held pair moves its value at
    /// its rate within its range; `C` centres all.
    pub fn steer(&self, keys: &ButtonInput<KeyCode>, now: &Inputs, dt: f64) -> Inputs {
        let mut next = now.clone();
        next.commands.resize(self.neutral.len(), 0.0);
        if self.allocation {
            next.tau = Some(now.tau.unwrap_or_else(Vector6::zeros));
        }
        if pressed(keys, Action::Centre) {
            next.commands.clone_from(&self.neutral);
            next.tau = next.tau.map(|_| Vector6::zeros());
        }
        for a in &self.axes {
            let step = a.rate
                * dt
                * (held(keys, a.increase) as i32 - held(keys, a.decrease) as i32) as f64;
            let value = match a.target {
                Target::Channel(k) => &mut next.commands[k],
                Target::Force(d) => match &mut next.tau {
                    Some(tau) => &mut tau[d.index()],
                    None => continue,
                },
            };
            *value = (*value + step).clamp(a.range.0, a.range.1);
            if let Target::Channel(k) = a.target {
                let v = next.commands[k];
                for &j in &a.also {
                    next.commands[j] = v;
                }
            }
        }
        if pressed(keys, Action::FinsToggle) && !self.toggles.is_empty() {
            let on = next.commands[self.toggles[0]] < 0.5;
            for &k in &self.toggles {
                next.commands[k] = if on { 1.0 } else { 0.0 };
            }
        }
        for (c, (lo, hi)) in next.commands.iter_mut().zip(&self.ranges) {
            *c = c.clamp(*lo, *hi);
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::options::shipped_vehicle as vehicle;

    fn keys(model: &VehicleModel) -> FlightKeys {
        FlightKeys::for_model(model, 1030.0)
    }

    fn pressing(codes: &[KeyCode]) -> ButtonInput<KeyCode> {
        let mut keys = ButtonInput::<KeyCode>::default();
        for k in codes {
            keys.press(*k);
        }
        keys
    }

    #[test]
    fn the_cyberseal_flies_its_fins_in_groups() {
        let seal = vehicle("cyberseal.ron");
        let set = &seal.actuators;
        let map = keys(&seal);
        let ch = |name: &str| set.channel(name).expect("channel");
        let start = crate::inputs::Inputs {
            commands: set.initial_state().commands,
            tau: None,
        };
        // F: every fin on at its file's starting frequency
        let on = map.steer(&pressing(&[KeyCode::KeyF]), &start, 0.1);
        for fin in ["tail_left", "tail_right", "side_left", "side_right"] {
            assert_eq!(on.commands[ch(&format!("{fin}_on"))], 1.0, "{fin}");
        }
        // W: all four frequencies up together; A: both tail fins inclined together (to port)
        let next = map.steer(&pressing(&[KeyCode::KeyW, KeyCode::KeyA]), &on, 0.1);
        let f = next.commands[ch("tail_left_frequency")];
        assert!(f > on.commands[ch("tail_left_frequency")]);
        for fin in ["tail_right", "side_left", "side_right"] {
            assert_eq!(next.commands[ch(&format!("{fin}_frequency"))], f, "{fin}");
        }
        let beta = next.commands[ch("tail_left_inclination")];
        assert!(beta > 0.0);
        assert_eq!(next.commands[ch("tail_right_inclination")], beta);
        assert_eq!(next.commands[ch("side_left_inclination")], 0.0);
        // Down: the side fins pitch the nose up (α > 0)
        let up = map.steer(&pressing(&[KeyCode::ArrowDown]), &next, 0.1);
        assert!(up.commands[ch("side_left_inclination")] > 0.0);
        assert_eq!(
            up.commands[ch("side_right_inclination")],
            up.commands[ch("side_left_inclination")]
        );
        // F again: all off
        let off = map.steer(&pressing(&[KeyCode::KeyF]), &up, 0.1);
        assert_eq!(off.commands[ch("side_right_on")], 0.0);
    }

    #[test]
    fn remus_flies_its_channels_and_the_rov_its_allocation() {
        let remus = vehicle("remus100.ron");
        let map = keys(&remus);
        assert!(!map.allocation);
        let on = |map: &FlightKeys, action: Action| {
            map.axes
                .iter()
                .find(|a| a.increase == action)
                .map(|a| a.target)
        };
        let channel = |m: &VehicleModel, name: &str| {
            Target::Channel(m.actuators.channel(name).expect("channel"))
        };
        assert_eq!(
            on(&map, Action::ThrottleUp),
            Some(channel(&remus, "propeller"))
        );
        assert_eq!(
            on(&map, Action::RudderLeft),
            Some(channel(&remus, "rudder"))
        );
        assert_eq!(
            on(&map, Action::PlanesDive),
            Some(channel(&remus, "stern_plane"))
        );

        let rov = vehicle("rrc_rov.ron");
        let map = keys(&rov);
        assert!(map.allocation);
        assert_eq!(
            on(&map, Action::ThrottleUp),
            Some(Target::Force(Dof::Surge))
        );
        assert_eq!(on(&map, Action::RudderRight), Some(Target::Force(Dof::Yaw)));
        assert_eq!(
            on(&map, Action::PlanesDive),
            Some(Target::Force(Dof::Heave))
        );
        assert!(
            map.axes
                .iter()
                .all(|a| matches!(a.target, Target::Force(_))),
            "no thruster on its own keys"
        );

        // the X4 commands pitch, not heave: Up (dive) is nose down, M < 0
        let x4 = vehicle("x4_auv_sphere.ron");
        let map = keys(&x4);
        assert_eq!(
            on(&map, Action::PlanesClimb),
            Some(Target::Force(Dof::Pitch))
        );
    }

    #[test]
    fn the_rov_forces_are_what_its_thrusters_give() {
        let rov = vehicle("rrc_rov.ron");
        // two laterals side by side: 2 × 103 N ahead, 2 × 77 N astern
        let (lo, hi) = force_range(&rov, Dof::Surge, 1030.0);
        let t = rov.actuators.actuators[0]
            .as_thruster()
            .expect("a thruster");
        let (t_lo, t_hi) = t.thrust_range(1030.0);
        assert!(
            (hi - 2.0 * t_hi).abs() < 1e-9 && (lo - 2.0 * t_lo).abs() < 1e-9,
            "{lo} {hi}"
        );
        // yaw: one pushes, the other pulls, 0.35 m either side: the astern one limits it
        let (lo, hi) = force_range(&rov, Dof::Yaw, 1030.0);
        assert!(
            (hi + t_lo * 0.7).abs() < 1e-9 && (lo - t_lo * 0.7).abs() < 1e-9,
            "{lo} {hi}"
        );
        assert_eq!(
            force_range(&rov, Dof::Pitch, 1030.0),
            (0.0, 0.0),
            "not allocated"
        );
    }

    #[test]
    fn the_throttle_moves_the_shaft_speed_within_its_range() {
        let remus = vehicle("remus100.ron");
        let map = keys(&remus);
        let k = remus.actuators.channel("propeller").expect("propeller");
        let ch = &remus.actuators.channels[k];
        let now = Inputs {
            commands: vec![0.0; remus.actuators.channels.len()],
            tau: None,
        };
        let w = pressing(&[KeyCode::KeyW]);
        let next = map.steer(&w, &now, 0.1);
        let rate = ch.max.abs().max(ch.min.abs()) / FULL_SCALE_SECONDS;
        assert!(
            (next.commands[k] - 0.1 * rate).abs() < 1e-12,
            "{:?}",
            next.commands
        );
        assert_eq!(
            map.steer(&w, &next, 100.0).commands[k],
            ch.max,
            "held at the top"
        );
        let s = pressing(&[KeyCode::KeyS]);
        assert_eq!(
            map.steer(&s, &next, 100.0).commands[k],
            ch.min,
            "astern to the bottom"
        );
        // the fins at their rate, in their signs: A is port rudder (δr > 0), Down climbs (δs < 0)
        let fins = map.steer(&pressing(&[KeyCode::KeyA, KeyCode::ArrowDown]), &now, 0.1);
        let (r, p) = (
            remus.actuators.channel("rudder").expect("rudder"),
            remus.actuators.channel("stern_plane").expect("stern_plane"),
        );
        assert!(
            fins.commands[r] > 0.0 && fins.commands[p] < 0.0,
            "{:?}",
            fins.commands
        );
        assert_eq!(fins.commands[k], 0.0, "the throttle stays");
        let centred = map.steer(&pressing(&[KeyCode::KeyC]), &fins, 0.1);
        assert!(
            centred.commands.iter().all(|c| *c == 0.0),
            "centred: {:?}",
            centred.commands
        );
    }

    #[test]
    fn the_rov_keys_move_the_desired_force_and_centre_stops_it() {
        let rov = vehicle("rrc_rov.ron");
        let map = keys(&rov);
        let now = Inputs {
            commands: vec![0.0; rov.actuators.channels.len()],
            tau: None,
        };
        let next = map.steer(
            &pressing(&[KeyCode::KeyW, KeyCode::KeyA, KeyCode::ArrowUp]),
            &now,
            100.0,
        );
        let tau = next.tau.expect("an allocation vehicle carries a τ");
        let surge = map.axis_of(Target::Force(Dof::Surge)).expect("surge");
        let yaw = map.axis_of(Target::Force(Dof::Yaw)).expect("yaw");
        assert_eq!(tau[0], surge.range.1, "full ahead");
        assert_eq!(tau[5], yaw.range.0, "A turns to port: N < 0");
        assert!(tau[2] > 0.0, "Up dives: Z > 0 (down)");
        let centred = map.steer(&pressing(&[KeyCode::KeyC]), &next, 0.1);
        assert_eq!(centred.tau, Some(Vector6::zeros()));
    }

    #[test]
    fn ballast_and_moving_mass_get_their_keys_when_the_file_has_them() {
        let hybrid = vehicle("hybrid_auv.ron");
        let map = keys(&hybrid);
        let mut found = 0;
        for (kind, key) in [
            ("ballast", Action::BallastUp),
            ("moving mass", Action::MassForward),
        ] {
            let Some(k) = hybrid
                .actuators
                .actuators
                .iter()
                .position(|a| a.kind() == kind)
            else {
                continue;
            };
            let axis = map.axis_of(Target::Channel(k)).expect("bound");
            assert_eq!(axis.increase, key, "{kind}");
            // the neutral command is the file's trim, not 0
            assert_eq!(
                map.neutral[k],
                hybrid.actuators.actuators[k].initial_state()[0]
            );
            found += 1;
        }
        assert!(found > 0, "the hybrid AUV has a ballast or a moving mass");
        assert!(
            keys(&vehicle("remus100.ron"))
                .axes
                .iter()
                .all(|a| a.increase != Action::BallastUp)
        );
    }
}
