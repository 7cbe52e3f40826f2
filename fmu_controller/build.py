"""Build an FMI 2.0 Co-Simulation FMU from an ONNX step model.

    read_contract -> emx-onnx-cgen (network C) + c/ftdt_fmi2.c (FMI wrapper) -> gcc -> zip

The FMU holds:
    modelDescription.xml           generated from the ONNX metadata (model_description.py)
    binaries/linux64/<id>.so       needs only libc, libm (and the C library's loader, for thread-local storage)
    binaries/win64/<id>.dll        with --platforms linux64,win64: the same sources cross-compiled with
                                   mingw-w64, needs only KERNEL32.dll and msvcrt.dll
    resources/model.onnx           the step model the binary was generated from
    sources/                       all C sources, FMI headers and buildDescription.xml, to rebuild elsewhere
    documentation/index.html       semantics, ISA baseline, provenance
Everything is built in a temporary folder; nothing needs the network. A linux64-only build (the
default) is byte for byte what it was before other platforms existed.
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
from fmu_controller.model_description import BinaryInfo, BuildInfo, build_description_xml, model_description_xml

BUILDER_VERSION = "1"
NET_FUNCTION = "ftdt_net"
WRAPPER_SOURCE = "ftdt_fmi2.c"
NET_UNIT_SOURCE = "ftdt_net_build.c"  # includes NET_SOURCE; the compiled unit of the network
NET_SOURCE = "ftdt_net.c"
CONFIG_HEADER = "ftdt_model_config.h"
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
PLATFORM_DIR = "linux64"
"""The platform every FMU has: the reference the other platforms' binaries are tested against."""
WIN64_CC = "x86_64-w64-mingw32-gcc"
# Static libgcc (and libwinpthread, where the toolchain uses it): the DLL needs system DLLs only. No
# automatic export: the FMI header's __declspec(dllexport) marks exactly the fmi2 functions. No time
# stamp and a fixed image base (relocated at load time anyway): the same build gives the same bytes.
WIN64_LDFLAGS = ("-static", "-static-libgcc",
                 "-Wl,--exclude-all-symbols,--no-insert-timestamp,--disable-auto-image-base")

ISA_BASELINE = "x86-64-v2"
"""Oldest x86-64 micro-architecture level the shipped binary runs on (SSE4.2, POPCNT; 2009 and later)."""

# Reassociation lets gcc vectorize the reductions of matrix products. Not -ffast-math: its
# finite-math assumption would break the -inf masks of attention and the NaN guards of the wrapper.
REASSOCIATION_FLAGS = ("-fassociative-math", "-fno-signed-zeros", "-fno-trapping-math", "-fno-math-errno")


@dataclass(frozen=True)
class Platform:
    """One FMI 2.0 platform the builder compiles for."""

    name: str
    """FMI 2.0 platform folder under binaries/."""
    fmi3_platform: str
    """The same platform as an FMI 3.0 platform tuple (sources/buildDescription.xml)."""
    suffix: str
    """Shared-library file suffix."""
    defines: tuple[str, ...]
    """Preprocessor definitions this platform's compile needs."""
    ldflags: tuple[str, ...]
    """Link flags after the sources."""
    kernels: str
    """How the network's kernels are chosen, as the modelDescription says it."""
    needs: str
    """The shared libraries the binary needs at run time."""


PLATFORMS = {
    "linux64": Platform("linux64", "x86_64-linux", ".so", (), (),
                        "network kernels also for x86-64-v3/v4, chosen at load time",
                        "libc.so.6, libm.so.6, ld-linux-x86-64.so.2"),
    # GCC's target_clones needs ifunc, which PE/COFF does not have: the baseline kernels only.
    "win64": Platform("win64", "x86_64-windows", ".dll", ("FTDT_NO_CLONES",), WIN64_LDFLAGS,
                      "baseline kernels only, Windows has no ifunc", "KERNEL32.dll, msvcrt.dll"),
}
"""Every platform the builder makes, in archive order."""
DEFAULT_PLATFORMS = (PLATFORM_DIR,)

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
    platforms: tuple[str, ...] = DEFAULT_PLATFORMS
    """FMI 2.0 platforms to compile for (PLATFORMS), linux64 among them; kept in archive order."""
    win64_cc: str = WIN64_CC
    """C compiler for win64 (the mingw-w64 cross compiler)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.max_steps_per_call, int) and 1 <= self.max_steps_per_call <= MAX_STEPS_PER_CALL_LIMIT):
            raise FmuBuildError(f"max_steps_per_call = {self.max_steps_per_call!r} must be a whole number in "
                                f"1..{MAX_STEPS_PER_CALL_LIMIT}")
        asked = (self.platforms,) if isinstance(self.platforms, str) else tuple(self.platforms)
        unknown = [p for p in asked if p not in PLATFORMS]
        if unknown or len(set(asked)) != len(asked) or PLATFORM_DIR not in asked:
            raise FmuBuildError(f"platforms {','.join(asked)!r}: give each of {', '.join(PLATFORMS)} at most once, "
                                f"{PLATFORM_DIR} always, e.g. --platforms linux64,win64")
        object.__setattr__(self, "platforms", tuple(p for p in PLATFORMS if p in asked))

    def compiler(self, platform: str) -> str:
        """C compiler command of one platform."""
        return self.win64_cc if platform == "win64" else self.cc

    def cflags(self, platform: str = PLATFORM_DIR) -> tuple[str, ...]:
        """Compiler flags of one platform's binary; linux64's are part of the GUID."""
        if platform == PLATFORM_DIR:
            flags = [self.opt_level, "-std=c99", "-fPIC", "-shared", f"-march={self.isa_baseline}", "-mtune=generic"]
            flags += ["-fvisibility=hidden"]
        else:  # PE/COFF: code is relocatable without -fPIC, and exports are chosen by dllexport, not visibility
            flags = [self.opt_level, "-std=c99", "-shared", f"-march={self.isa_baseline}", "-mtune=generic"]
        flags += ["-Wall", "-Wno-unused-function", "-Wno-unused-variable"]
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
    check_toolchains(options)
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

        t0 = time.perf_counter()
        binaries = []
        for name in options.platforms:
            target = PLATFORMS[name]
            binary = root / "binaries" / name / f"{identifier}{target.suffix}"
            binary.parent.mkdir(parents=True)
            flags = (*options.cflags(name), *(f"-D{d}" for d in target.defines))
            _compile(options.compiler(name), flags, [sources / f for f in source_files], sources, binary,
                     target.ldflags)
            binaries.append(_binary_info(options, target, binary.relative_to(root).as_posix()))
        compile_s = time.perf_counter() - t0
        # A linux64-only FMU records its binary as it always did, in Build's own attributes.
        recorded = tuple(binaries) if len(binaries) > 1 else ()
        (sources / "buildDescription.xml").write_bytes(
            build_description_xml(identifier, source_files, binaries=recorded))

        (root / "resources").mkdir()
        (root / "resources" / "model.onnx").write_bytes(onnx_bytes)
        build = BuildInfo(
            isa_baseline=options.isa_baseline, cflags=cflags, generator=gen, builder_version=BUILDER_VERSION,
            max_steps_per_call=options.max_steps_per_call, binaries=recorded,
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


def check_toolchains(options: BuildOptions) -> None:
    """Raise FmuBuildError unless this host can build every platform of `options`."""
    if platform.system() != "Linux" or platform.machine() not in {"x86_64", "AMD64"}:
        raise FmuBuildError(
            f"the builder runs on x86-64 Linux only (this is {platform.system()} {platform.machine()}); "
            "rebuild from the FMU's sources/ with the platform's own compiler"
        )
    if shutil.which(options.cc) is None:
        raise FmuBuildError(f"C compiler {options.cc!r} not found; install gcc or pass BuildOptions(cc=...)")
    if "win64" in options.platforms and shutil.which(options.win64_cc) is None:
        raise FmuBuildError(f"win64 needs the mingw-w64 cross compiler {options.win64_cc!r}, not found; on Debian: "
                            "apt-get install gcc-mingw-w64-x86-64 (or pass BuildOptions(win64_cc=...))")


def fmu_platforms(fmu_path: str | os.PathLike) -> tuple[str, ...]:
    """The platforms whose binaries an FMU holds (its binaries/ folders), in archive order."""
    with zipfile.ZipFile(fmu_path) as zf:
        found = {name.split("/")[1] for name in zf.namelist() if name.startswith("binaries/") and name.count("/") >= 2}
    known = [p for p in PLATFORMS if p in found]
    return (*known, *sorted(found - set(known)))


def _binary_info(options: BuildOptions, target: Platform, path: str) -> BinaryInfo:
    cc = options.compiler(target.name)
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.partition("\n")[0].strip()
    return BinaryInfo(platform=target.name, fmi3_platform=target.fmi3_platform, path=path, compiler=cc,
                      compiler_version=version, cflags=options.cflags(target.name), defines=target.defines,
                      ldflags=target.ldflags, kernels=target.kernels, needs=target.needs)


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


def _compile(cc: str, cflags: tuple[str, ...], files: list[Path], include_dir: Path, binary: Path,
             ldflags: tuple[str, ...] = ()) -> None:
    command = [cc, *cflags, f"-I{include_dir}", *map(str, files), "-o", str(binary), *ldflags, "-lm"]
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
            info.external_attr = (0o755 if path.suffix in {".so", ".dll"} else 0o644) << 16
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
{_other_binaries(build)}<h2>Semantics</h2>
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


def _other_binaries(build: BuildInfo) -> str:
    """One paragraph per binary besides linux64's (none for a linux64-only FMU: its page is unchanged)."""
    return "".join(
        f"<p>Binary: {html.escape(b.path)}, built from the same sources/ with {html.escape(b.compiler_version)}, "
        f"ISA baseline {build.isa_baseline}, {html.escape(b.kernels)}; needs only {html.escape(b.needs)}. "
        f"Compiled with: {html.escape(' '.join((*b.cflags, *(f'-D{d}' for d in b.defines), *b.ldflags)))}."
        "</p>\n"
        for b in build.binaries if b.platform != PLATFORM_DIR
    )
