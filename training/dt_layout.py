"""The Decision Transformer's layout, shared by the torch model (training/dt.py) and the graph
exporters (training/dt_graph.py, training/attention.py): tokens per step, the sizes read off its
weights, the step model's state size and the ALiBi slopes. Torch-free, so that the graphs build
without torch (the fmu_controller tests and benchmarks build paper-size graphs from random weights).

    # tokens: (R_1, s_1, a_1, R_2, s_2, a_2, ...); window W = 3 * context_steps tokens
    # state: [prev_action (4), count (1), K_0, Vt_0, K_1, Vt_1, ...], C = W - 1 cached tokens per layer
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from plant.signals import N_ACTION

FINE_ERROR_FEATURES = 3
"""the tracking errors e_h, e_psi, e_vt: the first three OBSERVATION features (DTConfig.fine_errors)"""

TOKENS_PER_STEP = 3  # (R_t, s_t, a_t)


@dataclass(frozen=True)
class DTDims:
    """Sizes of a DT, read off its weights (names as in training.dt.DecisionTransformer.state_dict())."""

    d_model: int
    n_layer: int
    n_head: int
    context_steps: int

    @property
    def window_tokens(self) -> int:
        """W: a token attends to itself and the W - 1 tokens before it."""
        return TOKENS_PER_STEP * self.context_steps

    @property
    def cache_tokens(self) -> int:
        """C = W - 1 cached keys/values per layer."""
        return self.window_tokens - 1

    @property
    def head_dim(self) -> int:
        return self.d_model // self.n_head

    @property
    def state_size(self) -> int:
        # [prev_action (4), count (1), then per layer K [H, C, dh] and V [H, C, dh]]
        return N_ACTION + 1 + 2 * self.n_layer * self.cache_tokens * self.d_model

    @classmethod
    def from_weights(cls, weights: Mapping[str, np.ndarray], n_head: int, context_steps: int) -> DTDims:
        d_model = weights["embed_ln.weight"].shape[0]
        n_layer = sum(1 for k in weights if k.endswith(".attn.qkv.weight"))
        if d_model % n_head:
            raise ValueError(f"d_model {d_model} is not a multiple of n_head {n_head}")
        return cls(d_model=d_model, n_layer=n_layer, n_head=n_head, context_steps=context_steps)


def alibi_slopes(n_head: int) -> np.ndarray:
    """ALiBi head slopes 2^(-8 h / H), h = 1..H (Press et al. 2022), float32."""
    return np.asarray([2.0 ** (-8.0 * (h + 1) / n_head) for h in range(n_head)], dtype=np.float32)


__all__ = ["TOKENS_PER_STEP", "DTDims", "alibi_slopes"]
