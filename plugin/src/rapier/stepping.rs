//! How Rapier 0.35 advances a free body over one step, and the torque that gives it the
//! model's angular acceleration over that step.
//!
//! bevy_rapier 0.36 runs `TimestepMode::Fixed { dt, substeps: k }` as k pipeline steps of dt/k
//! (`RapierContextSimulation::step_simulation`); in each, the solver splits the step into
//! `IntegrationParameters::num_solver_iterations` plus the body's `AdditionalSolverIterations`
//! substeps (`staged_island_solver/init.rs`: `num_solver_iterations + extra` substeps of
//! dt/that), each a symplectic Euler step with the held force. Between pipeline steps Rapier
//! refreshes the body's world inertia from its new attitude
//! (`physics_pipeline/substep.rs`, `update_world_mass_properties`), so one held torque gives a
//! different angular acceleration in each pipeline step of an anisotropic body.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// One step as Rapier runs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RapierStepping {
    /// The step \[s\].
    pub dt: f64,
    /// Pipeline steps per step (`TimestepMode`'s `substeps`), each refreshing the world inertia.
    pub pipeline_steps: usize,
    /// Solver substeps per pipeline step (`num_solver_iterations` + the body's
    /// `AdditionalSolverIterations`).
    pub solver_substeps: usize,
}

impl RapierStepping {
    /// One pipeline step of `dt` \[s\] in `solver_substeps` substeps.
    pub fn single(dt: f64, solver_substeps: usize) -> Self {
        Self {
            dt,
            pipeline_steps: 1,
            solver_substeps,
        }
    }

    /// Pipeline steps, at least 1.
    pub fn pipeline(&self) -> usize {
        self.pipeline_steps.max(1)
    }

    /// Solver substeps per pipeline step, at least 1.
    pub fn solver(&self) -> usize {
        self.solver_substeps.max(1)
    }

    /// Velocity increments over the whole step: pipeline steps × solver substeps.
    pub fn total_substeps(&self) -> usize {
        self.pipeline() * self.solver()
    }

    /// Length of one velocity increment \[s\].
    pub fn substep(&self) -> f64 {
        self.dt / self.total_substeps() as f64
    }
}

/// Rapier's rotation over one substep of `h` \[s\] at world angular velocity `omega` \[rad/s\]:
/// `normalize((1, ½ h ω) ⊗ q)` (`RigidBodyVelocity::integrate_linearized`).
pub fn rotate(attitude: &UnitQuaternion<f64>, omega: &Vector3<f64>, h: f64) -> UnitQuaternion<f64> {
    let half = 0.5 * h * omega;
    UnitQuaternion::new_normalize(
        Quaternion::new(1.0, half.x, half.y, half.z) * attitude.into_inner(),
    )
}

/// World inertia about the centre of mass `R I_G Rᵀ` \[kg·m²\].
pub fn world_inertia(attitude: &UnitQuaternion<f64>, inertia_cg: &Matrix3<f64>) -> Matrix3<f64> {
    let r = attitude.to_rotation_matrix();
    r.matrix() * inertia_cg * r.matrix().transpose()
}

/// Attitudes at the start of each pipeline step when ω grows by `alpha` \[rad/s²\] from `omega`
/// \[rad/s\] in every substep.
fn pipeline_attitudes(
    attitude: &UnitQuaternion<f64>,
    omega: &Vector3<f64>,
    alpha: &Vector3<f64>,
    stepping: &RapierStepping,
) -> Vec<UnitQuaternion<f64>> {
    let h = stepping.substep();
    let (mut q, mut w) = (*attitude, *omega);
    let mut starts = Vec::with_capacity(stepping.pipeline());
    for _ in 0..stepping.pipeline() {
        starts.push(q);
        for _ in 0..stepping.solver() {
            w += h * alpha;
            q = rotate(&q, &w, h);
        }
    }
    starts
}

/// The world torque about the centre of mass \[N·m\] to hold over the step so that Rapier's body
/// (inertia `inertia_cg` about the centre of mass, gyroscopic term off), at `attitude` and world
/// angular velocity `omega` \[rad/s\], gains `alpha · dt` \[rad/s\] of angular velocity.
///
/// - One pipeline step: `T = I_w(q₀) α`, exact.
/// - k pipeline steps: Rapier applies `α_j = I_w(q_j)⁻¹ T` in the j-th, so the step gains
///   `(dt/k) Σ_j I_w(q_j)⁻¹ T`; `T = k (Σ_j I_w(q_j)⁻¹)⁻¹ α` makes that `α dt`. The q_j are
///   predicted with α itself, which is off by the tiny difference between α_j and α (the
///   prediction's error in T is of order (ω dt)² relative). Within the step the angular
///   velocity wanders by `(dt/k)(α_j − α)`, of order `ω dt · α dt` × the inertia's anisotropy.
pub fn rapier_torque(
    attitude: &UnitQuaternion<f64>,
    omega: &Vector3<f64>,
    alpha: &Vector3<f64>,
    inertia_cg: &Matrix3<f64>,
    stepping: &RapierStepping,
) -> Vector3<f64> {
    if stepping.pipeline() == 1 {
        return world_inertia(attitude, inertia_cg) * alpha;
    }
    let sum: Matrix3<f64> = pipeline_attitudes(attitude, omega, alpha, stepping)
        .iter()
        .map(|q| {
            world_inertia(q, inertia_cg)
                .try_inverse()
                .expect("a validated inertia is invertible")
        })
        .sum();
    let mean_inverse = sum / stepping.pipeline() as f64;
    mean_inverse
        .try_inverse()
        .expect("a mean of positive-definite matrices is invertible")
        * alpha
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::math::rzyx;

    /// With k pipeline steps the held torque gives exactly α·dt over the step when the body
    /// turns as predicted: the sum of Rapier's per-pipeline-step accelerations, recomputed here
    /// from the attitudes, is k α.
    #[test]
    fn the_mean_inverse_inertia_gives_alpha_over_the_step() {
        let inertia = Matrix3::new(0.4, 0.01, 0.0, 0.01, 3.5, 0.02, 0.0, 0.02, 3.6);
        let (q, omega, alpha) = (
            rzyx(0.3, -0.2, 0.8),
            Vector3::new(0.4, -0.9, 0.5),
            Vector3::new(0.3, 2.0, -1.0),
        );
        for k in [1, 2, 3] {
            let stepping = RapierStepping {
                dt: 0.01,
                pipeline_steps: k,
                solver_substeps: 4,
            };
            let t = rapier_torque(&q, &omega, &alpha, &inertia, &stepping);
            let gained: Vector3<f64> = pipeline_attitudes(&q, &omega, &alpha, &stepping)
                .iter()
                .map(|qj| {
                    world_inertia(qj, &inertia)
                        .try_inverse()
                        .expect("invertible")
                        * t
                })
                .sum::<Vector3<f64>>()
                / k as f64;
            assert!((gained - alpha).norm() < 1e-12 * alpha.norm(), "k = {k}");
        }
    }
}
