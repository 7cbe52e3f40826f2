"""Neural Lyapunov function supervised by Koopman eigenfunction values (paper, "Neural Lyapunov
Function Learning"), and the one-step model that makes its use in the DT loss explicit.

    s = (e_h, e_psi, e_VT, phi, p, q, r), scaled by S_SCALE to order 1
    f(s) = ||s||_2
    phi(s_0) = sum_{t<T} e^{-lambda t} f(s_t) / sum_{t<T} e^{-lambda t}      (Laplace average, T = 60)
    V(s) = (MLP(s) - MLP(0))^2 : V(0) = 0 exactly and V >= 0 everywhere (squared output)
    L_Lyap = MSE(V(s_0), phi(s_0)) + alpha * mean(max(0, V(s_{t+1}) - V(s_t) + eps))

The paper leaves open how the DT's predicted action changes V. Here a learned one-step model
s_{t+1} = s_t + g(s_t, a_t) (an MLP on the dataset) carries it: the DT's Lyapunov term is the
decrease hinge of V(s_t + g(s_t, a_hat_t)) against V(s_t), with V and g frozen, so its gradient
reaches the DT only through a_hat.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from plant.signals import LYAPUNOV_STATE_NAMES
from training.configs import LyapunovConfig

# order-1 scaling of the Lyapunov state: 100 ft, 10 deg, 10 ft/s, 30 deg, 30 deg/s, 15 deg/s, 30 deg/s
S_SCALE = np.array([100.0, math.radians(10), 10.0, math.radians(30), math.radians(30), math.radians(15),
                    math.radians(30)], dtype=np.float32)


def laplace_average(f: np.ndarray, decay: float, horizon: int) -> np.ndarray:
    """phi_t = sum_{k<T} e^{-decay k} f_{t+k} / sum_{k<T} e^{-decay k}, truncated at the end of the
    sequence (the weights renormalize over the steps that exist). f: (N,), returns (N,)."""
    f = np.asarray(f, dtype=np.float64)
    n = len(f)
    w = np.exp(-decay * np.arange(horizon))
    num = np.zeros(n)
    den = np.zeros(n)
    for k in range(horizon):
        if k >= n:
            break
        num[: n - k] += w[k] * f[k:]
        den[: n - k] += w[k]
    return num / den


def koopman_targets(lyap_states: np.ndarray, starts: np.ndarray, decay: float = 0.05, horizon: int = 60) -> np.ndarray:
    """Koopman eigenfunction values phi(s_t) for every step, per episode (paper: T = 60)."""
    s = lyap_states / S_SCALE
    f = np.linalg.norm(s, axis=1)
    out = np.empty(len(s))
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        out[a:b] = laplace_average(f[a:b], decay, horizon)
    return out.astype(np.float32)


class LyapunovNet(nn.Module):
    """V(s) = (MLP(s) - MLP(0))^2 over the scaled Lyapunov state; 2 x 256 ReLU as in the paper."""

    def __init__(self, hidden: int = 256):
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(7, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, 1))
        self.register_buffer("scale", torch.from_numpy(S_SCALE))

    def forward(self, s: torch.Tensor) -> torch.Tensor:
        """s (..., 7) in physical units -> V (...,)."""
        z = self.mlp(s / self.scale) - self.mlp(torch.zeros(1, 7, dtype=s.dtype, device=s.device))
        return (z * z).squeeze(-1)


class OneStepModel(nn.Module):
    """s_{t+1} = s_t + g(s_t, a_t): the explicit path from a predicted action to V."""

    def __init__(self, hidden: int = 256):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(11, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, 7))
        self.register_buffer("scale", torch.from_numpy(S_SCALE))

    def forward(self, s: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        return s + self.net(torch.cat([s / self.scale, a], dim=-1)) * self.scale


def lyapunov_loss(V: LyapunovNet, s0, s1, target, alpha: float, margin: float):
    mse = torch.mean((V(s0) - target) ** 2)
    dec = torch.mean(torch.relu(V(s1) - V(s0) + margin))
    return mse + alpha * dec, mse, dec


def _pairs(starts: np.ndarray) -> np.ndarray:
    """Row indices t whose t + 1 is in the same episode."""
    idx = [np.arange(a, b - 1) for a, b in zip(starts[:-1], starts[1:], strict=True) if b - a > 1]
    return np.concatenate(idx) if idx else np.zeros(0, dtype=np.int64)


def train_lyapunov(lyap: np.ndarray, executed: np.ndarray, starts: np.ndarray, cfg: LyapunovConfig,
                   device: str = "cpu", log=print) -> tuple[LyapunovNet, OneStepModel, dict]:
    """Fit V on Koopman targets with the decrease hinge, and the one-step model g."""
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    targets = koopman_targets(lyap, starts, cfg.decay, cfg.horizon)
    pairs = _pairs(starts)
    if len(pairs) == 0:
        raise ValueError("the dataset has no consecutive steps to train the Lyapunov function on")
    S = torch.from_numpy(lyap).to(device)
    A = torch.from_numpy(executed).to(device)
    T = torch.from_numpy(targets).to(device)
    V, g = LyapunovNet().to(device), OneStepModel().to(device)
    opt = torch.optim.Adam(list(V.parameters()) + list(g.parameters()), lr=cfg.lr)
    stats = {}
    for it in range(cfg.steps):
        b = torch.from_numpy(rng.choice(pairs, size=min(cfg.batch_size, len(pairs)))).to(device)
        loss_v, mse, dec = lyapunov_loss(V, S[b], S[b + 1], T[b], cfg.alpha, cfg.margin)
        pred = g(S[b], A[b])
        loss_g = torch.mean(((pred - S[b + 1]) / V.scale) ** 2)
        opt.zero_grad()
        (loss_v + loss_g).backward()
        opt.step()
        if it % max(1, cfg.steps // 10) == 0 or it == cfg.steps - 1:
            stats = {"step": it, "mse": float(mse), "decrease_hinge": float(dec), "one_step_mse": float(loss_g)}
            log(f"lyapunov {stats}")
    return V.eval(), g.eval(), stats


def export_lyapunov_onnx(V: LyapunovNet, path: str, provenance: dict) -> None:
    """V(s) as ONNX: input s [1, 7] (physical units), output V [1]."""
    import json

    import onnx

    V = V.cpu().eval()
    torch.onnx.export(V, (torch.zeros(1, 7),), path, input_names=["s"], output_names=["V"],
                      opset_version=17, dynamo=False)
    model = onnx.load(path)
    for k, v in (("ftdt.lyapunov_state", json.dumps(list(LYAPUNOV_STATE_NAMES))),
                 ("ftdt.provenance", json.dumps(provenance, sort_keys=True))):
        model.metadata_props.add(key=k, value=v)
    onnx.save(model, path)
