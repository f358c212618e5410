//! A vehicle checked and prepared for stepping ([`VehicleModel`]: mass matrices built and
//! inverted once) from what its file says ([`VehicleSpec`], in `vehicle_spec`); the checks of a
//! spec, its physical limits among them, are here.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::actuators::{ActuatorSet, Allocator, PointMass, VehicleScale};
use super::geometry::{GeometryFigures, GeometryModel, SurfaceModel, derive};
use super::math::{from_blocks, smtrx};
use super::physical_limits;
pub use super::spec_error::SpecError;
use super::spec_error::{check_finite, check_non_negative};
pub use super::vehicle_spec::{
    BuoyancySpec, HullSpec, Hydrodynamics, PhysicalHydrodynamics, RigidBodySpec, SEA_WATER_DENSITY,
    STANDARD_GRAVITY, VehicleSpec,
};
use super::waterline::{HullSlices, WATERLINE_SLICES};

/// A checked vehicle with its mass matrices prepared.
#[derive(Clone, Debug)]
pub struct VehicleModel {
    /// The description it was built from.
    pub spec: VehicleSpec,
    /// The hydrodynamics the effects act on (a `Geometry` resolved to its coefficients).
    pub hydrodynamics: Hydrodynamics,
    /// For a vehicle described by geometry: the figures its coefficients came from.
    pub geometry: Option<GeometryFigures>,
    /// The hull cut into discs, for the buoyancy at the waterline.
    pub slices: HullSlices,
    /// Centre of gravity r_G \[m\].
    pub r_g: Vector3<f64>,
    /// Centre of buoyancy r_B \[m\].
    pub r_b: Vector3<f64>,
    /// Inertia tensor about the body origin I_O \[kg·m²\].
    pub inertia_origin: Matrix3<f64>,
    /// Rigid-body mass matrix M_RB about the body origin (Fossen 2011 eq. 3.44); symmetric to
    /// the bit as built, which the step relies on (`coriolis::file_c_rb_times`): keep it so
    /// when changing it.
    pub m_rb: Matrix6<f64>,
    /// Added-mass matrix M_A.
    pub m_a: Matrix6<f64>,
    /// Inverse of M = M_RB + M_A.
    pub m_inv: Matrix6<f64>,
    /// The actuators, with their command channels.
    pub actuators: ActuatorSet,
    /// The thrust allocation, if the file asks for one.
    pub allocator: Option<Allocator>,
    /// Density ρ_ref the buoyancy, M_A and the hydrodynamic coefficients are given at \[kg/m³\].
    pub reference_density: f64,
}

/// The rigid-body mass matrix and the inverse of the total mass matrix with the actuators'
/// point masses added ([`VehicleModel::mass_matrices`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassMatrices {
    /// M_RB with the point masses [kg, kg·m, kg·m²].
    pub m_rb: Matrix6<f64>,
    /// (M_RB + M_A)⁻¹.
    pub m_inv: Matrix6<f64>,
}

fn is_positive_definite(m: &Matrix6<f64>) -> bool {
    m.cholesky().is_some()
}

impl VehicleSpec {
    /// Checks every number for finiteness and physical validity (positive mass and inertia,
    /// symmetric added mass, positive-definite mass matrices, dissipative damping).
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_resolved(&self.hydrodynamics.resolve()?.0)
    }

    /// [`Self::validate`] with the hydrodynamics already resolved.
    fn validate_resolved(&self, hydrodynamics: &Hydrodynamics) -> Result<(), SpecError> {
        let rb = &self.rigid_body;
        check_finite("rigid_body.mass", &[rb.mass])?;
        check_finite("rigid_body.r_g", &rb.r_g)?;
        check_finite("rigid_body.inertia", &rb.inertia)?;
        check_finite("rigid_body.products_of_inertia", &rb.products_of_inertia)?;
        check_finite("buoyancy.force", &[self.buoyancy.force])?;
        check_finite("buoyancy.r_b", &self.buoyancy.r_b)?;
        if rb.mass <= 0.0 {
            return Err(SpecError::new(
                "rigid_body.mass",
                format!("{} kg: the mass must be positive", rb.mass),
            ));
        }
        if let Some(i) = rb.inertia.iter().position(|v| *v <= 0.0) {
            return Err(SpecError::new(
                format!("rigid_body.inertia[{i}]"),
                format!(
                    "{} kg·m²: moments of inertia must be positive",
                    rb.inertia[i]
                ),
            ));
        }
        let rho_ref = self.resolved_reference_density()?;
        if self.buoyancy.force < 0.0 {
            return Err(SpecError::new(
                "buoyancy.force",
                format!("{} N: buoyancy cannot be negative", self.buoyancy.force),
            ));
        }
        for (name, v) in [
            ("hull.length", self.hull.length),
            ("hull.diameter", self.hull.diameter),
        ] {
            check_finite(name, &[v])?;
            if v <= 0.0 {
                return Err(SpecError::new(name, format!("{v} m: must be positive")));
            }
        }
        if let Some((w, h)) = self.hull.open_frame
            && !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0)
        {
            return Err(SpecError::new(
                "hull.open_frame",
                format!("({w}, {h}) m: width and height must be positive"),
            ));
        }
        check_finite("hull.origin_from_nose", &[self.hull.origin()])?;
        physical_limits::check_hull(self)?;
        physical_limits::check_mass_properties(self, rho_ref)?;
        physical_limits::check_neutral(self)?;
        validate_hydrodynamics(hydrodynamics)?;
        let inertia = inertia_origin(rb);
        if inertia.cholesky().is_none() {
            return Err(SpecError::new(
                "rigid_body.products_of_inertia",
                "the inertia tensor is not positive definite",
            ));
        }
        let m_rb = rigid_body_mass_matrix(rb.mass, &Vector3::from(rb.r_g), &inertia);
        let inertia_cg =
            inertia + rb.mass * smtrx(&Vector3::from(rb.r_g)) * smtrx(&Vector3::from(rb.r_g));
        if inertia_cg.cholesky().is_none() {
            return Err(SpecError::new(
                "rigid_body.inertia",
                "the inertia about the centre of gravity (I_O + m S(r_G)²) is not positive definite: r_G is too far from the origin for these moments of inertia",
            ));
        }
        physical_limits::check_triangle_inequality(&inertia_cg)?;
        let m = m_rb + hydrodynamics.added_mass();
        if !is_positive_definite(&(0.5 * (m + m.transpose()))) || m.try_inverse().is_none() {
            return Err(SpecError::new(
                self.hydrodynamics.added_mass_field(),
                "the total mass matrix M_RB + M_A is not positive definite",
            ));
        }
        Ok(())
    }
}

impl VehicleSpec {
    /// The density ρ_ref \[kg/m³\] the file's numbers are given at: `reference_density`, or a
    /// geometry's `water_density`, or sea water; an error when the two disagree.
    pub fn resolved_reference_density(&self) -> Result<f64, SpecError> {
        let geometry = match &self.hydrodynamics {
            Hydrodynamics::Geometry(g) => Some(g.water_density),
            _ => None,
        };
        let rho = match (self.reference_density, geometry) {
            (Some(r), Some(g)) if r != g => {
                return Err(SpecError::new(
                    "reference_density",
                    format!(
                        "{r} kg/m³ disagrees with hydrodynamics.Geometry.water_density = {g} kg/m³ (leave one out)"
                    ),
                ));
            }
            (Some(r), _) => r,
            (None, Some(g)) => g,
            (None, None) => SEA_WATER_DENSITY,
        };
        physical_limits::check_water_density("reference_density", rho)?;
        Ok(rho)
    }
}

/// Checks a resolved (coefficient or physical) description.
fn validate_hydrodynamics(hydrodynamics: &Hydrodynamics) -> Result<(), SpecError> {
    match hydrodynamics {
        Hydrodynamics::Coefficients(c) => {
            for (name, v) in c.named() {
                check_finite(&format!("hydrodynamics.Coefficients.{name}"), &[v])?;
            }
            Ok(())
        }
        Hydrodynamics::Physical(p) => {
            if p.added_mass.len() != 6 {
                return Err(SpecError::new(
                    "hydrodynamics.Physical.added_mass",
                    format!(
                        "{} rows: the added-mass matrix has 6 rows of 6",
                        p.added_mass.len()
                    ),
                ));
            }
            for (i, row) in p.added_mass.iter().enumerate() {
                check_finite(&format!("hydrodynamics.Physical.added_mass[{i}]"), row)?;
            }
            check_finite("hydrodynamics.Physical.linear_damping", &p.linear_damping)?;
            check_finite(
                "hydrodynamics.Physical.quadratic_damping",
                &p.quadratic_damping,
            )?;
            check_non_negative("hydrodynamics.Physical.linear_damping", &p.linear_damping)?;
            check_non_negative(
                "hydrodynamics.Physical.quadratic_damping",
                &p.quadratic_damping,
            )?;
            let m_a = hydrodynamics.added_mass();
            let scale = m_a.abs().max().max(1.0);
            for i in 0..6 {
                for j in (i + 1)..6 {
                    if (m_a[(i, j)] - m_a[(j, i)]).abs() > 1e-9 * scale {
                        return Err(SpecError::new(
                            format!("hydrodynamics.Physical.added_mass[{i}][{j}]"),
                            format!(
                                "the added-mass matrix must be symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                                m_a[(i, j)],
                                m_a[(j, i)]
                            ),
                        ));
                    }
                }
            }
            if !is_positive_definite(&m_a) && m_a.symmetric_eigenvalues().min() < -1e-12 * scale {
                return Err(SpecError::new(
                    "hydrodynamics.Physical.added_mass",
                    "the added-mass matrix must be positive semi-definite (it stores kinetic energy of the fluid)",
                ));
            }
            Ok(())
        }
        // derived from a checked geometry; the total mass matrix is checked by the caller
        Hydrodynamics::Geometry(_) | Hydrodynamics::Surfaces(_) => Ok(()),
    }
}

impl Hydrodynamics {
    /// The description the effects act on: a geometry becomes its derived coefficient table
    /// (with the figures behind it); the other two are themselves.
    pub fn resolve(&self) -> Result<(Hydrodynamics, Option<GeometryFigures>), SpecError> {
        match self {
            Hydrodynamics::Geometry(g) => {
                g.validate()?;
                let derived = derive(g);
                let resolved = match g.model {
                    GeometryModel::Table => {
                        Hydrodynamics::Coefficients(Box::new(derived.coefficients.clone()))
                    }
                    GeometryModel::Surfaces => {
                        Hydrodynamics::Surfaces(Box::new(SurfaceModel::new(g, &derived)))
                    }
                };
                Ok((resolved, Some(derived.figures)))
            }
            other => Ok((other.clone(), None)),
        }
    }

    /// The added-mass matrix M_A (Fossen's sign convention).
    pub fn added_mass(&self) -> Matrix6<f64> {
        match self {
            Hydrodynamics::Coefficients(c) => c.added_mass(),
            Hydrodynamics::Physical(p) => {
                Matrix6::from_fn(|i, j| p.added_mass.get(i).map_or(0.0, |row| row[j]))
            }
            Hydrodynamics::Geometry(g) => derive(g).coefficients.added_mass(),
            Hydrodynamics::Surfaces(s) => s.m_a,
        }
    }

    fn added_mass_field(&self) -> &'static str {
        match self {
            Hydrodynamics::Coefficients(_) => "hydrodynamics.Coefficients",
            Hydrodynamics::Physical(_) => "hydrodynamics.Physical.added_mass",
            Hydrodynamics::Geometry(_) | Hydrodynamics::Surfaces(_) => "hydrodynamics.Geometry",
        }
    }
}

/// Inertia tensor about the origin from its moments and products \[kg·m²\].
fn inertia_origin(rb: &RigidBodySpec) -> Matrix3<f64> {
    let [ixx, iyy, izz] = rb.inertia;
    let [ixy, ixz, iyz] = rb.products_of_inertia;
    Matrix3::new(ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz)
}

/// Rigid-body mass matrix about the origin, `[[m I, −m S(r_G)], [m S(r_G), I_O]]`
/// (Fossen 2011 eq. 3.44; seed 001 eq. 5.7 with row 1 corrected to m z_g, −m y_g), symmetric
/// to the bit for a symmetric `inertia_origin` (its zeros all +0).
pub fn rigid_body_mass_matrix(
    mass: f64,
    r_g: &Vector3<f64>,
    inertia_origin: &Matrix3<f64>,
) -> Matrix6<f64> {
    let s = smtrx(r_g);
    let m = from_blocks(
        &(mass * Matrix3::identity()),
        &(-mass * s),
        &(mass * s),
        inertia_origin,
    );
    // −0 made +0 (x + 0 is x for every other x): an entry and its mirror then have the same
    // bits, where −m·0 and m·0 would give −0 against +0, so that M_RB is symmetric to the bit
    m.map(|x| x + 0.0)
}

impl VehicleModel {
    /// The message for a command channel `name` this vehicle does not have, listing the ones
    /// it has.
    pub fn unknown_channel(&self, name: &str) -> String {
        let valid = self.actuators.channel_names();
        if valid.is_empty() {
            format!(
                "no channel `{name}`: the vehicle `{}` has no actuators",
                self.spec.name.escape_debug()
            )
        } else {
            format!(
                "no channel `{name}`; the vehicle's channels are: {}",
                valid.join(", ")
            )
        }
    }

    /// Validates a description and prepares it.
    pub fn new(spec: VehicleSpec) -> Result<Self, SpecError> {
        let (hydrodynamics, geometry) = spec.hydrodynamics.resolve()?;
        spec.validate_resolved(&hydrodynamics)?;
        let rb = &spec.rigid_body;
        let r_g = Vector3::from(rb.r_g);
        let inertia = inertia_origin(rb);
        let m_rb = rigid_body_mass_matrix(rb.mass, &r_g, &inertia);
        let slices = match (&spec.hydrodynamics, &geometry) {
            (Hydrodynamics::Geometry(g), Some(fig)) => {
                HullSlices::new(&g.hull, fig.origin_from_nose, WATERLINE_SLICES)
            }
            _ => HullSlices::new(&spec.hull.capsule(), spec.hull.origin(), WATERLINE_SLICES),
        };
        let reference_density = spec.resolved_reference_density()?;
        let m_a = hydrodynamics.added_mass();
        let m_inv = (m_rb + m_a)
            .try_inverse()
            .ok_or_else(|| SpecError::new("hydrodynamics", "M_RB + M_A is singular"))?;
        let scale = VehicleScale {
            length: spec.hull.length,
            volume: slices.volume,
            hull: &slices,
        };
        let actuators = ActuatorSet::new(&spec.actuators, &scale)?;
        let allocator = spec
            .allocation
            .as_ref()
            .map(|a| Allocator::new(a, &actuators))
            .transpose()?;
        Ok(Self {
            actuators,
            allocator,
            r_g,
            r_b: Vector3::from(spec.buoyancy.r_b),
            inertia_origin: inertia,
            m_rb,
            m_a,
            m_inv,
            reference_density,
            hydrodynamics,
            geometry,
            slices,
            spec,
        })
    }

    /// M_RB and (M_RB + M_A)⁻¹ with point masses added to the file's rigid body (each a
    /// particle: `[[m I, −m S(r)], [m S(r), −m S(r)²]]`, Fossen 2011 eq. 3.44 with the
    /// parallel-axis inertia of eq. 3.37); `None` where the total is singular.
    pub fn mass_matrices(&self, masses: &[PointMass]) -> Option<MassMatrices> {
        let mut m_rb = self.m_rb;
        for p in masses {
            let s = smtrx(&p.position);
            m_rb += rigid_body_mass_matrix(p.mass, &p.position, &(-p.mass * s * s));
        }
        let m_inv = (m_rb + self.m_a).try_inverse()?;
        Some(MassMatrices { m_rb, m_inv })
    }

    /// Dry mass m \[kg\].
    pub fn mass(&self) -> f64 {
        self.spec.rigid_body.mass
    }

    /// ρ/ρ_ref \[-\]: how much denser the water is than the one the file's buoyancy, added mass
    /// and coefficients are given at (all of them are the water's density times geometry).
    pub fn density_ratio(&self, env: &super::Environment) -> f64 {
        env.density / self.reference_density
    }

    /// Buoyancy of the whole vehicle under water \[N\]: the weight of the displaced volume in this
    /// water, `ρ g ∇ = B_file (ρ/ρ_ref)(g/g₀)` (Archimedes; Fossen 2011 eq. 4.4). The one place
    /// B is computed ([`super::effects::Restoring`] scales it by the submerged fraction).
    pub fn buoyancy(&self, env: &super::Environment) -> f64 {
        self.spec.buoyancy.force * self.density_ratio(env) * (env.gravity / STANDARD_GRAVITY)
    }

    /// Displaced volume ∇ = B_file/(ρ_ref g₀) \[m³\].
    pub fn displaced_volume(&self) -> f64 {
        self.spec.buoyancy.force / (self.reference_density * STANDARD_GRAVITY)
    }

    /// Inertia tensor about the centre of gravity, `I_G = I_O + m S(r_G)²` \[kg·m²\]
    /// (parallel-axis theorem, Fossen 2011 eq. 3.37).
    pub fn inertia_cg(&self) -> Matrix3<f64> {
        let s = smtrx(&self.r_g);
        self.inertia_origin + self.mass() * s * s
    }

    /// The rigid body Rapier carries for contacts, with the file's mass: the scalar mass of the
    /// heave direction, `m + Z_ẇ` (M_A's (3, 3) entry, \[kg\]), the centre of gravity r_G and
    /// the inertia about it with M_A's rotational block added, `I_G + M_A,22` (symmetrized,
    /// \[kg·m²\]). A contact stops the body and its entrained water together, so Rapier, which
    /// knows one scalar mass, is given the one in which vehicles rest on the seabed: a REMUS
    /// (66 kg here against 30.5 kg dry) then presses on it with its whole net weight. Free
    /// flight does not depend on it (the plugin integrates the state and hands Rapier the force
    /// that gives this body the step's velocity change); see `plugins::contacts` for how its
    /// contact impulse is applied to the full M. [`Self::contact_mass_with`] adds the
    /// actuators' masses.
    pub fn contact_mass(&self) -> ContactMass {
        ContactMass {
            mass: self.mass() + self.m_a[(2, 2)].max(0.0),
            r_g: self.r_g,
            inertia: self.inertia_cg() + self.added_rotational_inertia(),
        }
    }

    /// M_A's rotational block, symmetrized \[kg·m²\].
    fn added_rotational_inertia(&self) -> Matrix3<f64> {
        let rot = self.m_a.fixed_view::<3, 3>(3, 3).into_owned();
        0.5 * (rot + rot.transpose())
    }

    /// The rigid body Rapier carries for the vehicle with its actuators acting at `acting` in
    /// water of density ρ \[kg/m³\] (the enabled `kinds`): [`Self::contact_mass_with`] the
    /// actuators' point masses where they change the mass (tank water, a shifted battery: what
    /// the plugin's Actuate hands Rapier), the file's [`Self::contact_mass`] otherwise.
    pub fn contact_mass_at(
        &self,
        acting: &[f64],
        density: f64,
        kinds: Option<&[&'static str]>,
    ) -> ContactMass {
        if !self.actuators.changes_mass() {
            return self.contact_mass();
        }
        let masses = self.actuators.point_masses_of(acting, density, kinds);
        self.contact_mass_with(&masses)
    }

    /// [`Self::contact_mass`] with the point masses `masses` added to the file's rigid body
    /// (tank water, a shifted battery: [`ActuatorSet::point_masses`]): the mass `m + Σ m_i`,
    /// the centre of gravity `(m r_G + Σ m_i r_i) / (m + Σ m_i)` and the inertia about it
    /// (Fossen 2011 eq. 3.37 for each point). The file's own where `masses` is empty.
    pub fn contact_mass_with(&self, masses: &[PointMass]) -> ContactMass {
        let file = self.contact_mass();
        if masses.is_empty() {
            return file;
        }
        let m = self.mass() + masses.iter().map(|p| p.mass).sum::<f64>();
        let first: Vector3<f64> = masses
            .iter()
            .fold(self.mass() * self.r_g, |acc, p| acc + p.mass * p.position);
        let r_g = first / m;
        let i_o = masses.iter().fold(self.inertia_origin, |acc, p| {
            let s = smtrx(&p.position);
            acc - p.mass * s * s
        });
        let s = smtrx(&r_g);
        ContactMass {
            mass: file.mass + (m - self.mass()),
            r_g,
            inertia: i_o + m * s * s + self.added_rotational_inertia(),
        }
    }

    /// Kinetic energy of body and entrained fluid, `½ νᵀ M ν` \[J\] (ν relative to the water).
    pub fn kinetic_energy(&self, nu: &Vector6<f64>) -> f64 {
        0.5 * (nu.transpose() * (self.m_rb + self.m_a) * nu)[(0, 0)]
    }
}

/// The rigid body Rapier carries for a vehicle ([`VehicleModel::contact_mass`]): the heave
/// mass with the entrained water \[kg\], the centre of gravity [m, body axes about the origin]
/// and the inertia about it with the added rotational inertia [kg·m², body axes].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactMass {
    /// `m + Z_ẇ` \[kg\].
    pub mass: f64,
    /// r_G \[m\].
    pub r_g: Vector3<f64>,
    /// `I_G + M_A,22` \[kg·m²\].
    pub inertia: Matrix3<f64>,
}
