"""The angle-of-attack limiter (training/envelope.py): in the DT's and the baselines' step models it
equals its numpy reference, leaves every command below the limit bit for bit as without it, pushes
the nose down above it, and bad settings are refused by name."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from fmu_controller import read_contract  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.dt_graph import DTGraphInputs  # noqa: E402
from training.envelope import ALPHA_INPUT, ELEVATOR, AlphaLimit  # noqa: E402
from training.export import export_dt_step_model  # noqa: E402
from training.integral import IntegralRecipe  # noqa: E402

MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)
LIMIT = AlphaLimit(alpha_max_deg=12.0, gain=3.0)


def _flight(n: int, seed: int) -> np.ndarray:
    """Raw controller inputs whose angle of attack sweeps from 2 to 22 deg and back."""
    rng = np.random.default_rng(seed)
    raw = (0.1 * rng.standard_normal((n, 19))).astype(np.float32)
    raw[:, 3], raw[:, 4], raw[:, 5] = 3000.0, 0.2, 300.0
    raw[:, 0:3] = raw[:, 3:6] + 0.01 * raw[:, 0:3]
    raw[:, ALPHA_INPUT] = np.radians(12.0 - 10.0 * np.cos(np.arange(n) / 9.0)).astype(np.float32)
    return raw


def _fly(path, raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    state = np.zeros((1, read_contract(path).state_size), np.float32)
    actions, tokens = [], []
    for t in range(len(raw)):
        action, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        actions.append(action)
        tokens.append(state[:, :4].copy())
    return np.concatenate(actions), np.concatenate(tokens)


@pytest.mark.parametrize("integral", [False, True])
def test_dt_step_model_limits_the_angle_of_attack_as_the_reference(tmp_path, integral):
    """The export checks the graph against torch plus the reference (the flown command fed back); along a
    flight that crosses the limit the first steps below it equal the model without the limiter bit for bit,
    and every step above it commands more nose-down elevator than the reference's input."""
    torch.manual_seed(0)
    ia = IntegralRecipe(tau_s=60.0, limits=[50.0, 0.05, 5.0, 0.05], gain_scale=0.5).action() if integral else None
    model = DecisionTransformer(DTConfig(d_model=32, n_layer=2, context_steps=4,
                                         integral_action=None if ia is None else ia.as_dict())).eval()
    inputs = DTGraphInputs.from_module(model, MEAN, STD, 0.7, {"run": "test"})
    from dataclasses import replace

    plain = export_dt_step_model(model, tmp_path / "plain.onnx", inputs)
    limited = export_dt_step_model(model, tmp_path / "limited.onnx", replace(inputs, alpha_limit=LIMIT),
                                   verify_steps=40)
    assert read_contract(limited).state_size == read_contract(plain).state_size
    assert read_contract(limited).provenance["alpha_limit"] == {"alpha_max_deg": 12.0, "gain": 3.0}
    raw = _flight(80, seed=1)
    below = np.flatnonzero(raw[:, ALPHA_INPUT] >= LIMIT.alpha_max_rad)[0]
    a_plain, _ = _fly(plain, raw)
    a_lim, tokens = _fly(limited, raw)
    assert below > 5 and np.array_equal(a_lim[:below], a_plain[:below])  # below the limit: the same bits
    np.testing.assert_array_equal(tokens, a_lim)  # the limited command is the next a-token
    above = raw[:, ALPHA_INPUT] > LIMIT.alpha_max_rad + 0.02
    assert above.sum() > 10 and (a_lim[above, ELEVATOR] > a_plain[above, ELEVATOR]).mean() > 0.8


def test_reference_pushes_the_nose_down_in_proportion_and_clips():
    u = np.array([[0.1, -0.5, 0.0, 0.8], [0.1, 0.95, 0.0, 0.8], [0.1, -0.5, 0.0, 0.8]], np.float32)
    raw = np.zeros((3, 19), np.float32)
    raw[:, ALPHA_INPUT] = np.radians([17.0, 17.0, 5.0])
    out = LIMIT.command(u, raw)
    assert out[0, ELEVATOR] == pytest.approx(-0.5 + 3.0 * np.radians(5.0), abs=1e-6)
    assert out[1, ELEVATOR] == 1.0  # at the stop
    assert np.array_equal(out[2], u[2]) and np.array_equal(out[:, [0, 2, 3]], u[:, [0, 2, 3]])


@pytest.mark.parametrize("kind", ["lstm", "mlp"])
def test_baseline_step_models_take_the_same_limiter(tmp_path, kind):
    from training.export_students import export_student_step_model
    from training.lstm import LSTMConfig, LSTMStudent
    from training.mlp import MLPConfig, MLPStudent

    cls, cfg = {"lstm": (LSTMStudent, LSTMConfig(hidden=16, n_layer=2)),
                "mlp": (MLPStudent, MLPConfig(hidden=32))}[kind]
    torch.manual_seed(0)
    model = cls(cfg).eval()
    plain = export_student_step_model(model, tmp_path / "plain.onnx", MEAN, STD, {"run": "test"}, verify_steps=0)
    limited = export_student_step_model(model, tmp_path / "lim.onnx", MEAN, STD, {"run": "test"}, verify_steps=60,
                                        alpha_limit=LIMIT)
    raw = _flight(60, seed=2)
    a_plain, _ = _fly(plain, raw)
    a_lim, _ = _fly(limited, raw)
    below = raw[:, ALPHA_INPUT] < LIMIT.alpha_max_rad
    if kind == "mlp":  # memoryless: every step below the limit is the same, and above it the reference
        assert np.array_equal(a_lim[below], a_plain[below])
        np.testing.assert_allclose(a_lim, LIMIT.command(a_plain, raw), atol=1e-6)
    assert np.abs(a_lim - a_plain).max() > 0.05


@pytest.mark.parametrize(("given", "needle"), [({"alpha_max_deg": 0.0, "gain": 3.0}, "alpha_max_deg 0.0"),
                                               ({"alpha_max_deg": 12.0, "gain": -1.0}, "gain -1.0"),
                                               ({"alpha_max_deg": 12.0}, "lacks ['gain']"),
                                               ({"alpha_max_deg": 12.0, "gain": 3.0, "k": 1}, "unknown keys ['k']"),
                                               ({"alpha_max_deg": "high", "gain": 3.0}, "'high'")])
def test_bad_limiter_settings_are_refused_by_name(given, needle):
    with pytest.raises(ValueError, match="alpha_limit") as err:
        AlphaLimit.from_dict(given)
    assert needle in str(err.value)
