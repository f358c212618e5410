//! Kernels of the 6-DOF model, named as in Fossen's PythonVehicleSimulator (`gnc.py`):
//! `smtrx` (cross-product matrix), `m2c` (Coriolis–centripetal matrix from a mass matrix),
//! `rzyx` (ZYX Euler rotation) and `tzyx` (Euler-angle rates).

use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3, Vector6};

/// Skew-symmetric cross-product matrix: `smtrx(a) * b == a × b` (Fossen 2011 eq. 2.10).
pub fn smtrx(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The upper-left, upper-right, lower-left and lower-right 3×3 blocks of a 6×6 matrix.
pub fn blocks(m: &Matrix6<f64>) -> [Matrix3<f64>; 4] {
    [
        m.fixed_view::<3, 3>(0, 0).into_owned(),
        m.fixed_view::<3, 3>(0, 3).into_owned(),
        m.fixed_view::<3, 3>(3, 0).into_owned(),
        m.fixed_view::<3, 3>(3, 3).into_owned(),
    ]
}

/// A 6×6 matrix from its four 3×3 blocks `[[a, b], [c, d]]`.
pub fn from_blocks(
    a: &Matrix3<f64>,
    b: &Matrix3<f64>,
    c: &Matrix3<f64>,
    d: &Matrix3<f64>,
) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

/// Linear part `[u, v, w]` of a generalized vector.
pub fn lin(nu: &Vector6<f64>) -> Vector3<f64> {
    nu.fixed_rows::<3>(0).into_owned()
}

/// Angular part `[p, q, r]` of a generalized vector.
pub fn ang(nu: &Vector6<f64>) -> Vector3<f64> {
    nu.fixed_rows::<3>(3).into_owned()
}

/// A generalized vector from its linear and angular parts.
pub fn stack(linear: &Vector3<f64>, angular: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
    )
}

/// Coriolis–centripetal matrix of a (symmetrized) 6×6 mass matrix, Fossen (2011) Theorem 3.2 /
/// eq. 6.43, `m2c` in PythonVehicleSimulator:
///
/// `C(ν) = [[0, −S(M11 ν1 + M12 ν2)], [−S(M11 ν1 + M12 ν2), −S(M21 ν1 + M22 ν2)]]`.
///
/// `C(ν)` is skew-symmetric for every ν, so `νᵀ C(ν) ν = 0`: it does no work.
pub fn m2c(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let sym = 0.5 * (m + m.transpose());
    let [m11, m12, m21, m22] = blocks(&sym);
    let (nu1, nu2) = (lin(nu), ang(nu));
    let s1 = smtrx(&(m11 * nu1 + m12 * nu2));
    let s2 = smtrx(&(m21 * nu1 + m22 * nu2));
    from_blocks(&Matrix3::zeros(), &(-s1), &(-s1), &(-s2))
}

/// `C(ν) ν` of [`m2c`] without building `C(ν)`: the same products summed in the same order as
/// the matrix–vector product `m2c(m, ν) * ν` (nalgebra's: each row from its first column on),
/// so the same bits, signed zeros and non-finite values included (tested against it), at a
/// fraction of the cost. `m` is symmetrized only where it is not symmetric already: the
/// symmetrization of a symmetric matrix gives it back to the bit, for entries below
/// `f64::MAX / 2` (beyond, `m + mᵀ` would overflow; no vehicle comes near).
pub fn m2c_times(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    if is_symmetric(m) {
        symmetric_m2c_times(m, nu)
    } else {
        symmetric_m2c_times(&(0.5 * (m + m.transpose())), nu)
    }
}

/// Whether each entry of `m` has the bits of its mirror across the diagonal (+0 and −0 are not
/// the same here: symmetrizing them would give +0 to both).
pub fn is_symmetric(m: &Matrix6<f64>) -> bool {
    // the 15 entries above the diagonal against those below (the columns as stored)
    let c = &m.data.0;
    (0..6).all(|i| (i + 1..6).all(|j| c[i][j].to_bits() == c[j][i].to_bits()))
}

/// [`m2c_times`] of a matrix that is symmetric already ([`is_symmetric`]; the rigid body's
/// M_RB is by construction): the same bits, without looking.
pub fn symmetric_m2c_times(sym: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let (nu1, nu2) = (lin(nu), ang(nu));
    let a = sym.fixed_view::<3, 3>(0, 0) * nu1 + sym.fixed_view::<3, 3>(0, 3) * nu2;
    let b = sym.fixed_view::<3, 3>(3, 0) * nu1 + sym.fixed_view::<3, 3>(3, 3) * nu2;
    let [x0, x1, x2, x3, x4, x5] = [nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]];
    // one row of C(ν) times ν: its columns in order, each product added to the sum so far;
    // the rows [0, −S(a)] and [−S(a), −S(b)], −S(v) as `-smtrx(v)` holds it (−0 on the
    // diagonal)
    let row = |c: [f64; 6]| {
        let mut y = c[0] * x0;
        y += c[1] * x1;
        y += c[2] * x2;
        y += c[3] * x3;
        y += c[4] * x4;
        y + c[5] * x5
    };
    Vector6::new(
        row([0.0, 0.0, 0.0, -0.0, a.z, -a.y]),
        row([0.0, 0.0, 0.0, -a.z, -0.0, a.x]),
        row([0.0, 0.0, 0.0, a.y, -a.x, -0.0]),
        row([-0.0, a.z, -a.y, -0.0, b.z, -b.y]),
        row([-a.z, -0.0, a.x, -b.z, -0.0, b.x]),
        row([a.y, -a.x, -0.0, b.y, -b.x, -0.0]),
    )
}

/// Body-to-earth rotation from ZYX Euler angles (roll φ, pitch θ, yaw ψ) \[rad\]:
/// `R = Rz(ψ) Ry(θ) Rx(φ)` (Fossen 2011 eq. 2.18; seed 001 eq. 3.3 with its typos corrected:
/// `R(3,2) = cos θ sin φ`, `R(1,3) = sin ψ sin φ + cos ψ cos φ sin θ`).
pub fn rzyx(phi: f64, theta: f64, psi: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(phi, theta, psi))
}

/// ZYX Euler angles `(φ, θ, ψ)` \[rad\] of a body-to-earth rotation (inverse of [`rzyx`]).
pub fn euler_zyx(q: &UnitQuaternion<f64>) -> (f64, f64, f64) {
    q.euler_angles()
}

/// Euler-angle rate transform `[φ̇, θ̇, ψ̇] = T(Θ) [p, q, r]` (Fossen 2011 eq. 2.29; seed 001
/// eq. 3.4b). Singular at θ = ±90°; used for read-outs only, never for integration (the pose
/// is integrated as a quaternion).
pub fn tzyx(phi: f64, theta: f64) -> Matrix3<f64> {
    let (sphi, cphi) = phi.sin_cos();
    let (cth, tth) = (theta.cos(), theta.tan());
    Matrix3::new(
        1.0,
        sphi * tth,
        cphi * tth,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi / cth,
        cphi / cth,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smtrx_is_the_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 4.0, -1.0);
        assert!((smtrx(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn rzyx_matches_the_seed_matrix_with_corrections() {
        let (phi, theta, psi) = (0.3, -0.4, 1.2);
        let r = rzyx(phi, theta, psi).to_rotation_matrix();
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = f64::sin_cos(theta);
        let (sp, cp) = psi.sin_cos();
        // seed 001 eq 3.3, corrected as in ../shared/reference/remus100_prestero.md
        let expected = Matrix3::new(
            cp * ct,
            -sp * cf + cp * st * sf,
            sp * sf + cp * cf * st,
            sp * ct,
            cp * cf + sp * st * sf,
            -cp * sf + sp * st * cf,
            -st,
            ct * sf,
            ct * cf,
        );
        assert!((r.matrix() - expected).norm() < 1e-12);
        let (a, b, c) = euler_zyx(&rzyx(phi, theta, psi));
        assert!((a - phi).abs() < 1e-12 && (b - theta).abs() < 1e-12 && (c - psi).abs() < 1e-12);
    }

    /// `m2c_times` gives `m2c(m, ν) * ν` to the bit: random symmetric and asymmetric matrices
    /// and velocities, with exact zeros of both signs, and infinities and NaN among them.
    #[test]
    fn m2c_times_is_the_matrix_product_to_the_bit() {
        let mut rng = crate::model::sensors::SplitMix64::new(3);
        let special = [0.0, -0.0, 1.0, -2.5, f64::INFINITY, f64::NAN, 1e-310, 1e300];
        let mut pick = |k: u64| -> f64 {
            let u = rng.uniform();
            if k.is_multiple_of(7) {
                special[(u * special.len() as f64) as usize % special.len()]
            } else {
                (u - 0.5) * 10f64.powi((k % 5) as i32)
            }
        };
        for case in 0..4000u64 {
            let mut m = Matrix6::from_fn(|i, j| pick(case + (i * 6 + j) as u64 * 3));
            if case % 2 == 0 {
                m = 0.5 * (m + m.transpose());
            }
            let mut nu = Vector6::from_fn(|i, _| pick(case * 11 + i as u64));
            if case % 5 == 1 {
                // at rest, its zeros signed at random: each row of C(ν)ν sums signed zeros
                nu = nu.map(|x| if x > 0.0 { 0.0 } else { -0.0 });
            }
            let (fast, slow) = (m2c_times(&m, &nu), m2c(&m, &nu) * nu);
            for (f, s) in fast.iter().zip(slow.iter()) {
                let same = f.to_bits() == s.to_bits() || (f.is_nan() && s.is_nan());
                assert!(same, "case {case}: {fast} against {slow}");
            }
        }
    }

    #[test]
    fn m2c_is_skew_symmetric() {
        let mut m =
            Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 + if i == j { 10.0 } else { 0.0 });
        m = 0.5 * (m + m.transpose());
        let nu = Vector6::new(1.0, -0.3, 0.2, 0.1, -0.5, 0.7);
        let c = m2c(&m, &nu);
        assert!((c + c.transpose()).norm() < 1e-12);
    }
}
