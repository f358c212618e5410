//! An oscillating (flapping) fin, the propulsor of fish-like vehicles such as the mini
//! CyberSeal (seed 000, Przybylski).
//!
//! ## The thrust
//! A fin beating at frequency f makes a thrust along its mean plane that is a constant part and
//! a sinusoid (seed 000 eq. 19):
//!
//! `T(t) = on · (T_av(f) + T_osc(f) · sin(φ(t) + φ0))`,  `φ = 2π ∫ f dt`,
//!
//! with `T_av(f)` and `T_osc(f)` interpolated linearly in the file's table (the seed measured them
//! on a bench, its Fig. 4; both grow with f), `φ0` the fin's phase offset (a counter-phased pair
//! is π apart) and `on` ∈ [0, 1] a gate (0: the fin is still, 1: it beats; between, a fraction
//! of the table's thrust). The phase is part of the actuator's state and is integrated exactly
//! from the frequency's own response ([`Response::integral`]), so a change of frequency keeps
//! the thrust continuous. With a fixed step the sinusoid is sampled at mid-step: a period must
//! span at least 20 steps ([`Actuator::max_step`]). When a period is a whole number of steps
//! the samples over it average to `T_av` exactly; otherwise n consecutive samples average to
//! `T_av` within `T_osc / (n sin(π f dt))` (the sum of a sampled sinusoid), which falls as 1/n.
//!
//! ## Where it acts
//! The thrust acts at the fin's pivot r (its centre of rotation) along `d(δ) = R(a, δ) d0`: the
//! thrust direction at zero inclination d0 turned by the inclination δ about the inclination
//! axis a (right-handed, a ⟂ d0). Its generalized force about the body origin is
//! `τ = [T d; r × T d]` (Fossen 2011 eq. 12.3 for one actuator), times the submerged fraction.
//!
//! ## Seed 000 eqs. 9–18, reconstructed
//! The extraction lost eqs. 9–18 and Fig. 3; eqs. 3–8 and the definitions of r1…r4 fix them.
//! Seen from above (x0 forward, y0 to starboard, z0 down; the origin O at the centre of
//! gravity), the tail fins pivot r1 aft of O and r2 either side of the centre line, the side
//! fins r3 ahead of O (assumed: the seed does not say ahead or aft; in the seed's four cases
//! their arm along x does not enter) and r4 either side:
//!
//! ```text
//!                 side fin l  (r3, −r4)          side fin p  (r3, +r4)
//!                        ==|                           |==
//!     port  (−y0)   .------+-----------O---------------+------.   starboard (+y0)
//!                   |           tl (−r1, −r2)  tp (−r1, +r2)   |
//!                   '-------------- \\ ------ // --------------'
//!                                    tail fins, aft (−x0)
//! ```
//!
//! A tail fin's thrust turns in the horizontal plane by β (about +z0: β > 0 swings the thrust
//! towards starboard, which is the blade's trailing edge swung to port); a side fin's thrust
//! turns in the vertical plane by α (about +y0: α > 0 swings the thrust up, the trailing edge
//! down). With `τ = r × F` about O this gives, for the left tail fin (tl) at (−r1, −r2, 0):
//!
//! - (9)  `X_tl = T_tl cos β_l`
//! - (10) `Y_tl = T_tl sin β_l`
//! - (11) `N_tl = T_tl (r2 cos β_l − r1 sin β_l)`
//!
//! and for the right tail fin (tp) at (−r1, +r2, 0), whose moment eq. 8 subtracts:
//!
//! - (12) `X_tp = T_tp cos β_p`
//! - (13) `Y_tp = T_tp sin β_p`
//! - (14) `N_tp = T_tp (r2 cos β_p + r1 sin β_p)`
//!
//! and for the left side fin (l) at (r3, −r4, 0) (the right one, p, with α_p and +r4):
//!
//! - (15) `X_l = T_l cos α_l`
//! - (16) `Z_l = −T_l sin α_l`
//! - (17) `M_l = r3 T_l sin α_l`
//! - (18) `N_l = r4 T_l cos α_l`
//!
//! Summed as eqs. 3–8: `X = X_tl + X_tp + X_l + X_p`, `Y = Y_tl + Y_tp`, `Z = Z_l + Z_p`,
//! `M = M_l + M_p`, `N = N_tl − N_tp + N_l − N_p`. Eq. 6's `K = 0` holds only while the side
//! fins are inclined alike: with α_l ≠ α_p their vertical forces at ±r4 roll the vehicle
//! (`K = r4 (T_l sin α_l − T_p sin α_p)`), which this module keeps (it takes r × F whole).
//!
//! **Which way a tail fin turns the vehicle.** The left tail fin with its blade swung 45° to
//! port (β_l = +45°) throws its wake to port and pushes the stern to starboard: its side force
//! `Y = T sin 45°` at r1 aft of O gives `−r1 T sin 45°`, and its forward thrust, now
//! `T cos 45°` at r2 to port, gives `+r2 T cos 45°`, in all `N_tl = −0.0672 T` for r1 = 0.11,
//! r2 = 0.015 m: the bow swings to port, and the right fin beating straight (N = −r2 T) adds to
//! it. The vehicle turns to port, as a fish does that bends its tail to port.

use std::f64::consts::TAU;

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::ActuatorKind;
use super::response::Response;
use super::{
    Actuator, ActuatorContext, ChannelSpec, VehicleScale, check_range, position_within, spec_error,
    unit_vector,
};
use crate::model::math::stack;
use crate::model::spec_error::SpecError;

/// The fewest fixed steps a beat period may span (the sinusoid must be resolved).
pub const STEPS_PER_PERIOD: f64 = 20.0;

/// State variables of an oscillating fin, in order.
const INCLINATION: usize = 0;
const FREQUENCY: usize = 1;
const ON: usize = 2;
const PHASE: usize = 3;

/// An oscillating fin as its file describes it: `OscillatingFin(name: "tail_left", ...)`.
/// Its channels are `<name>_inclination` \[rad\], `<name>_frequency` \[Hz\] and `<name>_on` \[-\].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OscillatingFinSpec {
    /// Name; its channels are this name with `_inclination`, `_frequency` and `_on`.
    pub name: String,
    /// The fin's pivot (its centre of rotation), where its thrust acts, body axes \[m\].
    pub position: [f64; 3],
    /// Direction of its thrust at zero inclination, body axes (normalised when loaded).
    pub direction: [f64; 3],
    /// Axis the inclination turns the thrust about, right-handed, body axes (normalised;
    /// perpendicular to `direction`).
    pub inclination_axis: [f64; 3],
    /// Range of the inclination (low, high) \[rad\].
    pub inclination_range: (f64, f64),
    /// How the inclination follows its command: servo rate \[rad/s\] and lag \[s\].
    #[serde(default)]
    pub inclination_response: Response,
    /// Range of the beat frequency (low, high) \[Hz\], low ≥ 0.
    pub frequency_range: (f64, f64),
    /// How the frequency follows its command: rate [Hz/s] and lag \[s\].
    #[serde(default)]
    pub frequency_response: Response,
    /// Phase offset φ0 \[rad\] (π for the second fin of a counter-phased pair).
    #[serde(default)]
    pub phase_offset: f64,
    /// Thrust table, rows `(f \[Hz\], T_av \[N\], T_osc \[N\])`, f increasing; T_osc ≥ 0.
    pub thrust_table: Vec<(f64, f64, f64)>,
    /// Length of the blade from its pivot to its trailing edge, against the thrust \[m\].
    pub blade_length: f64,
    /// Span (height) of the blade \[m\].
    pub blade_span: f64,
    /// Inclination at the start of a run \[rad\].
    #[serde(default)]
    pub initial_inclination: f64,
    /// Frequency at the start of a run \[Hz\].
    #[serde(default)]
    pub initial_frequency: f64,
    /// The on/off gate at the start of a run [0–1] (0: still).
    #[serde(default)]
    pub initial_on: f64,
}

/// An oscillating fin, written `OscillatingFin(…)` in a vehicle file.
impl ActuatorKind for OscillatingFinSpec {
    const NAME: &'static str = "OscillatingFin";
    const KIND: &'static str = "oscillating fin";
    fn build(
        &self,
        field: &str,
        scale: &super::VehicleScale,
    ) -> Result<std::sync::Arc<dyn Actuator>, SpecError> {
        Ok(std::sync::Arc::new(OscillatingFin::new(
            self, field, scale,
        )?))
    }
}

/// A checked oscillating fin.
#[derive(Clone, Debug, PartialEq)]
pub struct OscillatingFin {
    /// What the file said.
    pub spec: OscillatingFinSpec,
    /// Pivot r \[m\].
    pub position: Vector3<f64>,
    /// Unit thrust direction at zero inclination d0.
    pub direction: Vector3<f64>,
    /// Unit inclination axis a.
    pub axis: Vector3<f64>,
    on_response: Response,
}

fn check_table(field: &str, table: &[(f64, f64, f64)]) -> Result<(), SpecError> {
    if table.len() < 2 {
        return Err(spec_error(
            field,
            format!(
                "{} row(s): the table needs at least two (f, T_av, T_osc) rows to interpolate",
                table.len()
            ),
        ));
    }
    for (i, &(f, t_av, t_osc)) in table.iter().enumerate() {
        let row = format!("{field}[{i}]");
        if !(f.is_finite() && t_av.is_finite() && t_osc.is_finite()) {
            return Err(spec_error(
                row,
                format!("({f}, {t_av}, {t_osc}): entries must be finite"),
            ));
        }
        if f < 0.0 {
            return Err(spec_error(row, format!("f = {f} Hz: must be ≥ 0")));
        }
        if t_osc < 0.0 {
            return Err(spec_error(
                row,
                format!(
                    "T_osc = {t_osc} N: an amplitude cannot be negative (a sign belongs in phase_offset)"
                ),
            ));
        }
        if i > 0 && f <= table[i - 1].0 {
            return Err(spec_error(
                row,
                format!(
                    "f = {f} Hz after {} Hz: the frequencies must increase",
                    table[i - 1].0
                ),
            ));
        }
    }
    Ok(())
}

fn check_positive(field: &str, v: f64, unit: &str) -> Result<(), SpecError> {
    if !(v.is_finite() && v > 0.0) {
        return Err(spec_error(field, format!("{v} {unit}: must be positive")));
    }
    Ok(())
}

fn check_within(field: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), SpecError> {
    if !(v.is_finite() && (lo..=hi).contains(&v)) {
        return Err(spec_error(
            field,
            format!("{v} {unit} is outside the range ({lo}, {hi})"),
        ));
    }
    Ok(())
}

impl OscillatingFin {
    /// Checks a spec; `field` is its place in the file.
    pub fn new(
        spec: &OscillatingFinSpec,
        field: &str,
        scale: &VehicleScale,
    ) -> Result<Self, SpecError> {
        let f = |name: &str| format!("{field}.{name}");
        let position = position_within(
            &f("position"),
            spec.position,
            scale.length,
            "the vehicle's length",
        )?;
        let direction = unit_vector(&f("direction"), spec.direction)?;
        let axis = unit_vector(&f("inclination_axis"), spec.inclination_axis)?;
        if axis.dot(&direction).abs() > 1e-6 {
            return Err(spec_error(
                f("inclination_axis"),
                format!(
                    "{:?} is not perpendicular to the thrust direction {:?}: the inclination would not turn the thrust in a plane",
                    spec.inclination_axis, spec.direction
                ),
            ));
        }
        check_range(&f("inclination_range"), spec.inclination_range, "rad")?;
        let (lo, hi) = spec.inclination_range;
        if hi - lo > std::f64::consts::PI {
            return Err(spec_error(
                f("inclination_range"),
                format!("({lo}, {hi}) rad: may span at most π"),
            ));
        }
        check_range(&f("frequency_range"), spec.frequency_range, "Hz")?;
        check_table(&f("thrust_table"), &spec.thrust_table)?;
        let (f_lo, f_hi) = spec.frequency_range;
        let (t_lo, t_hi) = (
            spec.thrust_table[0].0,
            spec.thrust_table[spec.thrust_table.len() - 1].0,
        );
        if f_lo < t_lo || f_hi > t_hi {
            return Err(spec_error(
                f("frequency_range"),
                format!(
                    "({f_lo}, {f_hi}) Hz goes beyond the thrust table ({t_lo} to {t_hi} Hz): the table must cover every frequency the fin can be commanded"
                ),
            ));
        }
        if !spec.phase_offset.is_finite() {
            return Err(spec_error(
                f("phase_offset"),
                format!("{} is not a finite number", spec.phase_offset),
            ));
        }
        check_positive(&f("blade_length"), spec.blade_length, "m")?;
        check_positive(&f("blade_span"), spec.blade_span, "m")?;
        let trailing_edge = position - spec.blade_length * direction;
        if scale.hull.contains(&position) && scale.hull.contains(&trailing_edge) {
            return Err(spec_error(
                f("position"),
                format!(
                    "{:?} m with a blade {} m long: the whole fin is inside the hull, where it would push no water",
                    spec.position, spec.blade_length
                ),
            ));
        }
        check_within(
            &f("initial_inclination"),
            spec.initial_inclination,
            spec.inclination_range,
            "rad",
        )?;
        check_within(
            &f("initial_frequency"),
            spec.initial_frequency,
            spec.frequency_range,
            "Hz",
        )?;
        check_within(&f("initial_on"), spec.initial_on, (0.0, 1.0), "")?;
        spec.inclination_response
            .validate(&f("inclination_response"))?;
        spec.frequency_response.validate(&f("frequency_response"))?;
        Ok(Self {
            spec: spec.clone(),
            position,
            direction,
            axis,
            on_response: Response::default(),
        })
    }

    /// `(T_av, T_osc)` \[N\] at frequency f \[Hz\], interpolated in the table (its end rows
    /// beyond it).
    pub fn thrust_parts(&self, f: f64) -> (f64, f64) {
        let t = &self.spec.thrust_table;
        let k = t.partition_point(|row| row.0 <= f).clamp(1, t.len() - 1);
        let ((f0, a0, o0), (f1, a1, o1)) = (t[k - 1], t[k]);
        let s = ((f - f0) / (f1 - f0)).clamp(0.0, 1.0);
        (a0 + s * (a1 - a0), o0 + s * (o1 - o0))
    }

    /// Instantaneous thrust T \[N\] at state `x` (seed 000 eq. 19).
    pub fn thrust(&self, x: &[f64]) -> f64 {
        let (t_av, t_osc) = self.thrust_parts(x[FREQUENCY]);
        x[ON] * (t_av + t_osc * (x[PHASE] + self.spec.phase_offset).sin())
    }

    /// Unit thrust direction at inclination δ \[rad\]: d0 turned about a by δ (Rodrigues, a ⟂ d0).
    pub fn thrust_direction(&self, delta: f64) -> Vector3<f64> {
        self.direction * delta.cos() + self.axis.cross(&self.direction) * delta.sin()
    }
}

impl Actuator for OscillatingFin {
    fn kind(&self) -> &'static str {
        OscillatingFinSpec::KIND
    }
    fn name(&self) -> &str {
        &self.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        let n = &self.spec.name;
        vec![
            ChannelSpec::new(
                &format!("{n}_inclination"),
                self.spec.inclination_range,
                "rad",
            ),
            ChannelSpec::new(&format!("{n}_frequency"), self.spec.frequency_range, "Hz"),
            ChannelSpec::new(&format!("{n}_on"), (0.0, 1.0), "-"),
        ]
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["delta", "f", "on", "phase"]
    }
    fn initial_state(&self) -> Vec<f64> {
        let s = &self.spec;
        vec![
            s.initial_inclination,
            s.initial_frequency,
            s.initial_on,
            0.0,
        ]
    }
    fn response(&self, i: usize) -> &Response {
        match i {
            INCLINATION => &self.spec.inclination_response,
            FREQUENCY => &self.spec.frequency_response,
            _ => &self.on_response,
        }
    }
    fn advance(&self, commands: &[f64], x: &mut [f64], dt: f64) {
        let freq = &self.spec.frequency_response;
        // φ = 2π ∫ f dt over the step, f following its own response exactly
        let turned = TAU * freq.integral(x[FREQUENCY], commands[FREQUENCY], dt);
        x[PHASE] = (x[PHASE] + turned).rem_euclid(TAU);
        for i in [INCLINATION, FREQUENCY, ON] {
            x[i] = self.response(i).advance(x[i], commands[i], dt);
        }
    }
    fn max_step(&self) -> Option<(f64, String)> {
        let f = self.spec.frequency_range.1;
        (f > 0.0).then(|| {
            (
                1.0 / (STEPS_PER_PERIOD * f),
                format!(
                    "fin `{}` beats at up to {f} Hz and a period must span at least {STEPS_PER_PERIOD} steps",
                    self.spec.name
                ),
            )
        })
    }
    fn tau(&self, x: &[f64], ctx: &ActuatorContext) -> Vector6<f64> {
        let force = self.thrust(x) * self.thrust_direction(x[INCLINATION]);
        // Fossen 2011 eq. 12.3 for one actuator: τ = [F; r × F]
        ctx.submerged * stack(&force, &self.position.cross(&force))
    }
    fn output_names(&self) -> &'static [&'static str] {
        &["thrust"]
    }
    fn outputs(&self, x: &[f64], ctx: &ActuatorContext, out: &mut Vec<f64>) {
        out.push(ctx.submerged * self.thrust(x));
    }
}
