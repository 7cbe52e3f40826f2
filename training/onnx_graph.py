"""The ONNX graph toolkit every step-model exporter shares: the observation features (a numpy
reference and the same arithmetic as graph nodes), a small node-by-node graph builder, and the
wrapper that turns a graph into a checked contract model (DESIGN.md) with the plant's signal
metadata. Torch-free: graphs are built from numpy weights named as in a torch state_dict.

    controller_features(raw)                numpy reference: 19 raw CONTROLLER_INPUTS -> 17 OBSERVATION features
    GraphBuilder.features(obs, mean, std)   the same inside an ONNX graph, then normalized
    controller_model(builder, ...)          wraps nodes into a contract model with its metadata
    state_dict_arrays(module)               a torch module's weights as the numpy arrays the builders take
    float32_weights, require_weights, ...   reading those arrays: checked names, layer counts, LSTM sizes
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from fmu_controller.contract import write_metadata
from plant.signals import (
    ACTION,
    ACTION_HIGH,
    ACTION_LOW,
    CONTROL_PERIOD_S,
    CONTROLLER_INPUTS,
    N_ACTION,
    N_CONTROLLER_INPUTS,
    N_OBS,
)

OPSET = 17
IR_VERSION = 8
TWO_PI = np.float32(2.0 * math.pi)
PI = np.float32(math.pi)


# --- observation features (shared by every controller) ---------------------------------------


def controller_features(raw: np.ndarray) -> np.ndarray:
    """[..., 19] raw CONTROLLER_INPUTS -> [..., 17] OBSERVATION features, float32, as the graphs do.

    e_h = h_ref - h, e_psi = wrap(psi_ref - psi) to [-pi, pi), e_vt = vt_ref - vt, then h and the
    measured signals alpha .. nz in the order of plant.signals.OBSERVATION.
    """
    raw = np.asarray(raw, dtype=np.float32)
    if raw.shape[-1] != N_CONTROLLER_INPUTS:
        raise ValueError(f"raw inputs have {raw.shape[-1]} columns, expected {N_CONTROLLER_INPUTS}")
    err = raw[..., 0:3] - raw[..., 3:6]  # (h, psi, vt) references minus measurements
    e_psi = err[..., 1:2]
    e_psi = e_psi - TWO_PI * np.floor((e_psi + PI) / TWO_PI)
    return np.concatenate([err[..., 0:1], e_psi, err[..., 2:3], raw[..., 3:4], raw[..., 6:19]], axis=-1)


def normalize(features: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """(features - mean) / std in float32, the same arithmetic as the graph."""
    mean32, std32 = np.asarray(mean, np.float32), np.asarray(std, np.float32)
    return (np.asarray(features, np.float32) - mean32) / std32

# --- a small ONNX graph builder ----------------------------------------------------------------


class GraphBuilder:
    """Accumulates nodes and constant initializers with unique names."""

    def __init__(self) -> None:
        self.nodes: list[onnx.NodeProto] = []
        self.initializers: list[onnx.TensorProto] = []
        self._count = 0

    def _name(self, hint: str) -> str:
        self._count += 1
        return f"{hint}_{self._count}"

    def const(self, value: Any, hint: str = "c", dtype: Any = np.float32) -> str:
        name = self._name(hint)
        self.initializers.append(numpy_helper.from_array(np.asarray(value, dtype=dtype), name))
        return name

    def ints(self, values: Sequence[int], hint: str = "i") -> str:
        return self.const(np.asarray(values, dtype=np.int64), hint, dtype=np.int64)

    def op(
        self, op_type: str, inputs: Sequence[str], hint: str | None = None, output: str | None = None, **attrs
    ) -> str:
        out = output or self._name(hint or op_type.lower())
        self.nodes.append(helper.make_node(op_type, list(inputs), [out], **attrs))
        return out

    def slice(self, x: str, start: int, end: int, axis: int) -> str:
        return self.op("Slice", [x, self.ints([start]), self.ints([end]), self.ints([axis])], "slice")

    def reshape(self, x: str, shape: Sequence[int]) -> str:
        return self.op("Reshape", [x, self.ints(shape)], "reshape")

    def linear(
        self, x: str, weight: np.ndarray, bias: np.ndarray | None, hint: str = "linear", weight_major: bool = False
    ) -> str:
        """x @ weight.T + bias with a torch-layout weight [out, in]; Gemm(transB=1) keeps dot products contiguous.

        weight_major: compute (weight @ x.T).T instead, for a few rows x: the generated loops then use each
        weight row for all rows of x while it is in L1, reading the weights once per call instead of once per row.
        """
        w = self.const(weight, f"{hint}_w")
        if weight_major:
            inputs = [w, x] if bias is None else [w, x, self.const(np.asarray(bias)[:, None], f"{hint}_b")]
            return self.op("Transpose", [self.op("Gemm", inputs, hint, transB=1)], perm=[1, 0])
        inputs = [x, w] if bias is None else [x, w, self.const(bias, f"{hint}_b")]
        return self.op("Gemm", inputs, hint, transB=1)

    def layer_norm(self, x: str, weight: np.ndarray, bias: np.ndarray, eps: float = 1e-5) -> str:
        return self.op(
            "LayerNormalization", [x, self.const(weight, "ln_w"), self.const(bias, "ln_b")], "ln", axis=-1, epsilon=eps
        )

    def gelu(self, x: str) -> str:
        # Exact (erf) GELU, as torch.nn.GELU(): x * 0.5 * (1 + erf(x / sqrt(2)))
        e = self.op("Erf", [self.op("Mul", [x, self.const(np.float32(1.0 / math.sqrt(2.0)))])])
        return self.op(
            "Mul", [self.op("Mul", [x, self.const(np.float32(0.5))]), self.op("Add", [e, self.const(np.float32(1.0))])]
        )

    def features(self, obs: str, mean: np.ndarray, std: np.ndarray) -> str:
        """[1, 19] raw inputs -> [1, 17] normalized features; the graph form of controller_features + normalize."""
        feats = self.raw_features(obs)
        mean32 = np.asarray(mean, np.float32).reshape(1, N_OBS)
        std32 = np.asarray(std, np.float32).reshape(1, N_OBS)
        if not (np.all(np.isfinite(mean32)) and np.all(np.isfinite(std32)) and np.all(std32 > 0)):
            raise ValueError("obs_mean must be finite and obs_std finite and positive, one value per feature")
        return self.op("Div", [self.op("Sub", [feats, self.const(mean32, "obs_mean")]), self.const(std32, "obs_std")])

    def raw_features(self, obs: str) -> str:
        """[1, 19] raw inputs -> [1, 17] features in their units; the graph form of controller_features."""
        err = self.op("Sub", [self.slice(obs, 0, 3, 1), self.slice(obs, 3, 6, 1)], "err")
        e_psi = self.slice(err, 1, 2, 1)
        turns = self.op("Floor", [self.op("Div", [self.op("Add", [e_psi, self.const(PI)]), self.const(TWO_PI)])])
        e_psi = self.op("Sub", [e_psi, self.op("Mul", [self.const(TWO_PI), turns])], "e_psi_wrapped")
        parts = [
            self.slice(err, 0, 1, 1),
            e_psi,
            self.slice(err, 2, 3, 1),
            self.slice(obs, 3, 4, 1),
            self.slice(obs, 6, 19, 1),
        ]
        return self.op("Concat", parts, "features", axis=1)

    def lstm(self, x: str, state: str, offset: int, weights: Mapping[str, np.ndarray], prefix: str
             ) -> tuple[str, list[str]]:
        """One step of a stacked torch nn.LSTM (weights ``{prefix}.weight_ih_l{layer}`` etc.) from the (h, c)
        of each layer in ``state`` at ``offset`` on, [h_0, c_0, h_1, c_1, ...] each (1, H): x (1, in) -> (the
        top layer's h, the new [h_0, c_0, h_1, c_1, ...]). Gates in torch's order (i, f, g, o)."""
        n_layer, hd = lstm_sizes(weights, prefix)
        new_hc = []
        for layer in range(n_layer):
            off = offset + 2 * layer * hd
            h, c = self.slice(state, off, off + hd, 1), self.slice(state, off + hd, off + 2 * hd, 1)  # (1, H)
            p = f"{prefix}.{{}}_l{layer}"
            gates = self.op("Add", [self.linear(x, weights[p.format("weight_ih")], weights[p.format("bias_ih")], "ih"),
                                    self.linear(h, weights[p.format("weight_hh")], weights[p.format("bias_hh")], "hh")],
                            "gates")  # (1, 4H)
            i, f, gg, o = (self.slice(gates, j * hd, (j + 1) * hd, 1) for j in range(4))
            c = self.op("Add", [self.op("Mul", [self.op("Sigmoid", [f]), c]),
                                self.op("Mul", [self.op("Sigmoid", [i]), self.op("Tanh", [gg])])], "c")
            x = self.op("Mul", [self.op("Sigmoid", [o]), self.op("Tanh", [c])], "h")
            new_hc += [x, c]
        return x, new_hc

    def squash_action(self, z: str, margin: float = 0.0) -> str:
        """[1, 4] pre-activations -> normalized commands: tanh for the surfaces, (tanh + 1) / 2 for the
        throttle. ``margin`` > 0: tanh stretched by 1 + margin, then clipped to the actuator ranges
        (training.dt.DTConfig.command_margin)."""

        def tanh(lo: int, hi: int) -> str:
            t = self.op("Tanh", [self.slice(z, lo, hi, 1)])
            return self.op("Mul", [t, self.const(np.float32(1.0 + margin))]) if margin else t

        surfaces = tanh(0, 3)
        throttle = self.op(
            "Mul", [self.op("Add", [tanh(3, 4), self.const(np.float32(1.0))]), self.const(np.float32(0.5))]
        )
        action = self.op("Concat", [surfaces, throttle], "action_squashed", axis=1)
        if not margin:
            return action
        lo = self.const(np.asarray([ACTION_LOW], np.float32), "action_low")
        hi = self.const(np.asarray([ACTION_HIGH], np.float32), "action_high")
        return self.op("Max", [self.op("Min", [action, hi]), lo], "action_clipped")


def controller_model(
    builder: GraphBuilder,
    *,
    state_size: int,
    controller_id: str,
    provenance: Mapping[str, Any],
    initial_state: np.ndarray | None = None,
    graph_name: str = "controller_step",
) -> onnx.ModelProto:
    """Wrap `builder` (which must define tensors 'action' and 'state_out' from 'obs' and 'state') into a
    checked contract model with the plant's signal metadata."""
    graph = helper.make_graph(
        builder.nodes,
        graph_name,
        [
            helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, N_CONTROLLER_INPUTS]),
            helper.make_tensor_value_info("state", TensorProto.FLOAT, [1, state_size]),
        ],
        [
            helper.make_tensor_value_info("action", TensorProto.FLOAT, [1, N_ACTION]),
            helper.make_tensor_value_info("state_out", TensorProto.FLOAT, [1, state_size]),
        ],
        builder.initializers,
    )
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="ftdt.training.export"
    )
    model.ir_version = IR_VERSION
    write_metadata(
        model,
        obs=CONTROLLER_INPUTS,
        action=ACTION,
        sample_period_s=CONTROL_PERIOD_S,
        state_size=state_size,
        controller_id=controller_id,
        provenance=provenance,
        initial_state=initial_state,
    )
    onnx.checker.check_model(model, full_check=True)
    return model


def state_dict_arrays(model: Any) -> dict[str, np.ndarray]:
    """A torch module's weights as float32 numpy arrays, by state_dict name (what the graph builders take)."""
    import torch

    return {k: v.detach().cpu().to(torch.float32).numpy() for k, v in model.state_dict().items()}


def float32_weights(weights: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The weights as float32 numpy arrays, by name (what the graph builders read)."""
    return {k: np.asarray(v, np.float32) for k, v in weights.items()}


def require_weights(weights: Mapping[str, Any], what: str, names: Sequence[str]) -> None:
    """ValueError naming those of ``names`` that the weights of ``what`` (a model, a policy) lack, if any."""
    missing = [n for n in names if n not in weights]
    if missing:
        raise ValueError(f"{what} weights lack {missing}; pass the {what}'s state_dict() arrays")


def count_weights(weights: Mapping[str, Any], pattern: str) -> int:
    """How many weight names match the regular expression ``pattern`` in full (layers of a stack)."""
    rx = re.compile(pattern)
    return sum(1 for k in weights if rx.fullmatch(k))


def lstm_sizes(weights: Mapping[str, Any], prefix: str) -> tuple[int, int]:
    """(layers, hidden width H) of the torch nn.LSTM whose weights are ``{prefix}.weight_ih_l{layer}`` etc."""
    n_layer = count_weights(weights, rf"{re.escape(prefix)}\.weight_ih_l\d+")
    return n_layer, int(np.shape(weights[f"{prefix}.weight_hh_l0"])[1]) if n_layer else 0


__all__ = ["IR_VERSION", "OPSET", "GraphBuilder", "controller_features", "controller_model", "count_weights",
           "float32_weights", "lstm_sizes", "normalize", "require_weights", "state_dict_arrays"]
