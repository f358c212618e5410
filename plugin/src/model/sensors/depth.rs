//! Pressure depth sensor: the depth of the body origin with white noise and a bias,
//! `z_m = z + b + σ n` \[m\] (the pressure p = p_atm + ρ g z read as depth).

use super::noise::{NoiseSpec, NoisyChannel};

/// A depth sensor with its noise generator.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthSensor {
    channel: NoisyChannel,
}

impl DepthSensor {
    /// A sensor with this noise \[m\] and seed.
    pub fn new(noise: NoiseSpec, seed: u64) -> Self {
        Self {
            channel: NoisyChannel::new(noise, seed),
        }
    }

    /// The measured depth \[m\] for the true depth `z` \[m\].
    pub fn measure(&mut self, z: f64) -> f64 {
        self.channel.measure(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_readings_scatter_around_the_biased_depth() {
        let mut s = DepthSensor::new(
            NoiseSpec {
                std_dev: 0.02,
                bias: -0.1,
            },
            3,
        );
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| s.measure(10.0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(
            (mean - 9.9).abs() < 5.0 * 0.02 / (n as f64).sqrt(),
            "mean {mean}"
        );
        assert!((sd - 0.02).abs() < 0.001, "σ {sd}");
        let mut exact = DepthSensor::new(NoiseSpec::default(), 3);
        assert_eq!(exact.measure(12.5), 12.5);
    }
}
