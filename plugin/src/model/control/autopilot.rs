//! A vehicle's autopilot: a depth/pitch cascade, a heading autopilot and a speed controller,
//! each optional, each writing one command channel or one DOF of the thrust allocation.
//! Described by an [`AutopilotSpec`] (the scenario's `autopilot.controllers`), checked against
//! the vehicle and resolved to channel indices once ([`AutopilotSpec::resolve`]), so that the
//! per-step path looks no name up.

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use super::depth_pitch::{DepthPitchCascade, DepthPitchGains};
use super::goto::{GotoCommand, GotoController, GotoGains, GotoTarget};
use super::heading::{HeadingAutopilot, HeadingGains};
use super::pid::PidGains;
use super::speed::{SpeedController, SpeedGains};
use super::station::{Station, StationGains, StationKeeper};
use super::tracking::{Circle, PlanarModel, TrackingCommand, TrackingController, TrackingGains};
use super::yo_yo::{YoYo, YoYoGains};
use crate::model::actuators::Dof;
use crate::model::{SpecError, VehicleModel};

/// Where a controller's output goes.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Output {
    /// A command channel of the vehicle's actuators, by name (`"stern_plane"`).
    Channel(String),
    /// One DOF of the desired τ of the vehicle's thrust allocation [N or N·m].
    Allocation(Dof),
}

/// The depth loop of an [`AutopilotSpec`].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DepthLoopSpec {
    /// What it commands (REMUS: `Channel("stern_plane")`).
    pub output: Output,
    /// The cascade's gains.
    pub gains: DepthPitchGains,
    /// Depth set-points allowed (min, max) \[m\]; default from the surface (0) down.
    #[serde(default = "below_surface", skip_serializing_if = "is_below_surface")]
    pub limits: (f64, f64),
}

fn below_surface() -> (f64, f64) {
    (0.0, f64::INFINITY)
}
fn is_below_surface(v: &(f64, f64)) -> bool {
    *v == below_surface()
}

/// The heading loop of an [`AutopilotSpec`].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeadingLoopSpec {
    /// What it commands (REMUS: `Channel("rudder")`; X4: `Allocation(Yaw)`).
    pub output: Output,
    /// Its gains and turn-rate limit.
    pub gains: HeadingGains,
}

/// The speed loop of an [`AutopilotSpec`].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedLoopSpec {
    /// What it commands: a thruster's channel (shaft speed).
    pub output: Output,
    /// Its gains (output limits: the shaft's range) and feedforward.
    pub gains: SpeedGains,
}

/// The glider loop of an [`AutopilotSpec`]: a yo-yo by the buoyancy engine.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GliderLoopSpec {
    /// What it commands: a ballast's channel (volume).
    pub output: Output,
    /// Its dive and climb commands.
    pub gains: YoYoGains,
}

/// The station-keeping loop of an [`AutopilotSpec`]: surge and heave forces, and the heading
/// set-point of the heading loop (which it needs).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StationLoopSpec {
    /// Where the surge force goes (`Allocation(Surge)`).
    pub surge: Output,
    /// Where the heave force goes (`Allocation(Heave)`).
    pub heave: Output,
    /// Its gains.
    pub gains: StationGains,
}

/// The circle-tracking loop of an [`AutopilotSpec`] (seed 003's underactuated law): a surge
/// force and a yaw moment, sway left free.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackingLoopSpec {
    /// Where the surge force τ_u goes (`Allocation(Surge)`).
    pub surge: Output,
    /// Where the yaw moment τ_r goes (`Allocation(Yaw)`).
    pub yaw: Output,
    /// The law's gains.
    pub gains: TrackingGains,
}

/// The go-to-point loop of an [`AutopilotSpec`]: a surge force and a yaw moment.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GotoLoopSpec {
    /// Where the surge force goes (`Allocation(Surge)`).
    pub surge: Output,
    /// Where the yaw moment goes (`Allocation(Yaw)`).
    pub yaw: Output,
    /// Its gains.
    pub gains: GotoGains,
}

/// A loop that writes a surge force and a yaw moment, with what it saw in the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarLoop<C, R> {
    /// The controller.
    pub controller: C,
    /// Where the surge force goes.
    pub surge: Target,
    /// Where the yaw moment goes.
    pub yaw: Target,
    /// What it commanded in the last step; `None` while disengaged.
    pub last: Option<R>,
}

/// The tracking loop's controller: the vehicle's planar model and the gains, and the law
/// designed on them for the circle in force (made when a circle is set: its damping is
/// linearised on that circle).
#[derive(Clone, Debug, PartialEq)]
pub struct CircleTracker {
    /// The vehicle's surge/sway/yaw mass and damping.
    pub planar: PlanarModel,
    /// The law's gains.
    pub gains: TrackingGains,
    /// The law for the circle in force.
    pub law: Option<TrackingController>,
}

/// The tracking loop.
pub type TrackingLoop = PlanarLoop<CircleTracker, TrackingCommand>;

/// The go-to-point loop.
pub type GotoLoop = PlanarLoop<GotoController, GotoCommand>;

/// The station keeper with its two targets.
#[derive(Clone, Debug, PartialEq)]
pub struct StationLoop {
    /// The controller.
    pub keeper: StationKeeper,
    /// Where the surge force goes.
    pub surge: Target,
    /// Where the heave force goes.
    pub heave: Target,
    /// Whether it ran in the last step.
    pub engaged: bool,
}

/// The autopilot's loops, each optional.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AutopilotSpec {
    /// Depth through the pitch.
    #[serde(default)]
    pub depth: Option<DepthLoopSpec>,
    /// Heading.
    #[serde(default)]
    pub heading: Option<HeadingLoopSpec>,
    /// Surge speed.
    #[serde(default)]
    pub speed: Option<SpeedLoopSpec>,
    /// A glider's yo-yo.
    #[serde(default)]
    pub glider: Option<GliderLoopSpec>,
    /// Station keeping.
    #[serde(default)]
    pub station: Option<StationLoopSpec>,
    /// Circle tracking (seed 003's underactuated law).
    #[serde(default)]
    pub tracking: Option<TrackingLoopSpec>,
    /// Go to a point with a final heading.
    #[serde(default)]
    pub goto: Option<GotoLoopSpec>,
}

/// A resolved output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Command channel index.
    Channel(usize),
    /// Index into τ (0..6) of the allocation.
    Allocation(usize),
}

/// The set-points; `None` leaves that loop disengaged (its output untouched). Engaging a loop
/// takes over at the measured state from the command in force (no jump when the set-point is
/// the state), and acts on a set-point away from the state as on a step given at that moment:
/// the seed's depth step engaged at t = 0 flies as the same step given later does.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Setpoints {
    /// Depth z_d \[m\] (+ down).
    #[serde(default)]
    pub depth: Option<f64>,
    /// Heading ψ_d \[rad\] (0 north, + towards east).
    #[serde(default)]
    pub heading: Option<f64>,
    /// Surge speed u_d \[m/s\].
    #[serde(default)]
    pub speed: Option<f64>,
    /// The glider's yo-yo band (top, bottom) \[m\].
    #[serde(default)]
    pub yo_yo: Option<(f64, f64)>,
    /// A station to hold (its heading replaces `heading`).
    #[serde(default)]
    pub station: Option<Station>,
    /// A circle to follow (the tracking loop).
    #[serde(default)]
    pub circle: Option<Circle>,
    /// A point to go to, with its final heading (the goto loop).
    #[serde(default)]
    pub goto: Option<GotoTarget>,
}

/// The commands an autopilot writes: the channels' values and the allocation's τ.
#[derive(Debug)]
pub struct Commands<'a> {
    /// One per channel, in the vehicle's order [the channels' units].
    pub channels: &'a mut [f64],
    /// The allocation's desired τ [N, N·m].
    pub tau: &'a mut Vector6<f64>,
    /// Set when a loop wrote τ.
    pub allocation_used: bool,
}

impl Commands<'_> {
    fn get(&self, target: Target) -> f64 {
        match target {
            Target::Channel(i) => self.channels[i],
            Target::Allocation(i) => self.tau[i],
        }
    }

    fn set(&mut self, target: Target, value: f64) {
        match target {
            Target::Channel(i) => self.channels[i] = value,
            Target::Allocation(i) => {
                self.tau[i] = value;
                self.allocation_used = true;
            }
        }
    }
}

/// One loop with its target and whether it was engaged in the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct Loop<C> {
    /// The controller.
    pub controller: C,
    /// Where it writes.
    pub target: Target,
    /// Whether it ran in the last step.
    pub engaged: bool,
}

impl<C> Loop<C> {
    fn new(controller: C, target: Target) -> Self {
        Self {
            controller,
            target,
            engaged: false,
        }
    }
}

/// A resolved autopilot with its state.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Autopilot {
    /// The depth/pitch cascade.
    pub depth: Option<Loop<DepthPitchCascade>>,
    /// The heading autopilot.
    pub heading: Option<Loop<HeadingAutopilot>>,
    /// The speed controller.
    pub speed: Option<Loop<SpeedController>>,
    /// The glider's yo-yo.
    pub glider: Option<Loop<YoYo>>,
    /// The station keeper.
    pub station: Option<StationLoop>,
    /// The circle tracker.
    pub tracking: Option<TrackingLoop>,
    /// The go-to-point controller.
    pub goto: Option<GotoLoop>,
    /// The limits the set-points must keep.
    pub limits: SetpointLimits,
}

/// The set-points an autopilot accepts.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SetpointLimits {
    /// Depth (min, max) \[m\].
    pub depth: (f64, f64),
    /// Surge speed (min, max) \[m/s\] the speed loop's feedforward can reach within its shaft's
    /// range.
    pub speed: (f64, f64),
}

fn bad(field: &str, message: String) -> SpecError {
    SpecError {
        field: field.to_string(),
        message,
    }
}

impl Output {
    /// Resolves against the vehicle; `field` names this output in errors.
    pub fn resolve(&self, vehicle: &VehicleModel, field: &str) -> Result<Target, SpecError> {
        match self {
            Output::Channel(name) => vehicle
                .actuators
                .channel(name)
                .map(Target::Channel)
                .ok_or_else(|| bad(field, vehicle.unknown_channel(name))),
            Output::Allocation(dof) => {
                let Some(allocator) = &vehicle.allocator else {
                    return Err(bad(
                        field,
                        format!(
                            "the vehicle `{}` has no `allocation` in its file",
                            vehicle.spec.name
                        ),
                    ));
                };
                if !allocator.dofs.contains(dof) {
                    return Err(bad(
                        field,
                        format!(
                            "the vehicle's allocation commands {:?}, not {dof:?}",
                            allocator.dofs
                        ),
                    ));
                }
                let index = Dof::ALL.iter().position(|d| d == dof).unwrap_or(0);
                Ok(Target::Allocation(index))
            }
        }
    }
}

fn check_gains(gains: &PidGains, field: &str) -> Result<(), SpecError> {
    gains
        .validate()
        .map_err(|(f, m)| bad(&format!("{field}.{f}"), m))
}

impl AutopilotSpec {
    /// Checks the loops against the vehicle and resolves their outputs; `field` is where the
    /// spec sits in its file (`autopilot.controllers`), for the errors.
    pub fn resolve(&self, vehicle: &VehicleModel, field: &str) -> Result<Autopilot, SpecError> {
        let mut autopilot = Autopilot {
            limits: SetpointLimits {
                depth: (f64::NEG_INFINITY, f64::INFINITY),
                speed: (f64::NEG_INFINITY, f64::INFINITY),
            },
            ..Autopilot::default()
        };
        if let Some(d) = &self.depth {
            let f = format!("{field}.depth");
            let target = d.output.resolve(vehicle, &format!("{f}.output"))?;
            check_gains(&d.gains.depth, &format!("{f}.gains.depth"))?;
            check_gains(&d.gains.pitch, &format!("{f}.gains.pitch"))?;
            if d.gains.max_pitch.is_nan() || d.gains.max_pitch <= 0.0 {
                return Err(bad(&format!("{f}.gains.max_pitch"), "must be > 0".into()));
            }
            let (lo, hi) = d.limits;
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(bad(
                    &format!("{f}.limits"),
                    format!("({lo}, {hi}): min must not exceed max"),
                ));
            }
            autopilot.limits.depth = d.limits;
            autopilot.depth = Some(Loop::new(DepthPitchCascade::new(d.gains), target));
        }
        if let Some(h) = &self.heading {
            let f = format!("{field}.heading");
            let target = h.output.resolve(vehicle, &format!("{f}.output"))?;
            check_gains(&h.gains.pid, &format!("{f}.gains.pid"))?;
            if h.gains.max_turn_rate.is_nan() || h.gains.max_turn_rate <= 0.0 {
                return Err(bad(
                    &format!("{f}.gains.max_turn_rate"),
                    "must be > 0".into(),
                ));
            }
            autopilot.heading = Some(Loop::new(HeadingAutopilot::new(h.gains), target));
        }
        if let Some(s) = &self.speed {
            let f = format!("{field}.speed");
            let target = s.output.resolve(vehicle, &format!("{f}.output"))?;
            check_gains(&s.gains.pid, &format!("{f}.gains.pid"))?;
            if !s.gains.feedforward.is_finite() {
                return Err(bad(
                    &format!("{f}.gains.feedforward"),
                    "not a finite number".into(),
                ));
            }
            autopilot.limits.speed = speed_limits(vehicle, target, &s.gains);
            autopilot.speed = Some(Loop::new(SpeedController::new(s.gains), target));
        }
        if let Some(g) = &self.glider {
            let f = format!("{field}.glider");
            let target = g.output.resolve(vehicle, &format!("{f}.output"))?;
            for (name, v) in [("dive", g.gains.dive), ("climb", g.gains.climb)] {
                if !v.is_finite() {
                    return Err(bad(
                        &format!("{f}.gains.{name}"),
                        "not a finite number".into(),
                    ));
                }
            }
            autopilot.glider = Some(Loop::new(YoYo::new(g.gains), target));
        }
        if let Some(st) = &self.station {
            autopilot.station = Some(resolve_station(st, vehicle, &format!("{field}.station"))?);
            if autopilot.heading.is_none() {
                return Err(bad(
                    &format!("{field}.station"),
                    "station keeping needs a `heading` loop".into(),
                ));
            }
        }
        if let Some(t) = &self.tracking {
            autopilot.tracking = Some(resolve_tracking(t, vehicle, &format!("{field}.tracking"))?);
        }
        if let Some(g) = &self.goto {
            autopilot.goto = Some(resolve_goto(g, vehicle, &format!("{field}.goto"))?);
        }
        Ok(autopilot)
    }
}

/// Resolves a loop's surge and yaw outputs and the vehicle's planar model.
fn resolve_planar(
    surge: &Output,
    yaw: &Output,
    vehicle: &VehicleModel,
    f: &str,
) -> Result<(Target, Target, PlanarModel), SpecError> {
    let surge = surge.resolve(vehicle, &format!("{f}.surge"))?;
    let yaw = yaw.resolve(vehicle, &format!("{f}.yaw"))?;
    let model = PlanarModel::of_vehicle(vehicle).map_err(|m| bad(f, m))?;
    Ok((surge, yaw, model))
}

/// A tracking loop checked against the vehicle (the gains' model-free conditions; those on
/// d22, d33 when a circle is set).
fn resolve_tracking(
    t: &TrackingLoopSpec,
    vehicle: &VehicleModel,
    f: &str,
) -> Result<TrackingLoop, SpecError> {
    let (surge, yaw, model) = resolve_planar(&t.surge, &t.yaw, vehicle, f)?;
    t.gains
        .validate()
        .map_err(|(g, m)| bad(&format!("{f}.gains.{g}"), m))?;
    Ok(PlanarLoop {
        controller: CircleTracker {
            planar: model,
            gains: t.gains,
            law: None,
        },
        surge,
        yaw,
        last: None,
    })
}

/// A go-to-point loop checked against the vehicle.
fn resolve_goto(g: &GotoLoopSpec, vehicle: &VehicleModel, f: &str) -> Result<GotoLoop, SpecError> {
    let (surge, yaw, model) = resolve_planar(&g.surge, &g.yaw, vehicle, f)?;
    g.gains
        .validate()
        .map_err(|(k, m)| bad(&format!("{f}.gains.{k}"), m))?;
    Ok(PlanarLoop {
        controller: GotoController::new(g.gains, model),
        surge,
        yaw,
        last: None,
    })
}

/// A station loop checked against the vehicle.
fn resolve_station(
    st: &StationLoopSpec,
    vehicle: &VehicleModel,
    f: &str,
) -> Result<StationLoop, SpecError> {
    let surge = st.surge.resolve(vehicle, &format!("{f}.surge"))?;
    let heave = st.heave.resolve(vehicle, &format!("{f}.heave"))?;
    check_gains(&st.gains.surge, &format!("{f}.gains.surge"))?;
    check_gains(&st.gains.heave, &format!("{f}.gains.heave"))?;
    for (name, v) in [
        ("lookahead", st.gains.lookahead),
        ("max_correction", st.gains.max_correction),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(
                &format!("{f}.gains.{name}"),
                format!("{v}: must be > 0"),
            ));
        }
    }
    Ok(StationLoop {
        keeper: StationKeeper::new(st.gains),
        surge,
        heave,
        engaged: false,
    })
}

/// The surge speeds whose feedforward shaft speed lies within the channel's range (and the
/// PID's output limits) \[m/s\]; unlimited without a feedforward.
fn speed_limits(vehicle: &VehicleModel, target: Target, gains: &SpeedGains) -> (f64, f64) {
    let (mut lo, mut hi) = gains.pid.output_limits;
    if let Target::Channel(i) = target {
        let ch = &vehicle.actuators.channels[i];
        lo = lo.max(ch.min);
        hi = hi.min(ch.max);
    }
    let k = gains.feedforward;
    if k == 0.0 {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else if k > 0.0 {
        (lo / k, hi / k)
    } else {
        (hi / k, lo / k)
    }
}

impl Autopilot {
    /// Checks set-points against the limits; the error names the field under `field`.
    pub fn check(&self, setpoints: &Setpoints, field: &str) -> Result<(), SpecError> {
        let checks = [
            (
                "depth",
                setpoints.depth,
                self.depth.is_some(),
                self.limits.depth,
                "m",
            ),
            (
                "speed",
                setpoints.speed,
                self.speed.is_some(),
                self.limits.speed,
                "m/s",
            ),
            (
                "heading",
                setpoints.heading,
                self.heading.is_some(),
                (f64::NEG_INFINITY, f64::INFINITY),
                "rad",
            ),
        ];
        self.check_paths(setpoints, field)?;
        for (name, value, present, (lo, hi), unit) in checks {
            let Some(v) = value else { continue };
            let f = format!("{field}.{name}");
            if !present {
                return Err(bad(
                    &f,
                    format!("a {name} set-point, but the autopilot has no `{name}` loop"),
                ));
            }
            if !v.is_finite() {
                return Err(bad(&f, format!("{v} is not a finite number")));
            }
            if !(lo..=hi).contains(&v) {
                return Err(bad(
                    &f,
                    format!("{v} {unit} is outside the limits ({lo}, {hi}) {unit}"),
                ));
            }
        }
        Ok(())
    }

    /// Checks a circle and a goto target: a loop for them, finite and positive figures, and
    /// seed 003's gain conditions on the model linearised on the circle.
    pub fn check_paths(&self, setpoints: &Setpoints, field: &str) -> Result<(), SpecError> {
        if let Some(circle) = &setpoints.circle {
            let f = format!("{field}.circle");
            let Some(l) = &self.tracking else {
                return Err(bad(
                    &f,
                    "a circle, but the autopilot has no `tracking` loop".into(),
                ));
            };
            circle
                .validate()
                .map_err(|(k, m)| bad(&format!("{f}.{k}"), m))?;
            let model = l.controller.planar.linearised(circle);
            l.controller
                .gains
                .check_against(&model).map_err(|(k, m)| {
                bad(
                    &f,
                    format!("on this circle the tracking loop's gains.{k} breaks seed 003's condition: {m}"),
                )
            })?;
        }
        if let Some(target) = &setpoints.goto {
            let f = format!("{field}.goto");
            if self.goto.is_none() {
                return Err(bad(
                    &f,
                    "a goto target, but the autopilot has no `goto` loop".into(),
                ));
            }
            target
                .validate()
                .map_err(|(k, m)| bad(&format!("{f}.{k}"), m))?;
        }
        Ok(())
    }

    /// One step of length `dt` \[s\] from η, ν (earth position/attitude, body velocity; SNAME):
    /// every loop with a set-point writes its output into `commands`; a loop whose set-point is
    /// `None` is disengaged and leaves its output alone.
    pub fn update(
        &mut self,
        setpoints: &Setpoints,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        dt: f64,
        commands: &mut Commands,
    ) {
        let (z, theta, psi, u) = (eta[2], eta[4], eta[5], nu[0]);
        let mut setpoints = *setpoints;
        if let Some(heading) = self.update_station(&setpoints, eta, dt, commands) {
            setpoints.heading = Some(heading);
        }
        if let Some(l) = &mut self.depth {
            run_loop(l, setpoints.depth, commands, |c, z_d, engage, current| {
                if engage {
                    c.engage(z, theta, current);
                }
                c.update(z_d, z, theta, dt)
            });
        }
        if let Some(l) = &mut self.heading {
            run_loop(
                l,
                setpoints.heading,
                commands,
                |c, psi_d, engage, current| {
                    if engage {
                        c.engage(psi, current);
                    }
                    c.update(psi_d, psi, dt)
                },
            );
        }
        if let Some(l) = &mut self.speed {
            run_loop(l, setpoints.speed, commands, |c, u_d, engage, current| {
                if engage {
                    c.engage(u, current);
                }
                c.update(u_d, u, dt)
            });
        }
        self.update_glider(setpoints.yo_yo, z, commands);
        self.update_tracking(setpoints.circle, eta, nu, dt, commands);
        self.update_goto(setpoints.goto.as_ref(), eta, nu, commands);
    }

    /// The circle tracker: designs its controller on the circle when it changes.
    fn update_tracking(
        &mut self,
        circle: Option<Circle>,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        dt: f64,
        commands: &mut Commands,
    ) {
        let Some(l) = &mut self.tracking else { return };
        let Some(circle) = circle else {
            l.last = None;
            return;
        };
        let tracker = &mut l.controller;
        let same = tracker
            .law
            .as_ref()
            .and_then(|c| c.reference)
            .is_some_and(|r| r.circle == circle);
        if l.last.is_none() || !same {
            let model = tracker.planar.linearised(&circle);
            tracker.law = Some(TrackingController::new(tracker.gains, model));
        }
        let Some(c) = &mut tracker.law else { return };
        let cmd = c.update(circle, (eta[0], eta[1], eta[5]), (nu[0], nu[1], nu[5]), dt);
        commands.set(l.surge, cmd.tau_u);
        commands.set(l.yaw, cmd.tau_r);
        l.last = Some(cmd);
    }

    /// The go-to-point controller.
    fn update_goto(
        &mut self,
        target: Option<&GotoTarget>,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        commands: &mut Commands,
    ) {
        let Some(l) = &mut self.goto else { return };
        let Some(target) = target else {
            l.last = None;
            return;
        };
        let cmd = l
            .controller
            .update(target, (eta[0], eta[1], eta[5]), (nu[0], nu[5]));
        commands.set(l.surge, cmd.tau_u);
        commands.set(l.yaw, cmd.tau_r);
        l.last = Some(cmd);
    }

    /// The station keeper: its forces into `commands`, and the heading it asks for.
    fn update_station(
        &mut self,
        setpoints: &Setpoints,
        eta: &Vector6<f64>,
        dt: f64,
        commands: &mut Commands,
    ) -> Option<f64> {
        let l = self.station.as_mut()?;
        let Some(station) = setpoints.station else {
            l.engaged = false;
            return None;
        };
        if !l.engaged {
            l.keeper = StationKeeper::new(l.keeper.gains);
        }
        let c = l
            .keeper
            .update(&station, (eta[0], eta[1], eta[2]), eta[5], dt);
        commands.set(l.surge, c.surge);
        commands.set(l.heave, c.heave);
        l.engaged = true;
        Some(c.heading)
    }

    /// The glider's yo-yo: engaged while there is a band.
    fn update_glider(&mut self, band: Option<(f64, f64)>, z: f64, commands: &mut Commands) {
        let Some(l) = &mut self.glider else { return };
        let Some(band) = band else {
            l.engaged = false;
            return;
        };
        if !l.engaged {
            l.controller = YoYo::new(l.controller.gains);
        }
        commands.set(l.target, l.controller.update(band, z));
        l.engaged = true;
    }

    /// The commanded pitch of the depth loop θ_d \[rad\], while it is engaged.
    pub fn pitch_command(&self) -> Option<f64> {
        self.depth
            .as_ref()
            .filter(|l| l.engaged)
            .map(|l| l.controller.pitch_command)
    }

    /// The heading loop's reference heading ψ_ref \[rad\], while it is engaged.
    pub fn heading_reference(&self) -> Option<f64> {
        self.heading
            .as_ref()
            .filter(|l| l.engaged)
            .and_then(|l| l.controller.reference)
    }
}

/// Runs one loop: `step(controller, setpoint, engaging, command in force)` → new command.
fn run_loop<C: Reset>(
    l: &mut Loop<C>,
    setpoint: Option<f64>,
    commands: &mut Commands,
    step: impl FnOnce(&mut C, f64, bool, f64) -> f64,
) {
    let Some(r) = setpoint else {
        l.engaged = false;
        return;
    };
    let engage = !l.engaged;
    if engage {
        l.controller.reset();
    }
    let value = step(&mut l.controller, r, engage, commands.get(l.target));
    commands.set(l.target, value);
    l.engaged = true;
}

/// Controllers that can forget their state.
trait Reset {
    fn reset(&mut self);
}

impl Reset for DepthPitchCascade {
    fn reset(&mut self) {
        *self = DepthPitchCascade::new(self.gains);
    }
}
impl Reset for HeadingAutopilot {
    fn reset(&mut self) {
        *self = HeadingAutopilot::new(self.gains);
    }
}
impl Reset for SpeedController {
    fn reset(&mut self) {
        *self = SpeedController::new(self.gains);
    }
}
