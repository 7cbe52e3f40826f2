"""TCN student: a stack of causal dilated convolutions over (s_t, a_{t-1}) steps, with a step form for
the FMU (paper's baseline; Bai, Kolter & Koltun 2018, one convolution per residual block).

    # input per step: x_t = (s_t (17 normalized features), a_{t-1} (4 normalized commands)) -> a_t
    # block l (dilation d_l = 2^l, kernel k): h_{l+1,t} = h_{l,t} + proj_l(GELU(sum_j W_l[j] h_{l, t-(k-1-j) d_l}))

Receptive field: a command depends on x_{t-R+1} .. x_t with R = 1 + (k - 1)(2^L - 1) steps (k = 3,
L = 5: R = 63 steps, 6.3 s, about the DT's 60-step context); nothing older reaches it, so a step
form that buffers each layer's last (k - 1) d_l inputs computes exactly what `forward` computes, for
flights of any length. `forward` pads every convolution on the left with zeros, which is the step
form's zero initial buffer, so the two agree from the first step of an episode on as well.
training/export_students.py writes `step` out as ONNX; both must stay the same function.

state layout (float32, TCNConfig.state_size):
    [prev_action (4), B_0, B_1, ...]   B_l: the last (k - 1) d_l inputs h_l of block l, (steps, C), oldest first
    A fixed-length shift buffer: each step drops its oldest row and appends the newest, the static-shape
    form of a ring buffer (no index to carry, no gather).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from training.configs import ControllerDims
from training.mlp import StepModel, squash_commands


@dataclass(frozen=True)
class TCNConfig(ControllerDims):
    """Sizes of the TCN; the defaults give about 0.63M parameters, the DT's 0.6M."""

    channels: int = 176
    """C: width of every block."""
    n_layer: int = 5
    """L: residual blocks, dilations 1, 2, 4, ..., 2^(L-1)."""
    kernel_size: int = 3
    """k >= 2 (k = 1 would be memoryless)."""

    def __post_init__(self) -> None:
        if self.kernel_size < 2 or self.n_layer < 1 or self.channels < 1:
            raise ValueError(f"TCNConfig needs kernel_size >= 2, n_layer >= 1, channels >= 1, got {self}")

    @property
    def dilations(self) -> tuple[int, ...]:
        return tuple(2**layer for layer in range(self.n_layer))

    def buffer_steps(self, layer: int) -> int:
        """Past inputs block `layer` needs: (k - 1) d_l."""
        return (self.kernel_size - 1) * self.dilations[layer]

    @property
    def receptive_field_steps(self) -> int:
        """R = 1 + (k - 1)(2^L - 1): x_{t-R+1} .. x_t reach a_t."""
        return 1 + sum(self.buffer_steps(layer) for layer in range(self.n_layer))

    @property
    def state_size(self) -> int:
        return self.act_dim + self.channels * (self.receptive_field_steps - 1)


class TCNBlock(nn.Module):
    def __init__(self, cfg: TCNConfig, dilation: int):
        super().__init__()
        self.dilation = dilation
        self.conv = nn.Conv1d(cfg.channels, cfg.channels, cfg.kernel_size, dilation=dilation)
        self.proj = nn.Linear(cfg.channels, cfg.channels)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        """h (B, T, C) -> (B, T, C), causal: zero padding of (k - 1) d on the left."""
        pad = (self.conv.kernel_size[0] - 1) * self.dilation
        z = self.conv(F.pad(h.transpose(1, 2), (pad, 0))).transpose(1, 2)  # (B, T, C)
        return h + self.proj(F.gelu(z))


class TCNStudent(StepModel):
    def __init__(self, cfg: TCNConfig | None = None):
        cfg = cfg or TCNConfig()
        super().__init__(cfg)
        self.embed = nn.Linear(cfg.input_dim, cfg.channels)
        self.blocks = nn.ModuleList(TCNBlock(cfg, d) for d in cfg.dilations)
        self.head = nn.Linear(cfg.channels, cfg.act_dim)

    def forward(self, obs_features: torch.Tensor, prev_actions: torch.Tensor) -> torch.Tensor:
        """obs_features (B, T, 17) normalized, prev_actions (B, T, 4) = a_{t-1} -> commands (B, T, 4)."""
        h = self.embed(torch.cat([obs_features, prev_actions], dim=-1))  # (B, T, C)
        for block in self.blocks:
            h = block(h)
        return squash_commands(self.head(h))

    def step(self, obs_features: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One control step: obs_features (B, 17), state (B, N_STATE) -> (action (B, 4), state_out).

        Block l reads taps j = 0 .. k-2 of its buffer at rows j d_l (x_{t-(k-1-j) d_l}) plus the new
        input, then drops its oldest row and appends the new input. Exactly `forward` at step t.
        """
        cfg = self.config
        b, c, k = obs_features.shape[0], cfg.channels, cfg.kernel_size
        prev_action = state[:, : cfg.act_dim]
        h = self.embed(torch.cat([obs_features, prev_action], dim=-1))  # (B, C)
        offset, new_buffers = cfg.act_dim, []
        for layer, block in enumerate(self.blocks):
            n, d = cfg.buffer_steps(layer), block.dilation
            buf = state[:, offset : offset + n * c].reshape(b, n, c)  # (B, (k-1) d, C), oldest first
            offset += n * c
            taps = torch.stack([buf[:, j * d] for j in range(k - 1)] + [h], dim=-1)  # (B, C, k)
            z = torch.einsum("bik,oik->bo", taps, block.conv.weight) + block.conv.bias  # (B, C)
            new_buffers.append(torch.cat([buf[:, 1:], h[:, None]], dim=1).reshape(b, n * c))
            h = h + block.proj(F.gelu(z))
        action = squash_commands(self.head(h))  # (B, 4)
        return action, torch.cat([action, *new_buffers], dim=1)


__all__ = ["TCNBlock", "TCNConfig", "TCNStudent"]
