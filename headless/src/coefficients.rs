//! `hydro-headless coefficients`: the coefficient table a vehicle file gives, as text or as a
//! coefficient-model vehicle file.

use bevy_hydrodynamics::model::geometry::derive;
use bevy_hydrodynamics::model::{Hydrodynamics, PresteroCoefficients, VehicleModel, VehicleSpec};
use ron::extensions::Extensions;
use ron::ser::PrettyConfig;

/// Output format of the `coefficients` command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A readable table.
    Text,
    /// A vehicle file with the table as its `Coefficients` hydrodynamics.
    Ron,
}

/// The coefficient table of a vehicle: its own, or for a geometry vehicle the one derived from
/// its hull and fins; a `Physical` vehicle has none.
fn table(vehicle: &VehicleModel) -> Option<PresteroCoefficients> {
    match &vehicle.spec.hydrodynamics {
        Hydrodynamics::Coefficients(c) => Some((**c).clone()),
        Hydrodynamics::Geometry(g) => Some(derive(g).coefficients),
        _ => None,
    }
}

/// The table as text: the geometry figures (for a geometry vehicle) and each coefficient with
/// its unit.
pub fn as_text(vehicle: &VehicleModel) -> Result<String, String> {
    let c = table(vehicle).ok_or("a Physical vehicle has no coefficient table")?;
    let mut out = format!("{}\n", vehicle.spec.name.escape_debug());
    if let Some(g) = &vehicle.geometry {
        out += "geometry\n";
        for (name, value, unit) in [
            ("length", g.length, "m"),
            ("diameter", g.diameter, "m"),
            ("volume", g.volume, "m³"),
            (
                "centre of volume aft of nose",
                g.centre_of_volume_from_nose,
                "m",
            ),
            ("origin aft of nose", g.origin_from_nose, "m"),
            ("frontal area A_f", g.frontal_area, "m²"),
            ("planform area A_p", g.planform_area, "m²"),
            ("axial drag c_d", g.axial_drag_coefficient, "-"),
            ("Blevins alpha", g.blevins_alpha, "-"),
            ("body lift c_ydβ", g.body_lift_coefficient, "1/rad"),
            ("fin aspect ratio ARe", g.fin_aspect_ratio, "-"),
            ("fin lift slope C_Lα", g.fin_lift_slope, "1/rad"),
            ("fin tip radius a_fin", g.fin_tip_radius, "m"),
        ] {
            out += &format!("  {name:<30} {value:>12.5} {unit}\n");
        }
    }
    out += "coefficients\n";
    for ((name, value), (_, unit)) in c.named().into_iter().zip(PresteroCoefficients::units()) {
        out += &format!("  {name:<6} {value:>12.5} {unit}\n");
    }
    Ok(out)
}

/// A coefficient-model vehicle file equivalent to `vehicle`.
pub fn as_ron(vehicle: &VehicleModel) -> Result<String, String> {
    let c = table(vehicle).ok_or("a Physical vehicle has no coefficient table")?;
    let spec = VehicleSpec {
        hydrodynamics: Hydrodynamics::Coefficients(Box::new(c.clone())),
        ..vehicle.spec.clone()
    };
    let options =
        ron::Options::default().with_default_extension(Extensions::UNWRAP_VARIANT_NEWTYPES);
    let body = options
        .to_string_pretty(&spec, PrettyConfig::default().struct_names(false))
        .map_err(|e| e.to_string())?;
    Ok(format!(
        "// Coefficient table of `{}`, written by `hydro-headless coefficients --format ron`.\n// Units SI, SNAME axes; see assets/vehicles/remus100.ron for what each field means.\n{body}\n",
        vehicle.spec.name.escape_debug()
    ))
}
