"""The paper-size DT step model (random weights) through the FMU: equal to onnxruntime, runs for hours."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import onnx
import pytest

from fmu_controller import build_fmu, read_contract
from tests.fmu_controller import dt_models
from tests.fmu_controller.fmu_runner import FMI_OK, ControllerInstance, ExtractedFmu, OrtStepper

pytestmark = pytest.mark.slow

ATOL = 1e-5


@pytest.fixture(scope="module")
def dt_onnx(tmp_path_factory):
    path = tmp_path_factory.mktemp("dt") / "dt.onnx"
    onnx.save(dt_models.paper_dt_model(seed=0), path)
    return path


@pytest.fixture(scope="module")
def dt_fmu(dt_onnx):
    return build_fmu(dt_onnx, dt_onnx.with_name("dt_controller.fmu")).fmu_path


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed (the rnn model runs under ASan)")
def test_dt_fmu_under_valgrind(dt_fmu, tmp_path):
    """The paper-size graph (large temporaries in the scratch arena, cloned kernels) has no invalid access."""
    from tests.fmu_controller.test_c_master import Unzipped, _compile_master

    master = _compile_master(tmp_path / "master")
    fmu = Unzipped(dt_fmu, tmp_path / "fmu")
    xs = dt_models.flight_inputs(30, seed=3)
    (tmp_path / "in.bin").write_bytes(xs.astype("<f8").tobytes())
    vg = [
        "valgrind",
        "-q",
        "--leak-check=full",
        "--errors-for-leak-kinds=definite,indirect,possible",
        "--error-exitcode=99",
    ]
    for args in (["run", str(tmp_path / "in.bin"), str(tmp_path / "out.bin")], ["fuzz", "7", "400"]):
        mode, rest = args[0], args[1:]
        result = subprocess.run([*vg, str(master), *fmu.args(mode), *rest], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr[-3000:]
    assert np.all(np.isfinite(np.frombuffer((tmp_path / "out.bin").read_bytes(), "<f8")))


def test_paper_size_dt_contract(dt_onnx):
    contract = read_contract(dt_onnx)
    assert contract.n_obs == 19 and contract.state_size == 4 + 1 + 2 * 3 * 179 * 128
    params = sum(int(np.prod(t.dims)) for t in onnx.load(str(dt_onnx)).graph.initializer if len(t.dims) >= 2)
    assert 500_000 < params < 900_000


def _worst_gap_to_onnxruntime(fmu_path, onnx_path, xs: np.ndarray) -> float:
    """The largest |FMU output - onnxruntime output| over the inputs xs, stepped from the start."""
    ref = OrtStepper(onnx_path)
    worst = 0.0
    with ExtractedFmu(fmu_path) as fmu, ControllerInstance(fmu) as inst:
        for x in xs:
            status, out = inst.step(x)
            assert status == FMI_OK
            worst = max(worst, float(np.max(np.abs(out - ref.step(x)))))
    return worst


def test_dt_fmu_equals_onnxruntime_over_1000_steps(dt_fmu, dt_onnx):
    worst = _worst_gap_to_onnxruntime(dt_fmu, dt_onnx, dt_models.flight_inputs(1000, seed=1))
    assert worst <= ATOL, worst


def test_dt_fmu_with_fine_error_features_equals_onnxruntime(tmp_path):
    """The generated C runs the fine error features' Slice, Mul, Add, Tanh and Concat as onnxruntime
    does, with errors from zero to well past their scales."""
    path = tmp_path / "dt_fine.onnx"
    onnx.save(dt_models.fine_dt_model(seed=3), path)
    fmu_path = build_fmu(path, tmp_path / "dt_fine.fmu").fmu_path
    xs = dt_models.flight_inputs(400, seed=5)
    xs[:200, 3:6] = xs[:200, 0:3] + np.linspace(-1.0, 1.0, 200)[:, None] * [[30.0, 0.05, 6.0]]  # small errors
    worst = _worst_gap_to_onnxruntime(fmu_path, path, xs)
    assert worst <= ATOL, worst


def test_dt_fmu_state_round_trip_and_one_simulated_hour(dt_fmu, dt_onnx):
    """36,000 steps (one hour at 10 Hz): outputs stay finite, the cache count saturates, and each of the
    last steps equals onnxruntime started from the FMU's own serialized state."""
    contract = read_contract(dt_onnx)
    n_steps = 36_000
    xs = dt_models.flight_inputs(n_steps, seed=2)
    with ExtractedFmu(dt_fmu) as fmu, ControllerInstance(fmu) as inst:
        for k, x in enumerate(xs[:-20]):
            status, out = inst.step(x)
            assert status == FMI_OK
            if k % 1000 == 0:
                assert np.all(np.isfinite(out)) and np.all(np.abs(out[:3]) <= 1) and 0 <= out[3] <= 1
        snapshot = inst.slave.getFMUstate()
        blob = inst.slave.serializeFMUstate(snapshot)
        fields = dt_models.parse_serialized_state(blob, 19, 4, contract.state_size)
        assert fields["steps"] == n_steps - 20
        assert np.all(np.isfinite(fields["state"]))
        assert fields["state"][4] == 179.0  # count of valid cached tokens saturated at W - 1
        ref = OrtStepper(dt_onnx, initial_state=fields["state"].copy())
        first = []
        for x in xs[-20:]:
            status, out = inst.step(x)
            first.append(out)
            np.testing.assert_allclose(out, ref.step(x), atol=ATOL, rtol=0)
        inst.slave.setFMUstate(snapshot)  # rolling back replays the same, bit for bit
        inst.n -= 20  # the master steps on from the restored state's time
        inst.slave.freeFMUstate(snapshot)
        second = [inst.step(x)[1] for x in xs[-20:]]
        np.testing.assert_array_equal(np.array(first), np.array(second))
