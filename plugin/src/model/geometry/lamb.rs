//! Lamb's (1932, §373) exact added-mass factors of a prolate spheroid in potential flow.

/// `(k1, k2, k′)` of a prolate spheroid of semi-axes a ≥ b with `b_over_a` = b/a ∈ (0, 1]:
/// axial, transverse and rotational added mass as fractions of the displaced fluid's mass and
/// transverse moment of inertia. With e = √(1 − b²/a²):
/// α0 = 2(1 − e²)/e³ (½ ln((1+e)/(1−e)) − e), β0 = 1/e² − (1 − e²)/(2e³) ln((1+e)/(1−e)),
/// k1 = α0/(2 − α0), k2 = β0/(2 − β0),
/// k′ = e⁴(β0 − α0) / [(2 − e²)(2e² − (2 − e²)(β0 − α0))].
/// A sphere (b/a = 1) gives k1 = k2 = ½, k′ = 0. Blevins' (1979) axial coefficient α for an
/// ellipsoid of length ratio l/d (Prestero Table 4.1) is this k1 at b/a = d/l.
pub fn lamb_factors(b_over_a: f64) -> (f64, f64, f64) {
    let e2 = 1.0 - b_over_a * b_over_a;
    if e2 < 1e-6 {
        // series about the sphere: k1 = k2 = ½ − (3/70)·e² … ≈ ½
        return (0.5, 0.5, 0.0);
    }
    let e = e2.sqrt();
    let ln = ((1.0 + e) / (1.0 - e)).ln();
    let a0 = 2.0 * (1.0 - e2) / (e2 * e) * (0.5 * ln - e);
    let b0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e2 * e) * ln;
    let k1 = a0 / (2.0 - a0);
    let k2 = b0 / (2.0 - b0);
    let kp = e2 * e2 * (b0 - a0) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (b0 - a0)));
    (k1, k2, kp)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference page's values at b/a = 0.11875, and Blevins' α (Prestero Table 4.1).
    #[test]
    fn matches_tabulated_values() {
        let (k1, k2, kp) = lamb_factors(0.11875);
        assert!(
            (k1 - 0.02704).abs() < 5e-5 && (k2 - 0.9487).abs() < 5e-4 && (kp - 0.8507).abs() < 5e-4,
            "{k1} {k2} {kp}"
        );
        for (l_over_d, alpha) in [(5.0, 0.05912), (7.0, 0.03585), (10.0, 0.02071)] {
            assert!((lamb_factors(1.0 / l_over_d).0 - alpha).abs() < 1e-5);
        }
        let (s1, s2, _) = lamb_factors(1.0);
        assert!((s1 - 0.5).abs() < 1e-12 && (s2 - 0.5).abs() < 1e-12);
        let (n1, n2, _) = lamb_factors(0.9995);
        assert!(
            (n1 - 0.5).abs() < 1e-3 && (n2 - 0.5).abs() < 1e-3,
            "continuous towards the sphere: {n1} {n2}"
        );
    }
}
