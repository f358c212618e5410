//! GPS: the horizontal position (north, east) \[m\] of the body origin (the receiver corrects for
//! its antenna's lever arm), with white noise and a bias on each axis, only while the antenna is
//! above the free surface. Underwater there is no fix: radio does not reach through water.

use nalgebra::{UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::noise::{NoiseSpec, NoisyChannel, SplitMix64};

/// A GPS receiver as a scenario gives it.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct GpsSpec {
    /// The antenna: body axes (FRD) from the body origin \[m\] (a mast: negative z).
    #[serde(default)]
    pub antenna: [f64; 3],
    /// Position noise and bias, each horizontal axis \[m\].
    #[serde(default)]
    pub noise: NoiseSpec,
}

impl GpsSpec {
    /// Checks the values; the error is (field, message) relative to the spec.
    pub fn validate(&self) -> Result<(), (String, String)> {
        super::check_position(&self.antenna).map_err(|(_, m)| ("antenna".to_string(), m))?;
        self.noise
            .validate()
            .map_err(|(f, m)| (format!("noise.{f}"), m))
    }
}

/// A GPS receiver with its noise generators.
#[derive(Clone, Debug, PartialEq)]
pub struct Gps {
    /// The spec.
    pub spec: GpsSpec,
    channels: [NoisyChannel; 2],
}

impl Gps {
    /// A receiver whose two axes draw from independent streams of `seed`.
    pub fn new(spec: GpsSpec, seed: u64) -> Self {
        let mut seeds = SplitMix64::new(seed);
        Self {
            channels: [(); 2].map(|_| NoisyChannel::new(spec.noise, seeds.next_u64())),
            spec,
        }
    }

    /// Depth of the antenna \[m\] for the body origin at η with this attitude.
    pub fn antenna_depth(&self, eta: &Vector6<f64>, attitude: &UnitQuaternion<f64>) -> f64 {
        eta[2] + attitude.transform_vector(&Vector3::from(self.spec.antenna))[2]
    }

    /// The fix (north, east) \[m\], or `None` with the antenna at or below the `surface` depth.
    pub fn measure(
        &mut self,
        eta: &Vector6<f64>,
        attitude: &UnitQuaternion<f64>,
        surface: f64,
    ) -> Option<[f64; 2]> {
        if self.antenna_depth(eta, attitude) >= surface {
            return None;
        }
        Some([
            self.channels[0].measure(eta[0]),
            self.channels[1].measure(eta[1]),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fix_only_with_the_antenna_out_of_the_water() {
        let spec = GpsSpec {
            antenna: [0.0, 0.0, -0.3],
            noise: NoiseSpec {
                std_dev: 0.0,
                bias: 1.0,
            },
        };
        let mut gps = Gps::new(spec, 4);
        let level = UnitQuaternion::identity();
        let at = |z: f64| Vector6::new(100.0, -20.0, z, 0.0, 0.0, 0.0);
        // origin 0.2 m down, mast 0.3 m: antenna 0.1 m up
        assert_eq!(gps.measure(&at(0.2), &level, 0.0), Some([101.0, -19.0]));
        assert_eq!(gps.measure(&at(0.35), &level, 0.0), None);
        // rolled on its side, the mast is horizontal: no fix at 0.2 m
        let rolled = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((gps.antenna_depth(&at(0.2), &rolled) - 0.2).abs() < 1e-12);
        assert_eq!(gps.measure(&at(0.2), &rolled, 0.0), None);
    }

    #[test]
    fn noise_scatters_the_fix_with_its_sigma() {
        let spec = GpsSpec {
            antenna: [0.0; 3],
            noise: NoiseSpec {
                std_dev: 2.0,
                bias: 0.0,
            },
        };
        let mut gps = Gps::new(spec, 11);
        let eta = Vector6::new(0.0, 0.0, -1.0, 0.0, 0.0, 0.0);
        let level = UnitQuaternion::identity();
        let xs: Vec<f64> = (0..10_000)
            .map(|_| gps.measure(&eta, &level, 0.0).expect("a fix")[1])
            .collect();
        let sd = (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt();
        // standard error of σ from 10 000 samples: σ/√20 000 ≈ 0.014
        assert!((sd - 2.0).abs() < 0.06, "σ {sd}");
    }
}
