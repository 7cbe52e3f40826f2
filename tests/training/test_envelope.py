"""Envelope protection (training/envelope.py): in the DT's and the baselines' step models the angle-of-
attack and bank limiters equal their numpy reference, leave every command inside the limits bit for bit
as without them, push the nose down above the angle-of-attack limit and the wings toward level beyond the
bank limit, and bad settings are refused by name."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from fmu_controller import read_contract  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.dt_graph import DTGraphInputs  # noqa: E402
from training.envelope import AILERON, ALPHA_INPUT, ELEVATOR, PHI_INPUT, ROLL_RATE_INPUT, SPEED_INPUT, Envelope  # noqa: E402
from training.export import export_dt_step_model  # noqa: E402
from training.integral import IntegralRecipe  # noqa: E402

MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)
ALPHA = Envelope(alpha_max_deg=12.0, alpha_gain=3.0)
BOTH = Envelope(alpha_max_deg=12.0, alpha_gain=3.0, bank_max_deg=45.0, bank_gain=4.0, roll_rate_gain=0.5)
ALL = Envelope(alpha_max_deg=12.0, alpha_gain=3.0, bank_max_deg=45.0, bank_gain=4.0, roll_rate_gain=0.5,
               speed_min_fps=200.0, speed_gain=0.01)


def _flight(n: int, seed: int) -> np.ndarray:
    """Raw controller inputs whose angle of attack sweeps from 2 to 22 deg and back, whose bank sweeps
    from 0 to +-60 deg (a quarter period later), rolling away from level half the time, and whose
    airspeed dips from 300 to 160 ft/s and back."""
    rng = np.random.default_rng(seed)
    raw = (0.1 * rng.standard_normal((n, 19))).astype(np.float32)
    t = np.arange(n) / 9.0
    raw[:, 3], raw[:, 4] = 3000.0, 0.2
    raw[:, SPEED_INPUT] = (300.0 - 140.0 * np.sin(t / 3.0) ** 2).astype(np.float32)
    raw[:, 0:3] = raw[:, 3:6] + 0.01 * raw[:, 0:3]
    raw[:, ALPHA_INPUT] = np.radians(12.0 - 10.0 * np.cos(t)).astype(np.float32)
    raw[:, PHI_INPUT] = np.radians(60.0 * np.sin(t / 2.0) ** 2 * np.sign(np.sin(t / 4.0 + 0.1))).astype(np.float32)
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


def _inside(env: Envelope, raw: np.ndarray) -> np.ndarray:
    ok = raw[:, ALPHA_INPUT] < env.alpha_max_rad
    if env.bank_max_deg is not None:
        ok &= np.abs(raw[:, PHI_INPUT]) < env.bank_max_rad
    if env.speed_min_fps is not None:
        ok &= raw[:, SPEED_INPUT] > env.speed_min_fps
    return ok


@pytest.mark.parametrize(("integral", "env"), [(False, ALPHA), (True, ALPHA), (True, BOTH), (True, ALL)])
def test_dt_step_model_limits_as_the_reference(tmp_path, integral, env):
    """The export checks the graph against torch plus the reference (the flown command fed back); along a
    flight that crosses the limits the steps before the first crossing equal the model without the limiters
    bit for bit, every step above the angle-of-attack limit commands more nose-down elevator, and every
    step well beyond the bank limit less aileron toward the bank."""
    torch.manual_seed(0)
    ia = IntegralRecipe(tau_s=60.0, limits=[50.0, 0.05, 5.0, 0.05], gain_scale=0.5).action() if integral else None
    model = DecisionTransformer(DTConfig(d_model=32, n_layer=2, context_steps=4,
                                         integral_action=None if ia is None else ia.as_dict())).eval()
    inputs = DTGraphInputs.from_module(model, MEAN, STD, 0.7, {"run": "test"})
    from dataclasses import replace

    plain = export_dt_step_model(model, tmp_path / "plain.onnx", inputs)
    limited = export_dt_step_model(model, tmp_path / "limited.onnx", replace(inputs, envelope=env), verify_steps=40)
    assert read_contract(limited).state_size == read_contract(plain).state_size
    assert read_contract(limited).provenance["envelope"] == env.as_dict()
    raw = _flight(120, seed=1)
    first_out = np.flatnonzero(~_inside(env, raw))[0]
    a_plain, _ = _fly(plain, raw)
    a_lim, tokens = _fly(limited, raw)
    assert first_out > 5 and np.array_equal(a_lim[:first_out], a_plain[:first_out])  # inside: the same bits
    np.testing.assert_array_equal(tokens, a_lim)  # the limited command is the next a-token
    above = raw[:, ALPHA_INPUT] > env.alpha_max_rad + 0.02
    if env.speed_min_fps is not None:
        above |= raw[:, SPEED_INPUT] < env.speed_min_fps - 10.0
    assert above.sum() > 10 and (a_lim[above, ELEVATOR] > a_plain[above, ELEVATOR]).mean() > 0.8
    if env.bank_max_deg is not None:
        beyond = np.abs(raw[:, PHI_INPUT]) > env.bank_max_rad + 0.05
        toward = np.sign(raw[beyond, PHI_INPUT]) * (a_lim[beyond, AILERON] - a_plain[beyond, AILERON])
        assert beyond.sum() > 10 and (toward < 0).mean() > 0.8


def test_reference_pushes_the_nose_down_in_proportion_and_clips():
    u = np.array([[0.1, -0.5, 0.0, 0.8], [0.1, 0.95, 0.0, 0.8], [0.1, -0.5, 0.0, 0.8]], np.float32)
    raw = np.zeros((3, 19), np.float32)
    raw[:, ALPHA_INPUT] = np.radians([17.0, 17.0, 5.0])
    out = ALPHA.command(u, raw)
    assert out[0, ELEVATOR] == pytest.approx(-0.5 + 3.0 * np.radians(5.0), abs=1e-6)
    assert out[1, ELEVATOR] == 1.0  # at the stop
    assert np.array_equal(out[2], u[2]) and np.array_equal(out[:, [0, 2, 3]], u[:, [0, 2, 3]])


def test_reference_rolls_toward_level_beyond_the_bank_limit_either_way():
    env = Envelope(bank_max_deg=45.0, bank_gain=4.0, roll_rate_gain=0.5)
    u = np.tile(np.array([0.3, -0.2, 0.1, 0.6], np.float32), (5, 1))
    raw = np.zeros((5, 19), np.float32)
    raw[:, PHI_INPUT] = np.radians([55.0, -55.0, 55.0, 40.0, -50.0])
    raw[:, ROLL_RATE_INPUT] = [0.0, 0.0, 0.2, 0.5, 0.4]  # the third rolls further right, the last back left->level
    out = env.command(u, raw)
    excess = np.radians(10.0)
    assert out[0, AILERON] == pytest.approx(0.3 - 4.0 * excess, abs=1e-6)  # banked right: aileron left
    assert out[1, AILERON] == pytest.approx(0.3 + 4.0 * excess, abs=1e-6)  # banked left: aileron right
    assert out[2, AILERON] == pytest.approx(0.3 - 4.0 * excess - 0.5 * 0.2, abs=1e-6)  # and the roll damped
    assert np.array_equal(out[3], u[3])  # inside the limit, a roll rate changes nothing
    assert out[4, AILERON] == pytest.approx(0.3 + 4.0 * np.radians(5.0), abs=1e-6)  # rolling toward level: not damped
    assert np.array_equal(out[:, 1:], u[:, 1:])  # the other commands untouched (alpha limiter off)


def test_reference_pitches_down_below_the_speed_floor_only():
    env = Envelope(speed_min_fps=200.0, speed_gain=0.01)
    u = np.tile(np.array([0.1, -0.6, 0.0, 1.0], np.float32), (3, 1))
    raw = np.zeros((3, 19), np.float32)
    raw[:, SPEED_INPUT] = [150.0, 200.0, 320.0]
    out = env.command(u, raw)
    assert out[0, ELEVATOR] == pytest.approx(-0.6 + 0.01 * 50.0, abs=1e-6)
    assert np.array_equal(out[1:], u[1:]) and np.array_equal(out[:, [0, 2, 3]], u[:, [0, 2, 3]])


@pytest.mark.parametrize("kind", ["lstm", "mlp"])
def test_baseline_step_models_take_the_same_limiters(tmp_path, kind):
    from training.export_students import export_student_step_model
    from training.lstm import LSTMConfig, LSTMStudent
    from training.mlp import MLPConfig, MLPStudent

    cls, cfg = {"lstm": (LSTMStudent, LSTMConfig(hidden=16, n_layer=2)),
                "mlp": (MLPStudent, MLPConfig(hidden=32))}[kind]
    torch.manual_seed(0)
    model = cls(cfg).eval()
    plain = export_student_step_model(model, tmp_path / "plain.onnx", MEAN, STD, {"run": "test"}, verify_steps=0)
    limited = export_student_step_model(model, tmp_path / "lim.onnx", MEAN, STD, {"run": "test"}, verify_steps=60,
                                        envelope=ALL)
    raw = _flight(100, seed=2)
    a_plain, _ = _fly(plain, raw)
    a_lim, _ = _fly(limited, raw)
    inside = _inside(ALL, raw)
    if kind == "mlp":  # memoryless: every step inside the limits is the same, and outside the reference
        assert np.array_equal(a_lim[inside], a_plain[inside])
        np.testing.assert_allclose(a_lim, ALL.command(a_plain, raw), atol=1e-6)
    assert np.abs(a_lim - a_plain).max() > 0.05


@pytest.mark.parametrize(("given", "needle"), [
    ({"alpha_max_deg": 0.0, "alpha_gain": 3.0}, "alpha_max_deg 0.0"),
    ({"alpha_max_deg": 12.0, "alpha_gain": -1.0}, "alpha_gain -1.0"),
    ({"alpha_max_deg": 12.0}, "lacks ['alpha_gain']"),
    ({"alpha_max_deg": 12.0, "alpha_gain": 3.0, "k": 1}, "unknown keys ['k']"),
    ({"alpha_max_deg": "high", "alpha_gain": 3.0}, "'high'"),
    ({"bank_max_deg": 95.0, "bank_gain": 4.0}, "bank_max_deg 95.0"),
    ({"bank_max_deg": 45.0, "bank_gain": float("nan")}, "bank_gain nan"),
    ({"bank_gain": 4.0}, "lacks ['bank_max_deg']"),
    ({"alpha_max_deg": 12.0, "alpha_gain": 3.0, "roll_rate_gain": 0.5}, "roll_rate_gain needs bank_max_deg"),
    ({}, "sets no limiter"),
    ({"speed_min_fps": 200.0, "speed_gain": 2.0}, "speed_gain 2.0 must be a number in (0, 1]"),
    ({"speed_gain": 0.01}, "lacks ['speed_min_fps']"),
    ([12.0, 3.0], "must be a mapping")])
def test_bad_envelope_settings_are_refused_by_name(given, needle):
    with pytest.raises(ValueError, match="envelope") as err:
        Envelope.from_dict(given)
    assert needle in str(err.value)


def test_a_trial_around_the_shipped_step_model_flies_as_the_envelope_inside_it(tmp_path):
    """training.envelope_trial applies the limiters after a step model and writes the limited command
    back as the next a-token: along a flight that crosses both limits it commands what the step model
    exported with the same envelope commands."""
    from dataclasses import replace

    from training.envelope_trial import EnvelopedStudent, main
    from training.provenance import sha256_file

    torch.manual_seed(0)
    model = DecisionTransformer(DTConfig(d_model=32, n_layer=2, context_steps=4)).eval()
    inputs = DTGraphInputs.from_module(model, MEAN, STD, 0.7, {"run": "test"})
    plain = export_dt_step_model(model, tmp_path / "plain.onnx", inputs)
    limited = export_dt_step_model(model, tmp_path / "limited.onnx", replace(inputs, envelope=ALL))
    raw = _flight(120, seed=3)
    a_lim, _ = _fly(limited, raw)
    trial = EnvelopedStudent(plain, sha256_file(plain), ALL)
    trial.reset(None)
    a_trial = np.stack([trial.step(x, {}) for x in raw.astype(np.float64)])
    np.testing.assert_allclose(a_trial, a_lim, atol=2e-5)
    assert trial.active > 10
    from training.envelope_trial import trial as run_trial

    got = run_trial(plain, BOTH.as_dict(), ["nominal"], [0], workers=1)["scenarios"]["nominal"]
    assert got["as_shipped"]["episodes"] == got["with_envelope"]["episodes"] == 1
    assert got["as_shipped"]["active_steps"] == [0]
    assert main([str(plain), "--envelope", '{"bank_max_deg": 45}', "--scenarios", "nominal"]) == 2
    assert main([str(plain), "--envelope", "{bank", "--scenarios", "nominal"]) == 2
    assert main([str(tmp_path / "none.onnx"), "--envelope", '{"alpha_max_deg": 12, "alpha_gain": 3}',
                 "--scenarios", "nominal"]) == 2


def test_the_native_fmu_limits_as_onnxruntime(tmp_path):
    """The limiters' operators (Relu, Sign, Abs, clip) in the generated C: the FMU equals onnxruntime along a
    flight that crosses all three limits."""
    from fmu_controller import build_fmu
    from tests.fmu_controller.fmu_runner import FMI_OK, ControllerInstance, ExtractedFmu, OrtStepper
    from training.export_students import export_student_step_model
    from training.mlp import MLPConfig, MLPStudent

    torch.manual_seed(1)
    onnx_path = export_student_step_model(MLPStudent(MLPConfig(hidden=32)).eval(), tmp_path / "mlp.onnx", MEAN, STD,
                                          {"run": "test"}, verify_steps=0, envelope=ALL)
    fmu_path = build_fmu(onnx_path, tmp_path / "mlp_controller.fmu").fmu_path
    raw = _flight(120, seed=4).astype(np.float64)
    ref = OrtStepper(onnx_path)
    expected = np.stack([ref.step(x) for x in raw])
    with ExtractedFmu(fmu_path) as fmu, ControllerInstance(fmu) as inst:
        got = []
        for x in raw:
            status, out = inst.step(x)
            assert status == FMI_OK
            got.append(out)
    assert (~_inside(ALL, raw.astype(np.float32))).sum() > 30
    np.testing.assert_allclose(np.stack(got), expected, atol=1e-5)
