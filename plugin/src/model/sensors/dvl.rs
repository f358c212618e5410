//! Doppler velocity log: the velocity over ground at the DVL's point `r` \[m\] of the body, in
//! body axes, `v_m = v + ω × r + b + σ n` \[m/s\], while it has bottom lock — the seabed within its
//! maximum altitude along the body's down axis. The altitude comes from a ray cast in the
//! physics world (Bevy side: [`crate::plugins::sensors`]); without lock there is no reading.

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::noise::{NoiseSpec, NoisyChannel, SplitMix64};
use crate::model::math::{ang, lin};

/// A DVL as a scenario gives it.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DvlSpec {
    /// Where it sits: body axes (FRD) from the body origin \[m\].
    #[serde(default)]
    pub position: [f64; 3],
    /// Velocity noise and bias, each axis \[m/s\].
    #[serde(default)]
    pub noise: NoiseSpec,
    /// Largest range to the seabed at which it locks on, along the body's down axis \[m\] (> 0).
    pub max_altitude: f64,
}

impl DvlSpec {
    /// Checks the values; the error is (field, message) relative to the spec.
    pub fn validate(&self) -> Result<(), (String, String)> {
        super::check_position(&self.position)?;
        self.noise
            .validate()
            .map_err(|(f, m)| (format!("noise.{f}"), m))?;
        let h = self.max_altitude;
        if !(h.is_finite() && h > 0.0) {
            return Err((
                "max_altitude".into(),
                format!("{h}: a DVL's range must be finite and > 0 m"),
            ));
        }
        Ok(())
    }
}

/// One DVL reading with bottom lock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DvlReading {
    /// Velocity over ground at the DVL, body axes \[m/s\].
    pub velocity: Vector3<f64>,
    /// Range to the seabed along the body's down axis \[m\].
    pub altitude: f64,
}

/// A DVL with its noise generators.
#[derive(Clone, Debug, PartialEq)]
pub struct Dvl {
    /// The spec.
    pub spec: DvlSpec,
    channels: [NoisyChannel; 3],
}

impl Dvl {
    /// A DVL whose three axes draw from independent streams of `seed`.
    pub fn new(spec: DvlSpec, seed: u64) -> Self {
        let mut seeds = SplitMix64::new(seed);
        Self {
            channels: [(); 3].map(|_| NoisyChannel::new(spec.noise, seeds.next_u64())),
            spec,
        }
    }

    /// The reading for ν (over ground, at the body origin) with the seabed `altitude` \[m\] away
    /// along the down axis (`None`: nothing within reach): `None` without bottom lock.
    pub fn measure(&mut self, nu: &Vector6<f64>, altitude: Option<f64>) -> Option<DvlReading> {
        let altitude = altitude.filter(|h| *h <= self.spec.max_altitude)?;
        let r = Vector3::from(self.spec.position);
        let v = lin(nu) + ang(nu).cross(&r);
        Some(DvlReading {
            velocity: Vector3::from_fn(|i, _| self.channels[i].measure(v[i])),
            altitude,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> DvlSpec {
        DvlSpec {
            position: [0.2, 0.0, 0.1],
            noise: NoiseSpec::default(),
            max_altitude: 30.0,
        }
    }

    #[test]
    fn it_reads_the_velocity_at_its_point_only_with_bottom_lock() {
        let mut dvl = Dvl::new(spec(), 1);
        let nu = Vector6::new(1.5, 0.0, 0.1, 0.0, 0.0, 0.3);
        let r = dvl.measure(&nu, Some(12.0)).expect("lock at 12 m");
        // ω × r = (0, 0, 0.3) × (0.2, 0, 0.1) = (0, 0.06, 0)
        assert!((r.velocity - Vector3::new(1.5, 0.06, 0.1)).norm() < 1e-12);
        assert_eq!(r.altitude, 12.0);
        assert_eq!(dvl.measure(&nu, Some(30.5)), None);
        assert_eq!(dvl.measure(&nu, None), None);
    }

    #[test]
    fn a_range_that_is_not_positive_is_refused() {
        let bad = DvlSpec {
            max_altitude: 0.0,
            ..spec()
        };
        assert_eq!(bad.validate().expect_err("refused").0, "max_altitude");
        let far = DvlSpec {
            position: [f64::NAN, 0.0, 0.0],
            ..spec()
        };
        assert_eq!(far.validate().expect_err("refused").0, "position");
    }
}
