"""Integral action around the DT (training/integral.py): the step graph's integrators and command
equal the numpy reference, the gains have the signs that remove an error, and bad recipes are
refused by name."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from fmu_controller import read_contract  # noqa: E402
from plant.signals import CONTROL_PERIOD_S  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.dt_graph import DTGraphInputs  # noqa: E402
from training.export import export_dt_step_model  # noqa: E402
from training.integral import N_INTEGRALS, IntegralAction, IntegralRecipe, teacher_integral_gains  # noqa: E402
from training.onnx_graph import controller_features, normalize  # noqa: E402

MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)
RECIPE = {"gain_scale": 0.5, "tau_s": 60.0, "limits": [50.0, 0.05, 5.0, 0.05], "max_int_beta": 0.3}


def from_teacher(recipe: dict) -> IntegralAction:
    return IntegralRecipe(**recipe).action()


def _flight(n: int, seed: int) -> np.ndarray:
    """Raw controller inputs whose errors wander in and out of the integrators' limits."""
    rng = np.random.default_rng(seed)
    raw = (0.3 * rng.standard_normal((n, 19))).astype(np.float32)
    raw[:, 3], raw[:, 4], raw[:, 5] = 3000.0, 0.2, 300.0
    wave = np.sin(np.arange(n) / 7.0).astype(np.float32)
    raw[:, 0] = raw[:, 3] + 80.0 * wave  # altitude error +-80 ft: outside 50 ft part of the time
    raw[:, 1] = raw[:, 4] + 0.08 * wave  # heading error +-4.6 deg across the 2.9 deg limit
    raw[:, 2] = raw[:, 5] + 8.0 * wave
    raw[:, 7] = 0.07 * wave  # sideslip +-4 deg across its 2.9 deg limit
    return raw


def test_teacher_gains_remove_each_error():
    """A positive error calls for the command that reduces it: climb (elevator up, negative), turn right
    (aileron positive), speed up (throttle), and against positive sideslip rudder nose right, whose
    integral (of -beta) is then negative."""
    k = teacher_integral_gains()
    assert k.shape == (4, N_INTEGRALS)
    assert k[1, 0] < 0 and k[0, 1] > 0 and k[3, 2] > 0 and k[2, 3] > 0
    half = from_teacher(RECIPE)
    np.testing.assert_allclose(np.asarray(half.gains), 0.5 * k, rtol=1e-12)


@pytest.mark.parametrize("gate", [{}, {"gate": "all", "release_tau_s": 2.0}], ids=["each", "all-release"])
def test_dt_step_graph_integrates_and_adds_the_term_as_the_reference(tmp_path, gate):
    ia = from_teacher({**RECIPE, **gate})
    torch.manual_seed(0)
    cfg = DTConfig(d_model=32, n_layer=2, context_steps=4, integral_action=ia.as_dict())
    model = DecisionTransformer(cfg).eval()
    inputs = DTGraphInputs.from_module(model, MEAN, STD, 0.7, {"run": "test"})
    path = export_dt_step_model(model, tmp_path / "dt_int.onnx", inputs)
    contract = read_contract(path)
    assert contract.state_size == model.state_size + N_INTEGRALS
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    raw = _flight(120, seed=1)
    integrals = ia.integrate(raw)
    gated = np.abs(ia.errors(raw)) < np.asarray(ia.limits, np.float32)
    assert gated.any(axis=0).all() and (~gated).any(axis=0).all()  # every error both integrates and pauses
    state = np.zeros((1, contract.state_size), np.float32)
    t_state = model.initial_state()
    for t in range(len(raw)):
        action, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        with torch.no_grad():
            net, t_state = model.step(torch.from_numpy(normalize(controller_features(raw[t : t + 1]), MEAN, STD)),
                                      t_state, 0.7)
        flown = ia.command(net.numpy(), integrals[t : t + 1])
        t_state[:, :4] = torch.from_numpy(flown)  # the flown command is the next a-token
        np.testing.assert_allclose(state[:, -N_INTEGRALS:], integrals[t : t + 1], rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(action, flown, atol=1e-5)
        np.testing.assert_allclose(state[:, :4], flown, atol=1e-6)
    assert np.abs(integrals[-1]).max() > 0.01


def test_integrals_leak_gate_and_restart_with_each_flight():
    ia = from_teacher(RECIPE)
    raw = _flight(50, seed=2)
    both = ia.integrate(np.concatenate([raw, raw]), starts=[0, 50, 100])
    np.testing.assert_array_equal(both[:50], both[50:])
    e = ia.errors(raw)[:1]
    expected = CONTROL_PERIOD_S * np.where(np.abs(e) < np.asarray(ia.limits), e, 0.0)
    np.testing.assert_allclose(both[:1], expected, rtol=1e-6)
    held = np.repeat(raw[:1], 3000, axis=0)  # a standing error: the integral settles at tau * e
    inside = np.abs(e[0]) < np.asarray(ia.limits)
    np.testing.assert_allclose(ia.integrate(held)[-1][inside], (60.0 * e[0])[inside], rtol=0.02)


def test_integral_action_refuses_bad_recipes_by_name():
    with pytest.raises(ValueError, match="limits"):
        from_teacher({**RECIPE, "limits": [50.0, 0.05, 5.0]})
    with pytest.raises(ValueError, match="tau_s"):
        from_teacher({**RECIPE, "tau_s": 0.0})
    with pytest.raises(ValueError, match="gain_scale nan"):
        from_teacher({**RECIPE, "gain_scale": float("nan")})
    with pytest.raises(ValueError, match="max_int_beta -1"):
        from_teacher({**RECIPE, "max_int_beta": -1.0})
    with pytest.raises(ValueError, match="gains must be 4 x 4"):
        IntegralAction(np.zeros((4, 3)), RECIPE["limits"], 60.0)


def test_joint_gate_freezes_every_integral_and_bleeds_them_off():
    """gate all: one error past its limit closes every integral's gate; while closed they leak with
    release_tau_s; the plain gate keeps integrating the errors that are inside."""
    each = from_teacher(RECIPE)
    joint = from_teacher({**RECIPE, "gate": "all", "release_tau_s": 2.0})
    raw = _flight(1, seed=3)
    raw[:, 0], raw[:, 1], raw[:, 2], raw[:, 7] = raw[:, 3] + 10.0, raw[:, 4] + 0.01, raw[:, 5] + 1.0, 0.01
    inside = np.repeat(raw, 200, axis=0)  # every error inside its limit: both integrate alike
    np.testing.assert_allclose(joint.integrate(inside), each.integrate(inside), rtol=1e-6)
    start = joint.integrate(inside)[-1]
    slip = inside[:1].copy()
    slip[:, 7] = 0.2  # 11 deg of sideslip: past its limit
    e_each, e_joint = each.leak_step(start, slip[0]), joint.leak_step(start, slip[0])
    np.testing.assert_allclose(e_joint, np.float32(joint.release_leak) * start, rtol=1e-6)
    assert e_each[0] > start[0] * np.float32(each.leak)  # the plain gate still integrates the altitude error
    held = joint.integrate(np.concatenate([inside, np.repeat(slip, 100, axis=0)]))  # 10 s past the limit
    np.testing.assert_allclose(held[-1], start * np.exp(-10.0 / 2.0), rtol=1e-3)
    assert joint.as_dict()["gate"] == "all" and "gate" not in each.as_dict()
    assert IntegralAction.from_dict(joint.as_dict()) == joint


def test_integral_gate_refuses_bad_values_by_name():
    with pytest.raises(ValueError, match="gate 'both'"):
        from_teacher({**RECIPE, "gate": "both"})
    with pytest.raises(ValueError, match="release_tau_s 0"):
        from_teacher({**RECIPE, "release_tau_s": 0.0})
    with pytest.raises(ValueError, match="unknown keys.*bleed"):
        IntegralAction.from_dict({**from_teacher(RECIPE).as_dict(), "bleed": 1.0})


@pytest.mark.parametrize("kind", ["lstm", "tcn", "mlp"])
def test_baseline_step_graphs_take_the_same_integral_term(tmp_path, kind):
    """A baseline's step model with the DT's integral action: its integrals are the state's last four
    floats, its command is the network's plus the term (the export checks it against torch plus the
    numpy reference to 1e-5 over 60 steps, the flown command fed back), and the term moves the command."""
    from training.export_students import export_student_step_model
    from training.lstm import LSTMConfig, LSTMStudent
    from training.mlp import MLPConfig, MLPStudent
    from training.tcn import TCNConfig, TCNStudent

    cls, cfg = {"lstm": (LSTMStudent, LSTMConfig(hidden=16, n_layer=2)),
                "tcn": (TCNStudent, TCNConfig(channels=16, n_layer=3, kernel_size=2)),
                "mlp": (MLPStudent, MLPConfig(hidden=32, n_layer=2))}[kind]
    torch.manual_seed(0)
    model = cls(cfg).eval()
    ia = from_teacher({**RECIPE, "release_tau_s": 5.0})
    plain = export_student_step_model(model, tmp_path / "plain.onnx", MEAN, STD, {"run": "test"}, verify_steps=0)
    path = export_student_step_model(model, tmp_path / "int.onnx", MEAN, STD, {"run": "test"}, verify_steps=60,
                                     integral_action=ia)
    assert read_contract(path).state_size == read_contract(plain).state_size + N_INTEGRALS
    raw = _flight(200, seed=4)
    integrals = ia.integrate(raw)
    out = {}
    for name, p in (("plain", plain), ("int", path)):
        session = ort.InferenceSession(str(p), providers=["CPUExecutionProvider"])
        state = np.zeros((1, read_contract(p).state_size), np.float32)
        actions = []
        for t in range(len(raw)):
            action, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
            actions.append(action)
            if name == "int":
                np.testing.assert_allclose(state[:, -N_INTEGRALS:], integrals[t : t + 1], rtol=1e-5, atol=1e-6)
                np.testing.assert_allclose(state[:, :4], action, atol=1e-7)
        out[name] = np.concatenate(actions)
    assert np.abs(out["int"] - out["plain"]).max() > 1e-3
