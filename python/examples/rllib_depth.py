"""The gymnasium environment with RLlib's environment runners (PPO on RemusDepth-v0, two
runners on a local Ray instance). Needs `pip install "./python[ray]" torch`.

    python python/examples/rllib_depth.py [--iterations 5]
"""

import argparse


def main() -> None:
    import ray
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    parser = argparse.ArgumentParser()
    parser.add_argument("--iterations", type=int, default=5)
    args = parser.parse_args()

    def make(config):
        import gymnasium as gym

        import bevy_hydro  # noqa: F401  (registers the environments in the runner)

        return gym.make("BevyHydro/RemusDepth-v0", max_episode_steps=100)

    ray.init(num_cpus=2, include_dashboard=False)
    register_env("remus_depth", make)
    config = PPOConfig().environment("remus_depth").env_runners(num_env_runners=2)
    algo = config.build_algo()
    for i in range(args.iterations):
        result = algo.train()
        ret = result.get("env_runners", {}).get("episode_return_mean")
        print(f"iteration {i + 1}: mean episode return {ret}")
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
