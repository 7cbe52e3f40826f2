"""Decision Transformer student: causal decoder over (R, s, a) tokens, with a step form for the FMU.

    # tokens: (R_1, s_1, a_1, R_2, s_2, a_2, ...), the action a_t is predicted from s_t's output

No absolute position embedding (the controller must run for hours): token-type embeddings tell the
three kinds apart, and ALiBi biases (-slope_h * distance) over a banded causal mask of width
W = 3 * context_steps tokens carry order. Because no token sees further back than W - 1 tokens, a
key/value cache of the last W - 1 tokens per layer gives exactly the full-sequence result: `step`
runs one control step from a flat `state` (the ONNX contract's), `forward` the whole sequence for
training. training/dt_graph.py writes `step` out as ONNX; both must stay the same function.

state layout (float32, DTConfig.state_size):
    [prev_action (4), count (1), K_0, Vt_0, K_1, Vt_1, ...]   K_l: (H, C, dh), Vt_l: (H, dh, C), oldest first
    count: valid cached tokens, saturating at C = W - 1; prev_action: a_{t-1}, the last command.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from training.configs import DTConfig
from training.dt_layout import FINE_ERROR_FEATURES, TOKENS_PER_STEP, alibi_slopes
from training.mlp import StepModel, clip_commands, squash_commands

QUERY_CHUNK_TOKENS = 60
"""queries per chunk of the training forward's banded attention (20 control steps): with the
paper's 180-token window a chunk scores 60 x 239 keys instead of a whole 717-token window's row"""


class CausalSelfAttention(nn.Module):
    def __init__(self, cfg: DTConfig):
        super().__init__()
        self.n_head, self.head_dim = cfg.n_head, cfg.d_model // cfg.n_head
        self.qkv = nn.Linear(cfg.d_model, 3 * cfg.d_model)
        self.proj = nn.Linear(cfg.d_model, cfg.d_model)
        self.dropout = nn.Dropout(cfg.dropout)

    def split_heads(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(B, N, D) -> q, k, v each (B, H, N, dh)."""
        b, n, d = x.shape
        q, k, v = self.qkv(x).split(d, dim=-1)
        return tuple(t.view(b, n, self.n_head, self.head_dim).transpose(1, 2) for t in (q, k, v))

    def attend(self, q, k, v, allowed: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
        """q (B, H, n, dh) over k, v (B, H, m, dh); allowed (B or 1, 1, n, m) bool; bias (H, n, m)."""
        scores = (q @ k.transpose(-2, -1)) * (1.0 / math.sqrt(self.head_dim)) + bias  # (B, H, n, m)
        scores = scores.masked_fill(~allowed, float("-inf"))
        att = self.dropout(torch.softmax(scores, dim=-1)) @ v  # (B, H, n, dh)
        b, _, n, _ = att.shape
        return self.proj(att.transpose(1, 2).reshape(b, n, self.n_head * self.head_dim))

    def attend_banded(self, q, k, v, w: int, q_len: int, bias: torch.Tensor) -> torch.Tensor:
        """Banded causal attention over a whole sequence, q, k, v (B, H, N, dh): each chunk of q_len
        queries attends to its own span of q_len + w - 1 keys only, so the cost grows with N * (q_len + w)
        instead of N^2; the same function as ``attend`` under the band mask (masked keys weigh 0 in
        both). Keys before the sequence start are zero padding, masked out; bias from ``_chunk_bias``."""
        b, h, n, dh = q.shape
        n_chunks = -(-n // q_len)
        pad_q = n_chunks * q_len - n
        q = nn.functional.pad(q, (0, 0, 0, pad_q)).view(b, h, n_chunks, q_len, dh)
        span = q_len + w - 1
        k = nn.functional.pad(k, (0, 0, w - 1, pad_q)).unfold(2, span, q_len)  # (B, H, chunks, dh, span)
        v = nn.functional.pad(v, (0, 0, w - 1, pad_q)).unfold(2, span, q_len)
        start = torch.arange(n_chunks, device=q.device)[:, None] * q_len - (w - 1)
        before = (start + torch.arange(span, device=q.device)[None, :]) < 0  # (chunks, span) padding keys
        scores = (q @ k) * (1.0 / math.sqrt(self.head_dim)) + bias[:, None]  # (B, H, chunks, q_len, span)
        scores = scores.masked_fill(before[:, None, :], float("-inf"))
        att = self.dropout(torch.softmax(scores, dim=-1)) @ v.transpose(-2, -1)  # (B, H, chunks, q_len, dh)
        att = att.reshape(b, h, n_chunks * q_len, dh)[:, :, :n]
        return self.proj(att.transpose(1, 2).reshape(b, n, self.n_head * self.head_dim))


class Block(nn.Module):
    def __init__(self, cfg: DTConfig):
        super().__init__()
        self.ln1 = nn.LayerNorm(cfg.d_model)
        self.attn = CausalSelfAttention(cfg)
        self.ln2 = nn.LayerNorm(cfg.d_model)
        self.mlp = nn.Sequential()
        self.mlp.add_module("fc", nn.Linear(cfg.d_model, cfg.ffn_mult * cfg.d_model))
        self.mlp.add_module("gelu", nn.GELU())
        self.mlp.add_module("proj", nn.Linear(cfg.ffn_mult * cfg.d_model, cfg.d_model))
        self.dropout = nn.Dropout(cfg.dropout)

    def tail(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.dropout(self.mlp(self.ln2(x)))


class DecisionTransformer(StepModel):
    def __init__(self, cfg: DTConfig | None = None):
        cfg = cfg or DTConfig()
        super().__init__(cfg)
        d = cfg.d_model
        self.embed_rtg = nn.Linear(1, d)
        self.embed_obs = nn.Linear(cfg.obs_dim + (FINE_ERROR_FEATURES if cfg.fine_errors else 0), d)
        if cfg.fine_errors:  # tanh(x * fine_scale + fine_offset) = tanh(e / c): set from the normalization
            self.register_buffer("fine_scale", torch.ones(FINE_ERROR_FEATURES))
            self.register_buffer("fine_offset", torch.zeros(FINE_ERROR_FEATURES))
        self.embed_action = nn.Linear(cfg.act_dim, d)
        if not cfg.action_tokens:
            with torch.no_grad():
                self.embed_action.weight.zero_()
            self.embed_action.weight.requires_grad_(False)
        self.type_embedding = nn.Parameter(torch.zeros(TOKENS_PER_STEP, d))  # rows: R, s, a
        self.embed_ln = nn.LayerNorm(d)
        self.blocks = nn.ModuleList(Block(cfg) for _ in range(cfg.n_layer))
        self.ln_f = nn.LayerNorm(d)
        self.head = nn.Linear(d, cfg.act_dim)
        # training only (DTConfig.aux_outputs): the step form and its ONNX graph never read it
        self.aux_head = nn.Linear(d, cfg.aux_outputs) if cfg.aux_outputs else None
        self.register_buffer("slopes", torch.from_numpy(alibi_slopes(cfg.n_head)), persistent=False)
        nn.init.normal_(self.type_embedding, std=0.02)

    def squash(self, z: torch.Tensor, clip: bool = True) -> torch.Tensor:
        """Pre-activations -> normalized commands (training.mlp.squash_commands, shared by every student).
        With a ``command_margin``, ``clip`` gives the flown command and ``clip=False`` the stretched
        squash itself, which training fits (its gradient does not vanish at a stop)."""
        m = self.config.command_margin
        a = squash_commands(z, m)
        return clip_commands(a) if m and clip else a

    def set_normalization(self, obs_mean, obs_std) -> None:
        """Give the fine error features (DTConfig.fine_errors) the run's feature normalization: the
        raw error is x * std + mean, so tanh(e / c) = tanh(x * std / c + mean / c)."""
        if not self.config.fine_errors:
            return
        c = torch.tensor(self.config.fine_errors, dtype=torch.float64)
        mean = torch.as_tensor(obs_mean, dtype=torch.float64)[:FINE_ERROR_FEATURES]
        std = torch.as_tensor(obs_std, dtype=torch.float64)[:FINE_ERROR_FEATURES]
        self.fine_scale.copy_((std / c).float())
        self.fine_offset.copy_((mean / c).float())

    def widen(self, weights: dict) -> dict:
        """``weights`` of another student of this size for this one: without the fine error features,
        their embedding columns start at zero (the same function as before) and the scales are this
        model's; the auxiliary head (DTConfig.aux_outputs), a training-only output, is dropped where this
        model has none and starts from this model's initialization where ``weights`` have none."""
        aux = {k: v for k, v in self.state_dict().items() if k.startswith("aux_head.")}
        weights = {k: v for k, v in weights.items() if not k.startswith("aux_head.") or aux}
        if aux and not any(k.startswith("aux_head.") for k in weights):
            weights = {**weights, **{k: v.clone() for k, v in aux.items()}}
        if not self.config.fine_errors or "fine_scale" in weights:
            return weights
        e = weights["embed_obs.weight"]
        pad = torch.zeros(e.shape[0], FINE_ERROR_FEATURES, dtype=e.dtype, device=e.device)
        return {**weights, "embed_obs.weight": torch.cat([e, pad], dim=1),
                "fine_scale": self.fine_scale.clone(), "fine_offset": self.fine_offset.clone()}

    def embed_observation(self, obs_features: torch.Tensor) -> torch.Tensor:
        """The s-token's embedding of the normalized features (..., 17), with the fine error features."""
        if self.config.fine_errors:
            fine = torch.tanh(obs_features[..., :FINE_ERROR_FEATURES] * self.fine_scale + self.fine_offset)
            obs_features = torch.cat([obs_features, fine], dim=-1)
        return self.embed_obs(obs_features)

    def _bias(self, dist: torch.Tensor) -> torch.Tensor:
        return -self.slopes[:, None, None] * dist[None].to(self.slopes.dtype)  # (H, n, m)

    def forward(self, rtg: torch.Tensor, obs_features: torch.Tensor, actions: torch.Tensor,
                clip: bool = True, aux: bool = False,
                action_keep: torch.Tensor | None = None) -> torch.Tensor | tuple[torch.Tensor, torch.Tensor]:
        """rtg (B, T, 1), obs_features (B, T, 17) normalized, actions (B, T, 4) -> predicted actions (B, T, 4).

        The prediction for step t sees R, s up to t and actions up to t - 1, within the window.
        ``clip=False``: the unclipped squash (``squash``), for the training loss. ``aux``: also the
        auxiliary head's prediction (B, T, aux_outputs) from the same s-tokens. ``action_keep`` (B, T)
        bool, training only (TrainDTConfig.history_dropout): where False the a-token carries no
        command, only its type embedding.
        """
        if aux and self.aux_head is None:
            raise ValueError("aux=True, but this DT has no auxiliary head (DTConfig.aux_outputs = 0)")
        b, t, _ = obs_features.shape
        d = self.config.d_model
        tokens = torch.stack(
            [
                self.embed_rtg(rtg) + self.type_embedding[0],
                self.embed_observation(obs_features) + self.type_embedding[1],
                self._action_embedding(actions, action_keep) + self.type_embedding[2],
            ],
            dim=2,
        ).reshape(b, TOKENS_PER_STEP * t, d)  # (B, 3T, D)
        x = self.embed_ln(tokens)
        n, w = TOKENS_PER_STEP * t, self.config.window_tokens
        q_len = min(n, QUERY_CHUNK_TOKENS)
        bias = self._chunk_bias(q_len, w, x.device)
        for block in self.blocks:
            q, k, v = block.attn.split_heads(block.ln1(x))
            x = x + block.dropout(block.attn.attend_banded(q, k, v, w, q_len, bias))
            x = block.tail(x)
        s_tokens = self.ln_f(x[:, 1::TOKENS_PER_STEP])  # (B, T, D)
        actions_out = self.squash(self.head(s_tokens), clip)
        return (actions_out, self.aux_head(s_tokens)) if aux else actions_out

    def _action_embedding(self, actions: torch.Tensor, keep: torch.Tensor | None) -> torch.Tensor:
        e = self.embed_action(actions)  # (B, T, D)
        return e if keep is None else e * keep[..., None].to(e.dtype)

    def _chunk_bias(self, q_len: int, w: int, device) -> torch.Tensor:
        """ALiBi bias of a query chunk over its keys, -inf outside the causal band: (H, q_len, q_len + w - 1).
        Query i of a chunk and key j of its key span are i - j + w - 1 tokens apart, in every chunk."""
        dist = torch.arange(q_len, device=device)[:, None] - torch.arange(q_len + w - 1, device=device)[None, :] + w - 1
        band = (dist >= 0) & (dist < w)
        return self._bias(dist).masked_fill(~band[None], float("-inf"))

    def step(
        self, obs_features: torch.Tensor, state: torch.Tensor, target_rtg: float
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """One control step: obs_features (B, 17) normalized, state (B, N_STATE) -> (action (B, 4), state_out).

        New tokens a_{t-1} (from state), R_t (= target_rtg), s_t attend over the cached last C tokens
        and each other; the cache then drops its 3 oldest entries. Exactly `forward` restricted to step t.
        """
        cfg = self.config
        b = obs_features.shape[0]
        h, dh = cfg.n_head, cfg.d_model // cfg.n_head
        c, n_new = cfg.dims.cache_tokens, TOKENS_PER_STEP
        prev_action = state[:, : cfg.act_dim]
        count = state[:, cfg.act_dim : cfg.act_dim + 1]  # (B, 1)
        caches = state[:, cfg.act_dim + 1 :].reshape(b, 2 * cfg.n_layer, h, c, dh)  # Vt entries viewed (dh, C) below

        started = count > 0  # (B, 1)
        cache_valid = torch.arange(c, device=state.device)[None, :].to(state.dtype) >= (c - count)  # (B, C)
        key_valid = torch.cat([cache_valid, started, torch.ones(b, n_new - 1, dtype=torch.bool)], dim=1)  # (B, C+3)
        dist = (c + torch.arange(n_new))[:, None] - torch.arange(c + n_new)[None, :]  # (3, C+3)
        band = (dist >= 0) & (dist < cfg.window_tokens)
        allowed = ((key_valid[:, None, :] | (dist == 0)[None]) & band[None])[:, None]  # (B, 1, 3, C+3)
        bias = self._bias(dist)

        rtg = torch.full((b, 1), float(target_rtg), dtype=state.dtype)
        tokens = torch.stack(
            [
                self.embed_action(prev_action) + self.type_embedding[2],
                self.embed_rtg(rtg) + self.type_embedding[0],
                self.embed_observation(obs_features) + self.type_embedding[1],
            ],
            dim=1,
        )  # (B, 3, D): a_{t-1}, R_t, s_t
        x = self.embed_ln(tokens)
        new_caches = []
        for i, block in enumerate(self.blocks):
            q, k, v = block.attn.split_heads(block.ln1(x))  # (B, H, 3, dh)
            k_all = torch.cat([caches[:, 2 * i], k], dim=2)  # (B, H, C+3, dh)
            v_cache = caches[:, 2 * i + 1].reshape(b, h, dh, c).transpose(2, 3)  # stored transposed (H, dh, C)
            v_all = torch.cat([v_cache, v], dim=2)
            x = block.tail(x + block.attn.attend(q, k_all, v_all, allowed, bias))
            new_caches += [k_all[:, :, n_new:], v_all[:, :, n_new:].transpose(2, 3).reshape(b, h, c, dh)]
        action = self.squash(self.head(self.ln_f(x[:, 2])))  # (B, 4)
        count_out = torch.clamp(count + (n_new - 1) + started.to(state.dtype), max=float(c))
        state_out = torch.cat([action, count_out, torch.stack(new_caches, dim=1).reshape(b, -1)], dim=1)
        return action, state_out


def banded_forward_reference(model: DecisionTransformer, obs_features, actions, target_rtg: float) -> torch.Tensor:
    """forward() with the constant return-to-go used at run time; obs (B, T, 17), actions (B, T, 4)."""
    rtg = torch.full(obs_features.shape[:2] + (1,), float(target_rtg), dtype=obs_features.dtype)
    return model(rtg, obs_features, actions)


__all__ = ["Block", "CausalSelfAttention", "DTConfig", "DecisionTransformer", "banded_forward_reference"]
