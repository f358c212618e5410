//! Meshes built from a vehicle file: the hull revolved from its profile, the control fins (or
//! the file's lifting surfaces) and a propeller. Fins turn with the commanded angles and the
//! propeller spins with the thrust command. Nothing here is specific to one vehicle: a new
//! vehicle file gets its look from its own dimensions.

use std::f32::consts::TAU;

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::model::geometry::{CruciformFins, Fin, HullShape, SurfaceInput, surfaces};
use bevy_hydrodynamics::model::vehicle::{ControlLimits, Hydrodynamics};
use bevy_hydrodynamics::model::{ControlInputs, VehicleModel};
use bevy_hydrodynamics::nalgebra::Vector3;
use bevy_hydrodynamics::prelude::*;

use crate::scene::matte;
use crate::simulation::DemoVehicle;

/// The hull's outline: its shape and where the body origin is, aft of the nose [m].
pub fn hull_profile(model: &VehicleModel) -> (HullShape, f64) {
    if let Hydrodynamics::Geometry(g) = &model.spec.hydrodynamics {
        let origin = model
            .geometry
            .as_ref()
            .map_or(model.spec.hull.origin(), |f| f.origin_from_nose);
        return (g.hull.clone(), origin);
    }
    let hull = &model.spec.hull;
    let (l, d) = (hull.length, hull.diameter);
    let shape = if l < 1.05 * d {
        HullShape::Sphere { diameter: d }
    } else if l < 3.0 * d {
        HullShape::ProlateSpheroid {
            length: l,
            diameter: d,
        }
    } else {
        // a torpedo in REMUS's proportions (Prestero Table 2.1): Myring nose and tail
        HullShape::Myring {
            a: 0.12 * l,
            a_offset: 0.0,
            b: 0.56 * l,
            c: 0.32 * l,
            c_offset: 0.0,
            n: 2.0,
            theta: 0.436,
            d,
        }
    };
    (shape, hull.origin())
}

/// One movable or fixed lifting surface as drawn: the plugin's own [`Fin`] (position, span and
/// lead directions, the command that turns it — the same the physics uses) with its size.
#[derive(Clone, Debug, PartialEq)]
pub struct FinLayout {
    /// The fin as the physics sees it; `fin.position` is the centre of the drawn box.
    pub fin: Fin,
    /// Span [m].
    pub span: f64,
    /// Chord [m].
    pub chord: f64,
    /// Largest deflection shown [rad]: the vehicle's limit for its command and the fin's own.
    pub limit: f64,
}

impl FinLayout {
    fn new(fin: Fin, span: f64, chord: f64, limits: &ControlLimits) -> Self {
        let limit = match fin.input {
            SurfaceInput::Rudder => limits.rudder,
            SurfaceInput::SternPlane => limits.stern_plane,
            SurfaceInput::Fixed => 0.0,
        }
        .min(fin.max_deflection);
        Self {
            fin,
            span,
            chord,
            limit,
        }
    }
}

/// A cruciform set (the plugin's [`surfaces::cruciform`]) drawn with this span and chord.
fn cruciform_layouts(
    fins: &CruciformFins,
    root_radius: f64,
    limits: &ControlLimits,
) -> Vec<FinLayout> {
    surfaces::cruciform(fins, root_radius)
        .into_iter()
        .map(|fin| FinLayout::new(fin, fins.span, fins.mean_chord, limits))
        .collect()
}

/// The vehicle's fins: from its geometry where it has one; a cruciform in REMUS's proportions
/// for a coefficient model (which has rudder and stern-plane terms); none for a physical model.
pub fn fin_layouts(model: &VehicleModel) -> Vec<FinLayout> {
    let (shape, origin) = hull_profile(model);
    let limits = &model.spec.limits;
    match &model.spec.hydrodynamics {
        Hydrodynamics::Geometry(g) => {
            let mut fins = g.fins.as_ref().map_or_else(Vec::new, |f| {
                cruciform_layouts(f, shape.radius(origin - f.x_post), limits)
            });
            fins.extend(
                g.surfaces
                    .iter()
                    .map(|s| FinLayout::new(surfaces::surface(s), s.span, s.mean_chord, limits)),
            );
            fins
        }
        Hydrodynamics::Coefficients(_) => {
            // only the layout is drawn: the coefficients hold the fin forces
            let d = shape.max_diameter();
            let from_nose = 0.9 * shape.length();
            let (span, chord) = (0.4 * d, 0.45 * d);
            let x_post = origin - from_nose;
            let fins = CruciformFins {
                section: "drawn only".into(),
                area: span * chord,
                span,
                mean_chord: chord,
                x_post,
                x_range: [x_post - 0.5 * chord, x_post + 0.5 * chord],
                lift_efficiency: 0.9,
                crossflow_drag: 0.6,
                stall_angle: 0.25,
            };
            cruciform_layouts(&fins, shape.radius(from_nose), limits)
        }
        Hydrodynamics::Physical { .. } | Hydrodynamics::Surfaces(_) => Vec::new(),
    }
}

/// The deflection [rad] a fin shows for `inputs` (clamped to its limit).
pub fn deflection(layout: &FinLayout, inputs: &ControlInputs) -> f64 {
    let command = match layout.fin.input {
        SurfaceInput::Rudder => inputs.rudder,
        SurfaceInput::SternPlane => inputs.stern_plane,
        SurfaceInput::Fixed => 0.0,
    };
    command.clamp(-layout.limit, layout.limit)
}

/// Mesh vertices in Bevy's local axes, given in body axes.
#[derive(Default)]
struct Vertices {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
}

impl Vertices {
    fn push(&mut self, p: Vector3<f64>, n: Vector3<f64>) {
        self.positions.push(ned_to_bevy(&p).to_array());
        self.normals.push(ned_to_bevy(&n.normalize()).to_array());
    }
}

/// A surface of revolution of `shape` about body x, `rings` stations from nose to tail and
/// `segments` around, in Bevy's local axes (body origin `origin` [m] aft of the nose). Normals
/// are the profile's: at station s the outward normal is (R′(s), cos φ, sin φ)/√(1 + R′²) in
/// body axes; blunt ends are closed by flat discs.
pub fn hull_mesh(shape: &HullShape, origin: f64, rings: usize, segments: usize) -> Mesh {
    let l = shape.length();
    let radius = |s: f64| shape.radius(s.clamp(1e-9 * l, l * (1.0 - 1e-9)));
    // stations crowded towards the ends, where the radius changes fastest
    let stations: Vec<f64> = (0..=rings)
        .map(|i| 0.5 * l * (1.0 - (std::f64::consts::PI * i as f64 / rings as f64).cos()))
        .collect();
    let mut vertices = Vertices::default();
    let h = 1e-5 * l;
    for &s in &stations {
        let r = radius(s);
        let slope = (radius(s + h) - radius(s - h)) / (2.0 * h);
        for j in 0..=segments {
            let phi = TAU as f64 * j as f64 / segments as f64;
            let (c, sn) = (phi.cos(), phi.sin());
            vertices.push(
                Vector3::new(origin - s, r * c, r * sn),
                Vector3::new(slope, c, sn),
            );
        }
    }
    let row = segments + 1;
    let mut indices = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = ((i * row + j) as u32, ((i + 1) * row + j) as u32);
            // counter-clockwise seen from outside
            indices.extend_from_slice(&[a, b, a + 1, b, b + 1, a + 1]);
        }
    }
    // blunt ends (a flat nose or tail) are closed by a disc of their own vertices
    for (s, forward) in [(0.0, true), (l, false)] {
        let r = shape.radius(s);
        if r <= 1e-6 {
            continue;
        }
        let axis = Vector3::new(if forward { 1.0 } else { -1.0 }, 0.0, 0.0);
        let centre = vertices.positions.len() as u32;
        vertices.push(Vector3::new(origin - s, 0.0, 0.0), axis);
        for j in 0..=segments {
            let phi = TAU as f64 * j as f64 / segments as f64;
            vertices.push(Vector3::new(origin - s, r * phi.cos(), r * phi.sin()), axis);
        }
        for j in 0..segments as u32 {
            let (a, b) = (centre + 1 + j, centre + 2 + j);
            if forward {
                indices.extend_from_slice(&[centre, b, a]);
            } else {
                indices.extend_from_slice(&[centre, a, b]);
            }
        }
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, vertices.positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, vertices.normals)
    .with_inserted_indices(Indices::U32(indices))
}

/// A fin on the vehicle, turned by its command.
#[derive(Component, Clone, Debug)]
pub struct FinVisual {
    /// Its layout.
    pub layout: FinLayout,
    /// Its rotation at zero deflection.
    pub base: Quat,
    /// Bevy-local axis a positive deflection turns it about.
    pub axis: Vec3,
}

/// The propeller, spun by the thrust command.
#[derive(Component, Clone, Debug, Default)]
pub struct PropellerVisual {
    /// Blade angle [rad].
    pub angle: f32,
}

/// Propeller speed at command 1, for show [rev/s].
const PROPELLER_REV_PER_S: f32 = 4.0;

/// The box's axes for a fin: local X along the chord (forward), Y along the span; and the axis
/// (±Y) about which a positive command turns the leading edge towards the fin's `lead`.
fn fin_frame(fin: &Fin) -> (Quat, Vec3) {
    let x = ned_to_bevy(&Vector3::x());
    let y = ned_to_bevy(&fin.span).normalize();
    let z = x.cross(y);
    let base = Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize();
    // a rotation θ about local Y moves the leading edge (+X) towards −Z
    let lead = ned_to_bevy(&fin.lead);
    let sign = if (-z).dot(lead) >= 0.0 { 1.0 } else { -1.0 };
    (base, Vec3::Y * sign)
}

/// Builds and animates the vehicle's meshes.
pub struct VehicleVisualsPlugin;

impl Plugin for VehicleVisualsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Update, (dress_vehicle, turn_fins, spin_propeller));
    }
}

fn dress_vehicle(
    mut commands: Commands,
    added: Query<(Entity, &HydroBody), Added<DemoVehicle>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (entity, body) in &added {
        commands.entity(entity).insert(Visibility::default());
        let model = &body.model;
        let (shape, origin) = hull_profile(model);
        let hull = matte(&mut materials, Color::srgb(1.0, 0.74, 0.0), 0.45);
        let dark = matte(&mut materials, Color::srgb(0.08, 0.08, 0.09), 0.6);
        commands.spawn((
            Name::new("hull"),
            Mesh3d(meshes.add(hull_mesh(&shape, origin, 48, 32))),
            MeshMaterial3d(hull),
            Transform::IDENTITY,
            ChildOf(entity),
        ));
        for layout in fin_layouts(model) {
            let (base, axis) = fin_frame(&layout.fin);
            let size = Vec3::new(
                layout.chord as f32,
                layout.span as f32,
                0.12 * layout.chord as f32,
            );
            commands.spawn((
                Name::new("fin"),
                Mesh3d(meshes.add(Cuboid::from_size(size))),
                MeshMaterial3d(dark.clone()),
                Transform::from_translation(ned_to_bevy(&layout.fin.position)).with_rotation(base),
                FinVisual { layout, base, axis },
                ChildOf(entity),
            ));
        }
        if model.spec.propeller.thrust != 0.0 {
            spawn_propeller(&mut commands, entity, &shape, origin, &mut meshes, dark);
        }
    }
}

fn spawn_propeller(
    commands: &mut Commands,
    vehicle: Entity,
    shape: &HullShape,
    origin: f64,
    meshes: &mut Assets<Mesh>,
    material: Handle<StandardMaterial>,
) {
    let l = shape.length();
    let d = shape.max_diameter() as f32;
    let hub_at = Vector3::new(origin - l - 0.02 * l, 0.0, 0.0);
    let hub = commands
        .spawn((
            Name::new("propeller"),
            PropellerVisual::default(),
            Transform::from_translation(ned_to_bevy(&hub_at)),
            Visibility::default(),
            ChildOf(vehicle),
        ))
        .id();
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.09 * d).mesh().uv(12, 8))),
        MeshMaterial3d(material.clone()),
        ChildOf(hub),
    ));
    let blade = meshes.add(Cuboid::new(0.16 * d, 0.42 * d, 0.02 * d));
    for k in 0..3 {
        let around = Quat::from_rotation_z(TAU * k as f32 / 3.0);
        commands.spawn((
            Mesh3d(blade.clone()),
            MeshMaterial3d(material.clone()),
            Transform::from_rotation(around)
                .mul_transform(Transform::from_xyz(0.0, 0.25 * d, 0.0))
                .with_rotation(around * Quat::from_rotation_y(0.5)),
            ChildOf(hub),
        ));
    }
}

fn turn_fins(
    vehicles: Query<&Controls, With<DemoVehicle>>,
    mut fins: Query<(&ChildOf, &FinVisual, &mut Transform)>,
) {
    for (parent, fin, mut transform) in &mut fins {
        let Ok(controls) = vehicles.get(parent.parent()) else {
            continue;
        };
        let angle = deflection(&fin.layout, &controls.0) as f32;
        transform.rotation = fin.base * Quat::from_axis_angle(fin.axis, angle);
    }
}

fn spin_propeller(
    time: Res<Time<Virtual>>,
    vehicles: Query<(&Controls, &HydroBody), With<DemoVehicle>>,
    mut propellers: Query<(&ChildOf, &mut PropellerVisual, &mut Transform)>,
) {
    for (parent, mut propeller, mut transform) in &mut propellers {
        let Ok((controls, body)) = vehicles.get(parent.parent()) else {
            continue;
        };
        let n = controls.0.clamped(&body.model.spec.limits).propeller as f32;
        propeller.angle =
            (propeller.angle + TAU * PROPELLER_REV_PER_S * n * time.delta_secs()) % TAU;
        // the shaft is body x, Bevy-local −Z
        transform.rotation = Quat::from_rotation_z(-propeller.angle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_hydrodynamics::files::load_vehicle;
    use bevy_hydrodynamics::frames::bevy_to_ned;

    fn vehicle(name: &str) -> VehicleModel {
        let path = crate::options::assets_dir().join("vehicles").join(name);
        load_vehicle(&path, &[]).expect("vehicle file")
    }

    /// Where the trailing edge of `fin` goes (body axes) at deflection `angle`.
    fn trailing_edge(fin: &FinLayout, angle: f32) -> Vector3<f64> {
        let (base, axis) = fin_frame(&fin.fin);
        let rotation = base * Quat::from_axis_angle(axis, angle);
        let edge = rotation * Vec3::new(-0.5 * fin.chord as f32, 0.0, 0.0);
        bevy_to_ned(edge)
    }

    #[test]
    fn fins_deflect_the_way_the_model_signs_say() {
        for name in ["remus100.ron", "remus100_geometry.ron"] {
            let fins = fin_layouts(&vehicle(name));
            assert_eq!(fins.len(), 4, "{name}: a cruciform");
            for fin in &fins {
                let zero = trailing_edge(fin, 0.0);
                assert!(zero.x < 0.0 && zero.y.abs() < 1e-6 && zero.z.abs() < 1e-6);
                let edge = trailing_edge(fin, 0.2);
                match fin.fin.input {
                    // δr > 0: trailing edge to port (−y)
                    SurfaceInput::Rudder => assert!(edge.y < -0.01 * fin.chord, "{name}: {edge}"),
                    // δs > 0: trailing edge down (+z)
                    SurfaceInput::SternPlane => {
                        assert!(edge.z > 0.01 * fin.chord, "{name}: {edge}")
                    }
                    SurfaceInput::Fixed => {}
                }
            }
        }
    }

    #[test]
    fn a_physical_model_has_no_fins() {
        assert!(fin_layouts(&vehicle("sphere.ron")).is_empty());
    }

    #[test]
    fn the_hull_mesh_follows_the_profile_with_outward_normals() {
        let model = vehicle("remus100_geometry.ron");
        let (shape, origin) = hull_profile(&model);
        let mesh = hull_mesh(&shape, origin, 48, 32);
        let Some(bevy::mesh::VertexAttributeValues::Float32x3(positions)) =
            mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("positions");
        };
        let Some(bevy::mesh::VertexAttributeValues::Float32x3(normals)) =
            mesh.attribute(Mesh::ATTRIBUTE_NORMAL)
        else {
            panic!("normals");
        };
        let (mut nose, mut tail) = (f64::NEG_INFINITY, f64::INFINITY);
        for (p, n) in positions.iter().zip(normals) {
            let p = bevy_to_ned(Vec3::from_array(*p));
            let n = bevy_to_ned(Vec3::from_array(*n));
            let s = origin - p.x;
            let r = (p.y * p.y + p.z * p.z).sqrt();
            assert!(
                (r - shape.radius(s.clamp(1e-6, shape.length() - 1e-6))).abs() < 1e-3 || r < 1e-6
            );
            if r > 0.3 * shape.max_diameter() {
                let radial = Vector3::new(0.0, p.y, p.z) / r;
                assert!(
                    n.dot(&radial) > 0.0,
                    "normal points out at s = {s}: n = {n}, p = {p}, r = {r}"
                );
                // on the parallel middle body the normal is radial
                let slope = (shape.radius(s + 1e-4) - shape.radius(s - 1e-4)) / 2e-4;
                if slope.abs() < 1e-6 {
                    assert!(n.dot(&radial) > 0.99, "radial normal at s = {s}");
                }
            }
            nose = nose.max(p.x);
            tail = tail.min(p.x);
        }
        assert!(
            (nose - origin).abs() < 1e-4,
            "nose at the origin's distance ahead"
        );
        assert!(
            (nose - tail - shape.length()).abs() < 1e-3,
            "the hull's length"
        );
    }
}
