//! Seeded measurement noise: a SplitMix64 generator (Steele, Lea & Flood 2014) and Gaussian
//! samples from it by the Box–Muller transform, so that a run with the same seed gives the same
//! bits on every machine (no platform RNG, no thread-local state).

use serde::{Deserialize, Serialize};

/// A sensor's noise and bias, as the scenario gives them.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviation of the white Gaussian noise [the sensor's unit] (≥ 0).
    #[serde(default)]
    pub std_dev: f64,
    /// Constant bias [the sensor's unit].
    #[serde(default)]
    pub bias: f64,
}

impl NoiseSpec {
    /// Checks the values; the error is (field, message) relative to the spec.
    pub fn validate(&self) -> Result<(), (String, String)> {
        if !(self.std_dev.is_finite() && self.std_dev >= 0.0) {
            return Err((
                "std_dev".into(),
                format!(
                    "{}: a noise's standard deviation must be finite and ≥ 0",
                    self.std_dev
                ),
            ));
        }
        if !self.bias.is_finite() {
            return Err((
                "bias".into(),
                format!("{} is not a finite number", self.bias),
            ));
        }
        Ok(())
    }
}

/// SplitMix64: a 64-bit state, one add and a mix per sample.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample in (0, 1] (53 bits).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }
}

/// Gaussian samples N(0, 1) by Box–Muller, the second of each pair kept for the next call.
#[derive(Clone, Debug, PartialEq)]
pub struct Gaussian {
    rng: SplitMix64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            spare: None,
        }
    }

    /// The next N(0, 1) sample.
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.rng.uniform(), self.rng.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// A noisy channel: value + bias + σ·N(0, 1).
#[derive(Clone, Debug, PartialEq)]
pub struct NoisyChannel {
    /// Noise and bias.
    pub spec: NoiseSpec,
    gaussian: Gaussian,
}

impl NoisyChannel {
    /// A channel with its own seed.
    pub fn new(spec: NoiseSpec, seed: u64) -> Self {
        Self {
            spec,
            gaussian: Gaussian::new(seed),
        }
    }

    /// The measurement of `truth` [unit].
    pub fn measure(&mut self, truth: f64) -> f64 {
        let n = if self.spec.std_dev > 0.0 {
            self.spec.std_dev * self.gaussian.sample()
        } else {
            0.0
        };
        truth + self.spec.bias + n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64's published first outputs for seed 0 (the reference implementation).
    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
    }

    /// Mean, variance and the fraction within one σ of 200 000 samples, against N(0, 1):
    /// standard errors √(1/n), √(2/n) and √(p(1 − p)/n) ≈ 0.002, 0.003, 0.001; 5 of them allowed.
    #[test]
    fn gaussian_samples_have_unit_variance_and_the_normal_one_sigma_fraction() {
        let mut g = Gaussian::new(42);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
        let within = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
        assert!(mean.abs() < 5.0 * (1.0 / n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "variance {var}"
        );
        assert!((within - 0.682_689_5).abs() < 0.005, "within 1σ: {within}");
    }

    #[test]
    fn a_channel_adds_its_bias_and_the_same_seed_repeats() {
        let spec = NoiseSpec {
            std_dev: 0.1,
            bias: 0.5,
        };
        let (mut a, mut b, mut c) = (
            NoisyChannel::new(spec, 7),
            NoisyChannel::new(spec, 7),
            NoisyChannel::new(spec, 8),
        );
        let xa: Vec<f64> = (0..100).map(|_| a.measure(2.0)).collect();
        let xb: Vec<f64> = (0..100).map(|_| b.measure(2.0)).collect();
        let xc: Vec<f64> = (0..100).map(|_| c.measure(2.0)).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
        let mean = xa.iter().sum::<f64>() / 100.0;
        assert!((mean - 2.5).abs() < 0.05, "mean {mean}");
        let bad = NoiseSpec {
            std_dev: -0.1,
            bias: 0.0,
        };
        assert_eq!(bad.validate().map_err(|e| e.0), Err("std_dev".to_string()));
    }
}
