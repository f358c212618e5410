//! Control surfaces: a cruciform set of four fins (two rudders, two stern planes).

use serde::{Deserialize, Serialize};

/// Four identical fins in a cruciform at the tail: the vertical pair is the rudder, the
/// horizontal pair the stern planes. Positions in body axes relative to the body origin \[m\].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CruciformFins {
    /// Section name, for the record (e.g. "NACA 0012").
    pub section: String,
    /// Planform area of one fin S_fin \[m²\].
    pub area: f64,
    /// Span of one fin b_fin, hull to tip \[m\].
    pub span: f64,
    /// Mean chord c̄ \[m\].
    pub mean_chord: f64,
    /// Body x of the fin post, where the fin forces act, x_fin \[m\] (negative: aft of the origin).
    pub x_post: f64,
    /// Body x of the fins' trailing and leading edges at the root \[m\]: the strip-theory limits
    /// of the fin section.
    pub x_range: [f64; 2],
    /// Hoerner's lift-slope efficiency a \[-\] (≈ 0.9, Prestero eq 4.37).
    #[serde(default = "default_efficiency")]
    pub lift_efficiency: f64,
    /// Crossflow drag coefficient c_df \[-\] (Whicker & Fehlner: 0.1 + 0.7 × taper ratio).
    pub crossflow_drag: f64,
    /// Angle of attack at which the section stalls \[rad\].
    pub stall_angle: f64,
}

fn default_efficiency() -> f64 {
    0.9
}

impl CruciformFins {
    /// Effective aspect ratio ARe = 2 b²/S (the hull acts as a reflection plane; Prestero eq 4.39).
    pub fn effective_aspect_ratio(&self) -> f64 {
        2.0 * self.span * self.span / self.area
    }

    /// Lift slope [1/rad], [`hoerner_lift_slope`].
    pub fn lift_slope(&self) -> f64 {
        hoerner_lift_slope(self.lift_efficiency, self.effective_aspect_ratio())
    }

    /// Checks the numbers; the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        all_positive(&[
            ("area", self.area),
            ("span", self.span),
            ("mean_chord", self.mean_chord),
            ("lift_efficiency", self.lift_efficiency),
            ("crossflow_drag", self.crossflow_drag),
            ("stall_angle", self.stall_angle),
        ])
    }
}

/// Lift slope dC_L/dα = [1/(2aπ) + 1/(π ARe)]⁻¹ [1/rad] of a fin of effective aspect ratio
/// `aspect_ratio` with Hoerner's efficiency `a` (Hoerner 1985 p. 3-2; Prestero eq 4.37).
pub fn hoerner_lift_slope(a: f64, aspect_ratio: f64) -> f64 {
    let pi = std::f64::consts::PI;
    1.0 / (1.0 / (2.0 * a * pi) + 1.0 / (pi * aspect_ratio))
}

/// The first of `fields` that is not a positive finite number, as (field, message).
fn all_positive(fields: &[(&str, f64)]) -> Result<(), (String, String)> {
    match fields.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
        Some((field, v)) => Err((field.to_string(), format!("{v}: must be a positive number"))),
        None => Ok(()),
    }
}

/// The command that deflects a control surface.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceInput {
    /// The rudder δr.
    Rudder,
    /// The stern planes δs.
    SternPlane,
    /// None: a fixed fin.
    Fixed,
}

/// One lifting surface placed anywhere on the body. Directions in body axes; they need not be
/// unit vectors.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Section name, for the record.
    pub section: String,
    /// Where its forces act (its quarter-chord at mid-span), body axes \[m\].
    pub position: [f64; 3],
    /// Along the span, root to tip; perpendicular to body x (the chord lies along body x at
    /// zero deflection).
    pub span_direction: [f64; 3],
    /// The direction the leading edge turns towards for a positive command (perpendicular to
    /// the span and to body x).
    pub lead_direction: [f64; 3],
    /// Planform area \[m²\].
    pub area: f64,
    /// Span \[m\].
    pub span: f64,
    /// Mean chord \[m\].
    pub mean_chord: f64,
    /// Effective aspect ratio \[-\]; by default 2 span²/area (mounted on the hull, which acts as
    /// a reflection plane).
    #[serde(default)]
    pub aspect_ratio: Option<f64>,
    /// Hoerner's lift-slope efficiency a \[-\].
    #[serde(default = "default_efficiency")]
    pub lift_efficiency: f64,
    /// Drag coefficient broadside to the flow \[-\].
    pub crossflow_drag: f64,
    /// Stall angle \[rad\].
    pub stall_angle: f64,
    /// Largest deflection \[rad\] (the command is clamped to it).
    pub max_deflection: f64,
    /// The command that deflects it.
    pub input: SurfaceInput,
}

impl SurfaceSpec {
    /// Effective aspect ratio \[-\].
    pub fn effective_aspect_ratio(&self) -> f64 {
        self.aspect_ratio
            .unwrap_or(2.0 * self.span * self.span / self.area)
    }

    /// Lift slope [1/rad], [`hoerner_lift_slope`].
    pub fn lift_slope(&self) -> f64 {
        hoerner_lift_slope(self.lift_efficiency, self.effective_aspect_ratio())
    }

    /// Checks the numbers; the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let mut positive = vec![
            ("area", self.area),
            ("span", self.span),
            ("mean_chord", self.mean_chord),
            ("lift_efficiency", self.lift_efficiency),
            ("crossflow_drag", self.crossflow_drag),
            ("stall_angle", self.stall_angle),
        ];
        positive.extend(self.aspect_ratio.map(|a| ("aspect_ratio", a)));
        all_positive(&positive)?;
        if !(self.max_deflection.is_finite() && self.max_deflection >= 0.0) {
            return Err((
                "max_deflection".into(),
                format!("{}: must be ≥ 0", self.max_deflection),
            ));
        }
        let (span, lead) = (
            nalgebra::Vector3::from(self.span_direction),
            nalgebra::Vector3::from(self.lead_direction),
        );
        if self.position.iter().any(|v| !v.is_finite()) {
            return Err(("position".into(), "not finite".into()));
        }
        if !(span.norm() > 1e-9 && span.norm().is_finite()) {
            return Err(("span_direction".into(), "must be a non-zero vector".into()));
        }
        if span.normalize().x.abs() > 1e-6 {
            return Err((
                "span_direction".into(),
                "must be perpendicular to body x (swept surfaces are not modelled)".into(),
            ));
        }
        let lead_perp = lead - lead.dot(&span.normalize()) * span.normalize();
        if !(lead_perp.norm() > 1e-9 && lead_perp.norm().is_finite()) {
            return Err((
                "lead_direction".into(),
                "must not be parallel to the span".into(),
            ));
        }
        Ok(())
    }
}
