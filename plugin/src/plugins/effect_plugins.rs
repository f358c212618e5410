//! One plugin per physical effect: each registers its [`crate::model::Effect`] with the Solve
//! step, so leaving a plugin out (`HydroPlugins::default().build().disable::<DampingPlugin>()`)
//! removes exactly that term.

use crate::model::effects;

effect_plugin! {
    /// Weight and buoyancy, −g(η) (Fossen 2011 eq. 4.5). Hydro bodies take no Rapier gravity.
    RestoringPlugin => effects::Restoring
}
effect_plugin! {
    /// Prestero's coefficient model (seed 001 eq. 3.8) for `Coefficients` vehicles.
    CoefficientModelPlugin => effects::CoefficientModel
}
effect_plugin! {
    /// −C_A(ν_r) ν_r from the added mass (Fossen 2011 eq. 6.43) for `Physical` and geometry vehicles.
    AddedMassCoriolisPlugin => effects::AddedMassCoriolis
}
effect_plugin! {
    /// Linear and quadratic damping −D(ν_r) ν_r for `Physical` vehicles; hull drag for geometry ones.
    DampingPlugin => effects::Damping
}
effect_plugin! {
    /// Body lift and fin lift and drag with stall, for geometry vehicles at run time.
    LiftPlugin => effects::Lift
}
