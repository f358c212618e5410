//! Buoyancy at the waterline: how much of an axisymmetric hull is under the free surface, and
//! where the centroid of that part lies, from circular slices along the hull.
//!
//! Each slice is a short cylinder perpendicular to the body x axis. Pitched by θ, its disc of
//! radius R spans ±R cos θ in depth; the free surface cuts it along a chord, and the submerged
//! segment's area and centroid follow in closed form, averaged in closed form over the slice's
//! thickness (its faces lie dx |sin θ| apart in depth), so that a hull standing upright is cut
//! smoothly rather than disc by disc. Roll turns the direction in which the disc sinks, so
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
    /// Body x of each disc's centre \[m\].
    pub x: Vec<f64>,
    /// Radius of each disc \[m\].
    pub radius: Vec<f64>,
    /// Thickness of each disc \[m\].
    pub dx: f64,
    /// Volume of the whole hull, Σ πR² dx \[m³\].
    pub volume: f64,
    /// Centroid of the whole hull in body axes \[m\].
    pub centroid: Vector3<f64>,
    /// Farthest any point of the hull gets from the body origin \[m\].
    pub reach: f64,
}

/// The submerged part of a hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Submersion {
    /// Submerged volume over total volume, 0 to 1 (exactly 1 when deeper than the hull reaches).
    pub fraction: f64,
    /// Centroid of the submerged volume in body axes \[m\] (the whole hull's when fully under).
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

/// Antiderivative of the segment's area (in R²) over q: `∫ (acos q − q√(1 − q²)) dq`
/// = `q acos q − √(1 − q²) + (1 − q²)^{3/2}/3`, for |q| ≤ 1.
fn area_integral(q: f64) -> f64 {
    let root = (1.0 - q * q).max(0.0).sqrt();
    q * q.acos() - root + root * root * root / 3.0
}

/// Antiderivative of the segment's first moment (in R³) over q: `∫ ⅔ (1 − q²)^{3/2} dq`
/// = `⅔ [q (1 − q²)^{3/2}/4 + ⅜ (q √(1 − q²) + asin q)]`, for |q| ≤ 1.
fn moment_integral(q: f64) -> f64 {
    let root = (1.0 - q * q).max(0.0).sqrt();
    2.0 / 3.0 * (q * root * root * root / 4.0 + 3.0 / 8.0 * (q * root + q.asin()))
}

/// `∫_h^∞` of a disc's submerged area fraction and first moment (along the sinking direction,
/// in radii) over the surface's height h \[m\] above the disc's centre, for a disc spanning
/// ±`half` \[m\] in depth: what [`segment`] gives, integrated in closed form.
fn segment_integrals(h: f64, half: f64) -> (f64, f64) {
    if half <= 0.0 {
        return (h.min(0.0).abs(), 0.0);
    }
    let q = h / half;
    if q >= 1.0 {
        return (0.0, 0.0);
    }
    let top = (area_integral(1.0), moment_integral(1.0));
    if q <= -1.0 {
        // wholly under below q = −1: the area grows by one per unit of h, the moment no more
        let bottom = (area_integral(-1.0), moment_integral(-1.0));
        return (
            half * (top.0 - bottom.0) / PI - (h + half),
            half * (top.1 - bottom.1) / PI,
        );
    }
    (
        half * (top.0 - area_integral(q)) / PI,
        half * (top.1 - moment_integral(q)) / PI,
    )
}

/// Submerged area fraction and first moment (in radii, along the sinking direction) of a slice
/// of thickness dx whose faces lie `span` \[m\] apart in depth (dx |cos| of the axis' tilt), its
/// centre `h` \[m\] below the surface's height (h = surface − depth), its disc spanning ±`half`
/// \[m\]: the disc's [`segment`] averaged over the slice, in closed form. A slice of a hull
/// standing upright is then cut in proportion to how much of it is under, where discs alone
/// made f(depth) a staircase of 200 steps.
fn slice_submersion(h: f64, half: f64, span: f64) -> (f64, f64) {
    if span <= 1e-4 * half || span == 0.0 {
        if half > 1e-12 {
            let (a, c) = segment(h / half);
            return (a, a * c);
        }
        return (if h < 0.0 { 1.0 } else { 0.0 }, 0.0);
    }
    let lo = segment_integrals(h - 0.5 * span, half);
    let hi = segment_integrals(h + 0.5 * span, half);
    ((lo.0 - hi.0) / span, (lo.1 - hi.1) / span)
}

impl HullSlices {
    /// Cuts `hull` into `n` discs, with the body origin `origin_from_nose` \[m\] aft of its nose.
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

    /// The hull's radius at body x \[m\] (0 beyond its ends), from the disc there.
    pub fn radius_at(&self, x: f64) -> f64 {
        // the discs run from the nose (largest x) aft in steps of dx
        let from_first = (self.x[0] + 0.5 * self.dx - x) / self.dx;
        if !(0.0..self.x.len() as f64).contains(&from_first) {
            return 0.0;
        }
        self.radius[from_first as usize]
    }

    /// Whether a point in body axes \[m\] is inside the hull.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        p.y.hypot(p.z) < self.radius_at(p.x)
    }

    /// What is under the surface at earth depth `surface` \[m\] for the body origin at depth
    /// `origin_depth` \[m\] and body-to-earth `attitude`.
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
        // a slice's faces lie dx |down.x| apart in depth
        let span = self.dx * down.x.abs();
        for (x, r) in self.x.iter().zip(&self.radius) {
            let depth = origin_depth + x * down.x;
            // the disc spans depth ± r·s; it is under water beyond ζ > (surface − depth)/(r s)
            let (fraction, first_moment) = slice_submersion(surface - depth, r * s, span);
            let disc = PI * r * r * self.dx;
            volume += disc * fraction;
            moment += disc * (fraction * Vector3::new(*x, 0.0, 0.0) + first_moment * r * sink);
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
    /// Height of the hull's highest point above the surface \[m\] (negative: that far under).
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

#[cfg(test)]
mod upright {
    use super::*;
    use crate::model::geometry::EndShape;
    use crate::model::math::rzyx;
    use std::f64::consts::FRAC_PI_2;

    /// A flat-ended cylinder 2 m long, 0.2 m across, origin at mid-length.
    fn cylinder() -> HullSlices {
        let hull = HullShape::Cylinder {
            length: 2.0,
            diameter: 0.2,
            nose: EndShape::Flat,
            tail: EndShape::Flat,
        };
        HullSlices::new(&hull, 1.0, WATERLINE_SLICES)
    }

    /// The closed-form integrals differentiate back to the disc's segment: −d/dh of the area
    /// and moment integrals is the segment's area fraction and first moment.
    #[test]
    fn the_integrals_are_the_segments_antiderivatives() {
        let half = 0.3;
        for k in 0..=50 {
            let h = -0.45 + 0.9 * k as f64 / 50.0 + 1e-3;
            let d = 1e-6;
            let (lo, hi) = (
                segment_integrals(h - d, half),
                segment_integrals(h + d, half),
            );
            let (a, c) = segment(h / half);
            assert!(
                ((lo.0 - hi.0) / (2.0 * d) - a).abs() < 1e-7,
                "area at h = {h}"
            );
            assert!(
                ((lo.1 - hi.1) / (2.0 * d) - a * c).abs() < 1e-7,
                "moment at h = {h}"
            );
        }
    }

    /// Standing (nearly) upright, the hull's submerged fraction grows with depth at the rate of
    /// its waterplane: df/dz = (πR²/sin θ)/(πR² L) = 1/(L sin θ), at every depth where the
    /// surface cuts the side, and the gradient the waterline forces use says the same (the 200
    /// discs made f a staircase there, its central difference 0 or a spike).
    #[test]
    fn upright_the_fraction_grows_smoothly_with_depth() {
        let s = cylinder();
        for theta in [FRAC_PI_2, FRAC_PI_2 - 1e-3, FRAC_PI_2 - 0.02, 1.3] {
            let att = rzyx(0.2, theta, 0.5);
            let expected = 1.0 / (2.0 * theta.sin());
            for k in 0..40 {
                let depth = -0.6 + 0.03 * k as f64 + 1.3e-3;
                let h = 1e-5;
                let f = |z: f64| s.submersion(&att, z, 0.0).fraction;
                let slope = (f(depth + h) - f(depth - h)) / (2.0 * h);
                assert!(
                    (slope - expected).abs() < 0.01 * expected,
                    "θ = {theta}, depth {depth}: df/dz = {slope}, 1/(L sin θ) = {expected}"
                );
                let down = att.inverse_transform_vector(&Vector3::z());
                let grad = s.fraction_gradient(&att, depth, 0.0);
                let from_gradient = grad.fixed_rows::<3>(0).dot(&down);
                assert!(
                    (from_gradient - expected).abs() < 0.01 * expected,
                    "θ = {theta}, depth {depth}: ∇f says {from_gradient}"
                );
            }
        }
    }
}
