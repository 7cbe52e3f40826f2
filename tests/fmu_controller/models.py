"""Small ONNX step models built with onnx.helper, for the builder tests (no torch needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from fmu_controller.contract import write_metadata

OPSET = 17
SAMPLE_PERIOD_S = 0.1
UNITS = ("ft", "rad", "ft/s", "rad/s", "g", "1")


def obs_signals(n_obs: int) -> list[dict[str, str]]:
    return [{"name": f"in_{i}", "unit": UNITS[i % len(UNITS)], "description": f"test input {i}"} for i in range(n_obs)]


ACTION_SIGNALS = [
    {"name": "aileron_cmd_norm", "unit": "1", "description": "aileron command in [-1, 1]"},
    {"name": "elevator_cmd_norm", "unit": "1", "description": "elevator command in [-1, 1]"},
    {"name": "rudder_cmd_norm", "unit": "1", "description": "rudder command in [-1, 1]"},
    {"name": "throttle_cmd_norm", "unit": "1", "description": "throttle command in [0, 1]"},
]


def _finish(nodes, inits, n_obs: int, n_state: int, controller_id: str, initial_state=None) -> onnx.ModelProto:
    graph = helper.make_graph(
        nodes,
        f"{controller_id}_step",
        [
            helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, n_obs]),
            helper.make_tensor_value_info("state", TensorProto.FLOAT, [1, n_state]),
        ],
        [
            helper.make_tensor_value_info("action", TensorProto.FLOAT, [1, 4]),
            helper.make_tensor_value_info("state_out", TensorProto.FLOAT, [1, n_state]),
        ],
        [numpy_helper.from_array(np.asarray(v), k) for k, v in inits.items()],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = 8
    write_metadata(
        model,
        obs=obs_signals(n_obs),
        action=ACTION_SIGNALS,
        sample_period_s=SAMPLE_PERIOD_S,
        state_size=n_state,
        controller_id=controller_id,
        provenance={"test": "tests/fmu_controller/models.py"},
        initial_state=initial_state,
    )
    onnx.checker.check_model(model)
    return model


def mlp_model(n_obs: int = 19, hidden: int = 32, seed: int = 0) -> onnx.ModelProto:
    """Stateless MLP: action = squash(W2 tanh(W1 obs + b1) + b2); state (size 1) passes through."""
    rng = np.random.default_rng(seed)
    inits = {
        "W1": (rng.standard_normal((n_obs, hidden)) / np.sqrt(n_obs)).astype(np.float32),
        "b1": (0.1 * rng.standard_normal(hidden)).astype(np.float32),
        "W2": (rng.standard_normal((hidden, 4)) / np.sqrt(hidden)).astype(np.float32),
        "b2": (0.1 * rng.standard_normal(4)).astype(np.float32),
    }
    nodes = [
        helper.make_node("Gemm", ["obs", "W1", "b1"], ["h"]),
        helper.make_node("Tanh", ["h"], ["ht"]),
        helper.make_node("Gemm", ["ht", "W2", "b2"], ["z"]),
        helper.make_node("Tanh", ["z"], ["action"]),
        helper.make_node("Identity", ["state"], ["state_out"]),
    ]
    return _finish(nodes, inits, n_obs, 1, "mlp")


def recurrent_model(n_obs: int = 19, n_state: int = 16, seed: int = 1, initial_state=None) -> onnx.ModelProto:
    """Elman-style recurrent cell: h' = tanh(W_x obs + W_h h + b), action = tanh(W_o h'), state_out = h'."""
    rng = np.random.default_rng(seed)
    inits = {
        "Wx": (rng.standard_normal((n_obs, n_state)) / np.sqrt(n_obs)).astype(np.float32),
        "Wh": (0.9 * rng.standard_normal((n_state, n_state)) / np.sqrt(n_state)).astype(np.float32),
        "b": (0.1 * rng.standard_normal(n_state)).astype(np.float32),
        "Wo": (rng.standard_normal((n_state, 4)) / np.sqrt(n_state)).astype(np.float32),
        "scale": np.float32(0.01) * np.ones((1, n_obs), np.float32),
    }
    nodes = [
        helper.make_node("Mul", ["obs", "scale"], ["xs"]),
        helper.make_node("MatMul", ["xs", "Wx"], ["ax"]),
        helper.make_node("Gemm", ["state", "Wh", "b"], ["ah"]),
        helper.make_node("Add", ["ax", "ah"], ["pre"]),
        helper.make_node("Tanh", ["pre"], ["state_out"]),
        helper.make_node("MatMul", ["state_out", "Wo"], ["z"]),
        helper.make_node("Tanh", ["z"], ["action"]),
    ]
    return _finish(nodes, inits, n_obs, n_state, "rnn", initial_state=initial_state)


def save(model: onnx.ModelProto, path: Path) -> Path:
    onnx.save(model, path)
    return path
