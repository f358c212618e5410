"""Trained policies to ONNX, with their contract, for the Rust side to fly.

An exported file holds the policy's graph and, in its metadata under ``bevy_hydro.contract``,
what it was trained on (JSON, written by the Rust side: ``TaskEnvs.contract``): the environment
id, the observation's names, order, scaling and the sensors it reads, the action's channels
and their ranges, the control period and the physics step. A Bevy app flies it with
``hydro_scenario::policy::PolicyPilot`` (the ``policy`` feature; pure-Rust inference by
tract), and a scenario with ``policy: (file: "...", goal: ...)`` flies it in
``hydro-headless run``. ``OnnxPolicy(path)`` runs the same inference from Python::

    from bevy_hydro.cem import cross_entropy
    from bevy_hydro.onnx import export_linear, OnnxPolicy
    params, _ = cross_entropy(env)
    export_linear(params, env, "depth.onnx", trained_by="cross_entropy(seed 0)")
    policy = OnnxPolicy("depth.onnx")
    action = policy.act(obs[None, :])[0]

``export_linear`` builds the cross-entropy learner's graph with the ``onnx`` package alone
(no torch); ``export_sb3_ppo`` exports Stable-Baselines3 PPO's deterministic actor (torch).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ._hydro import OnnxPolicy as _TractPolicy

CONTRACT_KEY = "bevy_hydro.contract"

# the ONNX operator set the graphs are written for (tract 0.23 reads it)
OPSET = 17

__all__ = ["CONTRACT_KEY", "OnnxPolicy", "contract_of", "export_linear", "export_sb3_ppo"]


class OnnxPolicy:
    """A policy's ONNX file loaded by tract (the Rust side), its contract checked: the inference
    a Bevy app's PolicyPilot runs. ``ValueError`` names the file and the contract's field for a
    corrupt file, a missing or misfit contract, a graph of another size."""

    def __init__(self, path):
        self._policy = _TractPolicy(str(path))

    def act(self, obs) -> np.ndarray:
        """The actions (float32, as the graph computes them: not clipped) of one observation
        (shape ``(m,)``: gives ``(channels,)``) or of many (``(n, m)``: gives
        ``(n, channels)``), any float dtype."""
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim == 1:
            return self._policy.act(obs[None, :])[0]
        if obs.ndim != 2:
            raise ValueError(f"observations of shape {obs.shape}: give (m,) or (n, m)")
        return self._policy.act(np.ascontiguousarray(obs))

    @property
    def contract(self) -> str:
        """Its contract, as JSON."""
        return self._policy.contract

    @property
    def path(self):
        """The file it was read from."""
        return self._policy.path


def contract_of(env, trained_by: str | None = None) -> dict:
    """The contract of a policy trained in ``env`` (a ``BevyHydro`` environment made by
    ``gym.make``, a vector environment, or a ``TaskEnvs``), as the Rust side writes it."""
    core = getattr(getattr(env, "unwrapped", env), "core", env)
    contract = json.loads(core.contract)
    if trained_by is not None:
        contract["trained_by"] = trained_by
    return contract


def _metadata(model, contract: dict) -> None:
    entry = model.metadata_props.add()
    entry.key = CONTRACT_KEY
    entry.value = json.dumps(contract, sort_keys=True)


def linear_graph(weights: np.ndarray, bias: np.ndarray, contract: dict):
    """The ONNX model of a = tanh(W o + b) for observations ``o`` of shape (batch, m): W of
    shape (channels, m) and b (channels), stored as float32."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    m, w = len(contract["observation"]["names"]), len(contract["action"]["channels"])
    weights = np.asarray(weights, dtype=np.float32).reshape(w, m)
    bias = np.asarray(bias, dtype=np.float32).reshape(w)
    nodes = [
        helper.make_node("MatMul", ["observation", "weights_t"], ["linear"]),
        helper.make_node("Add", ["linear", "bias"], ["pre_action"]),
        helper.make_node("Tanh", ["pre_action"], ["action"]),
    ]
    graph = helper.make_graph(
        nodes,
        "linear_tanh_policy",
        [helper.make_tensor_value_info("observation", TensorProto.FLOAT, ["batch", m])],
        [helper.make_tensor_value_info("action", TensorProto.FLOAT, ["batch", w])],
        initializer=[
            numpy_helper.from_array(np.ascontiguousarray(weights.T), "weights_t"),
            numpy_helper.from_array(bias, "bias"),
        ],
    )
    model = helper.make_model(
        graph,
        producer_name="bevy_hydro",
        opset_imports=[helper.make_opsetid("", OPSET)],
        doc_string=f"a = tanh(W o + b) for {contract['env_id']}",
    )
    model.ir_version = 8
    _metadata(model, contract)
    onnx.checker.check_model(model)
    return model


def export_linear(params: np.ndarray, env, path, trained_by: str | None = None) -> Path:
    """Writes the cross-entropy learner's linear policy (``bevy_hydro.cem``: W of shape
    (channels, observation) then b, flat) trained in ``env`` to ``path`` with its contract."""
    import onnx

    contract = contract_of(env, trained_by)
    m, w = len(contract["observation"]["names"]), len(contract["action"]["channels"])
    params = np.asarray(params, dtype=np.float64)
    if params.shape != (w * (m + 1),):
        raise ValueError(f"{params.shape[0]} parameters; a linear policy of {m} observations "
                         f"and {w} channels has {w * (m + 1)}")
    model = linear_graph(params[: w * m], params[w * m :], contract)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(model, path)
    return path


def linear_reference(path) -> tuple[np.ndarray, np.ndarray]:
    """W (channels x observation) and b of a file ``export_linear`` wrote, as float32: numpy's
    reference for the same graph (``np.tanh(o @ W.T + b)`` in float32)."""
    import onnx
    from onnx import numpy_helper

    model = onnx.load(str(path))
    tensors = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
    return tensors["weights_t"].T.copy(), tensors["bias"].copy()


def export_sb3_ppo(model, env, path, trained_by: str | None = None) -> Path:
    """Writes a Stable-Baselines3 PPO policy's deterministic actor (the mean action of a
    Box action space, clipped to [-1, 1] as the environment clips it) trained in ``env`` to
    ``path`` with its contract. The observation goes in as the environment gives it: a model
    trained behind ``VecNormalize`` needs its normalisation folded in first (not done here).
    Needs torch (``pip install bevy_hydro[train]``); not run in CI:
    ``examples/train_ppo.py --onnx FILE`` exports with it."""
    import copy

    import gymnasium
    import onnx
    import torch

    if not isinstance(model.action_space, gymnasium.spaces.Box):
        raise ValueError(f"a policy of {model.action_space}: the environments' actions are a Box")
    contract = contract_of(env, trained_by)
    m = len(contract["observation"]["names"])

    class Actor(torch.nn.Module):
        def __init__(self, policy):
            super().__init__()
            self.policy = policy

        def forward(self, observation):
            features = self.policy.extract_features(observation, self.policy.pi_features_extractor)
            latent = self.policy.mlp_extractor.forward_actor(features)
            return torch.clamp(self.policy.action_net(latent), -1.0, 1.0)

    # a copy on the CPU: the caller's model stays where it is
    actor = Actor(copy.deepcopy(model.policy).cpu()).eval()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arguments = dict(
        input_names=["observation"],
        output_names=["action"],
        dynamic_axes={"observation": {0: "batch"}, "action": {0: "batch"}},
        opset_version=OPSET,
    )
    try:  # torch >= 2.9 exports through dynamo by default; the TorchScript exporter here
        torch.onnx.export(actor, torch.zeros(1, m), str(path), dynamo=False, **arguments)
    except TypeError:  # older torch: no `dynamo` argument
        torch.onnx.export(actor, torch.zeros(1, m), str(path), **arguments)
    exported = onnx.load(str(path))
    _metadata(exported, contract)
    onnx.save(exported, path)
    return path
