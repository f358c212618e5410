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
    // overrides, stepped through Simulation with the same commands; the state, the sensors'
    // depth and the observation agree at every environment step
    for kind in TaskKind::ALL {
        let mut envs = envs(kind, 3, Autoreset::NextStep);
        let mut out = Outputs::of(&envs);
        envs.reset(Some(11), None, &mut out.obs).expect("reset");
        let i = 2;
        let (vehicle, current) = envs.episode_draw(i);
        let mut overrides: Vec<String> = vehicle.iter().map(|o| format!("vehicle.{o}")).collect();
        overrides.push(format!(
            "environment.current=[{:?}, {:?}, {:?}]",
            current[0], current[1], current[2]
        ));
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
    assert!(why.contains("REMUS") && why.contains("speed"), "{why}");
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
    // the stern planes narrowed to ±0.2 rad: the next episodes' actions span that range
    let narrow = ["vehicle.actuators[2].ControlSurface.range=[-0.2, 0.2]".to_string()];
    envs.set_overrides(&narrow).expect("a range");
    envs.reset(Some(1), None, &mut out.obs).expect("reset");
    assert_eq!(envs.limits(0), (&[-0.2][..], &[0.2][..]));
    out.step(&mut envs, &[1.0, -1.0]);
    let plane = envs
        .vehicle()
        .actuators
        .channel("stern_plane")
        .expect("plane");
    assert_eq!(envs.arena().commands(0)[plane], 0.2);
    // a vehicle without the channel the task commands: refused, naming it, nothing changed
    let gone = ["vehicle.actuators=[]".to_string()];
    let err = envs.set_overrides(&gone).expect_err("no stern plane");
    assert!(
        err.contains("no channel") && err.contains("do not fit"),
        "{err}"
    );
    out.step(&mut envs, &[1.0, -1.0]);
    assert_eq!(envs.arena().commands(1)[plane], -0.2);
}
