"""Export a trained Decision Transformer (torch) into the ONNX step-model contract (DESIGN.md) for
fmu_controller: the graph comes from training/dt_graph.py, and the written file is checked against
the module's own ``step`` with onnxruntime. Torch is imported only here."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import onnx

from plant.signals import N_CONTROLLER_INPUTS
from training.dt_graph import DTGraphInputs, dt_step_onnx
from training.integral import N_INTEGRALS
from training.onnx_graph import controller_features, normalize


def export_dt_step_model(model: Any, path: str | os.PathLike, inputs: DTGraphInputs, *, verify_steps: int = 8
                         ) -> Path:
    """Export a training.dt.DecisionTransformer as the ONNX step model at `path`; returns the path.

    inputs: DTGraphInputs.from_module(model, ...), the module's weights with its checkpoint's
    statistics. The export is checked against the module's own `step` for `verify_steps` random steps
    with onnxruntime (0 to skip); with an integral action, against `step` and the integral term's
    numpy reference (training.integral), the flown command fed back as the next a-token; with an
    envelope protection (angle-of-attack and bank limiters), its numpy reference (training.envelope)
    after that.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(dt_step_onnx(inputs), path)
    if verify_steps:
        _verify_against_torch(model, path, inputs, verify_steps)
    return path


def _verify_against_torch(model: Any, path: Path, inputs: DTGraphInputs, n_steps: int) -> None:
    import onnxruntime as ort
    import torch

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    integral, limit = inputs.integral_action, inputs.envelope
    n_int = 0 if integral is None else N_INTEGRALS
    state = np.zeros((1, model.state_size + n_int), np.float32)
    t_state = torch.zeros(1, model.state_size)
    integrals = np.zeros((1, n_int), np.float32)
    for _ in range(n_steps):
        raw = (rng.standard_normal((1, N_CONTROLLER_INPUTS)) * 2.0).astype(np.float32)
        if limit is not None:  # either side of the limits
            limit.near_limits(raw, rng)
        if integral is not None:  # errors within the integrators' limits, so that they integrate
            raw[0, 0:3] = raw[0, 3:6] + 0.01 * raw[0, 0:3]
        action, state = session.run(None, {"obs": raw, "state": state})
        obs_norm = torch.from_numpy(normalize(controller_features(raw), inputs.obs_mean, inputs.obs_std))
        with torch.no_grad():
            t_action, t_state = model.step(obs_norm, t_state, inputs.target_rtg)
        flown = t_action.numpy()
        if integral is not None:
            integrals, flown = integral.step(flown, integrals, raw)
        if limit is not None:
            flown = limit.command(flown, raw)
        if integral is not None or limit is not None:
            t_action = torch.from_numpy(flown)
            t_state[:, : t_action.shape[1]] = t_action
        err = float(np.max(np.abs(action - t_action.numpy())))
        if not err <= 1e-4:
            raise RuntimeError(f"exported ONNX differs from DecisionTransformer.step by {err:.3g}; exporter bug")


__all__ = ["export_dt_step_model"]
