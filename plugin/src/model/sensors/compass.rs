//! Compass: the heading ψ with white noise and a bias, wrapped to (−π, π],
//! `ψ_m = wrap(ψ + b + σ n)` \[rad\].

use super::noise::{NoiseSpec, NoisyChannel};
use crate::model::control::wrap_angle;

/// A compass with its noise generator.
#[derive(Clone, Debug, PartialEq)]
pub struct Compass {
    channel: NoisyChannel,
}

impl Compass {
    /// A compass with this noise \[rad\] and seed.
    pub fn new(noise: NoiseSpec, seed: u64) -> Self {
        Self {
            channel: NoisyChannel::new(noise, seed),
        }
    }

    /// The measured heading \[rad\] for the true heading `psi` \[rad\].
    pub fn measure(&mut self, psi: f64) -> f64 {
        wrap_angle(self.channel.measure(psi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn compass_readings_wrap_across_south() {
        let mut c = Compass::new(
            NoiseSpec {
                std_dev: 0.01,
                bias: 0.0,
            },
            5,
        );
        let xs: Vec<f64> = (0..1000).map(|_| c.measure(PI - 0.001)).collect();
        assert!(xs.iter().all(|x| (-PI..=PI).contains(x)));
        // some readings are past south (negative), all within a few σ of it the short way
        assert!(xs.iter().any(|x| *x < 0.0));
        assert!(xs.iter().all(|x| wrap_angle(x - PI).abs() < 0.06));
    }
}
