//! Benchmarks of a trained policy's inference (`hydro_scenario::policy`, tract): one action of
//! the shipped depth-keeping policy (`assets/policies/remus_depth.onnx`, what a
//! `PolicyPilot` runs each control period), and `RemusDepth-v0` environment steps (10 physics
//! steps in the arena) with the policy's inference before each against the same steps with
//! fixed actions, side by side: their ratio is what inference costs a policy's evaluation.
//! divan's `items/s` is environment steps per second.
//! Run with `cargo bench -p hydro_scenario --features policy --bench policy`.

use std::path::PathBuf;

use divan::Bencher;
use divan::counter::ItemsCount;
use hydro_scenario::policy::OnnxPolicy;
use hydro_scenario::tasks::TaskKind;
use hydro_scenario::tasks::envs::{Autoreset, StepOut, TaskEnvs};

fn main() {
    divan::main();
}

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

fn policy() -> OnnxPolicy {
    OnnxPolicy::load(&assets().join("policies/remus_depth.onnx")).expect("the shipped policy")
}

/// One action of the shipped policy for a flight's observation.
#[divan::bench]
fn act(bencher: Bencher) {
    let policy = policy();
    let obs = [0.8f32, -0.3, 0.05, 0.2, -0.02];
    let mut action = [0.0f32];
    bencher.bench_local(|| {
        policy
            .act(divan::black_box(&obs), &mut action)
            .expect("inference");
        action[0]
    });
}

/// `n` sub-environments of `RemusDepth-v0` and their step's buffers.
struct Envs {
    envs: TaskEnvs,
    obs: Vec<f32>,
    rewards: Vec<f64>,
    flags: [Vec<bool>; 3],
    final_obs: Vec<f32>,
    actions: Vec<f64>,
}

impl Envs {
    fn new(n: usize) -> Self {
        let kind = TaskKind::RemusDepth;
        let path = assets().join("scenarios").join(kind.scenario());
        let envs =
            TaskEnvs::new(kind, &path, n, Vec::new(), true, Autoreset::NextStep).expect("the task");
        let m = kind.observation_len();
        Self {
            envs,
            obs: vec![0.0; n * m],
            rewards: vec![0.0; n],
            flags: [vec![false; n], vec![false; n], vec![false; n]],
            final_obs: vec![0.0; n * m],
            actions: vec![0.1; n],
        }
    }

    fn step(&mut self) {
        let [terminated, truncated, finished] = &mut self.flags;
        let out = StepOut {
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            terminated,
            truncated,
            final_obs: &mut self.final_obs,
            finished,
        };
        self.envs.step(&self.actions, out).expect("a step");
    }
}

/// An environment step of each of `n` sub-environments, the policy acting on each first.
#[divan::bench(args = [1, 256])]
fn env_step_with_the_policy(bencher: Bencher, n: usize) {
    let (policy, mut envs) = (policy(), Envs::new(n));
    let m = TaskKind::RemusDepth.observation_len();
    let mut action = [0.0f32];
    bencher.counter(ItemsCount::new(n)).bench_local(|| {
        for i in 0..n {
            policy
                .act(&envs.obs[i * m..(i + 1) * m], &mut action)
                .expect("inference");
            envs.actions[i] = action[0].clamp(-1.0, 1.0) as f64;
        }
        envs.step();
    });
}

/// [`env_step_with_the_policy`] with the actions held (no inference).
#[divan::bench(args = [1, 256])]
fn env_step_with_fixed_actions(bencher: Bencher, n: usize) {
    let mut envs = Envs::new(n);
    bencher
        .counter(ItemsCount::new(n))
        .bench_local(|| envs.step());
}
