//! Inertial measurement unit: a strapdown accelerometer, a gyro with a drifting bias, and the
//! roll and pitch of its attitude filter, at a point `r` \[m\] of the body (FRD).
//!
//! - Accelerometer, the specific force at `r` in body axes \[m/s²\]:
//!   `f = v̇ + ω × v + ω̇ × r + ω × (ω × r) − Rᵀ g_n`, `g_n = (0, 0, g)` (NED), plus bias and
//!   white noise (Fossen 2011 §14.4, eq. 14.92; Farrell 2008 eq. 11.3). At rest and level it reads
//!   `(0, 0, −g)`: the reaction to gravity, along −z (up).
//! - Gyro, the body rates \[rad/s\]: `ω_m = ω + b_k + b₀ + σ n`, with the bias a random walk
//!   `b_{k+1} = b_k + σ_b √Δt n` (angle random walk σ, rate random walk σ_b [rad/s/√s]).
//! - Attitude: roll φ and pitch θ \[rad\] as an AHRS reports them, with white noise and a bias.
//!
//! ν̇ is the acceleration the model applied over the last step (the step that led to the state
//! now measured), so a reading is the mean specific force over that step; in contact with the
//! seabed it is the free body's (the contact force is not in ν̇).

use nalgebra::{UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::noise::{Gaussian, NoiseSpec, NoisyChannel, SplitMix64};
use crate::model::math::{ang, lin};

/// An IMU as a scenario gives it.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ImuSpec {
    /// Where it sits: body axes (FRD) from the body origin \[m\].
    #[serde(default)]
    pub position: [f64; 3],
    /// Accelerometer noise and bias, each axis \[m/s²\].
    #[serde(default)]
    pub accelerometer: NoiseSpec,
    /// Gyro white noise and constant bias, each axis \[rad/s\].
    #[serde(default)]
    pub gyro: NoiseSpec,
    /// Gyro bias random walk σ_b [rad/s/√s] (≥ 0): after T seconds the bias has drifted by
    /// σ_b √T (one σ) on each axis.
    #[serde(default)]
    pub gyro_bias_drift: f64,
    /// Roll and pitch noise and bias \[rad\].
    #[serde(default)]
    pub attitude: NoiseSpec,
}

impl ImuSpec {
    /// Checks the values; the error is (field, message) relative to the spec.
    pub fn validate(&self) -> Result<(), (String, String)> {
        super::check_position(&self.position)?;
        for (name, n) in [
            ("accelerometer", self.accelerometer),
            ("gyro", self.gyro),
            ("attitude", self.attitude),
        ] {
            n.validate().map_err(|(f, m)| (format!("{name}.{f}"), m))?;
        }
        let d = self.gyro_bias_drift;
        if !(d.is_finite() && d >= 0.0) {
            return Err((
                "gyro_bias_drift".into(),
                format!("{d}: a bias random walk must be finite and ≥ 0 rad/s/√s"),
            ));
        }
        Ok(())
    }
}

/// One IMU reading.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ImuReading {
    /// Specific force at the IMU, body axes \[m/s²\].
    pub accel: Vector3<f64>,
    /// Body rates (p, q, r) \[rad/s\].
    pub gyro: Vector3<f64>,
    /// Roll φ \[rad\].
    pub roll: f64,
    /// Pitch θ \[rad\].
    pub pitch: f64,
}

/// What an IMU measures from: the body's attitude and motion.
#[derive(Clone, Copy, Debug)]
pub struct Motion<'a> {
    /// Body-to-earth (FRD → NED) rotation.
    pub attitude: &'a UnitQuaternion<f64>,
    /// ν at the body origin [m/s, rad/s].
    pub nu: &'a Vector6<f64>,
    /// ν̇ over the last step [m/s², rad/s²].
    pub nu_dot: &'a Vector6<f64>,
    /// Gravitational acceleration g \[m/s²\].
    pub gravity: f64,
}

/// An IMU with its noise generators.
#[derive(Clone, Debug, PartialEq)]
pub struct Imu {
    /// The spec.
    pub spec: ImuSpec,
    accel: [NoisyChannel; 3],
    gyro: [NoisyChannel; 3],
    attitude: [NoisyChannel; 2],
    drift: Gaussian,
    /// The gyro's drifted bias b_k \[rad/s\] (on top of the constant one).
    pub drifted_bias: Vector3<f64>,
}

impl Imu {
    /// An IMU whose nine channels and drift draw from independent streams of `seed`.
    pub fn new(spec: ImuSpec, seed: u64) -> Self {
        let mut seeds = SplitMix64::new(seed);
        let mut channel = |n: NoiseSpec| NoisyChannel::new(n, seeds.next_u64());
        Self {
            accel: [(); 3].map(|_| channel(spec.accelerometer)),
            gyro: [(); 3].map(|_| channel(spec.gyro)),
            attitude: [(); 2].map(|_| channel(spec.attitude)),
            drift: Gaussian::new(seeds.next_u64()),
            drifted_bias: Vector3::zeros(),
            spec,
        }
    }

    /// The specific force at the IMU without noise [m/s², body axes] (see the module docs).
    pub fn specific_force(&self, m: &Motion) -> Vector3<f64> {
        let r = Vector3::from(self.spec.position);
        let (v, w) = (lin(m.nu), ang(m.nu));
        let (v_dot, w_dot) = (lin(m.nu_dot), ang(m.nu_dot));
        // Fossen 2011 eq. 14.92: the inertial acceleration of the point r in body axes
        let a = v_dot + w.cross(&v) + w_dot.cross(&r) + w.cross(&w.cross(&r));
        let g_body = m
            .attitude
            .inverse_transform_vector(&Vector3::new(0.0, 0.0, m.gravity));
        a - g_body
    }

    /// One reading, after a step of `dt` \[s\] (the gyro bias drifts over it).
    pub fn measure(&mut self, m: &Motion, dt: f64) -> ImuReading {
        let sigma = self.spec.gyro_bias_drift * dt.max(0.0).sqrt();
        if sigma > 0.0 {
            for b in self.drifted_bias.iter_mut() {
                *b += sigma * self.drift.sample();
            }
        }
        let f = self.specific_force(m);
        let w = ang(m.nu);
        let (roll, pitch, _) = m.attitude.euler_angles();
        ImuReading {
            accel: Vector3::from_fn(|i, _| self.accel[i].measure(f[i])),
            gyro: Vector3::from_fn(|i, _| self.gyro[i].measure(w[i] + self.drifted_bias[i])),
            roll: self.attitude[0].measure(roll),
            pitch: self.attitude[1].measure(pitch),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_rest(attitude: &UnitQuaternion<f64>) -> Motion<'_> {
        const ZERO: Vector6<f64> = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        Motion {
            attitude,
            nu: &ZERO,
            nu_dot: &ZERO,
            gravity: 9.81,
        }
    }

    #[test]
    fn at_rest_the_accelerometer_reads_the_reaction_to_gravity() {
        let imu = Imu::new(ImuSpec::default(), 1);
        let level = UnitQuaternion::identity();
        let f = imu.specific_force(&at_rest(&level));
        assert!((f - Vector3::new(0.0, 0.0, -9.81)).norm() < 1e-12, "{f}");
        // pitched nose-up by θ: gravity has a body-x component −g sin θ, so f_x = +g sin θ
        let theta = 0.3_f64;
        let pitched = UnitQuaternion::from_euler_angles(0.0, theta, 0.0);
        let f = imu.specific_force(&at_rest(&pitched));
        let want = Vector3::new(9.81 * theta.sin(), 0.0, -9.81 * theta.cos());
        assert!((f - want).norm() < 1e-12, "{f} vs {want}");
    }

    /// In a steady level turn (u, r constant) the centripetal acceleration u r points to the
    /// centre (starboard for r > 0); an IMU a distance x ahead of the origin also feels the
    /// ω × (ω × r) term (−r² x, 0, 0), towards the turn's axis through the origin.
    #[test]
    fn in_a_steady_turn_it_reads_the_centripetal_and_lever_arm_terms() {
        let (u, r, x) = (1.5, 0.2, 0.4);
        let spec = ImuSpec {
            position: [x, 0.0, 0.0],
            ..ImuSpec::default()
        };
        let imu = Imu::new(spec, 2);
        let level = UnitQuaternion::identity();
        let nu = Vector6::new(u, 0.0, 0.0, 0.0, 0.0, r);
        let zero = Vector6::zeros();
        let m = Motion {
            attitude: &level,
            nu: &nu,
            nu_dot: &zero,
            gravity: 9.81,
        };
        let f = imu.specific_force(&m);
        let want = Vector3::new(-r * r * x, u * r, -9.81);
        assert!((f - want).norm() < 1e-12, "{f} vs {want}");
    }

    /// The specific force is the inertial acceleration of the IMU's point, less gravity: with
    /// ω̇ ≠ 0 and ω not along v it matches a central difference of that point's velocity in
    /// earth axes, R (v + ω × r), taken back to body axes (the ω̇ × r lever arm included).
    #[test]
    fn the_specific_force_is_the_acceleration_of_the_imu_point() {
        let r = Vector3::new(0.4, -0.1, 0.2);
        let spec = ImuSpec {
            position: r.into(),
            ..ImuSpec::default()
        };
        let imu = Imu::new(spec, 3);
        let nu0 = Vector6::new(1.2, 0.1, -0.05, 0.2, -0.3, 0.25);
        let nu_dot = Vector6::new(0.3, -0.2, 0.1, 0.5, 0.4, -0.6);
        let nu_at = |s: f64| nu0 + nu_dot * s;
        let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        // the attitude s away, turned at the rate halfway there (second order in s)
        let q_at = |s: f64| q0 * UnitQuaternion::from_scaled_axis(ang(&nu_at(0.5 * s)) * s);
        let velocity = |s: f64| {
            let nu = nu_at(s);
            q_at(s) * (lin(&nu) + ang(&nu).cross(&r))
        };
        let h = 1e-4;
        let fd = q0.inverse_transform_vector(&((velocity(h) - velocity(-h)) / (2.0 * h)));
        let m = Motion {
            attitude: &q0,
            nu: &nu0,
            nu_dot: &nu_dot,
            gravity: 0.0,
        };
        let f = imu.specific_force(&m);
        assert!((f - fd).norm() < 1e-6, "{f} against the difference {fd}");
        // the lever arm is a sizeable part of it
        assert!(ang(&nu_dot).cross(&r).norm() > 0.1);
    }

    /// The drifted bias is a random walk: after T its spread over many IMUs is σ_b √T, and its
    /// mean stays near zero (standard errors for 400 walks: σ/√400 and σ/√800).
    #[test]
    fn the_gyro_bias_drifts_as_a_random_walk() {
        let (sigma_b, dt, steps) = (0.002, 0.01, 2_000);
        let spec = ImuSpec {
            gyro_bias_drift: sigma_b,
            ..ImuSpec::default()
        };
        let level = UnitQuaternion::identity();
        let finals: Vec<f64> = (0..400)
            .map(|seed| {
                let mut imu = Imu::new(spec, seed);
                for _ in 0..steps {
                    imu.measure(&at_rest(&level), dt);
                }
                imu.drifted_bias[2]
            })
            .collect();
        let n = finals.len() as f64;
        let expected = sigma_b * (steps as f64 * dt).sqrt();
        let mean = finals.iter().sum::<f64>() / n;
        let sd = (finals.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(mean.abs() < 4.0 * expected / n.sqrt(), "mean {mean}");
        assert!(
            (sd / expected - 1.0).abs() < 4.0 / (2.0 * n).sqrt(),
            "σ {sd} vs {expected}"
        );
    }

    #[test]
    fn readings_add_bias_and_repeat_with_the_seed() {
        let spec = ImuSpec {
            gyro: NoiseSpec {
                std_dev: 0.001,
                bias: 0.01,
            },
            attitude: NoiseSpec {
                std_dev: 0.0,
                bias: -0.02,
            },
            ..ImuSpec::default()
        };
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 1.0);
        let (mut a, mut b) = (Imu::new(spec, 9), Imu::new(spec, 9));
        let ra: Vec<ImuReading> = (0..50).map(|_| a.measure(&at_rest(&q), 0.01)).collect();
        let rb: Vec<ImuReading> = (0..50).map(|_| b.measure(&at_rest(&q), 0.01)).collect();
        assert_eq!(ra, rb);
        assert!((ra[0].roll - 0.08).abs() < 1e-12 && (ra[0].pitch + 0.22).abs() < 1e-12);
        let mean_p = ra.iter().map(|r| r.gyro[0]).sum::<f64>() / 50.0;
        assert!((mean_p - 0.01).abs() < 0.001, "gyro mean {mean_p}");
        let bad = ImuSpec {
            gyro_bias_drift: -1.0,
            ..ImuSpec::default()
        };
        assert_eq!(bad.validate().expect_err("refused").0, "gyro_bias_drift");
    }
}
