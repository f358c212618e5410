//! Thrust allocation `τ = L·U` (seed 003 eq. 25–27; Fossen 2011 §12.3): the configuration
//! matrix L (here B) has one column `[d; r × d]` per thruster; a desired generalized force on
//! the degrees of freedom the vehicle commands is turned into thrusts by the weighted
//! pseudo-inverse
//!
//! `f = W⁻¹ B_dᵀ (B_d W⁻¹ B_dᵀ)⁻¹ τ_d` (Fossen 2011 eq. 12.9),
//!
//! B_d the rows of the commanded DOFs, W the thrusters' weights (a larger weight uses that
//! thruster less). Saturation is handled by redistribution: thrusters beyond their limits are
//! clamped there, and the rest of τ_d is allocated again over the others, until none exceeds
//! its limits; what cannot be met is reported ([`AllocationResult::unmet`]). Thrust is turned
//! into shaft speed by the inverse of each thruster's thrust law with its inflow, K_T(J)
//! included, so that the thrust commanded is the thrust that acts under way. Each thruster's
//! reaction torque about its axis, Q = ρ D⁵ K_Q |n| n at that speed (Fossen 2011 eq. 12.3),
//! is taken out of τ_d and the thrusts allocated again, a few fixed-point passes
//! ([`Allocator::command`]): a weight, one saturated thruster or a non-cancelling pair would
//! otherwise put Q into yaw (an ROV's vertical pair) or roll. The torque stays out of B, whose
//! redistribution under saturation would otherwise ask a pair for a moment through its small
//! Q/T lever (a few centimetres) rather than through the thrusters that have the arm.
//!
//! Hand-written on nalgebra rather than a QP crate: the problem is a handful of columns, the
//! unsaturated answer is exact, and redistribution is deterministic and allocation-free enough
//! for every step (a constrained QP solver would add a dependency for the saturated corner
//! only).

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::{ActuatorSet, spec_error};
use crate::model::math::stack;
use crate::model::spec_error::SpecError;

/// A degree of freedom.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Force along body x \[N\].
    Surge,
    /// Force along body y \[N\].
    Sway,
    /// Force along body z \[N\].
    Heave,
    /// Moment about body x \[N·m\].
    Roll,
    /// Moment about body y \[N·m\].
    Pitch,
    /// Moment about body z \[N·m\].
    Yaw,
}

impl Dof {
    /// Every DOF, in τ's order.
    pub const ALL: [Dof; 6] = [
        Dof::Surge,
        Dof::Sway,
        Dof::Heave,
        Dof::Roll,
        Dof::Pitch,
        Dof::Yaw,
    ];

    /// Its index in τ.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The allocation a vehicle file asks for: `allocation: (dofs: [Surge, Yaw, Heave])`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AllocationSpec {
    /// The DOFs a desired τ commands; the others are left to the vehicle.
    pub dofs: Vec<Dof>,
    /// The thrusters it drives, by name (default: every thruster).
    #[serde(default)]
    pub thrusters: Option<Vec<String>>,
    /// One weight per thruster it drives (default 1; larger = used less).
    #[serde(default)]
    pub weights: Option<Vec<f64>>,
}

/// What one allocation gives.
#[derive(Clone, Debug, PartialEq)]
pub struct AllocationResult {
    /// Thrust of each allocated thruster \[N\].
    pub thrusts: Vec<f64>,
    /// The part of τ_d on the commanded DOFs that could not be met, τ_d − B f [N, N·m]
    /// (zero on the other DOFs).
    pub unmet: Vector6<f64>,
    /// Whether any thruster is at a limit.
    pub saturated: bool,
}

/// A checked allocation, ready to run every step.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocator {
    /// The commanded DOFs.
    pub dofs: Vec<Dof>,
    /// Indices (actuator = channel) of the thrusters it drives.
    pub thrusters: Vec<usize>,
    /// The configuration matrix B (6 × thrusters), columns `[d; r × d]`.
    pub matrix: DMatrix<f64>,
    weights: DVector<f64>,
}

impl Allocator {
    /// Checks an allocation against the vehicle's actuators: named thrusters exist, weights
    /// are positive, and every commanded DOF can be reached independently.
    pub fn new(spec: &AllocationSpec, set: &ActuatorSet) -> Result<Self, SpecError> {
        let thrusters = thruster_indices(spec, set)?;
        let weights = match &spec.weights {
            None => DVector::from_element(thrusters.len(), 1.0),
            Some(w) if w.len() != thrusters.len() => {
                return Err(spec_error(
                    "allocation.weights",
                    format!("{} weights for {} thrusters", w.len(), thrusters.len()),
                ));
            }
            Some(w) => {
                if let Some(i) = w.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(spec_error(
                        format!("allocation.weights[{i}]"),
                        format!("{}: a weight must be positive", w[i]),
                    ));
                }
                DVector::from_column_slice(w)
            }
        };
        if spec.dofs.is_empty() {
            return Err(spec_error("allocation.dofs", "no DOF to command"));
        }
        for (i, d) in spec.dofs.iter().enumerate() {
            if spec.dofs[..i].contains(d) {
                return Err(spec_error(
                    format!("allocation.dofs[{i}]"),
                    format!("{d:?} is listed twice"),
                ));
            }
        }
        let columns: Vec<Vector6<f64>> = thrusters
            .iter()
            .filter_map(|&i| set.actuators[i].as_thruster().map(|t| t.column()))
            .collect();
        let matrix = DMatrix::from_fn(6, columns.len(), |r, c| columns[c][r]);
        let allocator = Self {
            dofs: spec.dofs.clone(),
            thrusters,
            matrix,
            weights,
        };
        allocator.check_reachable()?;
        Ok(allocator)
    }

    /// B_d: the rows of the commanded DOFs.
    pub fn commanded_rows(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.dofs.len(), self.matrix.ncols(), |r, c| {
            self.matrix[(self.dofs[r].index(), c)]
        })
    }

    fn check_reachable(&self) -> Result<(), SpecError> {
        let b = self.commanded_rows();
        for (i, d) in self.dofs.iter().enumerate() {
            if b.row(i).norm() < 1e-12 {
                return Err(spec_error(
                    format!("allocation.dofs[{i}]"),
                    format!(
                        "{d:?}: no thruster acts on this DOF (every column of B is zero there)"
                    ),
                ));
            }
        }
        let rank = b.clone().svd(false, false).rank(1e-9 * b.norm().max(1.0));
        if rank < self.dofs.len() {
            return Err(spec_error(
                "allocation.dofs",
                format!(
                    "{:?}: these {} DOFs cannot be commanded independently by these thrusters (B has rank {rank})",
                    self.dofs,
                    self.dofs.len()
                ),
            ));
        }
        Ok(())
    }

    /// The weighted pseudo-inverse `W⁻¹ B_dᵀ (B_d W⁻¹ B_dᵀ)⁻¹` (thrusters × DOFs) over the
    /// columns in `free` (Fossen 2011 eq. 12.9); the SVD least-squares answer where those
    /// columns do not span the DOFs.
    pub fn pseudo_inverse(&self, free: &[bool]) -> DMatrix<f64> {
        let b = self.commanded_rows();
        let k = b.ncols();
        let w_inv = DMatrix::from_fn(k, k, |r, c| {
            if r == c && free[r] {
                1.0 / self.weights[r]
            } else {
                0.0
            }
        });
        let bw = &b * &w_inv;
        let gram = &bw * b.transpose();
        match gram.clone().cholesky() {
            Some(ch) => bw.transpose() * ch.inverse(),
            None => {
                // W^{-1/2} pinv(B W^{-1/2}) restricted to the free columns
                let half = w_inv.map(f64::sqrt);
                let scaled = &b * &half;
                let pinv = scaled
                    .pseudo_inverse(1e-12)
                    .unwrap_or_else(|_| DMatrix::zeros(k, b.nrows()));
                half * pinv
            }
        }
    }

    /// Thrusts for the desired τ (only its commanded DOFs count), each within its
    /// `(low, high)` limits \[N\], by the redistributed pseudo-inverse.
    pub fn allocate(&self, tau: &Vector6<f64>, limits: &[(f64, f64)]) -> AllocationResult {
        let b = self.commanded_rows();
        let target =
            DVector::from_iterator(self.dofs.len(), self.dofs.iter().map(|d| tau[d.index()]));
        let k = b.ncols();
        let mut f = DVector::zeros(k);
        let mut free = vec![true; k];
        for _ in 0..=k {
            let fixed = DVector::from_fn(k, |i, _| if free[i] { 0.0 } else { f[i] });
            let rest = &target - &b * &fixed;
            let solved = self.pseudo_inverse(&free) * rest;
            let mut clamped_any = false;
            for i in 0..k {
                if !free[i] {
                    continue;
                }
                let (lo, hi) = limits[i];
                f[i] = solved[i];
                if f[i] > hi || f[i] < lo {
                    f[i] = f[i].clamp(lo, hi);
                    free[i] = false;
                    clamped_any = true;
                }
            }
            if !clamped_any || !free.iter().any(|x| *x) {
                break;
            }
        }
        let residual = target - &b * &f;
        let mut unmet = Vector6::zeros();
        for (r, d) in self.dofs.iter().enumerate() {
            unmet[d.index()] = residual[r];
        }
        AllocationResult {
            thrusts: f.iter().copied().collect(),
            unmet,
            saturated: free.iter().any(|x| !x),
        }
    }

    /// Writes the shaft-speed commands that give the desired τ into `commands` (one per
    /// channel of `set`) in water of density ρ \[kg/m³\] with the body moving at ν_r through
    /// it \[m/s, rad/s\] (each thruster's inflow), and returns the allocation.
    ///
    /// The thrusts are allocated ([`Self::allocate`], within each thruster's range at its
    /// inflow) and turned into shaft speeds by the thrust law with the inflow
    /// ([`super::Thruster::speed_for_thrust_at`]); the reaction torques Q of those speeds are
    /// taken out of τ_d and the thrusts allocated again, until the torques no longer change (at
    /// most [`PASSES`] passes; each takes the remainder down by the ratio of Q/T to the thrusters'
    /// arms). `unmet` is what the thrusts and torques then applied leave of τ_d on the
    /// commanded DOFs.
    pub fn command(
        &self,
        set: &ActuatorSet,
        tau: &Vector6<f64>,
        density: f64,
        nu_r: &Vector6<f64>,
        commands: &mut [f64],
    ) -> AllocationResult {
        let thrusters: Vec<_> = self
            .thrusters
            .iter()
            .filter_map(|&i| set.actuators[i].as_thruster().map(|t| (i, t)))
            .collect();
        let inflow: Vec<f64> = thrusters
            .iter()
            .map(|(_, t)| t.advance_speed(nu_r))
            .collect();
        let limits: Vec<(f64, f64)> = thrusters
            .iter()
            .zip(&inflow)
            .map(|((_, t), &va)| t.thrust_range_at(va, density))
            .collect();
        let mut torques = Vector6::zeros();
        let mut result = self.allocate(tau, &limits);
        let mut speeds = vec![0.0; thrusters.len()];
        for pass in 0..PASSES {
            let (mut applied, mut now) = (Vector6::zeros(), Vector6::zeros());
            for (k, ((_, t), &thrust)) in thrusters.iter().zip(&result.thrusts).enumerate() {
                speeds[k] = t.speed_for_thrust_at(thrust, inflow[k], density);
                // what acts at that speed, as the actuator clamps it (the inverse may not
                // reach the allocated thrust)
                let (lo, hi) = t.spec.speed_range;
                let n = speeds[k].clamp(lo, hi);
                let q = stack(&Vector3::zeros(), &(t.torque(n, density) * t.direction));
                applied += t.thrust(n, inflow[k], density) * t.column() + q;
                now += q;
            }
            result.unmet = self.commanded(&(tau - applied));
            let settled = (now - torques).norm() <= 1e-9 * (1.0 + tau.norm());
            if settled || pass + 1 == PASSES {
                break;
            }
            torques = now;
            result = self.allocate(&(tau - torques), &limits);
        }
        for ((i, _), n) in thrusters.iter().zip(&speeds) {
            commands[set.channel_range(*i).start] = *n;
        }
        result
    }

    /// `v` on the commanded DOFs, zero on the others.
    fn commanded(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for d in &self.dofs {
            out[d.index()] = v[d.index()];
        }
        out
    }
}

/// The most passes of [`Allocator::command`] over the reaction torques (Q/T is a few
/// centimetres, the thrusters' arms tens of centimetres: each pass takes the remainder down by
/// that ratio).
pub const PASSES: usize = 8;

fn thruster_indices(spec: &AllocationSpec, set: &ActuatorSet) -> Result<Vec<usize>, SpecError> {
    match &spec.thrusters {
        None => {
            let all: Vec<usize> = (0..set.actuators.len())
                .filter(|&i| set.actuators[i].as_thruster().is_some())
                .collect();
            if all.is_empty() {
                return Err(spec_error(
                    "allocation",
                    "the vehicle has no thruster to allocate to",
                ));
            }
            Ok(all)
        }
        Some(names) => names
            .iter()
            .enumerate()
            .map(|(k, name)| match set.actuator(name) {
                Some(i) if set.actuators[i].as_thruster().is_some() => Ok(i),
                _ => Err(spec_error(
                    format!("allocation.thrusters[{k}]"),
                    format!(
                        "`{name}` is not a thruster of this vehicle (thrusters: {})",
                        set.actuators
                            .iter()
                            .filter(|a| a.as_thruster().is_some())
                            .map(|a| a.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )),
            })
            .collect(),
    }
}
