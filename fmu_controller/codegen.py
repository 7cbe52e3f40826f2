"""ONNX -> C for one step model, through emx-onnx-cgen (installed from PyPI; no network needed).

The generated file defines one pure function
    void NAME(const float obs[1][N_OBS], const float state[1][N_STATE], float action[1][4], float state_out[1][N_STATE])
with every weight compiled in as a constant array. This module only runs the generator and checks
that the function it produced has that signature; the FMI side lives in c/ftdt_fmi2.c.
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import onnx

from fmu_controller.contract import INPUT_OBS, INPUT_STATE, OUTPUT_ACTION, OUTPUT_STATE, Contract
from fmu_controller.errors import FmuBuildError

GENERATOR = "emx-onnx-cgen"
CODEGEN_TIMEOUT_S = 1800.0


def generator_version() -> str:
    """Installed version of the code generator, or raise FmuBuildError if it is missing."""
    try:
        return importlib.metadata.version(GENERATOR)
    except importlib.metadata.PackageNotFoundError as exc:
        raise FmuBuildError(f"{GENERATOR} is not installed; pip install {GENERATOR}==1.4.0") from exc


def normalized_model(model: onnx.ModelProto) -> onnx.ModelProto:
    """Copy of `model` with graph inputs ordered (obs, state) and outputs (action, state_out).

    The generated C function takes its arguments in graph order; the contract fixes names, not order.
    """
    out = onnx.ModelProto()
    out.CopyFrom(model)
    initializer_names = {t.name for t in out.graph.initializer}
    inputs = {vi.name: vi for vi in out.graph.input}
    ordered_inputs = [inputs[INPUT_OBS], inputs[INPUT_STATE]]
    ordered_inputs += [vi for name, vi in inputs.items() if name in initializer_names]
    outputs = {vi.name: vi for vi in out.graph.output}
    ordered = [onnx.ValueInfoProto() for _ in ordered_inputs]
    for dst, src in zip(ordered, ordered_inputs, strict=True):
        dst.CopyFrom(src)
    del out.graph.input[:]
    out.graph.input.extend(ordered)
    ordered_outputs = [onnx.ValueInfoProto(), onnx.ValueInfoProto()]
    ordered_outputs[0].CopyFrom(outputs[OUTPUT_ACTION])
    ordered_outputs[1].CopyFrom(outputs[OUTPUT_STATE])
    del out.graph.output[:]
    out.graph.output.extend(ordered_outputs)
    return out


def generate_c(model: onnx.ModelProto, contract: Contract, work_dir: Path, c_path: Path, function_name: str) -> None:
    """Generate `c_path` defining `function_name` from `model` (already checked against `contract`)."""
    generator_version()
    onnx_path = work_dir / "codegen_input.onnx"
    onnx.save(normalized_model(model), onnx_path)
    command = [
        sys.executable,
        "-m",
        "emx_onnx_cgen",
        "compile",
        str(onnx_path),
        str(c_path),
        "--model-name",
        function_name,
        "--color",
        "never",
        # Every weight compiled in: the binary needs no data file at run time.
        "--large-weight-threshold",
        "0",
    ]
    try:
        result = subprocess.run(
            command,
            capture_output=True,
            text=True,
            timeout=CODEGEN_TIMEOUT_S,
            cwd=work_dir,
            env={**os.environ, "NO_COLOR": "1"},
        )
    except subprocess.TimeoutExpired as exc:
        raise FmuBuildError(f"{GENERATOR} took longer than {CODEGEN_TIMEOUT_S:.0f} s; the model is too large") from exc
    if result.returncode != 0 or not c_path.is_file():
        tail = "\n".join((result.stdout + result.stderr).strip().splitlines()[-15:])
        raise FmuBuildError(
            f"{GENERATOR} could not translate the model to C (exit status {result.returncode}); an operator or "
            f"attribute it does not support must be replaced at export. Its output ends:\n{tail}"
        )
    _check_signature(c_path, function_name, contract)


def _check_signature(c_path: Path, function_name: str, contract: Contract) -> None:
    text = c_path.read_text(encoding="utf-8", errors="replace")
    n_obs, n_state, n_action = contract.n_obs, contract.state_size, contract.n_action
    pattern = (
        rf"\bvoid\s+{function_name}\s*\(\s*const\s+float\s+\w+\s*\[\s*(?:restrict\s+)?1\s*\]\s*\[\s*{n_obs}\s*\]\s*,"
        rf"\s*const\s+float\s+\w+\s*\[\s*(?:restrict\s+)?1\s*\]\s*\[\s*{n_state}\s*\]\s*,"
        rf"\s*float\s+\w+\s*\[\s*(?:restrict\s+)?1\s*\]\s*\[\s*{n_action}\s*\]\s*,"
        rf"\s*float\s+\w+\s*\[\s*(?:restrict\s+)?1\s*\]\s*\[\s*{n_state}\s*\]\s*\)\s*\{{"
    )
    if not re.search(pattern, text):
        raise FmuBuildError(
            f"{GENERATOR} produced {c_path.name} without the expected entry point "
            f"{function_name}(obs[1][{n_obs}], state[1][{n_state}], action[1][{n_action}], "
            f"state_out[1][{n_state}]); the generator version may differ from 1.4.0"
        )
    if re.search(rf"\b{function_name}_load\s*\(\s*const\s+char\s*\*\s*\w+\s*\)\s*\{{\s*\(void\)", text) is None:
        raise FmuBuildError(
            f"{GENERATOR} produced {c_path.name} that loads weights from a data file; the FMU needs them "
            "compiled in (is --large-weight-threshold 0 honoured by this generator version?)"
        )
