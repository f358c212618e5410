//! Control surfaces: a cruciform set of four fins (two rudders, two stern planes).

use serde::{Deserialize, Serialize};

/// Four identical fins in a cruciform at the tail: the vertical pair is the rudder, the
/// horizontal pair the stern planes. Positions in body axes relative to the body origin [m].
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CruciformFins {
    /// Section name, for the record (e.g. "NACA 0012").
    pub section: String,
    /// Planform area of one fin S_fin [m²].
    pub area: f64,
    /// Span of one fin b_fin, hull to tip [m].
    pub span: f64,
    /// Mean chord c̄ [m].
    pub mean_chord: f64,
    /// Body x of the fin post, where the fin forces act, x_fin [m] (negative: aft of the origin).
    pub x_post: f64,
    /// Body x of the fins' trailing and leading edges at the root [m]: the strip-theory limits
    /// of the fin section.
    pub x_range: [f64; 2],
    /// Hoerner's lift-slope efficiency a [-] (≈ 0.9, Prestero eq 4.37).
    #[serde(default = "default_efficiency")]
    pub lift_efficiency: f64,
    /// Crossflow drag coefficient c_df [-] (Whicker & Fehlner: 0.1 + 0.7 × taper ratio).
    pub crossflow_drag: f64,
    /// Angle of attack at which the section stalls [rad].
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

    /// Lift slope dC_L/dα = [1/(2aπ) + 1/(π ARe)]⁻¹ [1/rad] (Hoerner 1985 p. 3-2; Prestero eq 4.37).
    pub fn lift_slope(&self) -> f64 {
        let pi = std::f64::consts::PI;
        1.0 / (1.0 / (2.0 * self.lift_efficiency * pi) + 1.0 / (pi * self.effective_aspect_ratio()))
    }
}
