"""Export a trained Decision Transformer (torch) into the ONNX step-model contract (DESIGN.md) for
fmu_controller: the graph comes from training/dt_graph.py, and the written file is checked against
the module's own ``step`` with onnxruntime. Torch is imported only here."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import onnx

from plant.signals import N_CONTROLLER_INPUTS
from training.dt_graph import dt_step_onnx
from training.onnx_graph import controller_features, normalize, state_dict_arrays


def export_dt_step_model(
    model: Any,
    path: str | os.PathLike,
    obs_mean: np.ndarray,
    obs_std: np.ndarray,
    target_rtg: float,
    provenance: Mapping[str, Any],
    *,
    verify_steps: int = 8,
) -> Path:
    """Export a training.dt.DecisionTransformer as the ONNX step model at `path`; returns the path.

    obs_mean/obs_std: normalization of the 17 features (training set statistics). target_rtg: the
    constant return-to-go token. The export is checked against the module's own `step` for
    `verify_steps` random steps with onnxruntime (0 to skip).
    """
    weights = state_dict_arrays(model)
    cfg = model.config
    onnx_model = dt_step_onnx(
        weights,
        n_head=cfg.n_head,
        context_steps=cfg.context_steps,
        obs_mean=obs_mean,
        obs_std=obs_std,
        target_rtg=target_rtg,
        provenance=provenance,
        command_margin=cfg.command_margin,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(onnx_model, path)
    if verify_steps:
        _verify_against_torch(model, path, obs_mean, obs_std, target_rtg, verify_steps)
    return path


def _verify_against_torch(model: Any, path: Path, obs_mean, obs_std, target_rtg: float, n_steps: int) -> None:
    import onnxruntime as ort
    import torch

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    state = np.zeros((1, model.state_size), np.float32)
    t_state = torch.zeros(1, model.state_size)
    for _ in range(n_steps):
        raw = (rng.standard_normal((1, N_CONTROLLER_INPUTS)) * 2.0).astype(np.float32)
        action, state = session.run(None, {"obs": raw, "state": state})
        obs_norm = torch.from_numpy(normalize(controller_features(raw), obs_mean, obs_std))
        with torch.no_grad():
            t_action, t_state = model.step(obs_norm, t_state, target_rtg)
        err = float(np.max(np.abs(action - t_action.numpy())))
        if not err <= 1e-4:
            raise RuntimeError(f"exported ONNX differs from DecisionTransformer.step by {err:.3g}; exporter bug")


__all__ = ["export_dt_step_model"]
