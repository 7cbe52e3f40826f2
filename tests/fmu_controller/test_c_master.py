"""The FMU in a non-Python importer: a small C master (master.c) that loads it with dlopen.

Also the randomized call-sequence test: under valgrind when installed, else against an
AddressSanitizer build of the same FMU.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest

from fmu_controller import BuildOptions, build_fmu
from tests.fmu_controller.cross import compile_master
from tests.fmu_controller.fmu_runner import OrtStepper
from tests.fmu_controller.test_fmu_semantics import input_sequence


def _compile_master(out: Path, extra: tuple[str, ...] = ()) -> Path:
    return compile_master("gcc", out, ("-ldl", "-lm"), ("-g", *extra))


class Unzipped:
    def __init__(self, fmu: Path, where: Path):
        where.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(fmu) as zf:
            zf.extractall(where)
        md = fmpy.read_model_description(str(fmu))
        self.root = where
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.lib = where / "binaries" / "linux64" / f"{self.model_identifier}.so"
        self.uri = (where / "resources").as_uri()
        self.n_obs = sum(v.causality == "input" for v in md.modelVariables)
        self.n_action = sum(v.causality == "output" for v in md.modelVariables)

    def args(self, mode: str, lib: Path | None = None) -> list[str]:
        """The master's first arguments; `lib` replaces the linux64 binary (another platform's)."""
        return [mode, str(lib or self.lib), self.guid, self.uri, str(self.n_obs), str(self.n_action)]


@pytest.fixture(scope="module")
def master(tmp_path_factory) -> Path:
    return _compile_master(tmp_path_factory.mktemp("master") / "master")


def test_c_master_runs_the_fmu_like_onnxruntime(master, rnn_fmu, rnn_onnx, tmp_path):
    fmu = Unzipped(rnn_fmu, tmp_path / "fmu")
    xs = input_sequence(300, seed=21)
    xs[100, 4] = np.nan  # one held step, as the NaN rule says
    (tmp_path / "in.bin").write_bytes(xs.astype("<f8").tobytes())
    subprocess.run([str(master), *fmu.args("run"), str(tmp_path / "in.bin"), str(tmp_path / "out.bin")], check=True)
    ys = np.frombuffer((tmp_path / "out.bin").read_bytes(), "<f8").reshape(-1, 4)
    assert ys.shape == (300, 4) and np.all(np.isfinite(ys))
    ref = OrtStepper(rnn_onnx)
    for k, x in enumerate(xs):
        if k == 100:
            np.testing.assert_array_equal(ys[k], ys[k - 1])
            continue
        np.testing.assert_allclose(ys[k], ref.step(x), atol=1e-5, rtol=0)


def test_random_call_sequences_plain(master, rnn_fmu, tmp_path):
    fmu = Unzipped(rnn_fmu, tmp_path / "fmu")
    for seed in range(1, 6):
        subprocess.run([str(master), *fmu.args("fuzz"), str(seed), "20000"], check=True, capture_output=True)


@pytest.mark.slow
def test_random_call_sequences_have_no_invalid_access_or_leak(rnn_onnx, tmp_path):
    if shutil.which("valgrind"):
        fmu_path = build_fmu(rnn_onnx, tmp_path / "rnn_vg.fmu", options=BuildOptions(extra_cflags=("-g",))).fmu_path
        master = _compile_master(tmp_path / "master")
        # "still reachable" is not counted: the dynamic loader keeps an 8-byte thread-local-storage
        # entry for the FMU's thread-local arena pointer until the thread exits; it is not ours to free.
        leaks = "--errors-for-leak-kinds=definite,indirect,possible"
        prefix = ["valgrind", "-q", "--leak-check=full", leaks, "--track-origins=yes", "--error-exitcode=99"]
    else:
        sanitize = ("-g", "-fsanitize=address,undefined", "-fno-omit-frame-pointer")
        fmu_path = build_fmu(rnn_onnx, tmp_path / "rnn_asan.fmu", options=BuildOptions(extra_cflags=sanitize)).fmu_path
        master = _compile_master(tmp_path / "master", sanitize)
        prefix = []
    fmu = Unzipped(fmu_path, tmp_path / "fmu")
    env = {**os.environ, "ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1", "UBSAN_OPTIONS": "halt_on_error=1"}
    for seed in (11, 12, 13):
        result = subprocess.run(
            [*prefix, str(master), *fmu.args("fuzz"), str(seed), "4000"], capture_output=True, text=True, env=env
        )
        assert result.returncode == 0, result.stderr[-3000:]
        assert "0 failures" in result.stderr


def _limits(fmu: Path) -> dict:
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(fmu) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    return root.find("VendorAnnotations/Tool/Build/Limits").attrib


@pytest.mark.parametrize("which", ["rnn_fmu", "mlp_fmu"])
def test_c_master_checks_the_bound_the_error_state_and_restored_states(master, which, request, tmp_path):
    """Issue 15, points 1-3 through a non-Python importer: a step above the documented bound is refused
    and changes nothing; every fmi2Error enters the error state, where only the standard's calls work,
    and fmi2Reset or fmi2SetFMUstate leave it; a step from the wrong time is refused; restored states
    with a NaN or off-grid time, a NaN start time, too many steps, a NaN output, a NaN network-state value
    or an unknown phase are refused and the instance keeps its values."""
    fmu_path = request.getfixturevalue(which)
    limits = _limits(fmu_path)
    bound = int(limits["maxModelStepsPerDoStep"])
    assert bound == 6000 and "unsupported" in limits["cancelStep"]
    fmu = Unzipped(fmu_path, tmp_path / "fmu")
    result = subprocess.run([str(master), *fmu.args("errors"), str(bound)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().endswith("0 failed")
    assert result.stdout.count("ok: ") >= 30


def test_the_bound_is_a_build_option_and_a_huge_step_is_refused_at_once(master, rnn_onnx, tmp_path):
    import time

    from fmu_controller.errors import FmuBuildError

    fmu_path = build_fmu(rnn_onnx, tmp_path / "rnn_b40.fmu", options=BuildOptions(max_steps_per_call=40)).fmu_path
    assert _limits(fmu_path)["maxModelStepsPerDoStep"] == "40"
    assert "at most 40 model steps" in fmpy.read_model_description(str(fmu_path)).description
    fmu = Unzipped(fmu_path, tmp_path / "fmu")
    result = subprocess.run([str(master), *fmu.args("errors"), "40"], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    # the step of 1e6 s that once ran for more than 20 s: refused without running a model step
    from tests.fmu_controller.fmu_runner import ControllerInstance, ExtractedFmu

    with ExtractedFmu(fmu_path) as ex, ControllerInstance(ex, logging_on=True) as inst:
        inst.slave.setReal(inst.in_vr, [1.0] * len(inst.in_vr))
        t0 = time.perf_counter()
        with pytest.raises(fmpy.fmi1.FMICallException):
            inst.do_step(0.0, 1e6)
        assert time.perf_counter() - t0 < 0.5
        assert any("above this FMU's bound of 40 model steps" in r.message for r in inst.log)
    for bad in (0, -1, 10**7, 2.5):
        with pytest.raises(FmuBuildError, match="max_steps_per_call"):
            BuildOptions(max_steps_per_call=bad)
