"""Run-time behaviour of built controller FMUs through fmpy, against onnxruntime as the reference."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from tests.fmu_controller.fmu_runner import FMI_OK, FMI_WARNING, ControllerInstance, ExtractedFmu, OrtStepper

ATOL = 1e-5


def input_sequence(n_steps: int, n_obs: int = 19, seed: int = 0) -> np.ndarray:
    """Random-walk inputs with magnitudes of the real signals (hundreds to thousands of ft, radians)."""
    rng = np.random.default_rng(seed)
    scale = np.where(np.arange(n_obs) % 3 == 0, 50.0, 0.2)
    offset = np.where(np.arange(n_obs) % 3 == 0, 1000.0, 0.0)
    return offset + np.cumsum(rng.standard_normal((n_steps, n_obs)) * scale * 0.1, axis=0)


@pytest.fixture
def rnn(rnn_fmu):
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu) as inst:
        yield inst


@pytest.mark.parametrize("which", ["rnn", "mlp", "rnn_init"])
def test_outputs_equal_onnxruntime_over_1000_steps(which, request):
    fmu_path = request.getfixturevalue(f"{which}_fmu")
    onnx_path = request.getfixturevalue(f"{which}_onnx")
    from fmu_controller import read_contract

    ref = OrtStepper(onnx_path, read_contract(onnx_path).initial_state)
    xs = input_sequence(1000, seed=3)
    worst = 0.0
    with ExtractedFmu(fmu_path) as fmu, ControllerInstance(fmu) as inst:
        np.testing.assert_array_equal(inst.outputs(), 0.0)  # before the first step
        for x in xs:
            status, out = inst.step(x)
            assert status == FMI_OK
            worst = max(worst, float(np.max(np.abs(out - ref.step(x)))))
    assert worst <= ATOL


def test_step_of_n_periods_runs_n_model_steps(rnn_fmu, rnn_onnx):
    ref = OrtStepper(rnn_onnx)
    xs = input_sequence(20, seed=4)
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu) as inst:
        for x in xs:
            status, out = inst.step(x, n_periods=3)
            assert status == FMI_OK
            for _ in range(3):
                expected = ref.step(x)  # sample and hold: the same input for the 3 model steps
            np.testing.assert_allclose(out, expected, atol=ATOL, rtol=0)


@pytest.mark.parametrize("h", [0.05, 0.15, 0.1000001, 0.0, -0.1, float("nan"), float("inf")])
def test_step_size_not_a_whole_multiple_is_refused(rnn, h):
    rnn.slave.setReal(rnn.in_vr, [1.0] * len(rnn.in_vr))
    with pytest.raises(FMICallException) as info:
        rnn.slave.doStep(0.0, h)
    assert info.value.status == 3
    assert any("not a positive whole multiple" in r.message for r in rnn.log)
    with pytest.raises(FMICallException):  # the FMI error state: no further step ...
        rnn.step(np.ones(19))
    rnn.slave.reset()  # ... until fmi2Reset
    rnn.initialize()
    rnn.n = 0
    status, out = rnn.step(np.ones(19))
    assert status == FMI_OK and np.all(np.isfinite(out))


def test_floating_point_multiples_are_accepted(rnn):
    rnn.slave.setReal(rnn.in_vr, [1.0] * len(rnn.in_vr))
    assert rnn.do_step(0.0, 0.30000000000000004) == FMI_OK
    assert rnn.do_step(0.3, 0.7) == FMI_OK


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf"), 1e300])
def test_non_finite_input_holds_last_command_and_state(rnn_fmu, rnn_onnx, bad):
    """Regression for the NaN rule: no NaN output, warning, logged name, state not advanced."""
    ref = OrtStepper(rnn_onnx)
    xs = input_sequence(30, seed=5)
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu) as inst:
        for k, x in enumerate(xs):
            if k in (10, 11, 20):
                held = inst.outputs()
                x_bad = x.copy()
                x_bad[7] = bad
                status, out = inst.step(x_bad)
                assert status == FMI_WARNING
                np.testing.assert_array_equal(out, held)
                continue
            status, out = inst.step(x)
            assert status == FMI_OK
            np.testing.assert_allclose(out, ref.step(x), atol=ATOL, rtol=0)  # state was not advanced
        warnings = [r for r in inst.log if r.status == FMI_WARNING]
        assert len(warnings) == 3
        assert all("in_7" in r.message and r.category == "logStatusWarning" for r in warnings)


def test_nan_before_first_step_gives_zero_commands(rnn):
    status, out = rnn.step(np.full(19, np.nan))
    assert status == FMI_WARNING
    np.testing.assert_array_equal(out, 0.0)


def test_get_set_fmu_state_round_trips_bit_exactly(rnn_fmu):
    xs = input_sequence(60, seed=6)
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu) as inst:
        for x in xs[:20]:
            inst.step(x)
        snapshot = inst.slave.getFMUstate()
        n_at_snapshot = inst.n
        first = [inst.step(x)[1] for x in xs[20:]]
        inst.slave.setFMUstate(snapshot)
        inst.n = n_at_snapshot
        second = [inst.step(x)[1] for x in xs[20:]]
        np.testing.assert_array_equal(np.array(first), np.array(second))
        # Re-using an existing state object overwrites it.
        inst.slave.fmi2GetFMUstate(inst.slave.component, __import__("ctypes").byref(snapshot))
        inst.slave.freeFMUstate(snapshot)


def test_serialized_state_restores_in_another_instance(rnn_fmu):
    xs = input_sequence(50, seed=7)
    with ExtractedFmu(rnn_fmu) as fmu:
        with ControllerInstance(fmu, "a") as a, ControllerInstance(fmu, "b") as b:
            for x in xs[:25]:
                a.step(x)
            state = a.slave.getFMUstate()
            blob = a.slave.serializeFMUstate(state)
            a.slave.freeFMUstate(state)
            restored = b.slave.deSerializeFMUstate(blob)
            b.slave.setFMUstate(restored)
            b.slave.freeFMUstate(restored)
            b.n = a.n
            assert b.slave.getReal(b.in_vr) == a.slave.getReal(a.in_vr)
            for x in xs[25:]:
                np.testing.assert_array_equal(a.step(x)[1], b.step(x)[1])


def test_deserialize_refuses_a_mismatched_buffer(rnn_fmu, mlp_fmu):
    with ExtractedFmu(rnn_fmu) as fmu_r, ExtractedFmu(mlp_fmu) as fmu_m:
        with ControllerInstance(fmu_r) as r, ControllerInstance(fmu_m) as m:
            state = r.slave.getFMUstate()
            blob = r.slave.serializeFMUstate(state)
            r.slave.freeFMUstate(state)
            for bad in (blob[:-1], blob + b"\0", b"X" + blob[1:], blob[:10] + b"\xff" + blob[11:]):
                with pytest.raises(FMICallException):
                    r.slave.deSerializeFMUstate(bad)
            mlp_state = m.slave.getFMUstate()
            mlp_blob = m.slave.serializeFMUstate(mlp_state)
            m.slave.freeFMUstate(mlp_state)
            with pytest.raises(FMICallException):
                r.slave.deSerializeFMUstate(mlp_blob)
            assert any("deserialize" in rec.message.lower() for rec in r.log)


def test_reset_restores_the_initial_state(rnn_init_fmu, rnn_init_onnx):
    from fmu_controller import read_contract

    xs = input_sequence(40, seed=8)
    with ExtractedFmu(rnn_init_fmu) as fmu, ControllerInstance(fmu) as inst:
        first = [inst.step(x)[1] for x in xs]
        inst.slave.reset()
        inst.initialize()
        inst.n = 0
        second = [inst.step(x)[1] for x in xs]
    np.testing.assert_array_equal(np.array(first), np.array(second))
    ref = OrtStepper(rnn_init_onnx, read_contract(rnn_init_onnx).initial_state)
    np.testing.assert_allclose(first[0], ref.step(xs[0]), atol=ATOL, rtol=0)


def test_instances_in_one_process_are_independent(rnn_fmu, rnn_onnx, mlp_fmu, mlp_onnx):
    xs_a, xs_b = input_sequence(100, seed=9), input_sequence(100, seed=10)
    ref_a, ref_b, ref_m = OrtStepper(rnn_onnx), OrtStepper(rnn_onnx), OrtStepper(mlp_onnx)
    with ExtractedFmu(rnn_fmu) as fmu, ExtractedFmu(mlp_fmu) as fmu_m:
        with ControllerInstance(fmu, "a") as a, ControllerInstance(fmu, "b") as b, ControllerInstance(fmu_m) as m:
            for xa, xb in zip(xs_a, xs_b, strict=True):
                np.testing.assert_allclose(a.step(xa)[1], ref_a.step(xa), atol=ATOL, rtol=0)
                np.testing.assert_allclose(b.step(xb)[1], ref_b.step(xb), atol=ATOL, rtol=0)
                np.testing.assert_allclose(m.step(xa)[1], ref_m.step(xa), atol=ATOL, rtol=0)


def test_calls_in_the_wrong_state_return_error_and_enter_the_error_state(rnn_fmu):
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu, initialize=False) as inst:
        s = inst.slave

        def refused(call, *args):
            with pytest.raises(FMICallException):
                call(*args)
            # the FMI 2.0 error state: getters still work, stepping and setting do not, fmi2Reset leaves it
            assert np.all(np.isfinite(s.getReal(inst.out_vr)))
            with pytest.raises(FMICallException):
                s.setReal(inst.in_vr[:1], [0.0])
            s.reset()

        refused(s.doStep, 0.0, 0.1)  # not initialized
        refused(s.getReal, inst.out_vr)  # not allowed while instantiated
        refused(s.exitInitializationMode)
        inst.initialize()
        refused(s.setupExperiment, 0.0)
        for call, args in ((s.enterInitializationMode, ()), (s.setReal, (inst.out_vr, [0.0] * 4)),
                           (s.getReal, ([9999],)), (s.getInteger, ([0],))):
            inst.initialize()
            refused(call, *args)
        inst.initialize()
        assert inst.do_step(0.0, 0.1) == FMI_OK
        s.terminate()
        assert np.all(np.isfinite(s.getReal(inst.out_vr)))  # getting is allowed after terminate
        with pytest.raises(FMICallException):
            s.doStep(0.1, 0.1)
        with pytest.raises(FMICallException):
            s.terminate()
        errors = [r for r in inst.log if r.status == 3]
        assert errors and all(r.category == "logStatusError" for r in errors)
        assert any("fmi2DoStep may not be called in state 'terminated'" in r.message for r in errors)
        assert any("fmi2Terminate may not be called in state 'error'" in r.message for r in errors)


def test_fmu_runs_for_one_simulated_hour(rnn_fmu, rnn_onnx):
    """36,000 steps of 0.1 s: outputs stay finite and equal to onnxruntime at the end."""
    xs = input_sequence(36_000, seed=11)
    ref = OrtStepper(rnn_onnx)
    with ExtractedFmu(rnn_fmu) as fmu, ControllerInstance(fmu) as inst:
        for x in xs[:-100]:
            status, out = inst.step(x)
            ref.step(x)
        assert status == FMI_OK and np.all(np.isfinite(out))
        for x in xs[-100:]:
            status, out = inst.step(x)
            assert status == FMI_OK
            np.testing.assert_allclose(out, ref.step(x), atol=ATOL, rtol=0)
