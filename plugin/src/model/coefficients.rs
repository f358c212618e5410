//! The Prestero (2001) coefficient model of a torpedo-shaped AUV: dimensional SNAME
//! coefficients (`Xuu` = X_u|u|, `Zuuds` = Z_uuδs, …) and the external forces of seed 001
//! eq. 3.8, with the corrections of `../shared/reference/remus100_prestero.md`.
//!
//! The cross terms (`Xwq`, `Yur`, `Muq`, …) already hold the added-mass Coriolis forces and the
//! fin lift, so a vehicle described this way gets neither C_A nor separate fin lift: the
//! [`super::vehicle::Hydrodynamics`] enum makes a vehicle one model or the other.

use nalgebra::{Matrix6, Vector6};
use serde::{Deserialize, Serialize};

use super::actuators::FinDeflections;

macro_rules! coefficient_table {
    ($( $(#[doc = $doc:literal])* $name:ident : $unit:literal ),* $(,)?) => {
        /// Dimensional manoeuvring coefficients (SI), named as in seed 001 Tables 3.1/3.2.
        #[allow(non_snake_case)]
        #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
        #[serde(deny_unknown_fields)]
        pub struct PresteroCoefficients {
            $( $(#[doc = $doc])* pub $name: f64, )*
        }

        impl PresteroCoefficients {
            /// Every coefficient with its name, in table order (for validation and printing).
            pub fn named(&self) -> Vec<(&'static str, f64)> {
                vec![$((stringify!($name), self.$name)),*]
            }

            /// The SI unit of each coefficient, in table order.
            pub fn units() -> Vec<(&'static str, &'static str)> {
                vec![$((stringify!($name), $unit)),*]
            }
        }
    };
}

coefficient_table! {
    /// X_u|u|: axial drag [kg/m]
    Xuu: "kg/m",
    /// X_u̇: axial added mass \[kg\]
    Xud: "kg",
    /// X_wq: added-mass cross term [kg/rad]
    Xwq: "kg/rad",
    /// X_qq: added-mass cross term [kg·m/rad]
    Xqq: "kg·m/rad",
    /// X_vr: added-mass cross term [kg/rad]
    Xvr: "kg/rad",
    /// X_rr: added-mass cross term [kg·m/rad]
    Xrr: "kg·m/rad",
    /// Y_v|v|: crossflow drag [kg/m]
    Yvv: "kg/m",
    /// Y_r|r|: crossflow drag [kg·m/rad²]
    Yrr: "kg·m/rad²",
    /// Y_uv: body lift [kg/m]
    Yuv: "kg/m",
    /// Y_v̇: added mass \[kg\]
    Yvd: "kg",
    /// Y_ṙ: added mass [kg·m/rad]
    Yrd: "kg·m/rad",
    /// Y_ur: added-mass cross term and fin lift [kg/rad]
    Yur: "kg/rad",
    /// Y_wp: added-mass cross term [kg/rad]
    Ywp: "kg/rad",
    /// Y_pq: added-mass cross term [kg·m/rad]
    Ypq: "kg·m/rad",
    /// Y_uuδr: rudder lift [kg/(m·rad)]
    Yuudr: "kg/(m·rad)",
    /// Z_w|w|: crossflow drag [kg/m]
    Zww: "kg/m",
    /// Z_q|q|: crossflow drag [kg·m/rad²]
    Zqq: "kg·m/rad²",
    /// Z_uw: body lift [kg/m]
    Zuw: "kg/m",
    /// Z_ẇ: added mass \[kg\]
    Zwd: "kg",
    /// Z_q̇: added mass [kg·m/rad]
    Zqd: "kg·m/rad",
    /// Z_uq: added-mass cross term and fin lift [kg/rad]
    Zuq: "kg/rad",
    /// Z_vp: added-mass cross term [kg/rad]
    Zvp: "kg/rad",
    /// Z_rp: added-mass cross term [kg/rad]
    Zrp: "kg/rad",
    /// Z_uuδs: stern-plane lift [kg/(m·rad)] (seed Table 3.1 mislabels it Z_uuδr)
    Zuuds: "kg/(m·rad)",
    /// K_p|p|: rolling resistance [kg·m²/rad²]
    Kpp: "kg·m²/rad²",
    /// K_ṗ: roll added mass [kg·m²/rad]
    Kpd: "kg·m²/rad",
    /// M_w|w|: crossflow drag \[kg\]
    Mww: "kg",
    /// M_q|q|: crossflow drag [kg·m²/rad²]
    Mqq: "kg·m²/rad²",
    /// M_uw: body and fin lift and Munk moment \[kg\]
    Muw: "kg",
    /// M_ẇ: added mass [kg·m]
    Mwd: "kg·m",
    /// M_q̇: added mass [kg·m²/rad]
    Mqd: "kg·m²/rad",
    /// M_uq: added-mass cross term and fin lift [kg·m/rad]
    Muq: "kg·m/rad",
    /// M_vp: added-mass cross term [kg·m/rad]
    Mvp: "kg·m/rad",
    /// M_rp: added-mass cross term [kg·m²/rad²]
    Mrp: "kg·m²/rad²",
    /// M_uuδs: stern-plane lift moment [kg/rad]
    Muuds: "kg/rad",
    /// N_v|v|: crossflow drag \[kg\]
    Nvv: "kg",
    /// N_r|r|: crossflow drag [kg·m²/rad²]
    Nrr: "kg·m²/rad²",
    /// N_uv: body and fin lift and Munk moment \[kg\]
    Nuv: "kg",
    /// N_v̇: added mass [kg·m]
    Nvd: "kg·m",
    /// N_ṙ: added mass [kg·m²/rad]
    Nrd: "kg·m²/rad",
    /// N_ur: added-mass cross term and fin lift [kg·m/rad]
    Nur: "kg·m/rad",
    /// N_wp: added-mass cross term [kg·m/rad]
    Nwp: "kg·m/rad",
    /// N_pq: added-mass cross term [kg·m²/rad²]
    Npq: "kg·m²/rad²",
    /// N_uuδr: rudder lift moment [kg/rad]
    Nuudr: "kg/rad",
}

impl PresteroCoefficients {
    /// Added-mass matrix in Fossen's sign convention, `M_A = −[∂τ/∂ν̇]` (seed 001 eq. 5.7,
    /// the hydrodynamic part of each entry).
    pub fn added_mass(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m[(0, 0)] = -self.Xud;
        m[(1, 1)] = -self.Yvd;
        m[(1, 5)] = -self.Yrd;
        m[(2, 2)] = -self.Zwd;
        m[(2, 4)] = -self.Zqd;
        m[(3, 3)] = -self.Kpd;
        m[(4, 2)] = -self.Mwd;
        m[(4, 4)] = -self.Mqd;
        m[(5, 1)] = -self.Nvd;
        m[(5, 5)] = -self.Nrd;
        m
    }

    /// Velocity- and fin-dependent forces of seed 001 eq. 3.8 (without the hydrostatic, the
    /// added-mass ν̇ and the propeller terms, which have their own effects) [N, N·m], from the
    /// velocity relative to the water `nu_r = [u, v, w, p, q, r]`.
    ///
    /// Fin lift uses `u²δ` as Prestero does (his eq. 4.54), so it keeps its sign when backing.
    pub fn tau(&self, nu_r: &Vector6<f64>, deflections: &FinDeflections) -> Vector6<f64> {
        let [u, v, w, p, q, r] = [nu_r[0], nu_r[1], nu_r[2], nu_r[3], nu_r[4], nu_r[5]];
        let (dr, ds) = (deflections.rudder, deflections.stern_plane);
        let uu = u * u;
        // seed 001 eq 3.8, X row; X_rr r² restored (missing from seed Table 3.1)
        let x = self.Xuu * u * u.abs()
            + self.Xwq * w * q
            + self.Xqq * q * q
            + self.Xvr * v * r
            + self.Xrr * r * r;
        // seed 001 eq 3.8, Y row; Y_r|r| and Y_uuδr restored
        let y = self.Yvv * v * v.abs()
            + self.Yrr * r * r.abs()
            + self.Yur * u * r
            + self.Ywp * w * p
            + self.Ypq * p * q
            + self.Yuv * u * v
            + self.Yuudr * uu * dr;
        // seed 001 eq 3.8, Z row
        let z = self.Zww * w * w.abs()
            + self.Zqq * q * q.abs()
            + self.Zuq * u * q
            + self.Zvp * v * p
            + self.Zrp * r * p
            + self.Zuw * u * w
            + self.Zuuds * uu * ds;
        // seed 001 eq 3.8, K row (K_prop is the propeller effect's)
        let k = self.Kpp * p * p.abs();
        // seed 001 eq 3.8, M row
        let m = self.Mww * w * w.abs()
            + self.Mqq * q * q.abs()
            + self.Muq * u * q
            + self.Mvp * v * p
            + self.Mrp * r * p
            + self.Muw * u * w
            + self.Muuds * uu * ds;
        // seed 001 eq 3.8, N row
        let n = self.Nvv * v * v.abs()
            + self.Nrr * r * r.abs()
            + self.Nur * u * r
            + self.Nwp * w * p
            + self.Npq * p * q
            + self.Nuv * u * v
            + self.Nuudr * uu * dr;
        Vector6::new(x, y, z, k, m, n)
    }
}
