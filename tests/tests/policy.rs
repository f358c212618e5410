//! Policies trained in Python flown in Bevy (`hydro_scenario::policy`): the shipped
//! depth-keeping policy flies an environment's episode through Bevy + Rapier to the bit, holds
//! its depth better than the zero action, and bad policy files and contracts that do not fit
//! are refused at load with the file and the field.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use hydro_scenario::policy::tract_onnx::pb;
use hydro_scenario::policy::{CONTRACT_KEY, Contract, OnnxPolicy, PolicyPilot};
use hydro_scenario::simulation::Simulation;
use hydro_scenario::tasks::envs::{Autoreset, StepOut, TaskEnvs};
use hydro_scenario::tasks::{Goal, TaskKind};
use prost::Message;

/// The shipped policy, from `python/examples/train_depth_policy.py`.
fn shipped() -> PathBuf {
    common::assets().join("policies/remus_depth.onnx")
}

/// A scenario of `assets/scenarios/` flown by the policy in `file` towards `goal`, with more
/// overrides; the load's error as text.
fn with_policy(
    scenario: &str,
    file: &Path,
    goal: &str,
    more: &[&str],
) -> Result<Simulation, String> {
    let path = common::assets().join("scenarios").join(scenario);
    let mut overrides = vec![format!(
        "policy={{\"file\": {:?}, \"goal\": {goal}}}",
        file.display().to_string()
    )];
    overrides.extend(more.iter().map(|s| s.to_string()));
    hydro_scenario::scenario::load(&path, &overrides)
        .map(Simulation::new)
        .map_err(|e| e.to_string())
}

/// The pilot on the simulation's vehicle.
fn pilot_of(sim: &Simulation) -> &PolicyPilot {
    (sim.app.world().get::<PolicyPilot>(sim.vehicle())).expect("the pilot")
}

/// `TaskEnvs`' one environment step with `action`.
fn env_step(envs: &mut TaskEnvs, action: &[f64], obs: &mut [f32]) -> (f64, bool) {
    let (mut r, mut te, mut tr, mut fo, mut fi) =
        ([0.0], [false], [false], vec![0.0; obs.len()], [false]);
    let out = StepOut {
        obs,
        rewards: &mut r,
        terminated: &mut te,
        truncated: &mut tr,
        final_obs: &mut fo,
        finished: &mut fi,
    };
    envs.step(action, out).expect("a step");
    (r[0], te[0] || tr[0])
}

#[test]
fn the_shipped_policy_flies_an_environments_episode_through_bevy_to_the_bit() {
    // RemusDepth-v0 randomised, episode of seed s: the policy's actions (tract) stepped in the
    // environment; the same scenario with the episode's overrides and goal flown by the
    // PolicyPilot through Bevy + Rapier. Every control step: the state, the action, the
    // observation and the reward agree to the bit.
    let policy = Arc::new(OnnxPolicy::load(&shipped()).expect("the shipped policy"));
    let kind = TaskKind::RemusDepth;
    let path = common::assets().join("scenarios").join(kind.scenario());
    for seed in [3, 1001] {
        let mut envs =
            TaskEnvs::new(kind, &path, 1, Vec::new(), true, Autoreset::Disabled).expect("the task");
        let mut obs = vec![0.0f32; kind.observation_len()];
        envs.reset(Some(seed), None, &mut obs).expect("reset");
        let goal = envs.episode(0).goal();
        let overrides = envs.episode_overrides(0);
        let more: Vec<&str> = overrides.iter().map(String::as_str).collect();
        let mut sim = with_policy(kind.scenario(), &shipped(), &goal.to_json(), &more)
            .expect("the scenario with the policy");
        let (mut action, mut total) = (vec![0.0f32; 1], 0.0);
        let mut last_reward = 0.0;
        for step in 0..kind.max_steps() {
            policy.act(&obs, &mut action).expect("inference");
            let seen = obs.clone();
            let a: Vec<f64> = action.iter().map(|a| a.clamp(-1.0, 1.0) as f64).collect();
            let (reward, _) = env_step(&mut envs, &a, &mut obs);
            for _ in 0..kind.frame_skip() {
                assert!(sim.step().is_none(), "seed {seed} step {step}: diverged");
            }
            let row = sim.row();
            let ours = &envs.arena().states()[0];
            assert_eq!(
                (row.eta, row.nu),
                (ours.eta(), ours.nu),
                "seed {seed} step {step}"
            );
            let pilot = pilot_of(&sim);
            assert_eq!(pilot.action(), &action[..], "seed {seed} step {step}");
            assert_eq!(pilot.observation(), &seen[..], "seed {seed} step {step}");
            if step > 0 {
                // the pilot pays a period's reward when it acts again
                assert_eq!(
                    pilot.rewards(),
                    (last_reward, total),
                    "seed {seed} step {step}"
                );
            }
            total += reward;
            last_reward = reward;
        }
        let z = envs.arena().states()[0].eta()[2];
        let Goal::Depth { target } = goal else {
            panic!("a depth goal")
        };
        println!(
            "seed {seed}: {} control steps, the same bits; return {total:.3}, final depth error {:.3} m",
            kind.max_steps(),
            z - target
        );
    }
}

/// The shipped policy's protobuf.
fn shipped_proto() -> pb::ModelProto {
    let bytes = std::fs::read(shipped()).expect("the shipped policy");
    pb::ModelProto::decode(bytes.as_slice()).expect("its protobuf")
}

/// A scratch folder of this test process.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-policy-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// `bytes` written to `name` in the scratch folder.
fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let path = scratch().join(name);
    std::fs::write(&path, bytes).expect("written");
    path
}

/// The shipped policy with its contract changed by `change`, written to `name`.
fn with_contract(name: &str, change: impl FnOnce(&mut Contract)) -> PathBuf {
    let mut proto = shipped_proto();
    let entry = (proto.metadata_props.iter_mut())
        .find(|p| p.key == CONTRACT_KEY)
        .expect("a contract");
    let mut contract = Contract::from_json(&entry.value).expect("it reads");
    change(&mut contract);
    entry.value = contract.to_json();
    write(name, &proto.encode_to_vec())
}

/// The load's error for `scenario` flown by `file` towards `goal` (JSON), with more overrides.
fn refused(scenario: &str, file: &Path, goal: &str, more: &[&str]) -> String {
    match with_policy(scenario, file, goal, more) {
        Ok(_) => panic!("{scenario} took {} towards {goal}", file.display()),
        Err(e) => e,
    }
}

/// The load's error for the shipped depth task's scenario flown by `file` towards 15 m.
fn refusal(file: &Path, more: &[&str]) -> String {
    let goal = Goal::Depth { target: 15.0 }.to_json();
    refused("gym_remus_depth.ron", file, &goal, more)
}

/// `text` says each of `says`.
fn says(text: &str, says: &[&str]) {
    for s in says {
        assert!(text.contains(s), "`{s}` not in: {text}");
    }
}

#[test]
fn a_bad_policy_file_is_refused_naming_it() {
    let bytes = std::fs::read(shipped()).expect("the shipped policy");
    let corrupt = write("corrupt.onnx", b"this is not a protobuf \xff\xfe\x00");
    let truncated = write("truncated.onnx", &bytes[..bytes.len() / 2]);
    let missing = scratch().join("missing.onnx");
    let mut proto = shipped_proto();
    proto.metadata_props.clear();
    let bare = write("bare.onnx", &proto.encode_to_vec());
    let mut proto = shipped_proto();
    proto.metadata_props[0].value = "{\"version\": 1,".into();
    let broken = write("broken_contract.onnx", &proto.encode_to_vec());
    for (file, what) in [
        (&corrupt, &["not an ONNX model"][..]),
        (&truncated, &["not an ONNX model"]),
        (&missing, &["cannot read it"]),
        (
            &bare,
            &[
                "no `bevy_hydro.contract` in its metadata",
                "bevy_hydro.onnx",
            ],
        ),
        (&broken, &["its contract", "EOF"]),
    ] {
        let e = refusal(file, &[]);
        says(
            &e,
            &[
                "gym_remus_depth.ron",
                "field `policy.file`",
                &file.display().to_string(),
            ],
        );
        says(&e, what);
        // the same from the policy alone
        let alone = OnnxPolicy::load(file).expect_err("refused").to_string();
        says(&alone, &[&file.display().to_string()]);
        says(&alone, what);
    }
}

#[test]
fn a_contract_that_does_not_fit_its_task_is_refused_naming_its_field() {
    let unknown = with_contract("unknown_env.onnx", |c| {
        c.env_id = "BevyHydro/Nowhere-v9".into()
    });
    let version = with_contract("version.onnx", |c| c.version = 7);
    let names = with_contract("names.onnx", |c| c.observation.names.swap(1, 2));
    let scale = with_contract("scale.onnx", |c| c.observation.scale[1] = 1.0);
    let channels = with_contract("channels.onnx", |c| {
        c.action.channels = vec!["rudder".into()]
    });
    let period = with_contract("period.onnx", |c| c.control_period = -0.1);
    let mut proto = shipped_proto();
    let graph = proto.graph.as_mut().expect("graph");
    // the input declared as 4 values: a graph of another size
    if let Some(pb::type_proto::Value::TensorType(t)) = graph.input[0]
        .r#type
        .as_mut()
        .and_then(|t| t.value.as_mut())
    {
        let dims = &mut t.shape.as_mut().expect("shape").dim;
        dims.last_mut().expect("a dim").value =
            Some(pb::tensor_shape_proto::dimension::Value::DimValue(4));
    }
    let size = write("size.onnx", &proto.encode_to_vec());
    for (file, what) in [
        (
            &unknown,
            &[
                "`env_id`",
                "no task `BevyHydro/Nowhere-v9`",
                "RemusDepth-v0",
            ][..],
        ),
        (&version, &["`version`", "7"]),
        (&names, &["`observation.names`", "10_q_rad_s"]),
        (&scale, &["`observation.scale`", "10.0"]),
        (&channels, &["`action.channels`", "stern_plane"]),
        (&period, &["`control_period`", "must be positive"]),
        (&size, &["takes 4 values", "observation has 5"]),
    ] {
        let e = refusal(file, &[]);
        says(&e, &["field `policy.file`", &file.display().to_string()]);
        says(&e, what);
    }
}

#[test]
fn a_policy_the_vehicle_or_scenario_cannot_serve_is_refused_naming_the_field() {
    let depth = Goal::Depth { target: 15.0 }.to_json();
    // the depth policy on the ROV: no stern plane
    let e = refused("gym_rov_station.ron", &shipped(), &depth, &[]);
    says(
        &e,
        &[
            "field `policy.file`",
            "`action.channels[0]`",
            "no channel `stern_plane`",
        ],
    );
    // a channel range other than the vehicle's
    let range = with_contract("range.onnx", |c| c.action.high[0] = 0.3);
    says(
        &refusal(&range, &[]),
        &["`action.channels[0]`", "trained on the range", "0.5236"],
    );
    // an observation the scenario cannot give: no depth sensor
    says(
        &refusal(&shipped(), &["sensors=null"]),
        &[
            "field `sensors.depth`",
            "reads the depth sensor",
            "does not have",
        ],
    );
    // trained on the truth, flown with a sensor
    let truth = with_contract("truth.onnx", |c| c.observation.sensors.clear());
    says(
        &refusal(&truth, &[]),
        &["field `sensors.depth`", "trained on the true depth"],
    );
    // another step than the one it was trained with; a control period that is no whole
    // number of steps
    says(
        &refusal(&shipped(), &["dt=0.02"]),
        &[
            "field `dt`",
            "0.02 s: the policy was trained with steps of 0.01 s",
        ],
    );
    let period = with_contract("period_whole.onnx", |c| c.control_period = 0.105);
    says(
        &refusal(&period, &[]),
        &[
            "`control_period`",
            "0.105 s is not a whole number of the steps of 0.01 s",
        ],
    );
    // an autopilot loop on the policy's channel would overwrite its action
    let e = refused("remus_depth_autopilot.ron", &shipped(), &depth, &[]);
    says(
        &e,
        &[
            "field `autopilot.controllers.depth.output`",
            "commands `stern_plane`",
        ],
    );
    // a goal of another task, or none where the task needs one
    let station = Goal::Station { station: [0.0; 4] }.to_json();
    let e = refused("gym_remus_depth.ron", &shipped(), &station, &[]);
    says(
        &e,
        &[
            "field `policy.goal`",
            "RovStation-v0",
            "the policy flies RemusDepth-v0",
        ],
    );
    let e = refused("gym_remus_depth.ron", &shipped(), "null", &[]);
    says(&e, &["field `policy.goal`", "needs a goal", "Depth(target"]);
}

#[test]
fn a_policy_whose_action_is_not_finite_stops_and_holds_its_commands() {
    // the bias made NaN and the tanh taken out (tract's tanh of NaN is finite): the first
    // action is NaN; the pilot says why and holds the commands it found (the schedule's 0.1),
    // the vehicle flies on
    let mut proto = shipped_proto();
    let graph = proto.graph.as_mut().expect("graph");
    let tanh = (graph.node.iter_mut())
        .find(|n| n.op_type == "Tanh")
        .expect("tanh");
    tanh.op_type = "Identity".into();
    let bias = (graph.initializer.iter_mut())
        .find(|t| t.name == "bias")
        .expect("the bias");
    bias.raw_data = f32::NAN.to_le_bytes().to_vec();
    let nan = write("nan.onnx", &proto.encode_to_vec());
    let goal = Goal::Depth { target: 15.0 }.to_json();
    let held = ["inputs[0].commands.stern_plane=0.1"];
    let mut sim = with_policy("gym_remus_depth.ron", &nan, &goal, &held).expect("it loads");
    for _ in 0..100 {
        assert!(sim.step().is_none());
    }
    let pilot = pilot_of(&sim);
    says(
        pilot.fault().expect("a fault"),
        &["nan.onnx", "is not finite"],
    );
    assert_eq!(pilot.commands(), &[0.1]);
    let stern = sim
        .loaded()
        .vehicle
        .actuators
        .channel("stern_plane")
        .expect("stern plane");
    let controls = sim
        .app
        .world()
        .get::<bevy_hydrodynamics::prelude::Controls>(sim.vehicle());
    assert_eq!(controls.expect("controls").values[stern], 0.1);
}

#[test]
fn the_shipped_policy_holds_depth_better_than_the_zero_action() {
    // remus_depth_policy.ron (15 m from 10 m, 60 s) against gym_remus_depth.ron, its twin
    // without the policy (the stern planes at 0): the depth error over the last 30 s
    let error = |rows: &[hydro_scenario::record::Row]| {
        let tail: Vec<f64> = rows
            .iter()
            .filter(|r| r.t >= 30.0)
            .map(|r| r.eta[2] - 15.0)
            .collect();
        (tail.iter().map(|e| e * e).sum::<f64>() / tail.len() as f64).sqrt()
    };
    let (_, policy) = common::run("remus_depth_policy.ron", &[]);
    let (_, zero) = common::run("gym_remus_depth.ron", &[]);
    let (p, z) = (error(&policy), error(&zero));
    println!("RMS depth error over 30-60 s: policy {p:.3} m, zero action {z:.3} m");
    assert!(p < 0.2, "the policy holds 15 m to {p} m RMS");
    assert!(p < 0.05 * z, "{p} m against the zero action's {z} m");
}

#[test]
fn a_pilot_disengaged_leaves_its_channels_and_acts_at_once_when_engaged() {
    let goal = Goal::Depth { target: 15.0 }.to_json();
    let mut sim = with_policy("gym_remus_depth.ron", &shipped(), &goal, &[]).expect("it loads");
    let stern = sim
        .loaded()
        .vehicle
        .actuators
        .channel("stern_plane")
        .expect("stern plane");
    let entity = sim.vehicle();
    sim.app
        .world_mut()
        .get_mut::<PolicyPilot>(entity)
        .expect("pilot")
        .engaged = false;
    for _ in 0..25 {
        sim.step_with(|c| c[stern] = 0.1);
    }
    let world = sim.app.world();
    let controls = world
        .get::<bevy_hydrodynamics::prelude::Controls>(entity)
        .expect("controls");
    assert_eq!(controls.values[stern], 0.1, "the caller's command stands");
    assert_eq!(
        world.get::<PolicyPilot>(entity).expect("pilot").action(),
        &[0.0]
    );
    sim.app
        .world_mut()
        .get_mut::<PolicyPilot>(entity)
        .expect("pilot")
        .engaged = true;
    sim.step_with(|c| c[stern] = 0.1);
    let world = sim.app.world();
    let pilot = world.get::<PolicyPilot>(entity).expect("pilot");
    assert_ne!(pilot.action(), &[0.0], "it acted on engaging");
    let controls = world
        .get::<bevy_hydrodynamics::prelude::Controls>(entity)
        .expect("controls");
    assert_eq!(controls.values[stern], pilot.commands()[0]);
    assert_eq!(pilot.policy().task(), TaskKind::RemusDepth);
}

#[test]
fn the_return_stops_where_the_task_ends() {
    // 50 m below the start: the depth task ends at once (more than 15 m off); the pilot flies
    // on and pays nothing more
    let goal = Goal::Depth { target: 60.0 }.to_json();
    let mut sim = with_policy("gym_remus_depth.ron", &shipped(), &goal, &[]).expect("it loads");
    for _ in 0..100 {
        assert!(sim.step().is_none());
    }
    let pilot = pilot_of(&sim);
    let (reward, total) = pilot.rewards();
    assert!(pilot.ended());
    assert_eq!(total, reward, "one period paid: {total}");
    assert!(reward < -240.0, "−(50²)/10 and more: {reward}");
    assert_ne!(pilot.action(), &[0.0], "it still acts");
}
