//! The training tasks on the arena (`hydro_scenario::tasks::envs::TaskEnvs`, what Python's
//! gymnasium environments step): a randomised episode flies through Bevy + Rapier to the bit,
//! a sub-environment of a vector flies as one alone, autoreset in each of gymnasium's modes,
//! and bad input refused with the figures.

mod common;

use std::path::PathBuf;

use hydro_scenario::simulation::Simulation;
use hydro_scenario::tasks::envs::{Autoreset, StepOut, TaskEnvs, check_actions};
use hydro_scenario::tasks::{DIVERGED_REWARD, Episode, TaskKind};

fn path(kind: TaskKind) -> PathBuf {
    common::assets().join("scenarios").join(kind.scenario())
}

fn envs(kind: TaskKind, n: usize, mode: Autoreset) -> TaskEnvs {
    TaskEnvs::new(kind, &path(kind), n, Vec::new(), true, mode).expect("the task")
}

/// One step's outputs, owned.
#[derive(Clone, Debug, PartialEq)]
struct Outputs {
    obs: Vec<f32>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    final_obs: Vec<f32>,
    finished: Vec<bool>,
}

impl Outputs {
    fn of(envs: &TaskEnvs) -> Self {
        let (n, m) = (envs.len(), envs.kind().observation_len());
        Self {
            obs: vec![0.0; n * m],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            final_obs: vec![0.0; n * m],
            finished: vec![false; n],
        }
    }

    fn step(&mut self, envs: &mut TaskEnvs, actions: &[f64]) {
        let out = StepOut {
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            final_obs: &mut self.final_obs,
            finished: &mut self.finished,
        };
        envs.step(actions, out).expect("a step");
    }
}

/// A sawtooth of actions in [−1, 1], different for each environment and step.
fn action(i: usize, step: usize, k: usize) -> f64 {
    (((i * 7 + step * 3 + k * 5) % 21) as f64 - 10.0) / 10.0
}

#[test]
fn a_randomised_episode_flies_through_bevy_to_the_bit() {
    // each task's sub-environment 2 of 3 after reset(seed = 11): its draw as scenario
    // overrides (the vehicle, the current, the sensors' seed), stepped through Simulation with
    // the same commands; the state, the sensors' depth and the observation agree at every
    // environment step
    for kind in TaskKind::ALL {
        let mut envs = envs(kind, 3, Autoreset::NextStep);
        let mut out = Outputs::of(&envs);
        envs.reset(Some(11), None, &mut out.obs).expect("reset");
        let i = 2;
        let overrides = envs.episode_overrides(i);
        let o: Vec<&str> = overrides.iter().map(String::as_str).collect();
        let loaded = common::scenario(kind.scenario(), &o);
        let controlled: Vec<usize> = (kind.channels().iter())
            .map(|c| loaded.vehicle.actuators.channel(c).expect("channel"))
            .collect();
        let (low, high) = envs.limits(i);
        let (low, high) = (low.to_vec(), high.to_vec());
        let mut sim = Simulation::new(loaded);
        let (w, m) = (envs.width(), kind.observation_len());
        let mut actions = vec![0.0; envs.len() * w];
        for step in 0..60 {
            for (k, a) in actions.iter_mut().enumerate() {
                *a = action(k / w, step, k % w);
            }
            out.step(&mut envs, &actions);
            let commands: Vec<f64> = (0..w)
                .map(|k| hydro_scenario::tasks::command(actions[i * w + k], low[k], high[k]))
                .collect();
            for _ in 0..kind.frame_skip() {
                sim.step_with(|c| {
                    for (k, &ch) in controlled.iter().enumerate() {
                        c[ch] = commands[k];
                    }
                });
            }
            let row = sim.row();
            let ours = &envs.arena().states()[i];
            assert_eq!(
                (row.eta, row.nu),
                (ours.eta(), ours.nu),
                "{kind:?} step {step}"
            );
            // the observation from Bevy's state and sensors, by the task's code
            let suite = sim.loaded().scenario.sensors.clone();
            let depth = suite.map(|s| {
                let v =
                    hydro_scenario::sensor_telemetry::values(&s, sim.app.world(), sim.vehicle());
                v[0]
            });
            if let (Episode::Depth { target }, Some(z)) = (envs.episode(i), depth) {
                assert_eq!(out.obs[i * m], (z - target) as f32, "{kind:?} step {step}");
            }
        }
        println!("{}: 60 environment steps, the same bits as Bevy", kind.id());
    }
}

#[test]
fn a_sub_environment_of_a_vector_flies_as_one_alone() {
    for kind in TaskKind::ALL {
        let mut vector = envs(kind, 4, Autoreset::NextStep);
        let mut out = Outputs::of(&vector);
        vector.reset(Some(20), None, &mut out.obs).expect("reset");
        let w = vector.width();
        let m = kind.observation_len();
        let mut alone: Vec<(TaskEnvs, Outputs)> = (0..4)
            .map(|i| {
                let mut e = envs(kind, 1, Autoreset::NextStep);
                let mut o = Outputs::of(&e);
                e.reset(Some(20 + i as u64), None, &mut o.obs)
                    .expect("reset");
                assert_eq!(
                    o.obs,
                    out.obs[i * m..(i + 1) * m],
                    "{kind:?} {i}: first obs"
                );
                (e, o)
            })
            .collect();
        let mut actions = vec![0.0; 4 * w];
        for step in 0..250 {
            for (k, a) in actions.iter_mut().enumerate() {
                *a = action(k / w, step, k % w);
            }
            out.step(&mut vector, &actions);
            for (i, (e, o)) in alone.iter_mut().enumerate() {
                o.step(e, &actions[i * w..(i + 1) * w]);
                assert_eq!(
                    o.obs,
                    out.obs[i * m..(i + 1) * m],
                    "{kind:?} {i} step {step}"
                );
                assert_eq!(o.rewards[0].to_bits(), out.rewards[i].to_bits());
                assert_eq!(
                    (o.terminated[0], o.truncated[0]),
                    (out.terminated[i], out.truncated[i])
                );
            }
        }
    }
}

#[test]
fn autoreset_follows_each_of_gymnasiums_modes() {
    // RemusDepth truncates after 200 steps; three copies of one sub-environment, one per mode
    let kind = TaskKind::RemusDepth;
    let modes = [
        Autoreset::NextStep,
        Autoreset::SameStep,
        Autoreset::Disabled,
    ];
    let mut all: Vec<(TaskEnvs, Outputs)> = modes
        .iter()
        .map(|&mode| {
            let mut e = envs(kind, 1, mode);
            let mut o = Outputs::of(&e);
            e.reset(Some(5), None, &mut o.obs).expect("reset");
            (e, o)
        })
        .collect();
    let mut last = Vec::new();
    for step in 0..200 {
        let a = [action(0, step, 0)];
        for (e, o) in &mut all {
            o.step(e, &a);
        }
        last = all.iter().map(|(_, o)| o.clone()).collect();
    }
    let (next, same, off) = (&last[0], &last[1], &last[2]);
    assert!(next.truncated[0] && same.truncated[0] && off.truncated[0]);
    // same step: the episode's last observation in final_obs, the next episode's first in obs
    assert!(same.finished[0] && !next.finished[0]);
    assert_eq!(same.final_obs, next.obs);
    assert_ne!(same.obs, next.obs);
    assert_eq!(all[1].0.episode_steps(0), 0);
    // next step: the step after returns the new episode's first observation, reward 0, and
    // ignores the action
    let mut twin = envs(kind, 1, Autoreset::NextStep);
    let mut t = Outputs::of(&twin);
    twin.reset(Some(5), None, &mut t.obs).expect("reset");
    for step in 0..200 {
        t.step(&mut twin, &[action(0, step, 0)]);
    }
    {
        let (e, o) = &mut all[0];
        o.step(e, &[1.0]);
        t.step(&mut twin, &[-1.0]);
        assert_eq!(o.rewards[0], 0.0);
        assert!(!o.terminated[0] && !o.truncated[0]);
        assert_eq!(o.obs, t.obs, "the action of the restarting step is ignored");
        assert_eq!(o.obs, same.obs, "the same next episode in both modes");
        assert_eq!(e.episode_steps(0), 0);
    }
    // disabled: the episode goes on until the caller resets it
    let (e, o) = &mut all[2];
    o.step(e, &[0.0]);
    assert_eq!(e.episode_steps(0), 201);
    assert_ne!(o.rewards[0], 0.0);
    e.reset(None, Some(&[true]), &mut o.obs).expect("reset");
    assert_eq!(
        o.obs, same.obs,
        "its stream goes on to the same next episode"
    );
}

#[test]
fn a_diverged_episode_terminates_with_the_large_negative_reward() {
    // a divergence limit below the start's 1.5 m/s: the first step diverges
    let kind = TaskKind::RemusDepth;
    let limit = vec!["divergence.max_speed=1.0".to_string()];
    let mut envs =
        TaskEnvs::new(kind, &path(kind), 2, limit, false, Autoreset::NextStep).expect("the task");
    let mut out = Outputs::of(&envs);
    out.step(&mut envs, &[0.0, 0.0]);
    assert_eq!(out.rewards, vec![DIVERGED_REWARD; 2]);
    assert_eq!(out.terminated, vec![true; 2]);
    assert!(out.obs.iter().all(|&o| o == 0.0));
    let why = envs.diverged(0).expect("diverged");
    assert!(
        why.contains("REMUS") && why.contains("speed") && why.contains("physics step 1 of its"),
        "{why}"
    );
    // the next step starts a new episode in each
    out.step(&mut envs, &[0.0, 0.0]);
    assert_eq!(out.rewards, vec![0.0; 2]);
    assert!(envs.diverged(0).is_none());
}

#[test]
fn bad_input_is_refused_with_the_figures() {
    let err = check_actions(&mut [0.0; 3], 2, 2).expect_err("3 values for 2 × 2");
    assert!(err.contains("3 action values; expected 2 × 2"), "{err}");
    let err = check_actions(&mut [0.0, 0.5, f64::NAN, 0.0], 2, 2).expect_err("NaN");
    assert!(err.contains("environment 1: action[0] = NaN"), "{err}");
    let err = check_actions(&mut [0.0, 1.5], 2, 1).expect_err("1.5");
    assert!(
        err.contains("environment 1") && err.contains("outside [-1, 1]"),
        "{err}"
    );
    let mut edge = [1.0 + 1e-7, -1.0];
    check_actions(&mut edge, 1, 2).expect("within the rounding");
    assert_eq!(edge, [1.0, -1.0]);
    // an arena too large for any machine: refused before allocating, with the figure
    let kind = TaskKind::RemusDepth;
    let huge = TaskEnvs::new(
        kind,
        &path(kind),
        1 << 40,
        Vec::new(),
        true,
        Autoreset::NextStep,
    );
    let err = huge.err().expect("refused");
    assert!(
        err.contains("1099511627776 environments need about") && err.contains("GB"),
        "{err}"
    );
    // an unknown integrator, through the scenario's own message
    let o = vec!["integrator=Rk45".to_string()];
    let err = TaskEnvs::new(kind, &path(kind), 1, o, true, Autoreset::NextStep)
        .err()
        .expect("refused");
    assert!(
        err.contains("Rk45") && err.contains("SemiImplicitEuler"),
        "{err}"
    );
}

#[test]
fn overrides_at_a_reset_change_the_episodes_or_are_refused_naming_what() {
    let kind = TaskKind::RemusDepth;
    let mut envs = envs(kind, 2, Autoreset::NextStep);
    let mut out = Outputs::of(&envs);
    // the stern planes narrowed to ±0.2 rad: the episodes' actions span that range
    let narrow = ["vehicle.actuators[2].ControlSurface.range=[-0.2, 0.2]".to_string()];
    envs.reset_overriding(&narrow, Some(1), &mut out.obs)
        .expect("a range");
    assert_eq!(envs.limits(0), (&[-0.2][..], &[0.2][..]));
    out.step(&mut envs, &[1.0, -1.0]);
    let plane = envs
        .vehicle()
        .actuators
        .channel("stern_plane")
        .expect("plane");
    assert_eq!(envs.arena().commands(0)[plane], 0.2);
    // any override holds: a step of 0.02 s
    let coarse = ["dt=0.02".to_string()];
    envs.reset_overriding(&coarse, Some(1), &mut out.obs)
        .expect("a step");
    assert_eq!((envs.dt(), envs.arena().dt()), (0.02, 0.02f32 as f64));
    // the file's ±30° again
    let full = envs.vehicle().actuators.channels[plane].max;
    assert!((full - 30f64.to_radians()).abs() < 1e-4, "{full}");
    assert_eq!(
        envs.limits(0).1,
        &[full][..],
        "a later call's overrides replace the earlier's"
    );
    // a vehicle without the channel the task commands: refused, naming it, nothing changed
    let gone = ["vehicle.actuators=[]".to_string()];
    let err = envs
        .reset_overriding(&gone, None, &mut out.obs)
        .expect_err("no stern plane");
    assert!(
        err.contains("no channel") && err.contains("do not fit"),
        "{err}"
    );
    out.step(&mut envs, &[1.0, -1.0]);
    assert_eq!(envs.arena().commands(1)[plane], -full);
}

#[test]
fn a_reset_with_a_mask_gives_the_others_their_observations_and_a_wrong_mask_is_refused() {
    let kind = TaskKind::RovStation;
    let mut envs = envs(kind, 3, Autoreset::Disabled);
    let mut out = Outputs::of(&envs);
    envs.reset(Some(2), None, &mut out.obs).expect("reset");
    let actions = vec![0.3; 3 * envs.width()];
    for _ in 0..5 {
        out.step(&mut envs, &actions);
    }
    let before = out.obs.clone();
    let mut obs = vec![f32::NAN; before.len()];
    envs.reset(None, Some(&[false, true, false]), &mut obs)
        .expect("reset one");
    let m = kind.observation_len();
    assert_eq!(obs[..m], before[..m]);
    assert_eq!(obs[2 * m..], before[2 * m..]);
    assert_ne!(obs[m..2 * m], before[m..2 * m]);
    assert_eq!((envs.episode_steps(0), envs.episode_steps(1)), (5, 0));
    let err = envs
        .reset(None, Some(&[true]), &mut obs)
        .expect_err("1 for 3");
    assert!(
        err.contains("a reset mask of 1 values for 3 environments"),
        "{err}"
    );
}

#[test]
fn the_waypoint_task_stepped_past_its_end_pays_nothing_more() {
    // three waypoints at the start itself: each step reaches one, then none is left
    let mut ep = Episode::Waypoints {
        points: [[0.0, 0.0]; 3],
        index: 0,
        distance: 0.0,
    };
    use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
    let state = bevy_hydrodynamics::model::VehicleState::new(
        Vector3::zeros(),
        UnitQuaternion::identity(),
        Vector6::zeros(),
    );
    let rewards: Vec<(f64, bool)> = (0..5)
        .map(|_| ep.reward(&state.eta(), &[0.0], &[0.5]))
        .collect();
    assert_eq!(rewards[..3], [(10.0, false), (10.0, false), (10.0, true)]);
    assert_eq!(rewards[3..], [(0.0, true), (0.0, true)]);
    let mut obs = [0.0f32; 6];
    ep.observe(&state.eta(), &state.nu, None, &mut obs);
    assert_eq!(obs[5], 0.0, "no waypoint left");
}
