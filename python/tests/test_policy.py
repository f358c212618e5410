"""Policies to ONNX and back (``bevy_hydro.onnx``): the exported contract is the environment's,
tract's inference (``OnnxPolicy``, what a Bevy app's PolicyPilot runs) matches onnxruntime's
and the exact value within 1e-6, the shipped policy is what its training command makes, and an
episode flown in Python flies in Bevy + Rapier to the bit."""

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import bevy_hydro
from bevy_hydro import Simulator
from bevy_hydro.onnx import CONTRACT_KEY, OnnxPolicy, export_linear, linear_reference

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "assets" / "policies" / "remus_depth.onnx"


def depth_env():
    return gym.make("BevyHydro/RemusDepth-v0")


def test_an_exported_policy_carries_the_environments_contract(tmp_path):
    env = depth_env()
    params = np.arange(6, dtype=np.float64) / 10.0
    path = export_linear(params, env, tmp_path / "p.onnx", trained_by="a test")
    contract = json.loads(OnnxPolicy(str(path)).contract)
    assert contract["env_id"] == "BevyHydro/RemusDepth-v0"
    assert contract["observation"]["names"] == env.unwrapped.core.observation_names
    assert contract["observation"]["sensors"] == ["depth"]
    assert contract["action"]["channels"] == ["stern_plane"]
    low, high = env.unwrapped.core.limits(0)
    assert (contract["action"]["low"], contract["action"]["high"]) == (list(low), list(high))
    assert contract["control_period"] == pytest.approx(0.1) and contract["dt"] == 0.01
    assert contract["trained_by"] == "a test"
    import onnx

    keys = [p.key for p in onnx.load(str(path)).metadata_props]
    assert keys == [CONTRACT_KEY]
    with pytest.raises(ValueError, match="7 parameters"):
        export_linear(np.zeros(7), env, tmp_path / "bad.onnx")


@pytest.mark.parametrize("which", ["shipped", "random"])
@pytest.mark.parametrize("spread", ["uniform", "normal"])
def test_tracts_actions_match_onnxruntime_and_the_exact_value_within_1e_6(tmp_path, which, spread):
    # 1000 observations, uniform over the whole box (±10: tanh saturates) or of a flight's
    # size (normal, sigma 0.5); the exact value is numpy's float64 of the float32 weights
    import onnx.reference
    import onnxruntime

    if which == "shipped":
        path = SHIPPED
    else:
        params = np.random.default_rng(5).normal(0.0, 1.5, 6)
        path = export_linear(params, depth_env(), tmp_path / "random.onnx")
    w, b = linear_reference(path)
    rng = np.random.default_rng(7)
    draw = rng.uniform(-10.0, 10.0, (1000, 5)) if spread == "uniform" else rng.normal(0, 0.5, (1000, 5))
    obs = draw.astype(np.float32)
    ours = OnnxPolicy(str(path)).act(obs)
    session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    (ort,) = session.run(None, {"observation": obs})
    exact = np.tanh(obs.astype(np.float64) @ w.T.astype(np.float64) + b.astype(np.float64))
    numpy32 = np.tanh(obs @ w.T + b)
    (reference,) = onnx.reference.ReferenceEvaluator(str(path)).run(None, {"observation": obs})
    d_ort, d_exact = np.abs(ours - ort).max(), np.abs(ours - exact).max()
    d32, dref = np.abs(ours - numpy32).max(), np.abs(ours - reference).max()
    print(f"{which}, {spread}: |tract - onnxruntime| <= {d_ort:.2e} ({np.mean(ours == ort):.1%} the same bits), "
          f"|tract - exact| <= {d_exact:.2e}, |onnxruntime - exact| <= {np.abs(ort - exact).max():.2e}, "
          f"|tract - numpy f32| <= {d32:.2e} (numpy f32 - exact {np.abs(numpy32 - exact).max():.2e}), "
          f"|tract - onnx reference| <= {dref:.2e}")
    assert ours.shape == (1000, 1) and ours.dtype == np.float32
    assert d_ort <= 1e-6 and d_exact <= 1e-6


def test_a_bad_file_is_a_value_error_naming_it(tmp_path):
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"\x08\x07 not a model")
    with pytest.raises(ValueError, match="bad.onnx: not an ONNX model"):
        OnnxPolicy(str(bad))
    policy = OnnxPolicy(SHIPPED)
    with pytest.raises(ValueError, match="observations of 4 values"):
        policy.act(np.zeros((2, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(1, 2, 5\)"):
        policy.act(np.zeros((1, 2, 5)))
    # one observation of any float dtype: one action, the same as in a batch
    one = policy.act(np.full(5, 0.25))
    assert one.shape == (1,) and one.dtype == np.float32
    assert one[0] == policy.act(np.full((3, 5), 0.25, dtype=np.float32))[2, 0]
    assert bevy_hydro.OnnxPolicy is OnnxPolicy


def test_the_shipped_policy_is_what_its_training_command_makes(tmp_path, monkeypatch):
    # the command its contract records, rerun: the same bytes
    contract = json.loads(OnnxPolicy(str(SHIPPED)).contract)
    argv = contract["trained_by"].split()[2:]
    sys.path.insert(0, str(ROOT / "python" / "examples"))
    try:
        import train_depth_policy
    finally:
        sys.path.pop(0)
    out = tmp_path / "again.onnx"
    train_depth_policy.main(argv + ["--out", str(out)])
    assert out.read_bytes() == SHIPPED.read_bytes()


def _episode(env, act, seed):
    """The states after each environment step, the actions and the return of one episode."""
    obs, info = env.reset(seed=seed)
    states, actions, total, done = [], [], 0.0, False
    while not done:
        a = act(obs)
        obs, reward, terminated, truncated, _ = env.step(a)
        states.append(env.unwrapped.state())
        actions.append(a)
        total += reward
        done = terminated or truncated
    return np.array(states), np.array(actions), total, info


def test_an_episode_flown_in_python_flies_through_bevy_to_the_bit():
    # RemusDepth-v0 randomised, episode of seed 42 with the shipped policy (tract): the same
    # scenario with the episode's overrides and its goal, flown by the PolicyPilot in a Bevy
    # world, gives the same state to the bit after every environment step. numpy's float32
    # policy flies the same episode to within the bound measured here.
    env = depth_env()
    policy = OnnxPolicy(str(SHIPPED))
    tract = lambda o: np.clip(policy.act(o[None, :])[0], -1.0, 1.0)  # noqa: E731
    states, actions, total, info = _episode(env, tract, 42)
    file = json.dumps(str(SHIPPED))
    overrides = info["overrides"] + [f'policy={{"file": {file}, "goal": {info["goal"]}}}']
    sim = Simulator(bevy_hydro.scenario_path("gym_remus_depth.ron"), overrides, [])
    assert sim.engine == "bevy"
    # the arena core does not fly a policy (its caller acts): refused, naming the field
    with pytest.raises(ValueError, match="policy"):
        Simulator(bevy_hydro.scenario_path("gym_remus_depth.ron"), overrides, [], engine="arena")
    for k, state in enumerate(states):
        sim.step(np.zeros(0), repeat=env.unwrapped.frame_skip)
        assert np.array_equal(sim.state(), state), f"environment step {k}"
    w, b = linear_reference(SHIPPED)
    numpy32 = lambda o: np.clip(np.tanh(w @ o + b), -1.0, 1.0).astype(np.float32)  # noqa: E731
    states32, actions32, total32, _ = _episode(env, numpy32, 42)
    da, dz = np.abs(actions32 - actions).max(), np.abs(states32 - states)[:, 2].max()
    dstate = np.abs(states32 - states).max()
    print(f"seed 42, {len(states)} steps: return {total:.4f} (tract) vs {total32:.4f} (numpy f32); "
          f"max |action difference| {da:.2e}, depth {dz:.2e} m, any state value {dstate:.2e}")
    assert da <= 1e-6 and dz <= 1e-4 and abs(total - total32) <= 1e-3
