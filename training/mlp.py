"""Memoryless MLP student: one observation in, one command out, no context at all (paper's baseline).

    # input per step: s_t (17 normalized OBSERVATION features) -> a_t (4 normalized commands)

It shows what the sequence models (DT, LSTM, TCN) gain from their context: it cannot infer a fault
from history, only react to the current state. `step` has the ONNX contract's shape; its state is
just the previous command (written, never read), so every student's state starts [prev_action (4), ...]
and the FMU shows the last command like the others. training/export_students.py writes `step` as
ONNX; `forward` and `step` must stay the same function. The file also holds what every controller
model shares: the output squash (`squash_commands`, `clip_commands`) and the `StepModel` base.

state layout (float32, MLPConfig.state_size = 4):
    [prev_action (4)]
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from plant.signals import ACTION_HIGH, ACTION_LOW
from training.configs import ControllerDims


def squash_commands(z: torch.Tensor, margin: float = 0.0) -> torch.Tensor:
    """Pre-activations -> normalized commands: tanh for surfaces, (tanh + 1) / 2 for the throttle
    (every student's output layer, the DT's included). ``margin`` > 0 stretches the tanh by 1 + margin,
    so that a command at its stop is a finite pre-activation (training.dt.DTConfig.command_margin);
    the result may then pass the stops by the margin, and ``clip_commands`` gives what flies."""
    t = torch.tanh(z)
    if margin:
        t = t * (1.0 + margin)
    return torch.cat([t[..., :3], (t[..., 3:] + 1.0) * 0.5], dim=-1)


def clip_commands(a: torch.Tensor) -> torch.Tensor:
    """Commands clipped to the actuators' ranges (plant.signals.ACTION_LOW / ACTION_HIGH)."""
    lo = torch.tensor(ACTION_LOW, dtype=a.dtype, device=a.device)
    hi = torch.tensor(ACTION_HIGH, dtype=a.dtype, device=a.device)
    return torch.minimum(torch.maximum(a, lo), hi)


class StepModel(nn.Module):
    """What every controller model (the DT; the LSTM, TCN and MLP students) shares: its ``config``, the
    size of its step form's flat state, and the zero state an episode starts from."""

    def __init__(self, cfg: ControllerDims):
        super().__init__()
        self.config = cfg

    @property
    def state_size(self) -> int:
        return self.config.state_size

    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())

    def initial_state(self, batch: int = 1) -> torch.Tensor:
        return torch.zeros(batch, self.state_size)


@dataclass(frozen=True)
class MLPConfig(ControllerDims):
    """Sizes of the MLP; the defaults give about 0.61M parameters, the DT's 0.6M."""

    hidden: int = 448
    """Width of every hidden layer."""
    n_layer: int = 4
    """Hidden layers (Linear + GELU each)."""

    @property
    def state_size(self) -> int:
        return self.act_dim

    @property
    def receptive_field_steps(self) -> int:
        """Control steps a command depends on: only the current one."""
        return 1


class MLPStudent(StepModel):
    def __init__(self, cfg: MLPConfig | None = None):
        cfg = cfg or MLPConfig()
        super().__init__(cfg)
        widths = [cfg.obs_dim] + [cfg.hidden] * cfg.n_layer
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in zip(widths[:-1], widths[1:], strict=True))
        self.act = nn.GELU()
        self.head = nn.Linear(cfg.hidden, cfg.act_dim)

    def forward(self, obs_features: torch.Tensor, prev_actions: torch.Tensor | None = None) -> torch.Tensor:
        """obs_features (B, T, 17) or (B, 17) normalized -> commands of the same leading shape, (..., 4).

        prev_actions is accepted (and ignored) so that every student trains through one call.
        """
        x = obs_features
        for layer in self.layers:
            x = self.act(layer(x))  # (..., hidden)
        return squash_commands(self.head(x))

    def step(self, obs_features: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One control step: obs_features (B, 17), state (B, 4) -> (action (B, 4), state_out = action)."""
        action = self.forward(obs_features)
        return action, action.clone()


__all__ = ["MLPConfig", "MLPStudent", "StepModel", "clip_commands", "squash_commands"]
