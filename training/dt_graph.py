"""The Decision Transformer as ONNX graphs, built node by node from its weights (numpy arrays named
as in training.dt.DecisionTransformer.state_dict()), not traced: the step form with its key/value
cache is written out explicitly and uses only operators the C generator handles. Torch-free.

DT step graph (one control step, DT token order R, s, a):
    new tokens (a_{t-1}, R_t, s_t); a_{t-1} is the previous action from `state`, R_t the constant
    target return, s_t the embedded normalized features. Each layer attends from the new tokens over
    its cached keys/values (the last W-1 tokens) plus the new ones, with ALiBi biases and the banded
    causal mask of width W = 3 * context_steps tokens, exactly as DecisionTransformer.forward does.

The pieces (DTGraphInputs, embed_token, rtg_token, dt_attention, dt_block_tail) also build the
attention probe (training/attention.py). random_dt_weights gives paper-size weights for tests and
benchmarks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper

from plant.signals import N_ACTION, N_OBS
from training.dt_layout import FINE_ERROR_FEATURES, TOKENS_PER_STEP, DTDims, alibi_slopes
from training.envelope import Envelope
from training.integral import N_INTEGRALS, IntegralAction
from training.onnx_graph import IR_VERSION, OPSET, GraphBuilder, controller_model, float32_weights, state_dict_arrays


def random_dt_weights(
    d_model: int = 128, n_layer: int = 3, ffn_mult: int = 4, seed: int = 0, obs_dim: int = N_OBS
) -> dict[str, np.ndarray]:
    """Random DT weights with the state_dict names of training.dt.DecisionTransformer (for tests, benchmarks)."""
    rng = np.random.default_rng(seed)

    def lin(name: str, n_out: int, n_in: int, out: dict[str, np.ndarray]) -> None:
        out[f"{name}.weight"] = (rng.standard_normal((n_out, n_in)) / math.sqrt(n_in)).astype(np.float32)
        out[f"{name}.bias"] = (0.02 * rng.standard_normal(n_out)).astype(np.float32)

    def ln(name: str, out: dict[str, np.ndarray]) -> None:
        out[f"{name}.weight"] = (1.0 + 0.1 * rng.standard_normal(d_model)).astype(np.float32)
        out[f"{name}.bias"] = (0.05 * rng.standard_normal(d_model)).astype(np.float32)

    w: dict[str, np.ndarray] = {}
    lin("embed_rtg", d_model, 1, w)
    lin("embed_obs", d_model, obs_dim, w)
    lin("embed_action", d_model, N_ACTION, w)
    w["type_embedding"] = (0.1 * rng.standard_normal((TOKENS_PER_STEP, d_model))).astype(np.float32)
    ln("embed_ln", w)
    for i in range(n_layer):
        p = f"blocks.{i}"
        ln(f"{p}.ln1", w)
        lin(f"{p}.attn.qkv", 3 * d_model, d_model, w)
        lin(f"{p}.attn.proj", d_model, d_model, w)
        ln(f"{p}.ln2", w)
        lin(f"{p}.mlp.fc", ffn_mult * d_model, d_model, w)
        lin(f"{p}.mlp.proj", d_model, ffn_mult * d_model, w)
    ln("ln_f", w)
    lin("head", N_ACTION, d_model, w)
    return w

def check_dt_weights(weights: Mapping[str, np.ndarray], dims: DTDims) -> None:
    needed = [
        "embed_rtg.weight",
        "embed_obs.weight",
        "embed_action.weight",
        "type_embedding",
        "ln_f.weight",
        "head.weight",
    ]
    missing = [k for k in needed if k not in weights]
    if missing or dims.n_layer == 0:
        raise ValueError(f"DT weights lack {missing or ['blocks.*']}; pass DecisionTransformer.state_dict() arrays")
    n_in = N_OBS + (FINE_ERROR_FEATURES if "fine_scale" in weights else 0)
    if weights["embed_obs.weight"].shape != (dims.d_model, n_in):
        raise ValueError(
            f"embed_obs.weight has shape {weights['embed_obs.weight'].shape}, expected ({dims.d_model}, {n_in})"
        )


def dt_weights(weights: Mapping[str, np.ndarray], n_head: int, context_steps: int, target_rtg: float
               ) -> tuple[dict[str, np.ndarray], DTDims]:
    """The weights as float32 arrays and the sizes read off them, checked, for a graph with the
    constant return-to-go ``target_rtg``."""
    w = float32_weights(weights)
    dims = DTDims.from_weights(w, n_head, context_steps)
    check_dt_weights(w, dims)
    if not math.isfinite(target_rtg):
        raise ValueError("target_rtg must be finite")
    return w, dims


@dataclass(frozen=True)
class DTGraphInputs:
    """What the step model and the attention probe are built from: a trained DT's weights, its
    sizes and the statistics of its checkpoint."""

    weights: Mapping[str, np.ndarray]
    """DecisionTransformer.state_dict() arrays."""
    n_head: int
    """Attention heads per layer (training.dt.DTConfig.n_head)."""
    context_steps: int
    """K, control steps in the attention window of W = 3K tokens (DTConfig.context_steps)."""
    obs_mean: np.ndarray
    """Mean of the 17 features, in their units (training set statistics)."""
    obs_std: np.ndarray
    """Standard deviation of the 17 features, in their units."""
    target_rtg: float
    """The constant return-to-go R_t of every step (the checkpoint's target_rtg)."""
    provenance: Mapping[str, Any]
    """Where the weights come from (run, step, dataset hash), written into the model's metadata."""
    command_margin: float = 0.0
    """DTConfig.command_margin: the graphs' action is the command clipped at the stops, as flown."""
    integral_action: IntegralAction | None = None
    """DTConfig.integral_action: integrators of the tracking errors in the step model's state, whose
    term is added to the network's command (training.integral)."""
    envelope: Envelope | None = None
    """the angle-of-attack and bank limiters on the flown command (training.envelope), set at export."""

    @classmethod
    def from_module(cls, model: Any, obs_mean: np.ndarray, obs_std: np.ndarray, target_rtg: float,
                    provenance: Mapping[str, Any]) -> DTGraphInputs:
        """The inputs for a torch training.dt.DecisionTransformer and its checkpoint's statistics."""
        cfg = model.config
        weights = {k: v for k, v in state_dict_arrays(model).items() if not k.startswith("aux_head.")}  # training only
        return cls(weights, cfg.n_head, cfg.context_steps, obs_mean, obs_std, target_rtg,
                   provenance, cfg.command_margin, cfg.integral)

    def checked_weights(self) -> tuple[dict[str, np.ndarray], DTDims]:
        """The weights as float32 arrays and the sizes read off them, checked (dt_weights)."""
        return dt_weights(self.weights, self.n_head, self.context_steps, self.target_rtg)


def dt_attention(
    g: GraphBuilder,
    w: Mapping[str, np.ndarray],
    prefix: str,
    h: str,
    n_query: int,
    dims: DTDims,
    cache_k: str | None,
    cache_v: str | None,
    allowed: str,
    bias: np.ndarray | str,
) -> tuple[str, str, str, str]:
    """Multi-head attention of n_query new tokens h [n_query, D] over (cache, new).

    bias: the ALiBi biases (H, n_query, C + n), as a constant or the name of a tensor in the graph.
    Returns (out, K_all, V_all, probs): probs (H, n_query, C + n) are the attention probabilities, which
    training/attention.py reads out for the report's attention maps.
    """
    d, n_head, dh = dims.d_model, dims.n_head, dims.head_dim
    qkv = g.linear(h, w[f"{prefix}.qkv.weight"], w[f"{prefix}.qkv.bias"], "qkv")  # (n, 3D)

    def heads(start: int) -> str:  # (n, D) slice -> (H, n, dh)
        part = g.slice(qkv, start, start + d, 1)
        return g.op("Transpose", [g.reshape(part, [n_query, n_head, dh])], perm=[1, 0, 2])

    q, k, v = heads(0), heads(d), heads(2 * d)
    k_all = k if cache_k is None else g.op("Concat", [cache_k, k], "k_all", axis=1)  # (H, C + n, dh)
    v_all = v if cache_v is None else g.op("Concat", [cache_v, v], "v_all", axis=1)
    k_t = g.op("Transpose", [k_all], perm=[0, 2, 1])  # (H, dh, C + n)
    scores = g.op("Mul", [g.op("MatMul", [q, k_t]), g.const(np.float32(1.0 / math.sqrt(dh)))])  # (H, n, C + n)
    scores = g.op("Add", [scores, bias if isinstance(bias, str) else g.const(bias, "alibi")])
    scores = g.op("Where", [allowed, scores, g.const(np.float32(-np.inf))], "masked_scores")
    probs = g.op("Softmax", [scores], axis=-1)
    att = g.op("MatMul", [probs, v_all])  # (H, n, dh)
    att = g.reshape(g.op("Transpose", [att], perm=[1, 0, 2]), [n_query, d])
    out = g.linear(att, w[f"{prefix}.proj.weight"], w[f"{prefix}.proj.bias"], "attn_proj")
    return out, k_all, v_all, probs


def _step_attention(
    g: GraphBuilder,
    w: Mapping[str, np.ndarray],
    prefix: str,
    h: str,
    dims: DTDims,
    cache_k: str,
    cache_vt: str,
    allowed_t: str,
    bias_t: np.ndarray,
) -> tuple[str, str, str]:
    """Attention of the 3 new tokens h [3, D] over (cache, new), laid out for the generated C.

    Keys are cached as (H, C, dh) and values transposed as (H, dh, C), and scores are computed
    transposed (H, C + 3, 3): every matrix product then runs its inner loop over contiguous memory
    and no large tensor is ever transposed. Returns (out [3, D], K_all, Vt_all).
    """
    d, n_head, dh, n_new = dims.d_model, dims.n_head, dims.head_dim, TOKENS_PER_STEP
    qkv = g.linear(h, w[f"{prefix}.qkv.weight"], w[f"{prefix}.qkv.bias"], "qkv", weight_major=True)  # (3, 3D)

    def heads(start: int, perm: list[int]) -> str:  # (3, D) slice -> (3, H, dh) -> perm
        part = g.slice(qkv, start, start + d, 1)
        return g.op("Transpose", [g.reshape(part, [n_new, n_head, dh])], perm=perm)

    q_t = heads(0, [1, 2, 0])  # (H, dh, 3)
    k = heads(d, [1, 0, 2])  # (H, 3, dh)
    v_t = heads(2 * d, [1, 2, 0])  # (H, dh, 3)
    k_all = g.op("Concat", [cache_k, k], "k_all", axis=1)  # (H, C + 3, dh)
    vt_all = g.op("Concat", [cache_vt, v_t], "vt_all", axis=2)  # (H, dh, C + 3)
    scores = g.op("Mul", [g.op("MatMul", [k_all, q_t]), g.const(np.float32(1.0 / math.sqrt(dh)))])  # (H, C + 3, 3)
    scores = g.op("Add", [scores, g.const(bias_t, "alibi")])
    scores = g.op("Where", [allowed_t, scores, g.const(np.float32(-np.inf))], "masked_scores")
    probs_t = g.op("Softmax", [scores], axis=1)  # over the keys
    att_t = g.op("MatMul", [vt_all, probs_t])  # (H, dh, 3)
    att = g.reshape(g.op("Transpose", [att_t], perm=[2, 0, 1]), [n_new, d])
    out = g.linear(att, w[f"{prefix}.proj.weight"], w[f"{prefix}.proj.bias"], "attn_proj", weight_major=True)
    return out, k_all, vt_all


def dt_block_tail(
    g: GraphBuilder, w: Mapping[str, np.ndarray], prefix: str, x: str, weight_major: bool = False
) -> str:
    """x + MLP(LN2(x))."""
    h = g.layer_norm(x, w[f"{prefix}.ln2.weight"], w[f"{prefix}.ln2.bias"])
    f = g.gelu(g.linear(h, w[f"{prefix}.mlp.fc.weight"], w[f"{prefix}.mlp.fc.bias"], "fc", weight_major))
    out = g.linear(f, w[f"{prefix}.mlp.proj.weight"], w[f"{prefix}.mlp.proj.bias"], "mlp_proj", weight_major)
    return g.op("Add", [x, out])


def embed_token(g: GraphBuilder, w: Mapping[str, np.ndarray], name: str, x: str, token_type: int) -> str:
    e = g.linear(x, w[f"{name}.weight"], w[f"{name}.bias"], name)
    return g.op("Add", [e, g.const(w["type_embedding"][token_type : token_type + 1])])


def embed_observation(g: GraphBuilder, w: Mapping[str, np.ndarray], obs_norm: str) -> str:
    """The s-tokens from the normalized features obs_norm [n, 17], with the fine error features
    tanh(x * fine_scale + fine_offset) of the first three when the weights carry them
    (training.dt.DecisionTransformer.embed_observation)."""
    x = obs_norm
    if "fine_scale" in w:
        z = g.op("Mul", [g.slice(obs_norm, 0, FINE_ERROR_FEATURES, 1), g.const(w["fine_scale"][None], "fine_scale")])
        fine = g.op("Tanh", [g.op("Add", [z, g.const(w["fine_offset"][None], "fine_offset")])])
        x = g.op("Concat", [obs_norm, fine], "obs_fine", axis=1)
    return embed_token(g, w, "embed_obs", x, token_type=1)


def dt_action_output(g: GraphBuilder, w: Mapping[str, np.ndarray], x: str, row: int, command_margin: float,
                     output: str | None = "action") -> str:
    """The network's command [1, 4] from token row ``row`` of the last block's output ``x``: final
    LayerNorm, head, squash (with the model's command margin: clipped at the stops); also the graph
    output ``output`` unless None; returns its name."""
    s_out = g.layer_norm(g.slice(x, row, row + 1, 0), w["ln_f.weight"], w["ln_f.bias"])
    action = g.squash_action(g.linear(s_out, w["head.weight"], w["head.bias"], "head"), command_margin)
    if output is not None:
        g.op("Identity", [action], output=output)
    return action


def rtg_token(w: Mapping[str, np.ndarray], target_rtg: float) -> np.ndarray:
    """Embedded constant return-to-go token [1, D], float32 as torch computes it."""
    r = np.float32(target_rtg)
    return ((r * w["embed_rtg.weight"][:, 0] + w["embed_rtg.bias"]) + w["type_embedding"][0]).astype(np.float32)[
        None, :
    ]


def dt_step_onnx(inputs: DTGraphInputs, *, controller_id: str = "dt") -> onnx.ModelProto:
    """The DT as an ONNX step model (obs [1, 19], state [1, N_STATE]) -> (action [1, 4], state_out).
    The action and the a_{t-1} kept in the state are the clipped, flown command (command_margin), with
    the integral term added when ``inputs.integral_action`` is set (its integrals are the state's last
    four entries), then limited by ``inputs.envelope`` when set."""
    w, dims = inputs.checked_weights()
    integral = inputs.integral_action
    state_size = dims.state_size + (N_INTEGRALS if integral is not None else 0)
    d, n_head, dh, c = dims.d_model, dims.n_head, dims.head_dim, dims.cache_tokens
    n_new = TOKENS_PER_STEP
    g = GraphBuilder()

    # state layout: [prev_action (4), count (1), K_0, Vt_0, K_1, Vt_1, ...]; K (H, C, dh), Vt (H, dh, C),
    # oldest token first
    prev_action = g.slice("state", 0, N_ACTION, 1)
    count = g.slice("state", N_ACTION, N_ACTION + 1, 1)  # valid cached tokens, saturates at C
    caches = []
    offset = N_ACTION + 1
    for i in range(2 * dims.n_layer):
        shape = [n_head, c, dh] if i % 2 == 0 else [n_head, dh, c]
        caches.append(g.reshape(g.slice("state", offset, offset + c * d, 1), shape))
        offset += c * d

    # masks over the C cached + 3 new keys (rows) for the 3 new queries a_{t-1}, R_t, s_t (columns)
    started = g.op("Greater", [count, g.const(np.float32(0.0))], "started")  # a_{t-1} exists from step 1 on
    count_col = g.reshape(count, [1, 1])
    cache_valid = g.op(
        "GreaterOrEqual",
        [g.const(np.arange(c, dtype=np.float32)[:, None], "slot"), g.op("Sub", [g.const(np.float32(c)), count_col])],
    )  # (C, 1)
    new_valid = g.op(
        "Concat", [g.reshape(started, [1, 1]), g.const(np.ones((n_new - 1, 1), bool), "new_valid", dtype=bool)], axis=0
    )
    key_valid = g.op("Concat", [cache_valid, new_valid], axis=0)  # (C + 3, 1)
    dist = (c + np.arange(n_new))[None, :] - np.arange(c + n_new)[:, None]  # (C + 3, 3): query minus key position
    band = (dist >= 0) & (dist < dims.window_tokens)
    itself = dist == 0  # a token always sees itself, so no column is all -inf (a_{-1} at step 0)
    allowed_t = g.op(
        "And", [g.op("Or", [key_valid, g.const(itself, "self", dtype=bool)]), g.const(band, "band", dtype=bool)]
    )
    bias_t = (-alibi_slopes(n_head)[:, None, None] * dist[None, :, :]).astype(np.float32)  # (H, C + 3, 3)

    # tokens of this step, in sequence order: a_{t-1}, R_t, s_t
    obs_norm = g.features("obs", inputs.obs_mean, inputs.obs_std)
    a_tok = embed_token(g, w, "embed_action", prev_action, token_type=2)
    r_tok = g.const(rtg_token(w, inputs.target_rtg), "rtg_token")
    s_tok = embed_observation(g, w, obs_norm)
    x = g.op("Concat", [a_tok, r_tok, s_tok], "tokens", axis=0)  # (3, D)
    x = g.layer_norm(x, w["embed_ln.weight"], w["embed_ln.bias"])

    new_caches = []
    for i in range(dims.n_layer):
        p = f"blocks.{i}"
        h = g.layer_norm(x, w[f"{p}.ln1.weight"], w[f"{p}.ln1.bias"])
        att, k_all, vt_all = _step_attention(
            g, w, f"{p}.attn", h, dims, caches[2 * i], caches[2 * i + 1], allowed_t, bias_t
        )
        x = dt_block_tail(g, w, p, g.op("Add", [x, att]), weight_major=True)
        # drop the 3 oldest tokens: the cache keeps the last C
        new_caches.append(g.reshape(g.slice(k_all, n_new, c + n_new, 1), [1, c * d]))
        new_caches.append(g.reshape(g.slice(vt_all, n_new, c + n_new, 2), [1, c * d]))

    # the s_t token (row 2) predicts a_t
    limit = inputs.envelope
    action = dt_action_output(g, w, x, 2, inputs.command_margin,
                              output=None if integral or limit else "action")
    tail = []
    if integral is not None:
        previous = g.slice("state", dims.state_size, state_size, 1)
        integrals = integral.graph_integrals(g, "obs", previous)
        action = integral.graph_command(g, action, integrals)
        tail = [integrals]
    if limit is not None:
        action = limit.graph_command(g, action, "obs")
    if integral is not None or limit is not None:
        g.op("Identity", [action], output="action")
    added = g.op(
        "Add", [g.op("Add", [count, g.const(np.float32(n_new - 1))]), g.op("Cast", [started], to=TensorProto.FLOAT)]
    )
    count_out = g.op("Min", [added, g.const(np.float32(c))], "count_out")
    g.op("Concat", [action, count_out, *new_caches, *tail], output="state_out", axis=1)
    return controller_model(
        g,
        state_size=state_size,
        controller_id=controller_id,
        provenance={**dict(inputs.provenance), "target_rtg": float(inputs.target_rtg),
                    "context_steps": inputs.context_steps,
                    **({"integral_action": integral.as_dict()} if integral is not None else {}),
                    **({"envelope": limit.as_dict()} if limit is not None else {})},
        graph_name="dt_step",
    )


def dt_window_onnx(
    weights: Mapping[str, np.ndarray], *, n_head: int, context_steps: int, target_rtg: float,
    command_margin: float = 0.0,
) -> onnx.ModelProto:
    """Reference form that re-runs the whole window every step (what the key/value cache avoids).

    Inputs obs_norm [K, 17] (s_{t-K+1} .. s_t) and actions [K, 4] (a_{t-K} .. a_{t-1}); output the
    action [1, 4] predicted from s_t. Tokens (a_{k-1}, R_k, s_k) per step, W = 3K in all. Same weights
    and cost per step as re-running a DT over its context; for one layer it equals the step form once
    the cache is full. With more layers the step form (and the banded training forward) also carries
    context older than the window through the cached keys/values of the deeper layers.
    """
    w, dims = dt_weights(weights, n_head, context_steps, target_rtg)
    k_steps, d = context_steps, dims.d_model
    n_tok = TOKENS_PER_STEP * k_steps
    g = GraphBuilder()
    a = embed_token(g, w, "embed_action", "actions", 2)
    r = g.op("Expand", [g.const(rtg_token(w, target_rtg)), g.ints([k_steps, d])])
    s = embed_observation(g, w, "obs_norm")
    stacked = g.op("Concat", [g.reshape(t, [k_steps, 1, d]) for t in (a, r, s)], axis=1)  # (K, 3, D)
    x = g.reshape(stacked, [n_tok, d])
    x = g.layer_norm(x, w["embed_ln.weight"], w["embed_ln.bias"])
    dist = np.arange(n_tok)[:, None] - np.arange(n_tok)[None, :]
    allowed = g.const((dist >= 0) & (dist < dims.window_tokens), "band", dtype=bool)
    bias = (-alibi_slopes(n_head)[:, None, None] * dist[None, :, :]).astype(np.float32)
    for i in range(dims.n_layer):
        p = f"blocks.{i}"
        h = g.layer_norm(x, w[f"{p}.ln1.weight"], w[f"{p}.ln1.bias"])
        att, _, _, _ = dt_attention(g, w, f"{p}.attn", h, n_tok, dims, None, None, allowed, bias)
        x = dt_block_tail(g, w, p, g.op("Add", [x, att]))
    dt_action_output(g, w, x, n_tok - 1, command_margin)
    graph = helper.make_graph(
        g.nodes,
        "dt_window",
        [
            helper.make_tensor_value_info("obs_norm", TensorProto.FLOAT, [k_steps, N_OBS]),
            helper.make_tensor_value_info("actions", TensorProto.FLOAT, [k_steps, N_ACTION]),
        ],
        [helper.make_tensor_value_info("action", TensorProto.FLOAT, [1, N_ACTION])],
        g.initializers,
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    return model


__all__ = ["DTGraphInputs", "check_dt_weights", "dt_action_output", "dt_attention", "dt_block_tail", "dt_step_onnx",
           "dt_weights", "dt_window_onnx", "embed_observation", "embed_token", "random_dt_weights", "rtg_token"]
