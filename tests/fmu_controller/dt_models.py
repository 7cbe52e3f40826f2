"""Paper-size Decision Transformer step models with random weights (no torch), and flight-like inputs."""

from __future__ import annotations

import numpy as np

from training.dt_graph import DTGraphInputs, dt_step_onnx, random_dt_weights

# Typical magnitudes of the 17 features (e_h ft, e_psi rad, e_vt ft/s, h ft, angles rad, rates rad/s,
# velocities ft/s, load factors g), used as normalization so random weights see O(1) inputs.
FEATURE_MEAN = np.array([0, 0, 0, 3000, 0.05, 0, 0, 0.03, 0, 0, 0, 150, 0, 8, 0, 0, -1], np.float32)
FEATURE_STD = np.array([100, 0.5, 10, 1000, 0.05, 0.05, 0.3, 0.1, 0.2, 0.1, 0.1, 20, 5, 5, 0.1, 0.1, 0.2], np.float32)
TARGET_RTG = 0.8
CONTEXT_STEPS = 60


def paper_dt_model(seed: int = 0, context_steps: int = CONTEXT_STEPS, d_model: int = 128, n_layer: int = 3):
    """3 layers, 4 heads, 128 wide, 60-step (180-token) window: about 0.6M parameters."""
    weights = random_dt_weights(d_model=d_model, n_layer=n_layer, seed=seed)
    return dt_step_onnx(DTGraphInputs(
        weights,
        n_head=4,
        context_steps=context_steps,
        obs_mean=FEATURE_MEAN,
        obs_std=FEATURE_STD,
        target_rtg=TARGET_RTG,
        provenance={"weights": f"random seed {seed}", "test": "tests/fmu_controller/dt_models.py"},
    ))


def fine_dt_model(seed: int = 0, d_model: int = 32, n_layer: int = 2, context_steps: int = 8):
    """A small DT with the fine error features (training.dt.DTConfig.fine_errors: c = 20 ft, 2 deg,
    4 ft/s): its s-token embeds 20 inputs, the last three tanh(x * fine_scale + fine_offset)."""
    weights = random_dt_weights(d_model=d_model, n_layer=n_layer, seed=seed, obs_dim=20)
    c = np.array([20.0, 0.035, 4.0])
    weights["fine_scale"] = (FEATURE_STD[:3] / c).astype(np.float32)
    weights["fine_offset"] = (FEATURE_MEAN[:3] / c).astype(np.float32)
    return dt_step_onnx(DTGraphInputs(weights, n_head=4, context_steps=context_steps, obs_mean=FEATURE_MEAN,
                                      obs_std=FEATURE_STD, target_rtg=TARGET_RTG,
                                      provenance={"weights": f"random seed {seed}, fine error features"}))


def flight_inputs(n_steps: int, seed: int = 0) -> np.ndarray:
    """[n_steps, 19] raw CONTROLLER_INPUTS: slowly varying set-points and noisy measured states."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_steps)[:, None]
    x = np.empty((n_steps, 19))
    x[:, 0:1] = 3000 + 200 * np.sin(t / 300.0)  # h_ref
    x[:, 1:2] = np.pi * np.sin(t / 500.0) + 0.5  # psi_ref, crosses the +-pi seam
    x[:, 2:3] = 150 + 5 * np.sin(t / 200.0)  # vt_ref
    x[:, 3] = x[:, 0] + np.cumsum(rng.normal(0, 2, n_steps)) % 300 - 150  # h
    x[:, 4] = (x[:, 1] + rng.normal(0, 0.3, n_steps) + np.pi) % (2 * np.pi) - np.pi  # psi
    x[:, 5] = x[:, 2] + rng.normal(0, 3, n_steps)  # vt
    scale = np.array([0.05, 0.05, 0.3, 0.1, 0.2, 0.1, 0.1, 20, 5, 5, 0.1, 0.1, 0.2])
    mean = np.array([0.05, 0, 0, 0.03, 0, 0, 0, 150, 0, 8, 0, 0, -1])
    x[:, 6:19] = mean + scale * rng.standard_normal((n_steps, 13))
    return x


def parse_serialized_state(blob: bytes, n_obs: int, n_action: int, n_state: int) -> dict:
    """Fields of an fmi2SerializeFMUstate blob (layout in fmu_controller/c/ftdt_fmi2.c)."""
    off = 8 + 4 * 4 + 64
    phase = np.frombuffer(blob, "<u4", 1, off)[0]
    start_time, time = np.frombuffer(blob, "<f8", 2, off + 8)
    steps = int(np.frombuffer(blob, "<u8", 1, off + 24)[0])
    off += 32
    inputs = np.frombuffer(blob, "<f8", n_obs, off)
    off += 8 * n_obs
    outputs = np.frombuffer(blob, "<f8", n_action, off)
    off += 8 * n_action
    state = np.frombuffer(blob, "<f4", n_state, off)
    assert off + 4 * n_state == len(blob)
    return {
        "phase": int(phase),
        "start_time": float(start_time),
        "time": float(time),
        "steps": steps,
        "inputs": inputs,
        "outputs": outputs,
        "state": state,
    }
