//! Actuators: what a vehicle file lists under `actuators`, each with a name, a kind and its
//! parameters, and its own state integrated in the fixed step.
//!
//! | kind | file | command channel | state | what it does |
//! |---|---|---|---|---|
//! | `Thruster` | [`thruster`] | shaft speed n \[rev/s\] | n | `T = K_T ρ D⁴ |n| n` along its axis at its position, reaction torque `Q = K_Q ρ D⁵ |n| n` |
//! | `ControlSurface` | [`servo`] | deflection δ \[rad\] | δ | the rudder δr or the stern planes δs the hydrodynamic model uses |
//! | `Ballast` | [`ballast`] | volume V \[m³\] | V | an internal tank (mass and r_G change) or an external bladder (B and r_B change) |
//! | `MovingMass` | [`moving_mass`] | position s \[m\] | s | a mass sliding along a body axis (r_G and inertia change; its motion pushes the hull back, [`internal_motion`]) |
//! | `OscillatingFin` | [`fin_propulsion`] | `<name>_inclination` \[rad\], `<name>_frequency` \[Hz\], `<name>_on` [0–1] | δ, f, on, φ | a flapping fin's thrust `T_av(f) + T_osc(f) sin(φ + φ0)` along its inclined direction |
//!
//! Most kinds have one channel, named after the actuator, and one state variable; a kind may
//! have several of each (an oscillating fin). Every kind follows its commands through the
//! same [`Response`] (first-order lag and rate
//! limit, solved exactly). Commands are named channels that the actuators declare (one per
//! actuator, named after it); they are resolved to indices once, when the vehicle is loaded, so
//! the per-step path looks no name up. Commands outside a channel's range are clamped, and the
//! clamping is reported ([`ActuatorState::clamped`]).
//!
//! Over a step of length dt, the forces act with each actuator's state at the middle of the
//! step (its response advanced by dt/2 from the state at the step's start), which is second
//! order in dt; the state then moves on by the whole step. An actuator without dynamics is at
//! its command over the whole step.
//!
//! A kind is one file here: a spec implementing [`ActuatorKind`] (its name in files, its label,
//! how it builds) and a type implementing [`Actuator`]. [`kinds`] reads `Name(…)` through a
//! registry of kinds, the built-in ones and a user's alike, and each kind's plugin
//! ([`crate::plugins::actuator_plugins`]) comes through the door a user's kind takes,
//! [`HydroAppExt::add_actuator_kind`](crate::HydroAppExt::add_actuator_kind), which adds its
//! [`ActuatorForces`](crate::model::effects::ActuatorForces) effect: leaving the plugin out
//! leaves that kind's actuators at their initial state and takes their forces out.

pub mod allocation;
pub mod ballast;
pub mod fin_propulsion;
pub mod internal_motion;
pub mod kinds;
pub mod moving_mass;
pub mod response;
pub mod servo;
pub mod thruster;

use std::ops::Range;
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::environment::Environment;
use super::geometry::SurfaceInput;
use super::spec_error::SpecError;
use super::waterline::HullSlices;

pub use allocation::{AllocationResult, AllocationSpec, Allocator, Dof};
pub use ballast::{Ballast, BallastDesign, BallastSpec};
pub use fin_propulsion::{OscillatingFin, OscillatingFinSpec};
pub use internal_motion::{InternalMotion, PartMotion};
pub use kinds::{ActuatorKind, ActuatorSpec, KindClash, actuator_kinds, register_actuator_kind};
pub use moving_mass::{MovingMass, MovingMassSpec};
pub use response::Response;
pub use servo::{ControlSurface, ControlSurfaceSpec};
pub use thruster::{Thruster, ThrusterSpec};

pub(crate) fn spec_error(field: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError {
        field: field.into(),
        message: message.into(),
    }
}

/// Whether the actuator kind `kind` is one of `kinds` (the enabled kinds of an effect list,
/// [`crate::model::integrator::enabled_kinds`]): each is tried by its address first (the same
/// literal, a kind's `KIND`, matches without comparing the text), then by its text.
pub fn kind_enabled(kinds: &[&'static str], kind: &str) -> bool {
    kinds.iter().any(|k| std::ptr::eq(*k, kind) || *k == kind)
}

/// One named command channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelSpec {
    /// Its name (the actuator's).
    pub name: String,
    /// Lowest command.
    pub min: f64,
    /// Highest command.
    pub max: f64,
    /// Unit of the command.
    pub unit: &'static str,
}

impl ChannelSpec {
    /// The channel `name` over `(min, max)` in `unit`.
    pub fn new(name: &str, (min, max): (f64, f64), unit: &'static str) -> Self {
        Self {
            name: name.to_string(),
            min,
            max,
            unit,
        }
    }
}

/// The fin deflections the hydrodynamic model sees \[rad\]: rudder δr (+ = trailing edge to
/// port, turns to port) and stern planes δs (+ = trailing edge down, dives).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FinDeflections {
    /// Rudder δr \[rad\].
    pub rudder: f64,
    /// Stern planes δs \[rad\].
    pub stern_plane: f64,
}

impl FinDeflections {
    /// The deflection a fin with this input sees \[rad\].
    pub fn of(&self, input: SurfaceInput) -> f64 {
        match input {
            SurfaceInput::Rudder => self.rudder,
            SurfaceInput::SternPlane => self.stern_plane,
            SurfaceInput::Fixed => 0.0,
        }
    }
}

/// A mass added to (or, negative, taken from) the file's rigid body at a point [kg, m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMass {
    /// Mass \[kg\] (negative: removed).
    pub mass: f64,
    /// Where, body axes about the origin \[m\].
    pub position: Vector3<f64>,
}

/// What an actuator's force may depend on.
#[derive(Clone, Copy, Debug)]
pub struct ActuatorContext<'a> {
    /// Body-to-earth rotation.
    pub attitude: &'a UnitQuaternion<f64>,
    /// Velocity relative to the water ν_r [m/s, rad/s].
    pub nu_r: &'a Vector6<f64>,
    /// The water.
    pub environment: &'a Environment,
    /// Submerged volume fraction of the hull \[-\].
    pub submerged: f64,
    /// Depth of the body origin, earth z \[m\] (an external bladder finds its own immersion
    /// from it).
    pub depth: f64,
}

/// One actuator of a vehicle. Implementations are pure: the state lives outside.
///
/// An actuator has one or more command channels and one or more state variables: the first
/// `channels().len()` state variables follow the channels, one each and in order (a shaft
/// speed its command, a fin's inclination its command); any further ones are its own (an
/// oscillating fin's phase).
pub trait Actuator: std::any::Any + Send + Sync + std::fmt::Debug {
    /// The label of its kind (`"thruster"`, `"control surface"`, …): its [`ActuatorKind::KIND`],
    /// which the kind's plugin enables.
    fn kind(&self) -> &'static str;
    /// Its name in the file; also its command channel's name when it has one channel.
    fn name(&self) -> &str;
    /// Its command channels: names, ranges and units.
    fn channels(&self) -> Vec<ChannelSpec>;
    /// Names of its state variables (telemetry columns `name.state`) [the channels' units].
    fn state_names(&self) -> &'static [&'static str];
    /// Its state when a run starts, unless the scenario says otherwise (one value per state
    /// variable).
    fn initial_state(&self) -> Vec<f64> {
        vec![0.0; self.state_names().len()]
    }
    /// How state variable `i` follows channel `i`'s command.
    fn response(&self, i: usize) -> &Response;
    /// Moves the state `x` over `dt` \[s\] with `commands` (one per channel, clamped) held. By
    /// default each followed variable moves through its [`Response`]; its own ones stay.
    fn advance(&self, commands: &[f64], x: &mut [f64], dt: f64) {
        for (i, (&c, xi)) in commands.iter().zip(x.iter_mut()).enumerate() {
            *xi = self.response(i).advance(*xi, c, dt);
        }
    }
    /// Whether [`Self::advance`] would leave `x` exactly as it is over any step with `commands`
    /// held, so that a step may skip it. False by default: an actuator with its own `advance`
    /// cannot be known to rest. One that keeps the default `advance` may answer
    /// [`responses_at_rest`].
    fn at_rest(&self, _commands: &[f64], _x: &[f64]) -> bool {
        false
    }
    /// The longest fixed step \[s\] that resolves what it does, and why (`None`: any step).
    fn max_step(&self) -> Option<(f64, String)> {
        None
    }
    /// Generalized force [N, N·m] in body axes about the origin at state `x`.
    fn tau(&self, _x: &[f64], _ctx: &ActuatorContext) -> Vector6<f64> {
        Vector6::zeros()
    }
    /// Whether [`Self::tau`] can be other than zero: false for an actuator whose forces enter
    /// the hydrodynamic model instead (a fin's deflection), so that an evaluation may leave its
    /// kind's sum out (adding zeros changes no bit of a sum that starts from +0). An actuator
    /// that gives `tau` must leave this true.
    fn exerts_force(&self) -> bool {
        true
    }
    /// Names of the figures it reports beside its state (telemetry `name.output`).
    fn output_names(&self) -> &'static [&'static str] {
        &[]
    }
    /// Those figures at state `x`, appended to `out` (a buffer kept from step to step, so that
    /// reporting them allocates nothing).
    fn outputs(&self, _x: &[f64], _ctx: &ActuatorContext, _out: &mut Vec<f64>) {}
    /// The fin deflection it sets, if it is a control surface.
    fn deflection(&self, _x: &[f64]) -> Option<(SurfaceInput, f64)> {
        None
    }
    /// Whether it changes the vehicle's mass properties ([`Self::point_masses`]).
    fn changes_mass(&self) -> bool {
        false
    }
    /// Mass it adds to the file's rigid body at state `x` in water of density ρ \[kg/m³\]
    /// (ballast water, a shifted mass); none at its reference state.
    fn point_masses(&self, _x: &[f64], _density: f64) -> Vec<PointMass> {
        Vec::new()
    }
    /// How a part of it moves relative to the hull, or takes in water, over a step of `dt` \[s\]
    /// (> 0) from state `start` to state `end` (a sliding mass, a tank's intake;
    /// [`internal_motion`]). Asked of every enabled actuator of a vehicle that has one that
    /// [changes the mass](Self::changes_mass) (a kind with moving parts must say it changes
    /// the mass, or it is not asked); none by default.
    fn part_motion(&self, _start: &[f64], _end: &[f64], _dt: f64) -> Option<PartMotion> {
        None
    }
    /// This actuator as a thruster, for thrust allocation.
    fn as_thruster(&self) -> Option<&Thruster> {
        None
    }
}

/// Whether the default [`Actuator::advance`] leaves `x` as it is over any step with `commands`
/// held: every followed variable at its command (`command − x` zero, the test
/// [`Response::advance`] stops at).
pub fn responses_at_rest(commands: &[f64], x: &[f64]) -> bool {
    commands.iter().zip(x).all(|(c, x)| c - x == 0.0)
}

/// The vehicle's size and hull, for checking that actuators fit it.
#[derive(Clone, Copy, Debug)]
pub struct VehicleScale<'a> {
    /// Overall length \[m\].
    pub length: f64,
    /// Hull volume \[m³\].
    pub volume: f64,
    /// The hull as discs along x, to tell whether a point is inside it.
    pub hull: &'a HullSlices,
}

/// Checks a `(low, high)` range: finite and in order.
pub(crate) fn check_range(field: &str, (lo, hi): (f64, f64), unit: &str) -> Result<(), SpecError> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(spec_error(
            field,
            format!("({lo}, {hi}) {unit}: limits must be finite"),
        ));
    }
    if lo > hi {
        return Err(spec_error(
            field,
            format!("({lo}, {hi}) {unit}: the limits are in the wrong order (low, high)"),
        ));
    }
    Ok(())
}

/// Checks a vector for finite entries and returns it.
pub(crate) fn finite_vector(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, SpecError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(spec_error(
            format!("{field}[{i}]"),
            format!("{} is not a finite number", v[i]),
        )),
        None => Ok(Vector3::from(v)),
    }
}

/// Checks a direction: finite and not of zero length; returns it normalised.
pub(crate) fn unit_vector(field: &str, v: [f64; 3]) -> Result<Vector3<f64>, SpecError> {
    let d = finite_vector(field, v)?;
    let n = d.norm();
    if n.is_nan() || n <= 1e-9 {
        return Err(spec_error(
            field,
            format!("{v:?}: a direction cannot have zero length"),
        ));
    }
    Ok(d / n)
}

/// Checks a position: finite and within `limit` \[m\] of the origin (`what` says what the limit
/// is, for the message).
pub(crate) fn position_within(
    field: &str,
    v: [f64; 3],
    limit: f64,
    what: &str,
) -> Result<Vector3<f64>, SpecError> {
    let r = finite_vector(field, v)?;
    if r.norm() > limit {
        return Err(spec_error(
            field,
            format!(
                "{v:?} m is {:.3} m from the body origin, more than {what} ({limit:.3} m): not on this vehicle",
                r.norm()
            ),
        ));
    }
    Ok(r)
}

/// The state of a vehicle's actuators: commands per channel, state variables per actuator
/// (flattened in file order; [`ActuatorSet::state_range`] says which are whose).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorState {
    /// The commands that act (clamped to their ranges), one per channel.
    pub commands: Vec<f64>,
    /// Whether the last command of each channel was clamped.
    pub clamped: Vec<bool>,
    /// Every actuator's state variables now.
    pub state: Vec<f64>,
    /// The same at the middle of the step being taken: what the forces use.
    pub acting: Vec<f64>,
    /// Each actuator's reported figures over the last step ([`ActuatorSet::output_names`]).
    pub outputs: Vec<f64>,
    /// What the parts that move inside the hull and the water taken in do over the step
    /// being taken ([`internal_motion`]; zero where no actuator changes the mass). A state
    /// replaced (a reset) starts from zero: a mass moving at that moment is taken to start
    /// from rest relative to the hull, and pushes it once more.
    #[serde(default)]
    pub internal: InternalMotion,
}

/// Where one actuator's channels, state variables and outputs sit in the flattened lists.
#[derive(Clone, Debug, Default)]
struct Slots {
    channels: Range<usize>,
    states: Range<usize>,
    outputs: Range<usize>,
}

/// A vehicle's actuators, with their channel table, checked and ready to step.
#[derive(Clone, Debug, Default)]
pub struct ActuatorSet {
    /// The actuators, in file order.
    pub actuators: Vec<Arc<dyn Actuator>>,
    /// Their command channels, in the same order (an actuator's channels together).
    pub channels: Vec<ChannelSpec>,
    slots: Vec<Slots>,
    state_names: Vec<String>,
    output_names: Vec<String>,
    /// For each channel, the index of the state variable that follows it.
    followers: Vec<usize>,
    has_mass: bool,
    step_limit: Option<(f64, String)>,
    /// The kinds present, each with its actuators' indices (so that an absent kind costs one
    /// look-up per step).
    by_kind: Vec<(&'static str, Vec<usize>)>,
}

impl ActuatorSet {
    /// Builds and checks every actuator of a file; channel names must be unique, and at most
    /// one control surface may set each of δr and δs.
    pub fn new(specs: &[ActuatorSpec], scale: &VehicleScale) -> Result<Self, SpecError> {
        let mut set = Self::default();
        for (i, spec) in specs.iter().enumerate() {
            let field = format!("actuators[{i}]");
            let actuator = spec.build(&field, scale)?;
            set.check_unique(&field, actuator.as_ref())?;
            set.push(actuator);
        }
        set.step_limit = set
            .actuators
            .iter()
            .filter_map(|a| a.max_step())
            .min_by(|a, b| a.0.total_cmp(&b.0));
        Ok(set)
    }

    fn check_unique(&self, field: &str, actuator: &dyn Actuator) -> Result<(), SpecError> {
        let taken = |name: &str| {
            self.actuators.iter().any(|a| a.name() == name) || self.channel(name).is_some()
        };
        if taken(actuator.name()) || actuator.channels().iter().any(|c| taken(&c.name)) {
            return Err(spec_error(
                format!("{field}.name"),
                format!(
                    "`{}`: two actuators have this name (or a channel of that name)",
                    actuator.name()
                ),
            ));
        }
        if let Some((role, _)) = actuator.deflection(&actuator.initial_state())
            && self.actuators.iter().any(|a| {
                a.deflection(&a.initial_state())
                    .is_some_and(|(r, _)| r == role)
            })
        {
            return Err(spec_error(
                format!("{field}.ControlSurface.role"),
                format!("{role:?}: another control surface already sets it"),
            ));
        }
        Ok(())
    }

    fn push(&mut self, actuator: Arc<dyn Actuator>) {
        let name = actuator.name().to_string();
        let (c0, s0, o0) = (
            self.channels.len(),
            self.state_names.len(),
            self.output_names.len(),
        );
        let channels = actuator.channels();
        self.followers.extend((0..channels.len()).map(|k| s0 + k));
        self.channels.extend(channels);
        self.state_names
            .extend(actuator.state_names().iter().map(|s| format!("{name}.{s}")));
        self.output_names.extend(
            actuator
                .output_names()
                .iter()
                .map(|o| format!("{name}.{o}")),
        );
        self.slots.push(Slots {
            channels: c0..self.channels.len(),
            states: s0..self.state_names.len(),
            outputs: o0..self.output_names.len(),
        });
        self.has_mass |= actuator.changes_mass();
        let index = self.actuators.len();
        match self.by_kind.iter_mut().find(|(k, _)| *k == actuator.kind()) {
            Some((_, list)) => list.push(index),
            None => self.by_kind.push((actuator.kind(), vec![index])),
        }
        self.actuators.push(actuator);
    }

    /// Index of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }

    /// Index of the actuator called `name`.
    pub fn actuator(&self, name: &str) -> Option<usize> {
        self.actuators.iter().position(|a| a.name() == name)
    }

    /// Every actuator of type `A` (a built-in kind's, `OscillatingFin`, or a user's), with its
    /// index, in order.
    pub fn of_type<A: Actuator>(&self) -> impl Iterator<Item = (usize, &A)> {
        self.actuators.iter().enumerate().filter_map(|(i, a)| {
            let any: &dyn std::any::Any = a.as_ref();
            any.downcast_ref::<A>().map(|a| (i, a))
        })
    }

    /// Every channel's name, in order.
    pub fn channel_names(&self) -> Vec<&str> {
        self.channels.iter().map(|c| c.name.as_str()).collect()
    }

    /// Names of the state variables, `name.state` (`propeller.n`, `rudder.delta`).
    pub fn state_names(&self) -> &[String] {
        &self.state_names
    }

    /// Names of the reported figures, `name.output` (`propeller.thrust`).
    pub fn output_names(&self) -> &[String] {
        &self.output_names
    }

    /// The index of the actuator whose channel `k` is.
    pub fn owner(&self, k: usize) -> usize {
        self.slots
            .iter()
            .position(|s| s.channels.contains(&k))
            .unwrap_or(0)
    }

    /// The index of the state variable that follows channel `k`.
    pub fn follower(&self, k: usize) -> usize {
        self.followers[k]
    }

    /// Whether any actuator changes the vehicle's mass properties.
    pub fn changes_mass(&self) -> bool {
        self.has_mass
    }

    /// The longest fixed step \[s\] every actuator can resolve, with the reason, if any sets one.
    pub fn max_step(&self) -> Option<(f64, &str)> {
        self.step_limit
            .as_ref()
            .map(|(dt, why)| (*dt, why.as_str()))
    }

    /// [`Self::max_step`] when a step of `dt` \[s\] is longer than it (beyond rounding).
    pub fn step_too_long(&self, dt: f64) -> Option<(f64, &str)> {
        self.max_step().filter(|(max, _)| dt > max * (1.0 + 1e-12))
    }

    /// The state when a run starts: every actuator at its initial state, each command at the
    /// state that follows it.
    pub fn initial_state(&self) -> ActuatorState {
        let state: Vec<f64> = self
            .actuators
            .iter()
            .flat_map(|a| a.initial_state())
            .collect();
        let commands: Vec<f64> = self.followers.iter().map(|&s| state[s]).collect();
        ActuatorState {
            clamped: vec![false; commands.len()],
            commands,
            acting: state.clone(),
            outputs: vec![0.0; self.output_names.len()],
            state,
            internal: InternalMotion::default(),
        }
    }

    /// Clamps `commands` (one per channel) to their ranges and moves every actuator whose
    /// kind `enabled` accepts over a step of `dt` \[s\]: `acting` at the step's middle, `state`
    /// at its end. A disabled kind keeps its state.
    pub fn actuate(
        &self,
        commands: &[f64],
        st: &mut ActuatorState,
        dt: f64,
        enabled: impl Fn(&'static str) -> bool,
    ) {
        self.actuate_where(commands, st, dt, |_, a| enabled(a.kind()));
    }

    /// Whether each actuator's kind is one `enabled` accepts, in file order: for
    /// [`Self::actuate_where`] over many steps, found once.
    pub fn enabled_mask(&self, enabled: impl Fn(&'static str) -> bool) -> Vec<bool> {
        self.actuators.iter().map(|a| enabled(a.kind())).collect()
    }

    /// [`Self::actuate`] with the actuators that move chosen by `moves(index, actuator)` (an
    /// [`Self::enabled_mask`] looked up by index, where the kinds do not change from step to
    /// step: no kind's name is compared in the step).
    pub fn actuate_where(
        &self,
        commands: &[f64],
        st: &mut ActuatorState,
        dt: f64,
        moves: impl Fn(usize, &dyn Actuator) -> bool,
    ) {
        for (k, ch) in self.channels.iter().enumerate() {
            let raw = commands.get(k).copied().unwrap_or(st.commands[k]);
            let command = raw.clamp(ch.min, ch.max);
            st.clamped[k] = command != raw;
            st.commands[k] = command;
        }
        // only a vehicle whose actuators change its mass has parts that move inside it; a step
        // of no length moves nothing and changes no momentum
        let mut internal = (self.has_mass && dt > 0.0).then(InternalMotion::default);
        for (i, (a, slots)) in self.actuators.iter().zip(&self.slots).enumerate() {
            let (c, s) = (slots.channels.clone(), slots.states.clone());
            match (&mut st.acting[s.clone()], &st.state[s.clone()]) {
                // one state variable (most actuators): a move, not a call to memcpy
                ([acting], [state]) => *acting = *state,
                (acting, state) => acting.copy_from_slice(state),
            }
            if !moves(i, a.as_ref()) {
                continue;
            }
            // one at rest at its commands stays where it is (and `acting` with it, copied above)
            let resting = a.at_rest(&st.commands[c.clone()], &st.state[s.clone()]);
            if !resting {
                a.advance(&st.commands[c.clone()], &mut st.state[s.clone()], dt);
            }
            // `acting` still holds the step's start here
            if let Some(internal) = internal.as_mut()
                && let Some(part) = a.part_motion(&st.acting[s.clone()], &st.state[s.clone()], dt)
            {
                internal.add(&part);
            }
            if !resting {
                a.advance(&st.commands[c], &mut st.acting[s], 0.5 * dt);
            }
        }
        if let Some(mut internal) = internal {
            internal.close(&st.internal.momentum);
            st.internal = internal;
        } else if self.has_mass {
            st.internal.impulse = Vector6::zeros();
        }
    }

    /// The fin deflections at the actuators' acting state.
    pub fn deflections(&self, acting: &[f64]) -> FinDeflections {
        let mut d = FinDeflections::default();
        for (a, slots) in self.actuators.iter().zip(&self.slots) {
            match a.deflection(&acting[slots.states.clone()]) {
                Some((SurfaceInput::Rudder, v)) => d.rudder = v,
                Some((SurfaceInput::SternPlane, v)) => d.stern_plane = v,
                _ => {}
            }
        }
        d
    }

    /// The indices of the actuators of one kind, if the vehicle has any.
    pub fn of_kind(&self, kind: &str) -> Option<&[usize]> {
        // the same literal, most often: its address settles it without comparing the text
        let same = |k: &str| std::ptr::eq(k, kind) || k == kind;
        self.by_kind
            .iter()
            .find(|(k, _)| same(k))
            .map(|(_, list)| list.as_slice())
    }

    /// Whether an actuator of `kind` exerts a force of its own ([`Actuator::exerts_force`]).
    pub fn kind_exerts_force(&self, kind: &str) -> bool {
        self.of_kind(kind)
            .is_some_and(|list| list.iter().any(|&i| self.actuators[i].exerts_force()))
    }

    /// Σ τ of the actuators of one kind at state `acting` [N, N·m].
    pub fn tau_of_kind(&self, kind: &str, acting: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        self.of_kind(kind)
            .map_or_else(Vector6::zeros, |list| self.tau_of(list, acting, ctx))
    }

    /// Σ τ of the actuators `list` (indices, as [`Self::of_kind`] gives them) at state
    /// `acting` [N, N·m], in the list's order.
    pub fn tau_of(&self, list: &[usize], acting: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        list.iter()
            .map(|&i| self.actuators[i].tau(&acting[self.slots[i].states.clone()], ctx))
            .sum()
    }

    /// Every actuator's reported figures at state `acting`, in [`Self::output_names`] order.
    pub fn outputs(&self, acting: &[f64], ctx: &ActuatorContext, out: &mut Vec<f64>) {
        out.clear();
        for (a, slots) in self.actuators.iter().zip(&self.slots) {
            a.outputs(&acting[slots.states.clone()], ctx, out);
        }
    }

    /// The masses the actuators add to the file's rigid body at state `acting` in water of
    /// density ρ \[kg/m³\].
    pub fn point_masses(&self, acting: &[f64], density: f64) -> Vec<PointMass> {
        self.point_masses_of(acting, density, None)
    }

    /// [`Self::point_masses`] of the kinds `kinds` (`None`: all; the enabled kinds of an
    /// effect list, [`crate::model::integrator::enabled_kinds`]): a kind left out (its plugin
    /// disabled) adds neither mass nor, its forces being left out with it, weight or moment.
    pub fn point_masses_of(
        &self,
        acting: &[f64],
        density: f64,
        kinds: Option<&[&'static str]>,
    ) -> Vec<PointMass> {
        self.actuators
            .iter()
            .zip(&self.slots)
            .filter(|(a, _)| kinds.is_none_or(|kinds| kind_enabled(kinds, a.kind())))
            .flat_map(|(a, slots)| a.point_masses(&acting[slots.states.clone()], density))
            .collect()
    }

    /// The channels' index range of actuator `i`.
    pub fn channel_range(&self, i: usize) -> Range<usize> {
        self.slots[i].channels.clone()
    }

    /// The state variables' index range of actuator `i`.
    pub fn state_range(&self, i: usize) -> Range<usize> {
        self.slots[i].states.clone()
    }

    /// The outputs' index range of actuator `i`.
    pub fn output_range(&self, i: usize) -> Range<usize> {
        self.slots[i].outputs.clone()
    }
}
