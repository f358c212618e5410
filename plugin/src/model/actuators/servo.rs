//! A fin servo: the deflection of the rudder (δr) or the stern planes (δs) follows its command
//! through a rate limit and an optional lag ([`Response`]); the hydrodynamic model (Prestero's
//! fin terms, or each fin as a lifting surface) uses the actual deflection, not the command.

use serde::{Deserialize, Serialize};

use super::ActuatorKind;
use super::response::Response;
use super::{Actuator, ChannelSpec, check_range, spec_error};
use crate::model::geometry::SurfaceInput;
use crate::model::spec_error::SpecError;

/// A control surface as its file describes it: `ControlSurface(name: "rudder", role: Rudder, ...)`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControlSurfaceSpec {
    /// Name; also its command channel (deflection \[rad\]).
    pub name: String,
    /// Which deflection it sets: `Rudder` (δr, + = trailing edge to port, turns to port) or
    /// `SternPlane` (δs, + = trailing edge down, dives).
    pub role: SurfaceInput,
    /// Range of the deflection (low, high) \[rad\].
    pub range: (f64, f64),
    /// How the deflection follows its command: servo rate \[rad/s\] and lag \[s\].
    #[serde(default)]
    pub response: Response,
}

/// A fin servo, written `ControlSurface(…)` in a vehicle file.
impl ActuatorKind for ControlSurfaceSpec {
    const NAME: &'static str = "ControlSurface";
    const KIND: &'static str = "control surface";
    fn build(
        &self,
        field: &str,
        _scale: &super::VehicleScale,
    ) -> Result<std::sync::Arc<dyn Actuator>, SpecError> {
        Ok(std::sync::Arc::new(ControlSurface::new(self, field)?))
    }
}

/// A checked control surface.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlSurface {
    /// What the file said.
    pub spec: ControlSurfaceSpec,
}

impl ControlSurface {
    /// Checks a spec; `field` is its place in the file.
    pub fn new(spec: &ControlSurfaceSpec, field: &str) -> Result<Self, SpecError> {
        if spec.role == SurfaceInput::Fixed {
            return Err(spec_error(
                format!("{field}.role"),
                "Fixed: a control surface sets `Rudder` or `SternPlane`",
            ));
        }
        check_range(&format!("{field}.range"), spec.range, "rad")?;
        let (lo, hi) = spec.range;
        if lo > 0.0 || hi < 0.0 || hi - lo > std::f64::consts::PI {
            return Err(spec_error(
                format!("{field}.range"),
                format!("({lo}, {hi}) rad: must contain 0 and span at most π"),
            ));
        }
        spec.response.validate(&format!("{field}.response"))?;
        Ok(Self { spec: spec.clone() })
    }
}

impl Actuator for ControlSurface {
    fn kind(&self) -> &'static str {
        ControlSurfaceSpec::KIND
    }
    // its deflection enters the hydrodynamic model: no force of its own
    fn exerts_force(&self) -> bool {
        false
    }
    fn name(&self) -> &str {
        &self.spec.name
    }
    fn channels(&self) -> Vec<ChannelSpec> {
        vec![ChannelSpec::new(&self.spec.name, self.spec.range, "rad")]
    }
    fn state_names(&self) -> &'static [&'static str] {
        &["delta"]
    }
    fn response(&self, _: usize) -> &Response {
        &self.spec.response
    }
    fn at_rest(&self, commands: &[f64], x: &[f64]) -> bool {
        super::responses_at_rest(commands, x)
    }
    fn deflection(&self, x: &[f64]) -> Option<(SurfaceInput, f64)> {
        Some((self.spec.role, x[0]))
    }
}
