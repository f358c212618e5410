//! Buoyancy at the waterline: how much of an axisymmetric hull is under the free surface, and
//! where the centroid of that part lies, from circular slices along the hull.
//!
//! Each slice is a disc perpendicular to the body x axis. Pitched by θ, a disc of radius R
//! spans ±R cos θ in depth; the free surface cuts it along a chord, and the submerged segment's
//! area and centroid follow in closed form. Roll turns the direction in which the disc sinks, so
//! the centre of buoyancy moves sideways in body axes as the hull rolls at the surface.
//!
//! Approximations (stated in the docs): the fins and appendages are not counted; the surface is
//! flat (no waves, no wave-making); added mass and damping are scaled by the submerged volume
//! fraction (the free-surface effect on added mass, which doubles or halves some terms near the
//! surface, is not modelled).

use std::f64::consts::PI;

use nalgebra::{UnitQuaternion, Vector3};

use super::geometry::HullShape;

/// A hull cut into discs along the body x axis.
#[derive(Clone, Debug, PartialEq)]
pub struct HullSlices {
    /// Body x of each disc's centre [m].
    pub x: Vec<f64>,
    /// Radius of each disc [m].
    pub radius: Vec<f64>,
    /// Thickness of each disc [m].
    pub dx: f64,
    /// Volume of the whole hull, Σ πR² dx [m³].
    pub volume: f64,
    /// Centroid of the whole hull in body axes [m].
    pub centroid: Vector3<f64>,
    /// Farthest any point of the hull gets from the body origin [m].
    pub reach: f64,
}

/// The submerged part of a hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Submersion {
    /// Submerged volume over total volume, 0 to 1 (exactly 1 when deeper than the hull reaches).
    pub fraction: f64,
    /// Centroid of the submerged volume in body axes [m] (the whole hull's when fully under).
    pub centroid: Vector3<f64>,
}

impl Submersion {
    /// Entirely under water.
    pub fn full(slices: &HullSlices) -> Self {
        Self {
            fraction: 1.0,
            centroid: slices.centroid,
        }
    }
}

/// Slices used for the waterline.
pub const WATERLINE_SLICES: usize = 200;

/// Area fraction and centroid distance (along the sinking direction, from the disc's centre, in
/// radii) of the part of a unit disc beyond the chord at `q` ∈ [−1, 1] (the submerged part is
/// ζ > q). `q = −1`: the whole disc; `q = 1`: nothing.
fn segment(q: f64) -> (f64, f64) {
    if q <= -1.0 {
        return (1.0, 0.0);
    }
    if q >= 1.0 {
        return (0.0, 0.0);
    }
    let root = (1.0 - q * q).sqrt();
    let area = q.acos() - q * root; // in units of R², π for the whole disc
    let centroid = if area > 0.0 {
        2.0 / 3.0 * root * root * root / area
    } else {
        1.0
    };
    (area / PI, centroid)
}

impl HullSlices {
    /// Cuts `hull` into `n` discs, with the body origin `origin_from_nose` [m] aft of its nose.
    pub fn new(hull: &HullShape, origin_from_nose: f64, n: usize) -> Self {
        let l = hull.length();
        let dx = l / n as f64;
        let from_nose: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
        let x: Vec<f64> = from_nose.iter().map(|s| origin_from_nose - s).collect();
        let radius: Vec<f64> = from_nose.iter().map(|s| hull.radius(*s)).collect();
        let volume: f64 = radius.iter().map(|r| PI * r * r * dx).sum();
        let moment: f64 = x
            .iter()
            .zip(&radius)
            .map(|(x, r)| x * PI * r * r * dx)
            .sum();
        let reach = x
            .iter()
            .zip(&radius)
            .map(|(x, r)| x.hypot(*r))
            .fold(0.0, f64::max)
            + dx;
        Self {
            centroid: Vector3::new(moment / volume, 0.0, 0.0),
            x,
            radius,
            dx,
            volume,
            reach,
        }
    }

    /// What is under the surface at earth depth `surface` [m] for the body origin at depth
    /// `origin_depth` [m] and body-to-earth `attitude`.
    pub fn submersion(
        &self,
        attitude: &UnitQuaternion<f64>,
        origin_depth: f64,
        surface: f64,
    ) -> Submersion {
        let down = attitude.inverse_transform_vector(&Vector3::z()); // earth "down" in body axes
        let s = (down.y * down.y + down.z * down.z).sqrt(); // cos of the axis' tilt from horizontal
        if origin_depth - self.reach > surface {
            return Submersion::full(self);
        }
        let sink = if s > 1e-12 {
            Vector3::new(0.0, down.y / s, down.z / s)
        } else {
            Vector3::zeros()
        };
        let (mut volume, mut moment) = (0.0, Vector3::zeros());
        for (x, r) in self.x.iter().zip(&self.radius) {
            let depth = origin_depth + x * down.x;
            let (fraction, offset) = if s * r > 1e-12 {
                // the disc spans depth ± r·s; it is under water beyond ζ > (surface − depth)/(r s)
                segment((surface - depth) / (r * s))
            } else {
                (if depth > surface { 1.0 } else { 0.0 }, 0.0)
            };
            let dv = PI * r * r * self.dx * fraction;
            volume += dv;
            moment += dv * (Vector3::new(*x, 0.0, 0.0) + offset * r * sink);
        }
        if volume <= 0.0 {
            return Submersion {
                fraction: 0.0,
                centroid: self.centroid,
            };
        }
        if volume >= self.volume {
            return Submersion::full(self);
        }
        Submersion {
            fraction: volume / self.volume,
            centroid: moment / volume,
        }
    }
}

impl HullSlices {
    /// Height of the hull's highest point above the surface [m] (negative: that far under).
    pub fn freeboard(
        &self,
        attitude: &UnitQuaternion<f64>,
        origin_depth: f64,
        surface: f64,
    ) -> f64 {
        let down = attitude.inverse_transform_vector(&Vector3::z());
        let s = (down.y * down.y + down.z * down.z).sqrt();
        self.x
            .iter()
            .zip(&self.radius)
            .map(|(x, r)| surface - (origin_depth + x * down.x - r * s))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Gradient of the submerged fraction with respect to small body-axes displacements
    /// (translations along and rotations about x, y, z) [1/m, 1/rad], by central differences:
    /// `ḟ = ∇fᵀ ν`. Zero when the hull is entirely in or out of the water.
    pub fn fraction_gradient(
        &self,
        attitude: &UnitQuaternion<f64>,
        origin_depth: f64,
        surface: f64,
    ) -> nalgebra::Vector6<f64> {
        const H: f64 = 1e-5;
        let f = |q: &UnitQuaternion<f64>, depth: f64| self.submersion(q, depth, surface).fraction;
        let mut g = nalgebra::Vector6::zeros();
        for i in 0..3 {
            let axis = Vector3::ith(i, 1.0);
            // a body-axis translation moves the origin's depth by (R eᵢ)_z
            let dz = attitude.transform_vector(&axis).z * H;
            g[i] = (f(attitude, origin_depth + dz) - f(attitude, origin_depth - dz)) / (2.0 * H);
            let turn = |sign: f64| *attitude * UnitQuaternion::from_scaled_axis(axis * (sign * H));
            g[3 + i] = (f(&turn(1.0), origin_depth) - f(&turn(-1.0), origin_depth)) / (2.0 * H);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::math::rzyx;

    fn sphere() -> HullSlices {
        HullSlices::new(&HullShape::Sphere { diameter: 2.0 }, 1.0, 2000)
    }

    #[test]
    fn segment_limits() {
        assert_eq!(segment(-1.0), (1.0, 0.0));
        assert_eq!(segment(1.0).0, 0.0);
        let (a, c) = segment(0.0);
        assert!((a - 0.5).abs() < 1e-15 && (c - 4.0 / (3.0 * PI)).abs() < 1e-15);
    }

    #[test]
    fn a_sphere_half_under_has_half_its_volume_below_and_its_centroid_at_3r_over_8() {
        let s = sphere();
        for att in [rzyx(0.0, 0.0, 0.0), rzyx(0.4, 0.3, 1.0)] {
            let sub = s.submersion(&att, 0.0, 0.0);
            assert!((sub.fraction - 0.5).abs() < 1e-4, "{}", sub.fraction);
            // the centroid of a half ball is 3R/8 below the centre, in any attitude
            let down_body = att.inverse_transform_vector(&Vector3::z());
            assert!(
                (sub.centroid - 0.375 * down_body).norm() < 2e-3,
                "{}",
                sub.centroid
            );
        }
        assert_eq!(s.submersion(&rzyx(0.0, 0.0, 0.0), 5.0, 0.0).fraction, 1.0);
        assert_eq!(s.submersion(&rzyx(0.0, 0.0, 0.0), -5.0, 0.0).fraction, 0.0);
    }

    #[test]
    fn a_level_cylinder_is_cut_like_its_cross_section() {
        let hull = HullShape::Cylinder {
            length: 2.0,
            diameter: 0.2,
            nose: crate::model::geometry::EndShape::Flat,
            tail: crate::model::geometry::EndShape::Flat,
        };
        let s = HullSlices::new(&hull, 1.0, 100);
        // centre 0.05 m (half a radius) under: the segment beyond q = −0.5
        let sub = s.submersion(&rzyx(0.0, 0.0, 0.0), 0.05, 0.0);
        let q: f64 = -0.5;
        let expected = (q.acos() - q * (1.0 - q * q).sqrt()) / PI;
        assert!((sub.fraction - expected).abs() < 1e-12);
        // pitched 90°, the cylinder stands upright: half of its length under
        let up = s.submersion(&rzyx(0.0, std::f64::consts::FRAC_PI_2, 0.0), 0.0, 0.0);
        assert!((up.fraction - 0.5).abs() < 1e-9, "{}", up.fraction);
    }
}
