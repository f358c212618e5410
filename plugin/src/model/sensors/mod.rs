//! Sensors: what controllers read instead of the truth when a vehicle has them. Each is a
//! plain struct with its own seeded noise generator ([`noise`]), so runs stay bit-identical;
//! the Bevy side is [`crate::plugins::sensors`] (one component and plugin each).
//!
//! | sensor | file | measurement |
//! |---|---|---|
//! | pressure depth | [`depth`] | z + b + σ n [m] |
//! | compass | [`compass`] | wrap(ψ + b + σ n) [rad] |
//! | noise | [`noise`] | SplitMix64, Box–Muller |

pub mod compass;
pub mod depth;
pub mod noise;

pub use compass::Compass;
pub use depth::DepthSensor;
pub use noise::{Gaussian, NoiseSpec, NoisyChannel, SplitMix64};
