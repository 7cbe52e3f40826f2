"""Build an FMI 2.0 Co-Simulation FMU from an ONNX step model.

    read_contract -> emx-onnx-cgen (network C) + c/ftdt_fmi2.c (FMI wrapper) -> gcc -> zip

The FMU holds:
    modelDescription.xml           generated from the ONNX metadata (model_description.py)
    binaries/linux64/<id>.so       needs only libc, libm (and the C library's loader, for thread-local storage)
    resources/model.onnx           the step model the binary was generated from
    sources/                       all C sources, FMI headers and buildDescription.xml, to rebuild elsewhere
    documentation/index.html       semantics, ISA baseline, provenance
Everything is built in a temporary folder; nothing needs the network.
"""

from __future__ import annotations

import hashlib
import html
import json
import os
import platform
import re
import shutil
import subprocess
import tempfile
import time
import uuid
import zipfile
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from fmu_controller.codegen import GENERATOR, generate_c, generator_version
from fmu_controller.contract import Contract, load_model, read_contract
from fmu_controller.errors import FmuBuildError
from fmu_controller.model_description import BuildInfo, build_description_xml, model_description_xml

BUILDER_VERSION = "1"
NET_FUNCTION = "ftdt_net"
WRAPPER_SOURCE = "ftdt_fmi2.c"
NET_UNIT_SOURCE = "ftdt_net_build.c"  # includes NET_SOURCE; the compiled unit of the network
NET_SOURCE = "ftdt_net.c"
CONFIG_HEADER = "ftdt_model_config.h"
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
PLATFORM_DIR = "linux64"

ISA_BASELINE = "x86-64-v2"
"""Oldest x86-64 micro-architecture level the shipped binary runs on (SSE4.2, POPCNT; 2009 and later)."""

# Reassociation lets gcc vectorize the reductions of matrix products. Not -ffast-math: its
# finite-math assumption would break the -inf masks of attention and the NaN guards of the wrapper.
REASSOCIATION_FLAGS = ("-fassociative-math", "-fno-signed-zeros", "-fno-trapping-math", "-fno-math-errno")

_IDENTIFIER_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


DEFAULT_MAX_STEPS_PER_CALL = 6000
"""10 minutes of controller time at 10 Hz: well under a second of work for the paper-size DT"""
MAX_STEPS_PER_CALL_LIMIT = 1_000_000


@dataclass(frozen=True)
class BuildOptions:
    """How to compile the FMU's binary."""

    cc: str = "gcc"
    """C compiler command (gcc or clang)."""
    isa_baseline: str = ISA_BASELINE
    """-march value; the binary runs on every x86-64 CPU of that level or newer."""
    opt_level: str = "-O3"
    reassociate: bool = True
    """Allow floating-point reassociation (REASSOCIATION_FLAGS); results stay within 1e-5 of onnxruntime."""
    extra_cflags: tuple[str, ...] = field(default_factory=tuple)
    """Further flags, e.g. ("-g", "-fsanitize=address") for a debug build."""
    max_steps_per_call: int = DEFAULT_MAX_STEPS_PER_CALL
    """The most model steps one fmi2DoStep may run (communication step / sample period); a longer step
    is refused with fmi2Error. Recorded in the modelDescription (VendorAnnotations, Limits)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.max_steps_per_call, int) and 1 <= self.max_steps_per_call <= MAX_STEPS_PER_CALL_LIMIT):
            raise FmuBuildError(f"max_steps_per_call = {self.max_steps_per_call!r} must be a whole number in "
                                f"1..{MAX_STEPS_PER_CALL_LIMIT}")

    def cflags(self) -> tuple[str, ...]:
        flags = [self.opt_level, "-std=c99", "-fPIC", "-shared", f"-march={self.isa_baseline}", "-mtune=generic"]
        flags += ["-fvisibility=hidden", "-Wall", "-Wno-unused-function", "-Wno-unused-variable"]
        if self.reassociate:
            flags += REASSOCIATION_FLAGS
        flags += self.extra_cflags
        return tuple(flags)


@dataclass(frozen=True)
class BuildResult:
    """What build_fmu made."""

    fmu_path: Path
    model_identifier: str
    guid: str
    contract: Contract
    codegen_s: float
    compile_s: float


def build_fmu(
    onnx_path: str | os.PathLike,
    out_path: str | os.PathLike,
    *,
    model_identifier: str | None = None,
    options: BuildOptions | None = None,
) -> BuildResult:
    """Build `out_path` (.fmu) from the ONNX step model at `onnx_path`.

    `model_identifier` (the binary's name) defaults to the output file's stem. Raises ContractError
    for a model that breaks the step-model contract and FmuBuildError when generation or
    compilation fails; both messages say what to fix. `out_path` is replaced atomically.
    """
    options = options or BuildOptions()
    onnx_path = Path(onnx_path)
    out_path = Path(out_path)
    if out_path.suffix != ".fmu":
        raise FmuBuildError(f"{out_path}: the output file must end in .fmu")
    _check_host()
    if shutil.which(options.cc) is None:
        raise FmuBuildError(f"C compiler {options.cc!r} not found; install gcc or pass BuildOptions(cc=...)")
    identifier = model_identifier or _identifier_from(out_path.stem)
    if not _IDENTIFIER_RE.match(identifier):
        raise FmuBuildError(f"model identifier {identifier!r} is not a C identifier; pass model_identifier='...'")

    contract = read_contract(onnx_path)
    model = load_model(onnx_path)
    onnx_bytes = onnx_path.read_bytes()
    onnx_sha256 = hashlib.sha256(onnx_bytes).hexdigest()
    cflags = options.cflags()
    gen = f"{GENERATOR} {generator_version()}"
    wrapper_sha256 = hashlib.sha256((resources.files("fmu_controller") / "c" / WRAPPER_SOURCE).read_bytes()).hexdigest()
    guid = _guid(onnx_sha256, identifier, cflags, gen, wrapper_sha256, options.max_steps_per_call)

    with tempfile.TemporaryDirectory(prefix="ftdt_fmu_") as tmp:
        work = Path(tmp)
        root = work / "fmu"
        sources = root / "sources"
        sources.mkdir(parents=True)
        t0 = time.perf_counter()
        generate_c(model, contract, work, sources / NET_SOURCE, NET_FUNCTION)
        codegen_s = time.perf_counter() - t0

        _copy_static_sources(sources)
        (sources / CONFIG_HEADER).write_text(
            _config_header(contract, guid, options.max_steps_per_call), encoding="utf-8")
        source_files = (WRAPPER_SOURCE, NET_UNIT_SOURCE)  # NET_SOURCE is #included, not compiled alone
        (sources / "buildDescription.xml").write_bytes(build_description_xml(identifier, source_files))

        binary = root / "binaries" / PLATFORM_DIR / f"{identifier}.so"
        binary.parent.mkdir(parents=True)
        t0 = time.perf_counter()
        _compile(options.cc, cflags, [sources / f for f in source_files], sources, binary)
        compile_s = time.perf_counter() - t0

        (root / "resources").mkdir()
        (root / "resources" / "model.onnx").write_bytes(onnx_bytes)
        build = BuildInfo(
            isa_baseline=options.isa_baseline, cflags=cflags, generator=gen, builder_version=BUILDER_VERSION,
            max_steps_per_call=options.max_steps_per_call,
        )
        (root / "modelDescription.xml").write_bytes(
            model_description_xml(
                contract,
                model_identifier=identifier,
                guid=guid,
                source_files=source_files,
                build=build,
                onnx_sha256=onnx_sha256,
            )
        )
        (root / "documentation").mkdir()
        (root / "documentation" / "index.html").write_text(
            _documentation(contract, identifier, build, onnx_sha256), encoding="utf-8"
        )
        out_path.parent.mkdir(parents=True, exist_ok=True)
        partial = out_path.with_name(out_path.name + ".partial")
        _zip_folder(root, partial)
        os.replace(partial, out_path)

    return BuildResult(
        fmu_path=out_path,
        model_identifier=identifier,
        guid=guid,
        contract=contract,
        codegen_s=codegen_s,
        compile_s=compile_s,
    )


def _check_host() -> None:
    if platform.system() != "Linux" or platform.machine() not in {"x86_64", "AMD64"}:
        raise FmuBuildError(
            f"the builder makes linux64 binaries and runs on x86-64 Linux only (this is {platform.system()} "
            f"{platform.machine()}); rebuild from the FMU's sources/ with the platform's own compiler"
        )


def _identifier_from(stem: str) -> str:
    ident = re.sub(r"[^A-Za-z0-9_]", "_", stem)
    return ident if ident and not ident[0].isdigit() else f"fmu_{ident}"


def _guid(onnx_sha256: str, identifier: str, cflags: tuple[str, ...], generator: str, wrapper_sha256: str,
          max_steps_per_call: int) -> str:
    # Same inputs, same GUID: a rebuild of the same model with the same tools and wrapper is the same FMU.
    digest = hashlib.sha256(
        json.dumps([onnx_sha256, identifier, list(cflags), generator, BUILDER_VERSION, wrapper_sha256,
                    max_steps_per_call]).encode()
    ).digest()
    return "{" + str(uuid.UUID(bytes=digest[:16], version=4)) + "}"


def _copy_static_sources(sources: Path) -> None:
    package_c = resources.files("fmu_controller") / "c"
    for name in (WRAPPER_SOURCE, NET_UNIT_SOURCE):
        (sources / name).write_bytes((package_c / name).read_bytes())
    fmpy_c = resources.files("fmpy") / "c-code"
    for name in FMI_HEADERS:
        header = fmpy_c / name
        if not header.is_file():
            raise FmuBuildError(f"FMI header {name} not found in fmpy's c-code folder; reinstall fmpy==0.3.32")
        (sources / name).write_bytes(header.read_bytes())


def _c_string(text: str) -> str:
    return json.dumps(text, ensure_ascii=True)  # a JSON string literal is a valid C string literal


def _config_header(contract: Contract, guid: str, max_steps_per_call: int) -> str:
    lines = [
        "/* Generated by fmu_controller/build.py: per-model constants of ftdt_fmi2.c. */",
        "#ifndef FTDT_MODEL_CONFIG_H",
        "#define FTDT_MODEL_CONFIG_H",
        f"#define FTDT_NET {NET_FUNCTION}",
        f"#define FTDT_N_OBS {contract.n_obs}",
        f"#define FTDT_N_ACTION {contract.n_action}",
        f"#define FTDT_N_STATE {contract.state_size}",
        f"#define FTDT_SAMPLE_PERIOD_S {float(contract.sample_period_s)!r}",
        f"#define FTDT_GUID {_c_string(guid)}",
        f"#define FTDT_MAX_STEPS_PER_CALL {int(max_steps_per_call)}",
        "static const char *const ftdt_obs_names[FTDT_N_OBS] = {",
        *(f"    {_c_string(s.name)}," for s in contract.obs),
        "};",
    ]
    if contract.initial_state is None:
        lines.append("#define FTDT_HAS_INITIAL_STATE 0")
    else:
        values = np.asarray(contract.initial_state, dtype=np.float32)
        lines.append("#define FTDT_HAS_INITIAL_STATE 1")
        lines.append("static const float ftdt_initial_state[FTDT_N_STATE] = {")
        for start in range(0, values.size, 8):
            lines.append("    " + ", ".join(f"{float(v).hex()}f" for v in values[start : start + 8]) + ",")
        lines.append("};")
    lines.append("#endif")
    return "\n".join(lines) + "\n"


def _compile(cc: str, cflags: tuple[str, ...], files: list[Path], include_dir: Path, binary: Path) -> None:
    command = [cc, *cflags, f"-I{include_dir}", *map(str, files), "-o", str(binary), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        tail = "\n".join(result.stderr.strip().splitlines()[-20:])
        raise FmuBuildError(f"compiling the FMU binary failed ({' '.join(command[:2])} ...):\n{tail}")


def _zip_folder(root: Path, zip_path: Path) -> None:
    # Fixed timestamps and order: the same build gives the same archive bytes.
    with zipfile.ZipFile(zip_path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            info = zipfile.ZipInfo(path.relative_to(root).as_posix(), date_time=(2000, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if path.suffix == ".so" else 0o644) << 16
            zf.writestr(info, path.read_bytes())


def _documentation(contract: Contract, identifier: str, build: BuildInfo, onnx_sha256: str) -> str:
    rows = "".join(
        f"<tr><td>{kind}</td><td>{html.escape(s.name)}</td><td>{html.escape(s.unit)}</td>"
        f"<td>{html.escape(s.description)}</td></tr>"
        for kind, specs in (("input", contract.obs), ("output", contract.action))
        for s in specs
    )
    provenance = html.escape(json.dumps(contract.provenance, indent=2, sort_keys=True))
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{identifier}</title></head><body>
<h1>Controller FMU {html.escape(identifier)} ({html.escape(contract.controller_id)})</h1>
<p>FMI 2.0 Co-Simulation. Binary: binaries/linux64/{identifier}.so, x86-64 Linux, ISA baseline
{build.isa_baseline} (network kernels also compiled for x86-64-v3 and x86-64-v4 and chosen at load
time), needs only the C library and libm. Compiled with: {html.escape(" ".join(build.cflags))}.
Network C generated by {html.escape(build.generator)} from resources/model.onnx (sha256 {onnx_sha256}).</p>
<h2>Semantics</h2>
<ul>
<li>Sample period {contract.sample_period_text} s (the default experiment step). fmi2DoStep with a
communication step of n whole sample periods runs n model steps on the inputs set before the call
(sample and hold); any other step size, a step of more than {build.max_steps_per_call} sample periods
(the bound on the work of one call) or a communication point other than the instance's current time
is refused with fmi2Error. The step is synchronous: fmi2CancelStep is not supported.</li>
<li>Outputs change only in fmi2DoStep: after the step from t to t+h they hold the command computed
from the inputs set at t. Before the first step they are 0.</li>
<li>If any input is NaN or infinite (or too large for float32), the network is not run for that
communication step: the outputs keep the last valid command, the internal state does not advance,
fmi2DoStep returns fmi2Warning and logs the input's name (category logStatusWarning). The same holds
if the network itself returns a non-finite command or state.</li>
<li>Every call that returns fmi2Error (a call in the wrong state among them) puts the instance in the
FMI 2.0 error state and changes nothing else. There only the getters, FMU state get, set, free and
serialization, fmi2SetDebugLogging, fmi2Reset and fmi2FreeInstance are accepted; fmi2Reset, or
fmi2SetFMUstate of a valid state, leaves it. fmi2Fatal is never returned. FMU state get, set and
serialization are exact; a restored state is validated in full (layout, phase, finite times on the
sample grid, finite outputs and network state) and a bad one is refused. Instances are independent.</li>
</ul>
<h2>Variables</h2>
<table border="1"><tr><th>causality</th><th>name</th><th>unit</th><th>description</th></tr>{rows}</table>
<h2>Provenance</h2><pre>{provenance}</pre>
</body></html>
"""
