//! The error of a vehicle description and the checks every part of the model shares: a module
//! of its own, so that the vehicle, its actuators, its coefficients and the environment each
//! depend on it rather than on one another.

/// What is wrong with a vehicle description: the field (dotted path) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field `{field}`: {message}")]
pub struct SpecError {
    /// Dotted path of the offending field, e.g. `rigid_body.mass`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

impl SpecError {
    /// An error in `field` (dotted path), saying what is wrong.
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// `field`'s values are finite numbers (the index in the field when there are several).
pub(crate) fn check_finite(field: &str, values: &[f64]) -> Result<(), SpecError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) if values.len() > 1 => Err(SpecError::new(
            format!("{field}[{i}]"),
            format!("{} is not a finite number", values[i]),
        )),
        Some(i) => Err(SpecError::new(
            field,
            format!("{} is not a finite number", values[i]),
        )),
        None => Ok(()),
    }
}

/// `field`'s values are not negative, as damping coefficients must be.
pub(crate) fn check_non_negative(field: &str, values: &[f64]) -> Result<(), SpecError> {
    match values.iter().position(|v| *v < 0.0) {
        Some(i) => Err(SpecError::new(
            format!("{field}[{i}]"),
            format!("{} is negative; damping must dissipate (≥ 0)", values[i]),
        )),
        None => Ok(()),
    }
}
