//! The underwater scene: a seabed and a few rocks and structures (Rapier colliders, so a
//! vehicle that hits them stops there), the water surface seen from below, underwater light and
//! drifting particles that show speed. Fog is on the camera ([`crate::camera`]).

use bevy::asset::RenderAssetUsages;
use bevy::image::{ImageAddressMode, ImageSampler, ImageSamplerDescriptor};
use bevy::math::Affine2;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy_rapier3d::prelude::{Collider, RigidBody};

use crate::options::StartPlan;
use crate::simulation::DemoVehicle;

/// Half the side of the square seabed \[m\].
pub const SEABED_HALF_SIZE: f32 = 300.0;
/// The colour of the water far away (fog and background).
pub const WATER_COLOUR: Color = Color::srgb(0.02, 0.16, 0.24);

/// A fixed obstacle on the seabed.
#[derive(Component, Clone, Copy, Debug)]
pub enum Obstacle {
    /// A boulder, a sphere of this radius \[m\] half buried.
    Rock {
        /// Radius \[m\].
        radius: f32,
    },
    /// A square pillar standing on the seabed: half extents \[m\].
    Pillar {
        /// Half width, half height, half depth \[m\].
        half: Vec3,
    },
    /// A pipeline lying along the Bevy x axis.
    Pipe {
        /// Radius \[m\].
        radius: f32,
        /// Half length \[m\].
        half_length: f32,
    },
}

/// Marks the seabed.
#[derive(Component, Debug)]
pub struct Seabed;

/// A small deterministic generator (the scene is the same at every start).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / ((1u64 << 24) as f32)
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

/// The obstacles and where they stand (Bevy world, origin above the start point).
pub fn obstacles(seabed_y: f32) -> Vec<(Obstacle, Vec3)> {
    let mut rng = Lcg(20261213);
    let mut list = Vec::new();
    for _ in 0..24 {
        let radius = rng.range(0.8, 3.5);
        let (x, z) = (rng.range(-70.0, 70.0), rng.range(-90.0, 40.0));
        list.push((
            Obstacle::Rock { radius },
            Vec3::new(x, seabed_y + 0.3 * radius, z),
        ));
    }
    // a row of pillars beside the start heading (north = −z), a pipeline across it
    for k in 0..4 {
        let half = Vec3::new(0.6, 6.0, 0.6);
        let z = -15.0 - 25.0 * k as f32;
        for x in [-9.0, 9.0] {
            list.push((
                Obstacle::Pillar { half },
                Vec3::new(x, seabed_y + half.y, z),
            ));
        }
    }
    list.push((
        Obstacle::Pipe {
            radius: 0.5,
            half_length: 120.0,
        },
        Vec3::new(0.0, seabed_y + 0.5, -60.0),
    ));
    list
}

fn collider_of(obstacle: &Obstacle) -> (Collider, Quat) {
    match *obstacle {
        Obstacle::Rock { radius } => (Collider::ball(radius), Quat::IDENTITY),
        Obstacle::Pillar { half } => (Collider::cuboid(half.x, half.y, half.z), Quat::IDENTITY),
        Obstacle::Pipe {
            radius,
            half_length,
        } => (
            Collider::cylinder(half_length, radius),
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
        ),
    }
}

/// The seabed and the obstacles as fixed Rapier colliders (part of the simulation: the
/// replay test has them too).
pub struct SceneCollidersPlugin;

impl Plugin for SceneCollidersPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Startup, spawn_colliders);
    }
}

fn seabed_y(plan: &StartPlan) -> f32 {
    -(plan.seabed_depth as f32)
}

fn spawn_colliders(mut commands: Commands, plan: Res<StartPlan>) {
    let y = seabed_y(&plan);
    commands.spawn((
        Name::new("seabed"),
        Seabed,
        RigidBody::Fixed,
        Collider::cuboid(SEABED_HALF_SIZE, 1.0, SEABED_HALF_SIZE),
        Transform::from_xyz(0.0, y - 1.0, 0.0),
    ));
    for (obstacle, position) in obstacles(y) {
        let (collider, rotation) = collider_of(&obstacle);
        commands.spawn((
            Name::new("obstacle"),
            obstacle,
            RigidBody::Fixed,
            collider,
            Transform::from_translation(position).with_rotation(rotation),
        ));
    }
}

/// Meshes for the seabed and obstacles, the water surface, light and particles.
pub struct ScenePlugin;

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(ClearColor(WATER_COLOUR))
            .insert_resource(GlobalAmbientLight {
                color: Color::srgb(0.45, 0.7, 0.8),
                brightness: 500.0,
                affects_lightmapped_meshes: true,
            })
            .add_systems(Startup, (spawn_light_and_surface, spawn_particles))
            .add_systems(Update, (dress_seabed, dress_obstacles, wrap_particles));
    }
}

fn spawn_light_and_surface(
    mut commands: Commands,
    plan: Res<StartPlan>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        DirectionalLight {
            color: Color::srgb(0.88, 0.96, 1.0),
            illuminance: 22000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(10.0, 50.0, 20.0).looking_at(Vec3::ZERO, Vec3::Z),
    ));
    // light scattered back by the water and the seabed, from below and aside
    commands.spawn((
        DirectionalLight {
            color: Color::srgb(0.55, 0.8, 0.85),
            illuminance: 7000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(-20.0, -30.0, 10.0).looking_at(Vec3::ZERO, Vec3::Z),
    ));
    // the surface seen from below: its face points down
    let surface_y = -(plan.environment.surface as f32);
    let size = 2.0 * SEABED_HALF_SIZE;
    commands.spawn((
        Name::new("water surface"),
        Mesh3d(meshes.add(Plane3d::new(Vec3::NEG_Y, Vec2::splat(0.5 * size)).mesh())),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgba(0.45, 0.8, 0.9, 0.55),
            alpha_mode: AlphaMode::Blend,
            unlit: true,
            ..default()
        })),
        Transform::from_xyz(0.0, surface_y, 0.0),
    ));
}

/// A sand texture with a 10 m grid (one tile = 10 m), to judge distance and speed.
fn seabed_texture() -> Image {
    const N: usize = 128;
    let mut rng = Lcg(7);
    let mut data = Vec::with_capacity(N * N * 4);
    for y in 0..N {
        for x in 0..N {
            let line = x < 2 || y < 2;
            let grain = rng.range(-12.0, 12.0);
            let (r, g, b) = if line {
                (120.0, 112.0, 90.0)
            } else {
                (190.0 + grain, 176.0 + grain, 138.0 + grain)
            };
            data.extend_from_slice(&[r as u8, g as u8, b as u8, 255]);
        }
    }
    let mut image = Image::new(
        Extent3d {
            width: N as u32,
            height: N as u32,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.sampler = ImageSampler::Descriptor(ImageSamplerDescriptor {
        address_mode_u: ImageAddressMode::Repeat,
        address_mode_v: ImageAddressMode::Repeat,
        ..ImageSamplerDescriptor::linear()
    });
    image
}

fn dress_seabed(
    mut commands: Commands,
    seabed: Query<Entity, Added<Seabed>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
) {
    for entity in &seabed {
        commands.entity(entity).insert(Visibility::default());
        let size = 2.0 * SEABED_HALF_SIZE;
        let mesh = Plane3d::new(Vec3::Y, Vec2::splat(0.5 * size)).mesh();
        let material = StandardMaterial {
            base_color_texture: Some(images.add(seabed_texture())),
            perceptual_roughness: 1.0,
            uv_transform: Affine2::from_scale(Vec2::splat(size / 10.0)),
            ..default()
        };
        // the collider's top face is 1 m above its centre
        commands.spawn((
            Mesh3d(meshes.add(mesh)),
            MeshMaterial3d(materials.add(material)),
            Transform::from_xyz(0.0, 1.0, 0.0),
            ChildOf(entity),
        ));
    }
}

/// A plain material of this colour and roughness.
pub fn matte(
    materials: &mut Assets<StandardMaterial>,
    colour: Color,
    roughness: f32,
) -> Handle<StandardMaterial> {
    materials.add(StandardMaterial {
        base_color: colour,
        perceptual_roughness: roughness,
        ..default()
    })
}

fn dress_obstacles(
    mut commands: Commands,
    added: Query<(Entity, &Obstacle), Added<Obstacle>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    if added.is_empty() {
        return;
    }
    let rock = matte(&mut materials, Color::srgb(0.36, 0.34, 0.31), 0.95);
    let concrete = matte(&mut materials, Color::srgb(0.55, 0.55, 0.5), 0.8);
    let steel = matte(&mut materials, Color::srgb(0.62, 0.3, 0.12), 0.6);
    for (entity, obstacle) in &added {
        let (mesh, material) = match *obstacle {
            Obstacle::Rock { radius } => (Sphere::new(radius).mesh().ico(2).ok(), rock.clone()),
            Obstacle::Pillar { half } => {
                (Some(Cuboid::from_size(2.0 * half).into()), concrete.clone())
            }
            Obstacle::Pipe {
                radius,
                half_length,
            } => (
                Some(
                    Cylinder::new(radius, 2.0 * half_length)
                        .mesh()
                        .resolution(16)
                        .into(),
                ),
                steel.clone(),
            ),
        };
        if let Some(mesh) = mesh {
            commands
                .entity(entity)
                .insert((Mesh3d(meshes.add(mesh)), MeshMaterial3d(material)));
        }
    }
}

/// A drifting speck of marine snow; the specks stay in a box around the vehicle.
#[derive(Component, Debug)]
pub struct Particle;

/// Side of the box of particles around the vehicle \[m\].
const PARTICLE_BOX: f32 = 40.0;

fn spawn_particles(
    mut commands: Commands,
    plan: Res<StartPlan>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let mesh = meshes.add(Sphere::new(0.025).mesh().uv(6, 4));
    let material = materials.add(StandardMaterial {
        base_color: Color::srgb(0.85, 0.92, 0.9),
        unlit: true,
        ..default()
    });
    let mut rng = Lcg(99);
    let centre = Vec3::new(0.0, -(plan.initial.position.z as f32), 0.0);
    for _ in 0..600 {
        let offset = Vec3::new(rng.next(), rng.next(), rng.next()) - Vec3::splat(0.5);
        commands.spawn((
            Particle,
            Mesh3d(mesh.clone()),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(centre + offset * PARTICLE_BOX),
        ));
    }
}

fn wrap_particles(
    vehicle: Query<&Transform, (With<DemoVehicle>, Without<Particle>)>,
    mut particles: Query<&mut Transform, With<Particle>>,
) {
    let Ok(centre) = vehicle.single().map(|t| t.translation) else {
        return;
    };
    for mut t in &mut particles {
        let d = t.translation - centre;
        let wrapped = (d / PARTICLE_BOX + Vec3::splat(0.5)).fract_gl() - Vec3::splat(0.5);
        t.translation = centre + wrapped * PARTICLE_BOX;
    }
}
