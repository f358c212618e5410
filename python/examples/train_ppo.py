"""Trains PPO (Stable-Baselines3) on BevyHydro/RemusDepth-v0 and compares it with the zero
action on unseen seeds. Needs torch: `pip install "./python[train]"` (a large download).

    # the single environment, 50,000 steps (PPO's defaults)
    python python/examples/train_ppo.py [--steps 50000]
    # N sub-environments of one arena (gymnasium's vector environment, same-step autoreset,
    # through the small SB3 adapter below), evaluated every --eval-every steps until the mean
    # return on the unseen seeds reaches --target; prints the training wall time to it
    python python/examples/train_ppo.py --envs 16 --target -250 [--steps 200000]
    # the trained actor exported to ONNX with its contract (bevy_hydro.onnx), flown by a Bevy
    # app's PolicyPilot or a scenario's `policy`; its actions checked against tract's
    python python/examples/train_ppo.py --onnx out/ppo_depth.onnx

Episodes are 100 steps (10 s); the return is the mean over seeds 100-104 of the deterministic
policy in the single environment. The wall time counts training only (the evaluations are
timed apart and left out).
"""

import argparse
import time

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import bevy_hydro  # noqa: F401
from bevy_hydro.cem import mean_return
from bevy_hydro.vector import HydroVectorEnv

UNSEEN = (100, 101, 102, 103, 104)
EPISODE_STEPS = 100


def sb3_vector(num_envs: int, seed: int):
    """A Stable-Baselines3 `VecEnv` over the vector environment (same-step autoreset: SB3's
    own convention, the finished episode's last observation in `terminal_observation`)."""
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv

    class HydroSB3(VecEnv):
        def __init__(self):
            self.venv = HydroVectorEnv(
                num_envs,
                max_episode_steps=EPISODE_STEPS,
                autoreset_mode=AutoresetMode.SAME_STEP,
            )
            self._seed = seed
            super().__init__(
                num_envs, self.venv.single_observation_space, self.venv.single_action_space
            )

        def reset(self):
            obs, _ = self.venv.reset(seed=self._seed)
            self._seed = None
            return obs

        def step_async(self, actions):
            self._actions = np.asarray(actions, dtype=np.float32)

        def step_wait(self):
            obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
            dones = terminated | truncated
            infos = [{} for _ in range(num_envs)]
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = info["final_obs"][i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            return obs, rewards.astype(np.float32), dones, infos

        def close(self):
            self.venv.close()

        def seed(self, seed=None):
            self._seed = seed
            return [seed]

        def get_attr(self, attr_name, indices=None):
            return [getattr(self.venv, attr_name, None)] * num_envs

        def set_attr(self, attr_name, value, indices=None):
            setattr(self.venv, attr_name, value)

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [None] * num_envs

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * num_envs

    return HydroSB3()


def main() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--envs", type=int, default=0, help="sub-environments (0: the single env)")
    parser.add_argument("--target", type=float, default=None, help="stop at this mean return")
    parser.add_argument("--eval-every", type=int, default=8192)
    parser.add_argument("--onnx", default=None, help="export the deterministic actor to this file")
    args = parser.parse_args()
    evaluation = gym.make("BevyHydro/RemusDepth-v0", max_episode_steps=EPISODE_STEPS)
    if args.envs == 0:
        env = gym.make("BevyHydro/RemusDepth-v0", max_episode_steps=EPISODE_STEPS)
        model = PPO("MlpPolicy", env, seed=0, verbose=0)
    else:
        env = sb3_vector(args.envs, seed=0)
        # a rollout of 256 steps a sub-environment, minibatches of 256
        model = PPO("MlpPolicy", env, seed=0, verbose=0, n_steps=256, batch_size=256)

    def score():
        return mean_return(evaluation, lambda obs: model.predict(obs, deterministic=True)[0], UNSEEN)

    class Checkpoints(BaseCallback):
        """Evaluates every --eval-every steps; stops at the target."""

        def __init__(self):
            super().__init__()
            self.next, self.eval_time, self.history = args.eval_every, 0.0, []

        def _on_step(self) -> bool:
            if self.num_timesteps < self.next:
                return True
            self.next += args.eval_every
            t0 = time.perf_counter()
            r = score()
            self.eval_time += time.perf_counter() - t0
            self.history.append((self.num_timesteps, time.perf_counter() - start - self.eval_time, r))
            print(f"  {self.num_timesteps:7d} steps, {self.history[-1][1]:6.1f} s: return {r:.1f}", flush=True)
            return args.target is None or r < args.target

    checkpoints = Checkpoints()
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps, callback=checkpoints if args.envs else None)
    elapsed = time.perf_counter() - start - checkpoints.eval_time
    zero = lambda obs: np.zeros(1, dtype=np.float32)  # noqa: E731
    setup = f"{args.envs} sub-environments" if args.envs else "the single environment"
    print(f"PPO on {setup}: {model.num_timesteps} steps in {elapsed:.1f} s of training")
    print(f"mean return on unseen seeds: PPO {score():.1f}, zero action {mean_return(evaluation, zero, UNSEEN):.1f}")
    reached = [h for h in checkpoints.history if args.target is not None and h[2] >= args.target]
    if reached:
        print(f"reached {args.target} after {reached[0][0]} steps, {reached[0][1]:.1f} s of training")
    if args.onnx:
        from bevy_hydro.onnx import OnnxPolicy, export_sb3_ppo

        path = export_sb3_ppo(model, evaluation, args.onnx, trained_by=f"python/examples/train_ppo.py --steps {args.steps} --envs {args.envs} (PPO seed 0)")
        obs = np.random.default_rng(0).normal(0.0, 0.5, (1000, 5)).astype(np.float32)
        ours = OnnxPolicy(path).act(obs)
        sb3 = np.stack([model.predict(o, deterministic=True)[0] for o in obs])
        print(f"wrote {path}; |tract - SB3| <= {np.abs(np.clip(ours, -1, 1) - sb3).max():.2e} on 1000 observations")


if __name__ == "__main__":
    main()
