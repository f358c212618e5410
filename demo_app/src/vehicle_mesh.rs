//! Meshes built from a vehicle file: the hull revolved from its profile (or, for an open-frame
//! ROV, a frame of tubes), the control fins (or the file's lifting surfaces), and its thrusters
//! ([`crate::thruster_visuals`]). Fins turn with their servos' actual deflection. Nothing here
//! is specific to one vehicle: a new vehicle file gets its look from its own dimensions.

use std::f32::consts::TAU;

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy_hydrodynamics::frames::ned_to_bevy;
use bevy_hydrodynamics::model::geometry::{CruciformFins, Fin, HullShape, SurfaceInput, surfaces};
use bevy_hydrodynamics::model::vehicle::Hydrodynamics;
use bevy_hydrodynamics::model::{FinDeflections, VehicleModel};
use bevy_hydrodynamics::nalgebra::Vector3;
use bevy_hydrodynamics::prelude::*;

use crate::scene::matte;
use crate::simulation::DemoVehicle;
use crate::thruster_visuals::spawn_thrusters;
use crate::tubes::{box_edges, tube_between};

/// The hull's outline: its shape and where the body origin is, aft of the nose \[m\].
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
    /// Span \[m\].
    pub span: f64,
    /// Chord \[m\].
    pub chord: f64,
    /// Deflections shown (low, high) \[rad\]: its servo's range within the fin's own limit; none
    /// for a fin that no control surface of the file moves.
    pub range: (f64, f64),
}

/// The range of the control surface that sets `input` \[rad\]; (0, 0) when none does.
fn servo_range(model: &VehicleModel, input: SurfaceInput) -> (f64, f64) {
    let set = &model.actuators;
    set.actuators
        .iter()
        .enumerate()
        .find(|(_, a)| {
            a.deflection(&a.initial_state())
                .is_some_and(|(role, _)| role == input)
        })
        .map_or((0.0, 0.0), |(i, _)| {
            let ch = &set.channels[set.channel_range(i).start];
            (ch.min, ch.max)
        })
}

impl FinLayout {
    fn new(fin: Fin, span: f64, chord: f64, model: &VehicleModel) -> Self {
        let (lo, hi) = servo_range(model, fin.input);
        let m = fin.max_deflection;
        Self {
            range: (lo.max(-m), hi.min(m)),
            fin,
            span,
            chord,
        }
    }
}

/// A cruciform set (the plugin's [`surfaces::cruciform`]) drawn with this span and chord.
fn cruciform_layouts(
    fins: &CruciformFins,
    root_radius: f64,
    model: &VehicleModel,
) -> Vec<FinLayout> {
    surfaces::cruciform(fins, root_radius)
        .into_iter()
        .map(|fin| FinLayout::new(fin, fins.span, fins.mean_chord, model))
        .collect()
}

/// The vehicle's fins: from its geometry where it has one; a cruciform in REMUS's proportions
/// for a coefficient model (which has rudder and stern-plane terms); none for a physical model.
pub fn fin_layouts(model: &VehicleModel) -> Vec<FinLayout> {
    let (shape, origin) = hull_profile(model);
    match &model.spec.hydrodynamics {
        Hydrodynamics::Geometry(g) => {
            let mut fins = g.fins.as_ref().map_or_else(Vec::new, |f| {
                cruciform_layouts(f, shape.radius(origin - f.x_post), model)
            });
            fins.extend(
                g.surfaces
                    .iter()
                    .map(|s| FinLayout::new(surfaces::surface(s), s.span, s.mean_chord, model)),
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
            cruciform_layouts(&fins, shape.radius(from_nose), model)
        }
        Hydrodynamics::Physical { .. } | Hydrodynamics::Surfaces(_) => Vec::new(),
    }
}

/// The deflection \[rad\] a fin shows for the servos' actual deflections (within its range).
pub fn deflection(layout: &FinLayout, actual: &FinDeflections) -> f64 {
    actual
        .of(layout.fin.input)
        .clamp(layout.range.0, layout.range.1)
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
/// `segments` around, in Bevy's local axes (body origin `origin` \[m\] aft of the nose). Normals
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
        app.add_systems(
            Update,
            (
                dress_vehicle,
                turn_fins,
                crate::thruster_visuals::spin_rotors,
                crate::fin_visuals::flap_fins,
            ),
        );
    }
}

/// The hull's colour.
const HULL_YELLOW: Color = Color::srgb(1.0, 0.74, 0.0);

fn dress_vehicle(
    mut commands: Commands,
    added: Query<(Entity, &HydroBody), Added<DemoVehicle>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for (entity, body) in &added {
        commands.entity(entity).insert(Visibility::default());
        let model = &body.model;
        let hull = matte(&mut materials, HULL_YELLOW, 0.45);
        let dark = matte(&mut materials, Color::srgb(0.08, 0.08, 0.09), 0.6);
        match frame_size(model) {
            Some(size) => spawn_frame(&mut commands, entity, model, size, &mut meshes, &hull),
            None => {
                let (shape, origin) = hull_profile(model);
                commands.spawn((
                    Name::new("hull"),
                    Mesh3d(meshes.add(hull_mesh(&shape, origin, 48, 32))),
                    MeshMaterial3d(hull),
                    Transform::IDENTITY,
                    ChildOf(entity),
                ));
            }
        }
        spawn_fins(&mut commands, entity, model, &mut meshes, &dark);
        spawn_thrusters(&mut commands, entity, model, &mut meshes, &dark);
        crate::fin_visuals::spawn_oscillating_fins(
            &mut commands,
            entity,
            model,
            &mut meshes,
            &dark,
        );
    }
}

fn spawn_fins(
    commands: &mut Commands,
    vehicle: Entity,
    model: &VehicleModel,
    meshes: &mut Assets<Mesh>,
    material: &Handle<StandardMaterial>,
) {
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
            MeshMaterial3d(material.clone()),
            Transform::from_translation(ned_to_bevy(&layout.fin.position)).with_rotation(base),
            FinVisual { layout, base, axis },
            ChildOf(vehicle),
        ));
    }
}

/// An open frame's box: length along body x, width along y, height along z \[m\].
pub fn frame_size(model: &VehicleModel) -> Option<Vector3<f64>> {
    let hull = &model.spec.hull;
    hull.open_frame
        .map(|(width, height)| Vector3::new(hull.length, width, height))
}

/// An open frame: its box of tubes, and a block of buoyancy foam along its top.
fn spawn_frame(
    commands: &mut Commands,
    vehicle: Entity,
    model: &VehicleModel,
    size: Vector3<f64>,
    meshes: &mut Assets<Mesh>,
    material: &Handle<StandardMaterial>,
) {
    let hull = &model.spec.hull;
    let centre = Vector3::new(hull.origin() - 0.5 * hull.length, 0.0, 0.0);
    let radius = (0.025 * size.min()) as f32;
    let tube = meshes.add(Cylinder::new(radius, 1.0).mesh().resolution(10));
    for (a, b) in box_edges(&centre, &size) {
        commands.spawn((
            Name::new("frame tube"),
            Mesh3d(tube.clone()),
            MeshMaterial3d(material.clone()),
            tube_between(&a, &b),
            ChildOf(vehicle),
        ));
    }
    // the foam: 90 % of the top face, a fifth of the height
    let foam = Vector3::new(0.9 * size.x, 0.9 * size.y, 0.2 * size.z);
    let at = centre - Vector3::new(0.0, 0.0, 0.5 * (size.z - foam.z));
    commands.spawn((
        Name::new("buoyancy foam"),
        Mesh3d(meshes.add(Cuboid::from_size(ned_to_bevy(&foam).abs()))),
        MeshMaterial3d(material.clone()),
        Transform::from_translation(ned_to_bevy(&at)),
        ChildOf(vehicle),
    ));
}

fn turn_fins(
    vehicles: Query<(&HydroBody, &ActuatorStates), With<DemoVehicle>>,
    mut fins: Query<(&ChildOf, &FinVisual, &mut Transform)>,
) {
    for (parent, fin, mut transform) in &mut fins {
        let Ok((body, states)) = vehicles.get(parent.parent()) else {
            continue;
        };
        let actual = body.model.actuators.deflections(&states.state);
        let angle = deflection(&fin.layout, &actual) as f32;
        transform.rotation = fin.base * Quat::from_axis_angle(fin.axis, angle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_hydrodynamics::frames::bevy_to_ned;

    use crate::options::shipped_vehicle as vehicle;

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
    fn the_x4_hulls_are_a_sphere_and_a_spheroid_of_their_file() {
        let (sphere, origin) = hull_profile(&vehicle("x4_auv_sphere.ron"));
        assert_eq!(sphere, HullShape::Sphere { diameter: 0.3 });
        assert!((origin - 0.15).abs() < 1e-12, "origin at the centre");
        let (spheroid, _) = hull_profile(&vehicle("x4_auv_ellipsoid.ron"));
        assert_eq!(
            spheroid,
            HullShape::ProlateSpheroid {
                length: 0.45,
                diameter: 0.3
            }
        );
        assert!(frame_size(&vehicle("x4_auv_sphere.ron")).is_none());
    }

    #[test]
    fn the_rov_frame_is_the_box_of_its_file() {
        let size = frame_size(&vehicle("rrc_rov.ron")).expect("an open frame");
        assert_eq!(size, Vector3::new(1.0, 0.9, 0.9));
        let edges = box_edges(&Vector3::zeros(), &size);
        assert_eq!(edges.len(), 12);
        // four edges along each axis, each as long as the box is on that axis
        for axis in 0..3 {
            let along: Vec<_> = edges
                .iter()
                .filter(|(a, b)| (b - a).normalize()[axis].abs() > 0.999)
                .collect();
            assert_eq!(along.len(), 4, "axis {axis}");
            for (a, b) in along {
                assert!(((b - a).norm() - size[axis]).abs() < 1e-12);
                for k in (0..3).filter(|k| *k != axis) {
                    assert!(
                        (a[k].abs() - 0.5 * size[k]).abs() < 1e-12,
                        "on the box's faces"
                    );
                }
            }
        }
        // a tube from one corner to the next spans it
        let (a, b) = &edges[0];
        let t = tube_between(a, b);
        let ends = [
            t.transform_point(Vec3::Y * 0.5),
            t.transform_point(Vec3::Y * -0.5),
        ];
        let mut got = [bevy_to_ned(ends[0]), bevy_to_ned(ends[1])];
        got.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        let mut want = [*a, *b];
        want.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-5, "{g} vs {w}");
        }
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
