"""LSTM student: a stacked LSTM over (s_t, a_{t-1}) steps, with a step form for the FMU (paper's baseline).

    # input per step: x_t = (s_t (17 normalized features), a_{t-1} (4 normalized commands)) -> a_t

`forward` runs torch's nn.LSTM over a whole sequence (from a zero state) for training; `step` runs
the same cells one control step at a time from a flat `state` (the ONNX contract's), gates in
torch's order (i, f, g, o). Its memory is unbounded in principle, so training sees truncated windows
(training/train_student.py says why that is the standard approximation). training/export_students.py
writes `step` out as ONNX; both must stay the same function.

state layout (float32, LSTMConfig.state_size):
    [prev_action (4), h_0 (H), c_0 (H), h_1 (H), c_1 (H), ...]   one (h, c) pair per layer
    prev_action: a_{t-1}, the last command (zeros at the start, as in the dataset's first row).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from training.configs import ControllerDims
from training.mlp import StepModel, squash_commands


@dataclass(frozen=True)
class LSTMConfig(ControllerDims):
    """Sizes of the LSTM; the defaults give about 0.63M parameters, the DT's 0.6M."""

    hidden: int = 224
    """H: width of h and c in every layer."""
    n_layer: int = 2

    @property
    def state_size(self) -> int:
        return self.act_dim + 2 * self.n_layer * self.hidden


class LSTMStudent(StepModel):
    def __init__(self, cfg: LSTMConfig | None = None):
        cfg = cfg or LSTMConfig()
        super().__init__(cfg)
        self.lstm = nn.LSTM(cfg.input_dim, cfg.hidden, num_layers=cfg.n_layer, batch_first=True)
        self.head = nn.Linear(cfg.hidden, cfg.act_dim)

    def forward(self, obs_features: torch.Tensor, prev_actions: torch.Tensor) -> torch.Tensor:
        """obs_features (B, T, 17) normalized, prev_actions (B, T, 4) = a_{t-1} -> commands (B, T, 4).

        Starts from h = c = 0, the step form's initial state.
        """
        x = torch.cat([obs_features, prev_actions], dim=-1)  # (B, T, 21)
        h, _ = self.lstm(x)  # (B, T, H)
        return squash_commands(self.head(h))

    def step(self, obs_features: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One control step: obs_features (B, 17), state (B, N_STATE) -> (action (B, 4), state_out)."""
        cfg = self.config
        b, hd = obs_features.shape[0], cfg.hidden
        prev_action = state[:, : cfg.act_dim]
        hc = state[:, cfg.act_dim :].reshape(b, cfg.n_layer, 2, hd)  # (B, L, (h, c), H)
        x = torch.cat([obs_features, prev_action], dim=-1)  # (B, 21)
        new_hc = []
        for layer in range(cfg.n_layer):
            h, c = hc[:, layer, 0], hc[:, layer, 1]  # (B, H) each
            w_ih, w_hh = getattr(self.lstm, f"weight_ih_l{layer}"), getattr(self.lstm, f"weight_hh_l{layer}")
            b_ih, b_hh = getattr(self.lstm, f"bias_ih_l{layer}"), getattr(self.lstm, f"bias_hh_l{layer}")
            gates = x @ w_ih.T + b_ih + h @ w_hh.T + b_hh  # (B, 4H): i, f, g, o
            i, f, g, o = gates.split(hd, dim=-1)
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
            h = torch.sigmoid(o) * torch.tanh(c)
            new_hc += [h, c]
            x = h
        action = squash_commands(self.head(x))  # (B, 4)
        return action, torch.cat([action, *new_hc], dim=1)


__all__ = ["LSTMConfig", "LSTMStudent"]
