"""Export the LSTM, TCN and MLP students into the ONNX step-model contract (DESIGN.md), like the DT.

Graphs are built node by node from the models' weights (numpy arrays named as in the torch
state_dict), with training/onnx_graph.py's GraphBuilder (its `features` normalizes the 19 raw inputs
inside the graph) and `controller_model` (contract metadata, checked model). Only operators the C
generator handles are used: Gemm, Slice, Concat, Add, Mul, Sigmoid, Tanh, Erf (GELU); the TCN's
convolutions are written as one Gemm over the taps of a shift buffer, no Conv operator. Sizes are
read off the weights, so no torch is needed to build a graph; torch is imported only by
`export_student_step_model`, which reads a module and checks the export against its `step`.

Step graphs (one control step, x_t = (s_t, a_{t-1}) for the sequence models):
    mlp   s_t -> (Gemm, GELU) x L -> head -> squash;              state [a_{t-1} (4)], written, never read
    lstm  x_t -> L LSTM cells (gates i, f, g, o) -> head -> squash; state [a_{t-1}, (h, c) per layer]
    tcn   x_t -> embed -> L blocks h + proj(GELU(conv taps of the buffer and h)) -> head -> squash;
          state [a_{t-1}, shift buffer of each block's last (k - 1) d_l inputs, oldest first]
With an integral action (training/integral.py, as the DT's), the state also keeps the four integrals,
its last floats; the flown command is clip(squash + gains @ I), and it is the next step's a_{t-1}.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import onnx

from plant.signals import N_ACTION, N_CONTROLLER_INPUTS
from training.envelope import Envelope
from training.integral import N_INTEGRALS, IntegralAction
from training.onnx_graph import (
    GraphBuilder,
    controller_features,
    controller_model,
    count_weights,
    float32_weights,
    lstm_sizes,
    normalize,
    require_weights,
    state_dict_arrays,
)

STUDENT_KINDS = ("lstm", "tcn", "mlp")
VERIFY_ATOL = 1e-5


def _sequence_input(g: GraphBuilder, obs_mean: np.ndarray, obs_std: np.ndarray) -> str:
    """x_t = (s_t, a_{t-1}) (1, 21): the normalized features and the last command, read from the state."""
    prev_action = g.slice("state", 0, N_ACTION, 1)
    return g.op("Concat", [g.features("obs", obs_mean, obs_std), prev_action], "x", axis=1)


def _mlp_nodes(g: GraphBuilder, w: Mapping[str, np.ndarray], obs_mean: np.ndarray, obs_std: np.ndarray):
    """The MLP up to its head; state [a_{t-1}], written, never read."""
    n_layer = count_weights(w, r"layers\.\d+\.weight")
    require_weights(w, "MLP", [f"layers.{i}.weight" for i in range(n_layer)] + ["head.weight"])
    if n_layer == 0:
        raise ValueError("MLP weights lack layers.*; pass MLPStudent.state_dict() arrays")
    x = g.features("obs", obs_mean, obs_std)  # (1, 17)
    for i in range(n_layer):
        x = g.gelu(g.linear(x, w[f"layers.{i}.weight"], w[f"layers.{i}.bias"], f"fc{i}"))  # (1, hidden)
    return x, [], N_ACTION, {"receptive_field_steps": 1}


def _lstm_nodes(g: GraphBuilder, w: Mapping[str, np.ndarray], obs_mean: np.ndarray, obs_std: np.ndarray):
    """The LSTM up to its head; state [1, 4 + 2 L H]."""
    require_weights(w, "LSTM", ["lstm.weight_hh_l0", "head.weight"])
    n_layer, hd = lstm_sizes(w, "lstm")
    # state layout: [prev_action (4), h_0, c_0, h_1, c_1, ...], each (H,)
    h, new_hc = g.lstm(_sequence_input(g, obs_mean, obs_std), "state", N_ACTION, w, "lstm")
    return h, new_hc, N_ACTION + 2 * n_layer * hd, {"hidden": hd, "n_layer": n_layer}


def _tcn_nodes(g: GraphBuilder, w: Mapping[str, np.ndarray], obs_mean: np.ndarray, obs_std: np.ndarray):
    """The TCN up to its head; state [1, 4 + C (R - 1)]. Dilations are 2^l (training.tcn.TCNConfig);
    channels and kernel size are read off the weights."""
    n_layer = count_weights(w, r"blocks\.\d+\.conv\.weight")
    require_weights(w, "TCN", ["embed.weight", "head.weight"] + [f"blocks.{i}.conv.weight" for i in range(n_layer)])
    if n_layer == 0:
        raise ValueError("TCN weights lack blocks.*; pass TCNStudent.state_dict() arrays")
    c, _, k = w["blocks.0.conv.weight"].shape
    dilations = [2**layer for layer in range(n_layer)]
    buffer_steps = [(k - 1) * d for d in dilations]

    # state layout: [prev_action (4), B_0, B_1, ...]; B_l flat ((k - 1) d_l rows of C), oldest row first
    h = g.linear(_sequence_input(g, obs_mean, obs_std), w["embed.weight"], w["embed.bias"], "embed")  # (1, C)
    offset, new_buffers = N_ACTION, []
    for layer, (d, n) in enumerate(zip(dilations, buffer_steps, strict=True)):
        p = f"blocks.{layer}"
        buf = g.slice("state", offset, offset + n * c, 1)  # (1, n C)
        offset += n * c
        taps = [g.slice(buf, j * d * c, (j * d + 1) * c, 1) for j in range(k - 1)]  # x_{t-(k-1-j) d}, (1, C)
        stacked = g.op("Concat", [*taps, h], "taps", axis=1)  # (1, k C), tap-major
        w_conv = np.ascontiguousarray(w[f"{p}.conv.weight"].transpose(0, 2, 1).reshape(c, k * c))  # [C, k C]
        z = g.linear(stacked, w_conv, w[f"{p}.conv.bias"], "conv")  # (1, C)
        kept = [g.slice(buf, c, n * c, 1)] if n > 1 else []  # drop the oldest row
        new_buffers.append(g.op("Concat", [*kept, h], "buffer", axis=1))
        h = g.op("Add", [h, g.linear(g.gelu(z), w[f"{p}.proj.weight"], w[f"{p}.proj.bias"], "proj")], "h")
    return h, new_buffers, N_ACTION + c * sum(buffer_steps), {
        "channels": int(c), "kernel_size": int(k), "n_layer": n_layer, "receptive_field_steps": 1 + sum(buffer_steps)}


STUDENT_NODES = {"mlp": _mlp_nodes, "lstm": _lstm_nodes, "tcn": _tcn_nodes}
"""kind -> (g, weights, obs_mean, obs_std) -> (the head's input, the new state after a_t, state size, facts
for the provenance): each kind's graph between the input features and the head."""


def student_step_onnx(
    kind: str,
    weights: Mapping[str, Any],
    *,
    obs_mean: np.ndarray,
    obs_std: np.ndarray,
    provenance: Mapping[str, Any],
    controller_id: str | None = None,
    integral_action: IntegralAction | None = None,
    envelope: Envelope | None = None,
) -> onnx.ModelProto:
    """An LSTM / TCN / MLP student as an ONNX step model (obs [1, 19], state) -> (action [1, 4], state_out),
    from its state_dict() arrays; controller_id defaults to the kind. ``integral_action``: the DT's
    integral term (training/integral.py) added to the network's command, its integrals the state's last
    four floats; ``envelope``: the angle-of-attack and bank limiters on the flown command (training/envelope.py)."""
    w = float32_weights(weights)
    g = GraphBuilder()
    x, new_state, state_size, facts = STUDENT_NODES[kind](g, w, obs_mean, obs_std)
    action = g.squash_action(g.linear(x, w["head.weight"], w["head.bias"], "head"))
    tail = []
    if integral_action is not None:
        previous = g.slice("state", state_size, state_size + N_INTEGRALS, 1)
        tail = [integral_action.graph_integrals(g, "obs", previous)]
        action = integral_action.graph_command(g, action, tail[0])
        state_size += N_INTEGRALS
        facts = {**facts, "integral_action": integral_action.as_dict()}
    if envelope is not None:
        action = envelope.graph_command(g, action, "obs")
        facts = {**facts, "envelope": envelope.as_dict()}
    action = g.op("Identity", [action], output="action")
    if new_state or tail:
        g.op("Concat", [action, *new_state, *tail], output="state_out", axis=1)
    else:  # the MLP: state_out = action
        g.op("Identity", [action], output="state_out")
    return controller_model(g, state_size=state_size, controller_id=controller_id or kind,
                            provenance={**dict(provenance), "kind": kind, **facts}, graph_name=f"{kind}_step")


# --- from a torch module ---------------------------------------------------------------------------

def student_kind(model: Any) -> str:
    """'lstm', 'tcn' or 'mlp' for a training.{lstm,tcn,mlp} student module."""
    from training.lstm import LSTMStudent
    from training.mlp import MLPStudent
    from training.tcn import TCNStudent

    for kind, cls in (("lstm", LSTMStudent), ("tcn", TCNStudent), ("mlp", MLPStudent)):
        if isinstance(model, cls):
            return kind
    raise TypeError(f"{type(model).__name__} is not a student model (LSTMStudent, TCNStudent, MLPStudent)")


def export_student_step_model(
    model: Any,
    path: str | os.PathLike,
    obs_mean: np.ndarray,
    obs_std: np.ndarray,
    provenance: Mapping[str, Any],
    *,
    controller_id: str | None = None,
    verify_steps: int = 50,
    integral_action: IntegralAction | None = None,
    envelope: Envelope | None = None,
) -> Path:
    """Export an LSTM / TCN / MLP student as the ONNX step model at `path`; returns the path.

    obs_mean/obs_std: normalization of the 17 features (training set statistics). controller_id
    defaults to the kind. The export is checked against the module's own `step` for `verify_steps`
    random steps with onnxruntime, action and state within VERIFY_ATOL (0 to skip).
    """
    kind = student_kind(model)
    weights = state_dict_arrays(model)
    onnx_model = student_step_onnx(kind, weights, obs_mean=obs_mean, obs_std=obs_std, provenance=provenance,
                                   controller_id=controller_id, integral_action=integral_action,
                                   envelope=envelope)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(onnx_model, path)
    if verify_steps:
        err = max_step_error(model, path, obs_mean, obs_std, verify_steps, integral_action=integral_action,
                             envelope=envelope)
        if not err <= VERIFY_ATOL:
            raise RuntimeError(f"exported ONNX differs from {type(model).__name__}.step by {err:.3g}; exporter bug")
    return path


def raw_inputs_for(obs_mean, obs_std, rng: np.random.Generator, scale: float = 2.0) -> np.ndarray:
    """[1, 19] raw controller inputs whose normalized features are scale * N(0, 1): the range a model
    trained with this normalization sees (raw N(0, 1) inputs would sit thousands of std off in altitude)."""
    mean, std = np.asarray(obs_mean, np.float64), np.asarray(obs_std, np.float64)
    f = mean + std * scale * rng.standard_normal(mean.shape)  # 17 features
    raw = np.empty(N_CONTROLLER_INPUTS)
    raw[3], raw[4], raw[5] = f[3], rng.uniform(-np.pi, np.pi), 300.0  # h, psi, vt measured
    raw[0], raw[1], raw[2] = raw[3] + f[0], raw[4] + f[1], raw[5] + f[2]  # references: measured + error
    raw[6:] = f[4:]
    return raw[None].astype(np.float32)


def max_step_error(model: Any, path: str | os.PathLike, obs_mean, obs_std, n_steps: int, seed: int = 0,
                   integral_action: IntegralAction | None = None, envelope: Envelope | None = None) -> float:
    """Largest |ONNX - torch step| of the action, and of the state relative to 1 + |state|, each run
    in its own closed loop for n_steps from the initial state. With an integral action the torch side
    adds the term's numpy reference (training/integral.py) and feeds the flown command back, and the
    inputs sit near the set-points so that the errors integrate; with an angle-of-attack limiter, its
    numpy reference (training/envelope.py) after that, the angle of attack and the bank within 0.1 rad of
    their limits."""
    import onnxruntime as ort
    import torch

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(seed)
    n_int = 0 if integral_action is None else N_INTEGRALS
    state = np.zeros((1, model.state_size + n_int), np.float32)
    t_state = torch.zeros(1, model.state_size)
    integrals = np.zeros((1, n_int), np.float32)
    err = 0.0
    was_training = model.training
    model.eval()
    try:
        for _ in range(n_steps):
            raw = raw_inputs_for(obs_mean, obs_std, rng)
            if envelope is not None:  # either side of the limits
                envelope.near_limits(raw, rng)
            if integral_action is not None:  # errors within the integrators' limits, so that they integrate
                raw[:, 0:3] = raw[:, 3:6] + np.float32(0.5) * np.asarray(integral_action.limits[:3], np.float32) \
                    * rng.uniform(-1, 1, 3).astype(np.float32)
                raw[:, 7] = 0.5 * integral_action.limits[3] * rng.uniform(-1, 1)
            action, state = session.run(None, {"obs": raw, "state": state})
            obs_norm = torch.from_numpy(normalize(controller_features(raw), obs_mean, obs_std))
            with torch.no_grad():
                t_action, t_state = model.step(obs_norm, t_state)
            flown = t_action.numpy()
            if integral_action is not None:
                integrals, flown = integral_action.step(flown, integrals, raw)
            if envelope is not None:
                flown = envelope.command(flown, raw)
            if integral_action is not None or envelope is not None:
                t_action = torch.from_numpy(flown)
                t_state = t_state.clone()
                t_state[:, :N_ACTION] = t_action  # the flown command is the next a_{t-1}
            ts = np.concatenate([t_state.numpy(), integrals], axis=1)
            err = max(err, float(np.max(np.abs(action - t_action.numpy()))),
                      float(np.max(np.abs(state - ts) / (1.0 + np.abs(ts)))))
    finally:
        model.train(was_training)
    return err


__all__ = [
    "STUDENT_KINDS",
    "STUDENT_NODES",
    "export_student_step_model",
    "max_step_error",
    "raw_inputs_for",
    "student_kind",
    "student_step_onnx",
]
