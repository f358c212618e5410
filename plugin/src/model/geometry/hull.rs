//! Axisymmetric hull shapes: the radius R(x) along the body, and integrals over it.

use serde::{Deserialize, Serialize};

/// How a cylinder's end is closed.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum EndShape {
    /// A hemisphere of the cylinder's radius.
    Hemisphere,
    /// Half an ellipsoid of revolution of this length \[m\].
    Ellipsoid(f64),
    /// A flat end.
    Flat,
}

/// An axisymmetric hull. Lengths in metres; `x` below is measured aft from the nose tip.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum HullShape {
    /// Myring's profile with Prestero's parameters (thesis Table 2.1, eqs 2.1–2.2): elliptic-power
    /// nose, cylinder, cubic tail, with the nose and tail cut short by their offsets.
    Myring {
        /// Full nose length a \[m\].
        a: f64,
        /// Missing nose length a_offset \[m\].
        a_offset: f64,
        /// Midbody (cylinder) length b \[m\].
        b: f64,
        /// Full tail length c \[m\].
        c: f64,
        /// Missing tail length c_offset \[m\].
        c_offset: f64,
        /// Nose exponent n \[-\].
        n: f64,
        /// Tail half-angle θ \[rad\].
        theta: f64,
        /// Maximum diameter d \[m\].
        d: f64,
    },
    /// A cylinder closed by two end shapes.
    Cylinder {
        /// Overall length, ends included \[m\].
        length: f64,
        /// Diameter \[m\].
        diameter: f64,
        /// Nose end.
        nose: EndShape,
        /// Tail end.
        tail: EndShape,
    },
    /// A sphere.
    Sphere {
        /// Diameter \[m\].
        diameter: f64,
    },
    /// A prolate spheroid (ellipsoid of revolution about its long axis).
    ProlateSpheroid {
        /// Length 2a \[m\].
        length: f64,
        /// Diameter 2b \[m\].
        diameter: f64,
    },
}

fn ellipse_radius(r: f64, half_length: f64, s: f64) -> f64 {
    // distance s from the end of an ellipse of semi-axes half_length, r
    let u = 1.0 - s / half_length;
    r * (1.0 - u * u).max(0.0).sqrt()
}

fn end_radius(shape: EndShape, r: f64, s: f64) -> f64 {
    match shape {
        EndShape::Hemisphere => ellipse_radius(r, r, s),
        EndShape::Ellipsoid(l) => ellipse_radius(r, l, s),
        EndShape::Flat => r,
    }
}

fn end_length(shape: EndShape, r: f64) -> f64 {
    match shape {
        EndShape::Hemisphere => r,
        EndShape::Ellipsoid(l) => l,
        EndShape::Flat => 0.0,
    }
}

impl HullShape {
    /// Overall length l \[m\].
    pub fn length(&self) -> f64 {
        match *self {
            HullShape::Myring {
                a,
                a_offset,
                b,
                c,
                c_offset,
                ..
            } => a - a_offset + b + c - c_offset,
            HullShape::Cylinder { length, .. } => length,
            HullShape::Sphere { diameter } => diameter,
            HullShape::ProlateSpheroid { length, .. } => length,
        }
    }

    /// Maximum diameter d \[m\].
    pub fn max_diameter(&self) -> f64 {
        match *self {
            HullShape::Myring { d, .. } => d,
            HullShape::Cylinder { diameter, .. }
            | HullShape::Sphere { diameter }
            | HullShape::ProlateSpheroid { diameter, .. } => diameter,
        }
    }

    /// Radius R(x) \[m\] at distance `x` \[m\] aft of the nose tip (0 outside the hull).
    pub fn radius(&self, x: f64) -> f64 {
        let l = self.length();
        if !(0.0..=l).contains(&x) {
            return 0.0;
        }
        match *self {
            HullShape::Myring {
                a,
                a_offset,
                b,
                c,
                theta,
                d,
                n,
                ..
            } => {
                let nose_end = a - a_offset;
                let l_f = nose_end + b;
                if x < nose_end {
                    // Prestero eq 2.1
                    let s = (x + a_offset - a) / a;
                    0.5 * d * (1.0 - s * s).max(0.0).powf(1.0 / n)
                } else if x <= l_f {
                    0.5 * d
                } else {
                    // Prestero eq 2.2
                    let s = x - l_f;
                    let t = theta.tan();
                    0.5 * d - (3.0 * d / (2.0 * c * c) - t / c) * s * s
                        + (d / (c * c * c) - t / (c * c)) * s * s * s
                }
            }
            HullShape::Cylinder {
                diameter,
                nose,
                tail,
                length,
            } => {
                let r = 0.5 * diameter;
                let (ln, lt) = (end_length(nose, r), end_length(tail, r));
                if x < ln {
                    end_radius(nose, r, x)
                } else if x > length - lt {
                    end_radius(tail, r, length - x)
                } else {
                    r
                }
            }
            HullShape::Sphere { diameter } => ellipse_radius(0.5 * diameter, 0.5 * diameter, x),
            HullShape::ProlateSpheroid { length, diameter } => {
                ellipse_radius(0.5 * diameter, 0.5 * length, x)
            }
        }
    }

    /// ∫₀ˡ f(x, R(x)) dx by the composite Simpson rule on `n` (even) intervals; `x` from the nose.
    pub fn integrate(&self, n: usize, f: impl Fn(f64, f64) -> f64) -> f64 {
        integrate(0.0, self.length(), n, |x| f(x, self.radius(x)))
    }

    /// Displaced volume ∇ = ∫ π R² dx \[m³\].
    pub fn volume(&self) -> f64 {
        self.integrate(SLICES, |_, r| std::f64::consts::PI * r * r)
    }

    /// Distance of the centre of volume aft of the nose \[m\].
    pub fn centre_of_volume(&self) -> f64 {
        self.integrate(SLICES, |x, r| x * std::f64::consts::PI * r * r) / self.volume()
    }
}

/// Slices used for the hull integrals (Simpson, even).
pub const SLICES: usize = 4000;

/// ∫ₐᵇ f(x) dx by the composite Simpson rule on `n` intervals (rounded up to even).
pub fn integrate(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    let n = (n.max(2) + 1) & !1;
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}
