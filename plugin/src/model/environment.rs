//! The water a vehicle moves in.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Water properties and a constant, irrotational ocean current.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Environment {
    /// Water density ρ \[kg/m³\]. A vehicle's buoyancy ρ g ∇, its added mass and every
    /// hydrodynamic force scale with it by ρ/ρ_ref, ρ_ref being the density its file gives them
    /// at (`VehicleSpec::reference_density`, sea water 1030 kg/m³ by default).
    pub density: f64,
    /// Gravitational acceleration g \[m/s²\]; weight W = m g, buoyancy B = ρ g ∇.
    pub gravity: f64,
    /// Current velocity in earth axes (north, east, down) \[m/s\].
    pub current: [f64; 3],
    /// Earth z (depth) of the flat free surface \[m\]: 0 is the surface; a vehicle deeper than
    /// its own extent below it is fully submerged.
    pub surface: f64,
}

impl Default for Environment {
    fn default() -> Self {
        Self {
            density: 1030.0,
            gravity: 9.81,
            current: [0.0; 3],
            surface: 0.0,
        }
    }
}

impl Environment {
    /// The current as a vector in earth (NED) axes \[m/s\].
    pub fn current_ned(&self) -> Vector3<f64> {
        Vector3::from(self.current)
    }

    /// Checks that every value is finite and physical; names the offending field.
    pub fn validate(&self) -> Result<(), super::spec_error::SpecError> {
        let bad = |field: &str, message: String| {
            Err(super::spec_error::SpecError {
                field: field.into(),
                message,
            })
        };
        super::physical_limits::check_water_density("environment.density", self.density)?;
        if !(self.gravity.is_finite() && (0.0..=100.0).contains(&self.gravity)) {
            return bad(
                "environment.gravity",
                format!("{} m/s²: must be 0 to 100 m/s²", self.gravity),
            );
        }
        if !self.surface.is_finite() {
            return bad(
                "environment.surface",
                format!("{} m is not a finite number", self.surface),
            );
        }
        if let Some(i) = self.current.iter().position(|c| !c.is_finite()) {
            return bad(
                &format!("environment.current[{i}]"),
                format!("{} m/s is not a finite number", self.current[i]),
            );
        }
        Ok(())
    }
}
