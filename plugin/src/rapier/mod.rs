//! The Rapier adapter: how Rapier 0.35 advances a free body ([`stepping`]) in each timestep
//! mode ([`timestep`]), the force that takes its body to the plugin's end of the step
//! ([`wrench`]), leaving the vehicles out of Rapier's step while it has nothing to resolve for
//! them ([`parking`]), and the hand-over of the f64 state to `Transform` and `Velocity`
//! ([`hand_over`]). The pure model (`crate::model`) knows no Rapier type; this module is where
//! the two meet.

pub mod hand_over;
pub mod parking;
pub mod stepping;
pub mod timestep;
pub mod wrench;
