//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use bevy_hydrodynamics::files::load_vehicle;
use bevy_hydrodynamics::model::vehicle::{BuoyancySpec, HullSpec, RigidBodySpec};
use bevy_hydrodynamics::model::{
    Environment, Hydrodynamics, PhysicalHydrodynamics, VehicleModel, VehicleSpec,
};
use hydro_scenario::record::{Row, Summary};
use hydro_scenario::run::run_with;
use hydro_scenario::scenario::{
    self, DivergenceSpec, InitialSpec, InputSchedule, InputStep, LoadedScenario, RecordSpec,
    Scenario,
};

/// The repository's `assets/` folder.
pub fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// A shipped vehicle with overrides.
pub fn vehicle(file: &str, overrides: &[&str]) -> VehicleModel {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load_vehicle(&assets().join("vehicles").join(file), &o).unwrap_or_else(|e| panic!("{e}"))
}

/// A shipped scenario with overrides.
pub fn scenario(file: &str, overrides: &[&str]) -> LoadedScenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(&assets().join("scenarios").join(file), &o).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs a shipped scenario with overrides; returns its summary and every step's row (panics if
/// it diverges).
pub fn run(file: &str, overrides: &[&str]) -> (Summary, Vec<Row>) {
    let mut rows = Vec::new();
    let summary = run_with(scenario(file, overrides), |r| {
        rows.push(r.clone());
        Ok(())
    })
    .expect("run");
    assert!(summary.diverged.is_none(), "{file}: {:?}", summary.diverged);
    (summary, rows)
}

/// The error text of loading the scenario file `path` with overrides (panics if it loads).
pub fn load_error_at(path: &Path, overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match scenario::load(path, &o) {
        Ok(_) => panic!("{} {overrides:?} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

/// Commands from `t` on, by channel.
pub fn commands(t: f64, commands: &[(&str, f64)]) -> InputStep {
    InputStep {
        t,
        commands: commands.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        allocation: None,
    }
}

/// A scenario around an in-memory vehicle.
pub fn custom(
    vehicle: VehicleModel,
    initial: InitialSpec,
    inputs: Vec<InputStep>,
    duration: f64,
    dt: f64,
) -> LoadedScenario {
    let scenario = Scenario {
        vehicle: "<test>".into(),
        vehicle_overrides: vec![],
        initial,
        environment: Environment::default(),
        inputs,
        autopilot: None,
        controllers: Vec::new(),
        sensors: None,
        seabed: None,
        policy: None,
        duration,
        dt,
        integrator: Default::default(),
        record: RecordSpec::default(),
        divergence: DivergenceSpec::default(),
        fleet: None,
        expect: Vec::new(),
    };
    let initial_actuators = scenario
        .initial_actuators(&vehicle)
        .unwrap_or_else(|e| panic!("{e}"));
    let schedule = InputSchedule::new(
        &scenario.inputs,
        &vehicle,
        initial_actuators.commands.clone(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    LoadedScenario {
        path: PathBuf::from("<test>"),
        scenario,
        vehicle_path: PathBuf::from("<test>"),
        vehicle: Arc::new(vehicle),
        initial_actuators,
        schedule,
        autopilot: None,
        policy: None,
    }
}

/// A neutrally buoyant sphere of radius 0.2 m in water of 1030 kg/m³ with the given ratio of
/// added mass to mass on the translational diagonal (a real sphere: M_A/m = ½ ρ_water/ρ_body).
pub fn sphere(ratio: f64) -> VehicleModel {
    let radius: f64 = 0.2;
    let volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let mass = 1030.0 * volume;
    let inertia = 0.4 * mass * radius * radius;
    let mut m_a = vec![[0.0; 6]; 6];
    for (i, row) in m_a.iter_mut().enumerate().take(3) {
        row[i] = ratio * mass;
    }
    VehicleModel::new(VehicleSpec {
        name: format!("sphere M_A/m = {ratio}"),
        rigid_body: RigidBodySpec {
            mass,
            r_g: [0.0; 3],
            inertia: [inertia; 3],
            products_of_inertia: [0.0; 3],
        },
        buoyancy: BuoyancySpec {
            neutral: false,
            force: mass * 9.81,
            r_b: [0.0; 3],
        },
        hydrodynamics: Hydrodynamics::Physical(PhysicalHydrodynamics {
            added_mass: m_a,
            linear_damping: [0.0; 6],
            quadratic_damping: [0.0; 6],
        }),
        actuators: vec![],
        allocation: None,
        hull: HullSpec {
            length: 2.0 * radius,
            diameter: 2.0 * radius,
            origin_from_nose: None,
            open_frame: None,
        },
        reference_density: None,
    })
    .expect("valid sphere")
}

/// Start at `position` (NED, m), level, heading north, with body velocity ν.
pub fn at(position: [f64; 3], velocity: [f64; 6]) -> InitialSpec {
    InitialSpec {
        position,
        attitude: [0.0; 3],
        velocity,
        actuators: Default::default(),
    }
}

/// A rotating-body test vehicle: CG offset on every axis, products of inertia, a full
/// symmetric added-mass matrix with off-diagonal couplings, and damping.
pub fn coupled_spec() -> VehicleSpec {
    let mut m_a = [[0.0; 6]; 6];
    let diag = [12.0, 40.0, 45.0, 0.3, 6.0, 5.5];
    for i in 0..6 {
        m_a[i][i] = diag[i];
    }
    for (i, j, v) in [
        (1, 5, 2.0),
        (2, 4, -2.5),
        (0, 4, 0.4),
        (3, 5, 0.05),
        (1, 3, 0.2),
    ] {
        m_a[i][j] = v;
        m_a[j][i] = v;
    }
    VehicleSpec {
        name: "coupled".into(),
        rigid_body: RigidBodySpec {
            mass: 30.0,
            r_g: [0.02, -0.01, 0.03],
            inertia: [0.4, 3.5, 3.6],
            products_of_inertia: [0.01, -0.02, 0.015],
        },
        buoyancy: BuoyancySpec {
            neutral: false,
            force: 300.0,
            r_b: [0.0, 0.0, 0.0],
        },
        hydrodynamics: Hydrodynamics::Physical(PhysicalHydrodynamics {
            added_mass: m_a.to_vec(),
            linear_damping: [2.0, 8.0, 8.0, 0.2, 3.0, 3.0],
            quadratic_damping: [1.6, 130.0, 130.0, 0.1, 9.0, 9.0],
        }),
        actuators: vec![],
        allocation: None,
        hull: HullSpec {
            length: 1.3,
            diameter: 0.2,
            origin_from_nose: None,
            open_frame: None,
        },
        reference_density: None,
    }
}

pub fn coupled() -> VehicleModel {
    VehicleModel::new(coupled_spec()).expect("valid test vehicle")
}

/// [`coupled`] with W = B and r_G = r_B, so that it has no restoring force at all.
pub fn coupled_neutral() -> VehicleModel {
    let mut spec = coupled_spec();
    spec.rigid_body.r_g = [0.0; 3];
    spec.buoyancy.force = spec.rigid_body.mass * 9.81;
    VehicleModel::new(spec).expect("valid")
}

/// Runs a shipped scenario; every recorded row and the summary.
pub fn run_rows(
    file: &str,
    overrides: &[&str],
) -> (
    Vec<hydro_scenario::record::Row>,
    hydro_scenario::record::Summary,
) {
    let mut rows = Vec::new();
    let summary = hydro_scenario::run::run_with(scenario(file, overrides), |row| {
        rows.push(row.clone());
        Ok(())
    })
    .expect("run");
    assert!(
        summary.diverged.is_none(),
        "{file} diverged: {:?}",
        summary.diverged
    );
    (rows, summary)
}

/// Column `name` of a vehicle's telemetry rows (a channel, `name.state` or `name.output`).
pub fn column(
    vehicle: &VehicleModel,
    rows: &[hydro_scenario::record::Row],
    name: &str,
) -> Vec<f64> {
    let set = &vehicle.actuators;
    let n = set.channels.len();
    let k = if let Some(k) = set.channel(name) {
        k
    } else if let Some(k) = set.state_names().iter().position(|s| s == name) {
        n + k
    } else {
        let k = set.output_names().iter().position(|s| s == name);
        n + set.state_names().len() + k.unwrap_or_else(|| panic!("no column {name}"))
    };
    rows.iter()
        .map(|r| {
            if k < n {
                r.commands[k]
            } else {
                r.actuators[k - n]
            }
        })
        .collect()
}

/// How far Bevy + Rapier and the model-alone integrator came apart over a run.
#[derive(Clone, Copy, Debug)]
pub struct Comparison {
    /// Largest distance between the two positions of the body origin \[m\].
    pub worst: f64,
    /// Largest difference of the two roll angles \[rad\].
    pub worst_roll: f64,
    /// Distance run \[m\].
    pub distance: f64,
}

/// A shipped scenario run through Bevy + Rapier and through the model-alone integrator side by
/// side (same dt in f32 as Rapier has it): the largest distance between the two positions and
/// the distance run \[m\]. Each step the actuators' states must agree exactly.
pub fn bevy_against_model(file: &str, overrides: &[&str]) -> (f64, f64) {
    let loaded = scenario(file, overrides);
    let c = bevy_against_model_with(loaded, |_| {});
    (c.worst, c.distance)
}

/// [`bevy_against_model`] for a loaded scenario, the Bevy app first set up by `setup` (to run
/// Rapier another way).
pub fn bevy_against_model_with(
    loaded: LoadedScenario,
    setup: impl FnOnce(&mut hydro_scenario::simulation::Simulation),
) -> Comparison {
    use bevy_hydrodynamics::model::integrator;
    use bevy_hydrodynamics::model::{Effect, VehicleState, all_effects};
    let s = loaded.scenario.clone();
    let model = loaded.vehicle.clone();
    let init = s.initial_state();
    let mut pure = VehicleState::new(init.position, init.attitude, init.nu);
    let dt = s.dt as f32 as f64;
    let mut actuators = loaded.initial_actuators.clone();
    let schedule = loaded.schedule.clone();
    let effects = all_effects();
    let list: Vec<&dyn Effect> = effects.iter().map(|e| e.as_ref()).collect();
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    setup(&mut sim);
    let mut c = Comparison {
        worst: 0.0,
        worst_roll: 0.0,
        distance: 0.0,
    };
    let mut last = init.position;
    while sim.step < s.steps() {
        let commands = schedule.at(sim.time()).to_vec();
        assert!(sim.step().is_none(), "diverged");
        let integration = integrator::Integration {
            effects: &list,
            environment: &s.environment,
            integrator: s.integrator,
        };
        integrator::step_with(
            &integration,
            &model,
            &mut pure,
            &mut actuators,
            &commands,
            dt,
        );
        let p = pure.position;
        c.distance += (p - last).norm();
        last = p;
        let row = sim.row();
        let bevy = nalgebra::Vector3::new(row.eta[0], row.eta[1], row.eta[2]);
        c.worst = c.worst.max((bevy - p).norm());
        c.worst_roll = c.worst_roll.max((row.eta[3] - pure.eta()[3]).abs());
        let n = actuators.state.len();
        assert_eq!(
            &row.actuators[..n],
            &actuators.state[..],
            "step {}",
            sim.step
        );
    }
    c
}

/// REMUS in pure surge from rest (W = B, r_G = 0, no propeller torque: nothing else is
/// excited) with the propeller at `shaft_speed` \[rev/s\] for 10 s, against the closed form
/// u(t) = ±U tanh(t U |X_u|u|| / (m − X_u̇)), U = √(X_prop / |X_u|u||) (X_prop at 1500 rpm;
/// `../shared/reference/remus100_prestero.md`, "Behaviour to expect"). Asserts that every
/// other velocity stays zero; returns the worst relative error along the run and the last row.
pub fn surge_from_rest(shaft_speed: f64) -> (f64, hydro_scenario::record::Row) {
    surge_from_rest_with(shaft_speed, Default::default(), 0.01)
}

/// The closed form of [`surge_from_rest`] at `t` \[s\] for a vehicle of mass `m` \[kg\]:
/// u(t) = ±U tanh(t U |X_u|u|| / (m − X_u̇)), U = √(X_prop / |X_u|u||), the sign of
/// `shaft_speed` (Prestero's X_u|u| = −1.62 kg/m, X_u̇ = −0.93 kg, X_prop = 3.86 N at 1500 rpm).
pub fn surge_closed_form(m: f64, shaft_speed: f64, t: f64) -> f64 {
    let (xuu, xud, xprop): (f64, f64, f64) = (-1.62, -0.93, 3.86);
    let u_big = shaft_speed.signum() * (xprop / xuu.abs()).sqrt();
    u_big * (t * u_big.abs() * xuu.abs() / (m - xud)).tanh()
}

/// [`surge_from_rest`] stepped by `integrator` at `dt` \[s\] (10 s in all).
pub fn surge_from_rest_with(
    shaft_speed: f64,
    integrator: bevy_hydrodynamics::model::Integrator,
    dt: f64,
) -> (f64, hydro_scenario::record::Row) {
    let v = vehicle(
        "remus100.ron",
        &[
            "buoyancy.force=299.0",
            "rigid_body.r_g=[0,0,0]",
            "actuators[0].Thruster.torque_coefficient=0",
        ],
    );
    let m = v.mass();
    let inputs = vec![commands(
        0.0,
        &[
            ("rudder", 0.0),
            ("stern_plane", 0.0),
            ("propeller", shaft_speed),
        ],
    )];
    let mut loaded = custom(v, at([0.0, 0.0, 50.0], [0.0; 6]), inputs, 10.0, dt);
    loaded.scenario.integrator = integrator;
    let steps = loaded.scenario.steps();
    let mut sim = hydro_scenario::simulation::Simulation::new(loaded);
    let mut worst: f64 = 0.0;
    while sim.step < steps {
        assert!(sim.step().is_none());
        let row = sim.row();
        let exact = surge_closed_form(m, shaft_speed, row.t);
        worst = worst.max(((row.nu[0] - exact) / exact).abs());
        for i in 1..6 {
            assert!(
                row.nu[i].abs() < 1e-9,
                "ν[{i}] = {} in pure surge",
                row.nu[i]
            );
        }
    }
    (worst, sim.row())
}
