"""Attention probe of the Decision Transformer: what the token that predicts a command attends to.

An ONNX graph for the campaign report (workflows/report.py), run by onnxruntime only, never by the
FMU or the C generator. It replays a window of what the controller saw and did, long enough to be
exact (burn-in + K steps, as in training: train_dt.burn_in_steps), through the banded forward, and
returns the attention probabilities of s_t, the token that predicts the window's last command, per
layer and head over its W = 3K keys: exactly what the step model (dt_step_onnx, the FMU) computes at
that step, with the same constant return-to-go.

    # tokens of the window: (R_{t-T+1}, s_{t-T+1}, a_{t-T+1}, ..., a_{t-1}, R_t, s_t), 3T - 1
    # keys of s_t (oldest first): a_{t-K}, (R, s, a) of t-K+1 .. t-1, R_t, s_t   (key_layout)

    inputs   obs [T, 19]          raw CONTROLLER_INPUTS of steps t-T+1 .. t
             actions [T-1, 4]     commands the controller output at steps t-T+1 .. t-1
             valid_steps [1]      int64: how many of the window's last steps the flight has had; the
                                  rows before them precede its first step and are ignored, as the
                                  step model's empty cache ignores them (any values, NaN included)
    outputs  attention [L, H, 3K]
             action [1, 4]        the command predicted from s_t, to check the replay against the flight

The graph is built with onnx.helper from the state_dict like the step model (no tracing), from
the same pieces (training/dt_graph.py); torch is imported only by `export_dt_attention_onnx`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper

from plant.signals import N_ACTION, N_CONTROLLER_INPUTS
from training.dt_graph import (
    DTGraphInputs,
    dt_action_output,
    dt_attention,
    dt_block_tail,
    embed_observation,
    embed_token,
    rtg_token,
)
from training.dt_layout import TOKENS_PER_STEP, alibi_slopes
from training.onnx_graph import IR_VERSION, OPSET, GraphBuilder, controller_features, normalize

TOKEN_NAMES = ("R", "s", "a")
"""Token types by type-embedding row (training.dt.DecisionTransformer.type_embedding)."""
PROBE_KIND = "ftdt.dt_attention"
"""metadata_props["kind"] of a probe, so the report refuses a step model or another graph."""


def probe_steps(n_layer: int, context_steps: int) -> int:
    """T = burn-in + K steps: the burn-in n_layer * (3K - 1) / 3, rounded up, covers the reach of the
    deeper layers' caches (each saw W - 1 tokens of the layer below), as train_dt.burn_in_steps."""
    return -(-n_layer * (TOKENS_PER_STEP * context_steps - 1) // TOKENS_PER_STEP) + context_steps


def key_layout(context_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(token type, steps back) of s_t's 3K keys, oldest first; types index TOKEN_NAMES.

    Key k is token 3(T - K) - 1 + k of the window: the a of K steps back, then R, s, a per step,
    ending with R_t, s_t (0 steps back).
    """
    k = np.arange(TOKENS_PER_STEP * context_steps) - 1
    return np.mod(k, TOKENS_PER_STEP), context_steps - 1 - np.floor_divide(k, TOKENS_PER_STEP)


def window_inputs(inputs: np.ndarray, actions: np.ndarray, end: int, n_steps: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The probe's feeds for the window of n_steps steps ending at flight step `end` (0-based).

    inputs (N, 19) and actions (N, 4) per flight step (the trajectory's in.* and *_cmd_norm rows);
    rows before the flight's first step are zeros and counted out by valid_steps.
    """
    if not 0 <= end < len(inputs):
        raise ValueError(f"window end {end} is outside the flight's {len(inputs)} steps")
    obs = np.zeros((n_steps, N_CONTROLLER_INPUTS), np.float32)
    act = np.zeros((n_steps - 1, N_ACTION), np.float32)
    valid = min(end + 1, n_steps)
    obs[n_steps - valid:] = inputs[end + 1 - valid : end + 1]
    act[n_steps - valid:] = actions[end + 1 - valid : end]
    return obs, act, np.array([valid], np.int64)


def dt_attention_onnx(inputs: DTGraphInputs) -> onnx.ModelProto:
    """The probe graph (module docstring) of the DT that the step model is built from."""
    w, dims = inputs.checked_weights()
    n_steps = probe_steps(dims.n_layer, inputs.context_steps)
    n_tok, d, n_keys = TOKENS_PER_STEP * n_steps - 1, dims.d_model, dims.window_tokens
    g = GraphBuilder()

    # steps before the flight's first one: zeroed (masked below, but 0 * NaN would still leak)
    first = g.op("Sub", [g.ints([n_steps]), "valid_steps"], "first_step")  # [1]
    steps = np.arange(n_steps, dtype=np.int64)[:, None]
    row_valid = g.op("GreaterOrEqual", [g.const(steps, "step", np.int64), first], "row_valid")  # (T, 1)
    zero = g.const(np.float32(0.0))
    obs = g.op("Where", [row_valid, "obs", zero], "obs_in_flight")
    act = g.op("Where", [g.slice(row_valid, 0, n_steps - 1, 0), "actions", zero], "actions_in_flight")

    s_tok = embed_observation(g, w, g.features(obs, inputs.obs_mean, inputs.obs_std))  # (T, D)
    a_tok = embed_token(g, w, "embed_action", act, token_type=2)  # (T-1, D)
    r_tok = g.op("Expand", [g.const(rtg_token(w, inputs.target_rtg), "rtg_token"), g.ints([n_steps, d])])  # (T, D)
    per_step = [g.reshape(g.slice(t, 0, n_steps - 1, 0), [n_steps - 1, 1, d]) for t in (r_tok, s_tok)]
    head = g.reshape(g.op("Concat", [*per_step, g.reshape(a_tok, [n_steps - 1, 1, d])], axis=1), [n_tok - 2, d])
    last = [g.slice(t, n_steps - 1, n_steps, 0) for t in (r_tok, s_tok)]
    x = g.op("Concat", [head, *last], "tokens", axis=0)  # (3T - 1, D), s_t last
    x = g.layer_norm(x, w["embed_ln.weight"], w["embed_ln.bias"])

    # banded causal mask and ALiBi biases as DecisionTransformer.forward, less the keys before the flight;
    # the (N, N) tables are computed in the graph, a constant per layer would be 8 MB at paper size
    pos = np.arange(n_tok, dtype=np.int64)
    dist = g.op("Sub", [g.const(pos[:, None], "query_pos", np.int64), g.const(pos[None, :], "key_pos", np.int64)])
    key_valid = g.op("GreaterOrEqual", [g.const((pos // TOKENS_PER_STEP)[None, :], "token_step", np.int64), first])
    itself = g.op("Equal", [dist, g.ints([0])], "self")  # a padded query sees itself: no row is all -inf
    band = g.op("And", [g.op("GreaterOrEqual", [dist, g.ints([0])]), g.op("Less", [dist, g.ints([n_keys])])], "band")
    allowed = g.op("And", [g.op("Or", [key_valid, itself]), band], "allowed")  # (N, N)
    slopes = g.const(-alibi_slopes(dims.n_head)[:, None, None], "neg_slopes")  # (H, 1, 1)
    bias = g.op("Mul", [slopes, g.op("Cast", [dist], to=TensorProto.FLOAT)], "alibi")  # (H, N, N)

    maps = []
    for i in range(dims.n_layer):
        p = f"blocks.{i}"
        h = g.layer_norm(x, w[f"{p}.ln1.weight"], w[f"{p}.ln1.bias"])
        att, _, _, probs = dt_attention(g, w, f"{p}.attn", h, n_tok, dims, None, None, allowed, bias)
        x = dt_block_tail(g, w, p, g.op("Add", [x, att]))
        s_row = g.slice(g.slice(probs, n_tok - 1, n_tok, 1), n_tok - n_keys, n_tok, 2)  # (H, 1, W)
        maps.append(g.reshape(s_row, [1, dims.n_head, n_keys]))
    g.op("Concat", maps, output="attention", axis=0)
    dt_action_output(g, w, x, n_tok - 1, inputs.command_margin)

    graph = helper.make_graph(
        g.nodes,
        "dt_attention",
        [
            helper.make_tensor_value_info("obs", TensorProto.FLOAT, [n_steps, N_CONTROLLER_INPUTS]),
            helper.make_tensor_value_info("actions", TensorProto.FLOAT, [n_steps - 1, N_ACTION]),
            helper.make_tensor_value_info("valid_steps", TensorProto.INT64, [1]),
        ],
        [
            helper.make_tensor_value_info("attention", TensorProto.FLOAT, [dims.n_layer, dims.n_head, n_keys]),
            helper.make_tensor_value_info("action", TensorProto.FLOAT, [1, N_ACTION]),
        ],
        g.initializers,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)],
                              producer_name="ftdt.training.attention")
    model.ir_version = IR_VERSION
    helper.set_model_props(model, {
        "kind": PROBE_KIND,
        "context_steps": str(inputs.context_steps),
        "window_steps": str(n_steps),
        "target_rtg": repr(float(inputs.target_rtg)),
        "provenance": json.dumps(dict(inputs.provenance), sort_keys=True, default=str),
    })
    onnx.checker.check_model(model, full_check=True)
    return model


def export_dt_attention_onnx(model: Any, path: str | os.PathLike, inputs: DTGraphInputs, *, verify: bool = True
                             ) -> Path:
    """Write the probe of a training.dt.DecisionTransformer at `path`; returns the path.

    Same arguments as export_dt_step_model. `verify`: check the probe's action against the module's
    forward over a random window, whole and opening at a flight's first step, with onnxruntime.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(dt_attention_onnx(inputs), path)
    if verify:
        _verify_against_forward(model, path, inputs.obs_mean, inputs.obs_std, inputs.target_rtg)
    return path


def _verify_against_forward(model: Any, path: Path, obs_mean, obs_std, target_rtg: float) -> None:
    import onnxruntime as ort
    import torch

    from training.dt import banded_forward_reference

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    n = probe_steps(model.config.n_layer, model.config.context_steps)
    rng = np.random.default_rng(0)
    raw = (rng.standard_normal((n, N_CONTROLLER_INPUTS)) * 2.0).astype(np.float32)
    actions = rng.uniform(-1.0, 1.0, (n, N_ACTION)).astype(np.float32)
    for valid in (n, max(1, n // 3)):
        obs, act, v = window_inputs(raw, actions, valid - 1, n)
        _, action = session.run(None, {"obs": obs, "actions": act, "valid_steps": v})
        feats = torch.from_numpy(normalize(controller_features(raw[:valid]), obs_mean, obs_std))
        with torch.no_grad():
            ref = banded_forward_reference(model, feats[None], torch.from_numpy(actions[:valid])[None], target_rtg)
        err = float(np.max(np.abs(action[0] - ref[0, -1].numpy())))
        if not err <= 1e-4:
            raise RuntimeError(f"attention probe differs from DecisionTransformer.forward by {err:.3g}; exporter bug")


__all__ = ["TOKEN_NAMES", "dt_attention_onnx", "export_dt_attention_onnx", "key_layout", "probe_steps",
           "window_inputs"]
