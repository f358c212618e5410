//! The bounds a physical vehicle stays within, checked at load so that absurd numbers (a hull
//! 1e308 m long, a mass of 1e-46 kg, an inertia that no mass distribution has) are refused as
//! bad input, naming the field, instead of surfacing as a divergence at the first step.
//!
//! Each bound is physics, not taste: the hull's bounding box holds the vehicle, so the mass, the
//! displaced volume, r_G, r_B and the radii of gyration fit in it; principal moments of inertia
//! obey the triangle inequality; a file that claims neutral buoyancy has B = W.

use nalgebra::Matrix3;

use super::spec_error::SpecError;
use super::vehicle_spec::{STANDARD_GRAVITY, VehicleSpec};

/// Shortest and longest hull \[m\]: a millimetre to ten kilometres.
pub const HULL_LENGTH_RANGE: (f64, f64) = (1e-3, 1e4);

/// Mean density of the vehicle over its hull's bounding box \[kg/m³\]: from lighter than any
/// foam hull (1) to denser than solid tungsten (2.2e4).
pub const BOX_DENSITY_RANGE: (f64, f64) = (1.0, 2.2e4);

/// Water densities the model's coefficients scale to \[kg/m³\]: from light oils to dense brines.
pub const WATER_DENSITY_RANGE: (f64, f64) = (500.0, 2000.0);

/// Largest relative imbalance |B − W|/W of a file that says `neutral: true` \[-\]: about fifty
/// f64 ulps, so that the promise "a neutral vehicle at rest drifts < 1 mm in an hour" holds.
pub const NEUTRAL_TOLERANCE: f64 = 1e-14;

fn bad(field: &str, message: String) -> Result<(), SpecError> {
    Err(SpecError {
        field: field.into(),
        message,
    })
}

/// The hull's bounding box (length, width, height) \[m\].
fn bounding_box(spec: &VehicleSpec) -> (f64, f64, f64) {
    let h = &spec.hull;
    let (w, ht) = h.open_frame.unwrap_or((h.diameter, h.diameter));
    (h.length, w.max(h.diameter), ht.max(h.diameter))
}

/// The hull's own dimensions: a length in range, a diameter no larger than it (an
/// open frame's box may be wider), the origin on the hull.
pub fn check_hull(spec: &VehicleSpec) -> Result<(), SpecError> {
    let h = &spec.hull;
    let (lo, hi) = HULL_LENGTH_RANGE;
    if !(lo..=hi).contains(&h.length) {
        return bad(
            "hull.length",
            format!("{:?} m: a hull is {lo} to {hi} m long", h.length),
        );
    }
    if h.open_frame.is_none() && h.diameter > h.length {
        return bad(
            "hull.diameter",
            format!(
                "{:?} m is larger than the length {:?} m (a hull is at least as long as it is wide)",
                h.diameter, h.length
            ),
        );
    }
    if let Some(x) = h.origin_from_nose
        && !(x.is_finite() && (0.0..=h.length).contains(&x))
    {
        return bad(
            "hull.origin_from_nose",
            format!(
                "{x:?} m: the origin must lie on the hull (0 to {:?} m)",
                h.length
            ),
        );
    }
    Ok(())
}

/// Mass, displaced volume, centres and radii of gyration fit the hull's bounding box.
pub fn check_mass_properties(spec: &VehicleSpec, rho_ref: f64) -> Result<(), SpecError> {
    let (l, w, h) = bounding_box(spec);
    let (volume, reach) = (l * w * h, (l * l + w * w + h * h).sqrt());
    let rb = &spec.rigid_body;
    let (lo, hi) = BOX_DENSITY_RANGE;
    let density = rb.mass / volume;
    if !(lo..=hi).contains(&density) {
        return bad(
            "rigid_body.mass",
            format!(
                "{:?} kg in a hull box of {volume:.4e} m³ is {density:.3e} kg/m³; a vehicle's mean density over its box is {lo} to {hi} kg/m³",
                rb.mass
            ),
        );
    }
    let displaced = spec.buoyancy.force / (rho_ref * STANDARD_GRAVITY);
    if displaced > volume {
        return bad(
            "buoyancy.force",
            format!(
                "{:?} N displaces {displaced:.4e} m³ of water, more than the hull's box of {volume:.4e} m³ holds",
                spec.buoyancy.force
            ),
        );
    }
    for (field, r) in [
        ("rigid_body.r_g", rb.r_g),
        ("buoyancy.r_b", spec.buoyancy.r_b),
    ] {
        let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if d > reach {
            return bad(
                field,
                format!("{d:?} m from the origin: outside the hull's box (diagonal {reach} m)"),
            );
        }
    }
    for (i, &inertia) in rb.inertia.iter().enumerate() {
        let gyration = (inertia / rb.mass).sqrt();
        if gyration > reach {
            return bad(
                &format!("rigid_body.inertia[{i}]"),
                format!(
                    "{inertia:?} kg·m²: a radius of gyration of {gyration:.4e} m, larger than the hull's box (diagonal {reach} m)"
                ),
            );
        }
    }
    Ok(())
}

/// The principal moments of the inertia about the CG obey the triangle inequality
/// (I₁ + I₂ ≥ I₃ for any mass distribution).
pub fn check_triangle_inequality(inertia_cg: &Matrix3<f64>) -> Result<(), SpecError> {
    let e = inertia_cg.symmetric_eigenvalues();
    let (sum, max) = (e.sum(), e.max());
    if max > sum - max + 1e-9 * max.abs() {
        return bad(
            "rigid_body.inertia",
            format!(
                "principal moments about the CG ({:.6}, {:.6}, {:.6}) kg·m² violate the triangle inequality (the largest must not exceed the sum of the other two)",
                e[0], e[1], e[2]
            ),
        );
    }
    Ok(())
}

/// A file that says `neutral: true` has B = W = m g₀ to [`NEUTRAL_TOLERANCE`].
pub fn check_neutral(spec: &VehicleSpec) -> Result<(), SpecError> {
    if !spec.buoyancy.neutral {
        return Ok(());
    }
    let (b, w) = (spec.buoyancy.force, spec.rigid_body.mass * STANDARD_GRAVITY);
    if (b - w).abs() > NEUTRAL_TOLERANCE * w {
        return bad(
            "buoyancy.force",
            format!(
                "{b:?} N, but the file says `neutral: true` and W = m g₀ = {w:?} N (|B − W| = {:.3e} N); write force: {w:?}",
                (b - w).abs()
            ),
        );
    }
    Ok(())
}

/// A water density \[kg/m³\] in [`WATER_DENSITY_RANGE`].
pub fn check_water_density(field: &str, rho: f64) -> Result<(), SpecError> {
    let (lo, hi) = WATER_DENSITY_RANGE;
    if !(lo..=hi).contains(&rho) {
        return bad(
            field,
            format!("{rho:?} kg/m³: the model's water is {lo} to {hi} kg/m³"),
        );
    }
    Ok(())
}
