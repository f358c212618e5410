//! Every component and resource a user sees of a vehicle derives `Reflect` and is registered by
//! its plugin: read here through the type registry alone, as an inspector or Bevy's remote
//! protocol reads them.

use std::path::Path;

use bevy::ecs::reflect::{ReflectComponent, ReflectResource};
use bevy::prelude::*;
use bevy::reflect::serde::ReflectSerializer;
use bevy::reflect::{GetPath, TypeRegistry};
use bevy_hydrodynamics::prelude::*;
use hydro_scenario::scenario;
use hydro_scenario::simulation::Simulation;

/// REMUS with its sensor suite and autopilot, 1 s into its dive.
fn flying() -> Simulation {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/remus_sensor_suite.ron");
    let loaded = scenario::load(&path, &[]).expect("a shipped scenario");
    let mut sim = Simulation::new(loaded);
    for _ in 0..100 {
        assert!(sim.step().is_none());
    }
    sim
}

/// The component or resource of type path `path` as JSON, read through its registration.
fn as_json(
    world: &World,
    registry: &TypeRegistry,
    entity: Entity,
    path: &str,
) -> serde_json::Value {
    let registration = registry
        .get_with_type_path(path)
        .unwrap_or_else(|| panic!("{path} is registered"));
    let component = registration
        .data::<ReflectComponent>()
        .unwrap_or_else(|| panic!("{path} reflects a component (a resource is one)"));
    // a resource is a component of an entity of its own
    let owner = if registration.data::<ReflectResource>().is_some() {
        let id = world.components().get_id(registration.type_id());
        let id = id.unwrap_or_else(|| panic!("{path} is in the world"));
        world.resource_entities().get(id).expect("its entity")
    } else {
        entity
    };
    let value: &dyn Reflect = component
        .reflect(world.entity(owner))
        .unwrap_or_else(|| panic!("{path} is there"));
    let json = serde_json::to_value(ReflectSerializer::new(value.as_partial_reflect(), registry));
    let json = json.unwrap_or_else(|e| panic!("{path} serializes: {e}"));
    json[path].clone()
}

#[test]
fn a_vehicles_components_and_the_plugins_resources_read_through_the_type_registry() {
    let sim = flying();
    let world = sim.app.world();
    let registry = world.resource::<AppTypeRegistry>().read();
    let state = world.get::<HydroState>(sim.vehicle()).expect("a body");
    // the state, as serde writes nalgebra's vectors: ν's six numbers, bit for bit
    let json = as_json(
        world,
        &registry,
        sim.vehicle(),
        "bevy_hydrodynamics::components::HydroState",
    );
    let nu: Vec<f64> = serde_json::from_value(json["nu"].clone()).expect("ν as numbers");
    assert_eq!(nu, state.nu.as_slice());
    // a plain struct's fields by name: the commands, in their channels' order
    let reg = registry
        .get_with_type_path("bevy_hydrodynamics::components::Controls")
        .expect("Controls registered");
    let controls = reg.data::<ReflectComponent>().expect("a component");
    let controls = controls
        .reflect(world.entity(sim.vehicle()))
        .expect("controls");
    let propeller = controls.reflect_path("values[0]").expect("a first value");
    assert_eq!(propeller.try_downcast_ref::<f64>(), Some(&25.0));
    // the water and a count, as resources
    let water = as_json(
        world,
        &registry,
        sim.vehicle(),
        "bevy_hydrodynamics::components::WaterEnvironment",
    );
    assert_eq!(water["density"], serde_json::json!(1030.0), "{water}");
    let steps = as_json(
        world,
        &registry,
        sim.vehicle(),
        "bevy_hydrodynamics::components::HydroStepCount",
    );
    assert_eq!(steps, serde_json::json!(100));
    // every other component the vehicle carries and every resource, each readable
    for path in [
        "components::ActuatorStates",
        "components::ExternalGeneralizedForce",
        "components::EarthPose",
        "components::ContactForces",
        "components::HydroSettings",
        "components::HydroIntegrator",
        "components::RapierParked",
        "components::ParkInRapier",
        "components::FloatingOrigin",
    ] {
        let json = as_json(
            world,
            &registry,
            sim.vehicle(),
            &format!("bevy_hydrodynamics::{path}"),
        );
        assert!(!json.is_null(), "{path}: {json}");
    }
    // a thrust allocation's (REMUS has none)
    let allocation = registry.get_with_type_path("bevy_hydrodynamics::components::Allocation");
    assert!(allocation.is_some_and(|r| r.data::<ReflectComponent>().is_some()));
    // the model and the sensors and autopilot, which hold the pure model's types: reflected
    // whole (opaque), with their Debug text
    for path in [
        "components::HydroBody",
        "plugins::control::Autopilot",
        "plugins::sensors::DepthSensor",
        "plugins::sensors::Compass",
        "plugins::sensors::Imu",
        "plugins::sensors::Dvl",
        "plugins::sensors::Gps",
    ] {
        let path = format!("bevy_hydrodynamics::{path}");
        let registration = registry
            .get_with_type_path(&path)
            .unwrap_or_else(|| panic!("{path} is registered"));
        let component = registration
            .data::<ReflectComponent>()
            .expect("a component");
        let value = component
            .reflect(world.entity(sim.vehicle()))
            .unwrap_or_else(|| panic!("the vehicle has a {path}"));
        assert!(!format!("{value:?}").is_empty());
    }
}
