"""Portable controller FMUs (issue 17): a win64 DLL in the archive, run under wine, and the FMU's
sources/ compiled for aarch64 as its build description says, run under qemu.

Every platform runs the same C master (master.c, compiled for it) over the same 1,000 steps of inputs,
one of them NaN (the NaN rule), and must match the linux64 binary within 1e-5.
"""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import fmpy
import numpy as np
import onnx
import pytest
from fmpy.validation import validate_fmu

from fmu_controller.cli import build_fmu_main
from tests.fmu_controller import cross, dt_models
from tests.fmu_controller.cross import needs_aarch64, needs_mingw, needs_wine
from tests.fmu_controller.test_c_master import Unzipped, _compile_master
from tests.fmu_controller.test_fmu_semantics import input_sequence

ATOL = 1e-5
N_STEPS = 1000

# FMI 2.0 standard, sections 2.1 (common functions) and 4.2 (Co-Simulation): what a CS FMU exports.
FMI2_CS_FUNCTIONS = frozenset(
    """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
    fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
    fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
    fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
    fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
    fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus
    fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus""".split()
)
# What every Windows installation has: the kernel and the C run time (the old msvcrt or the UCRT).
SYSTEM_DLLS = {"kernel32.dll", "msvcrt.dll", "ucrtbase.dll"}


def _build(onnx_path: Path, out: Path) -> Path:
    # through the command line, as a user builds one
    assert build_fmu_main([str(onnx_path), "-o", str(out), "--platforms", "linux64,win64"]) == 0
    return out


@pytest.fixture(scope="module")
def rnn_two(rnn_onnx, tmp_path_factory) -> Path:
    if cross.MINGW_CC is None:
        pytest.skip("x86_64-w64-mingw32-gcc not installed")
    return _build(rnn_onnx, tmp_path_factory.mktemp("portable") / "rnn_controller.fmu")


@pytest.fixture(scope="module")
def dt_two(tmp_path_factory) -> Path:
    if cross.MINGW_CC is None:
        pytest.skip("x86_64-w64-mingw32-gcc not installed")
    folder = tmp_path_factory.mktemp("portable_dt")
    onnx.save(dt_models.paper_dt_model(seed=0), folder / "dt.onnx")
    return _build(folder / "dt.onnx", folder / "dt_controller.fmu")


ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"


def _shipped(name: str) -> Path:
    """A shipped FMU: it must carry the win64 binary beside linux64 (issue 17)."""
    fmu = ARTIFACTS / f"{name}_controller.fmu"
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
    assert {f"binaries/linux64/{name}_controller.so", f"binaries/win64/{name}_controller.dll"} <= names, fmu
    return fmu


@pytest.fixture(scope="module")
def shipped_dt_two() -> Path:
    return _shipped("dt")


@pytest.fixture(scope="module")
def shipped_lstm_two() -> Path:
    return _shipped("lstm")


def _inputs(model: str) -> np.ndarray:
    xs = input_sequence(N_STEPS, seed=21) if model == "rnn" else dt_models.flight_inputs(N_STEPS, seed=5)
    xs[400, 4] = np.nan  # one held step
    return xs


MODELS = ["rnn", pytest.param("dt", marks=pytest.mark.slow)]
SHIPPED = [pytest.param("shipped_dt", marks=pytest.mark.slow), pytest.param("shipped_lstm", marks=pytest.mark.slow)]


@pytest.fixture(scope="module")
def host_master(tmp_path_factory) -> Path:
    return _compile_master(tmp_path_factory.mktemp("host_master") / "master")


@pytest.fixture(scope="module")
def wine(tmp_path_factory):
    w = cross.Wine(tmp_path_factory.mktemp("wineprefix"))
    yield w
    w.close()


class Case:
    """One model's two-platform FMU, extracted, with its inputs and the linux64 binary's outputs."""

    def __init__(self, model: str, fmu: Path, folder: Path, host_master: Path):
        self.fmu = Unzipped(fmu, folder / "fmu")
        self.dll = self.fmu.root / "binaries" / "win64" / f"{self.fmu.model_identifier}.dll"
        self.folder = folder
        self.inputs = folder / "in.bin"
        self.inputs.write_bytes(_inputs(model).astype("<f8").tobytes())
        self.reference = self.run([str(host_master)], None, "linux64")

    def run(self, prefix: list[str], lib: Path | None, tag: str, runner=None) -> np.ndarray:
        """Outputs of `prefix` (the master, maybe under an emulator) on `lib`; `runner(args, cwd)` starts it."""
        runner = runner or _run
        out = self.folder / f"out_{tag}.bin"
        result = runner([*prefix, *self.fmu.args("run", lib), str(self.inputs), str(out)], cwd=self.folder)
        assert result.returncode == 0, (result.stdout, result.stderr)
        ys = np.frombuffer(out.read_bytes(), "<f8").reshape(-1, self.fmu.n_action)
        assert ys.shape == (N_STEPS, 4) and np.all(np.isfinite(ys))
        np.testing.assert_array_equal(ys[400], ys[399])  # the NaN rule held the command
        return ys


@pytest.fixture
def case(request, host_master, tmp_path) -> Case:
    model = request.param
    return Case(model, request.getfixturevalue(f"{model}_two"), tmp_path, host_master)


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=600)


def _objdump(dll: Path) -> tuple[set[str], set[str]]:
    """(imported DLLs, exported names) of a PE file."""
    text = subprocess.run([cross.MINGW_OBJDUMP, "-p", str(dll)], capture_output=True, text=True, check=True).stdout
    imports = {line.split(":", 1)[1].strip() for line in text.splitlines() if line.strip().startswith("DLL Name:")}
    table = text.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    exports = {line.split("]", 1)[1].strip() for line in table.splitlines() if "]" in line}
    return imports, exports


@needs_mingw
@pytest.mark.parametrize("case", MODELS, indirect=True)
def test_win64_dll_needs_system_dlls_only_and_exports_exactly_fmi2(case):
    imports, exports = _objdump(case.dll)
    assert imports and {name.lower() for name in imports} <= SYSTEM_DLLS, imports  # no libgcc, no winpthread
    assert exports == FMI2_CS_FUNCTIONS, exports ^ FMI2_CS_FUNCTIONS
    nm = subprocess.run(["nm", "-D", "--defined-only", str(case.fmu.lib)], capture_output=True, text=True,
                        check=True).stdout
    assert {line.split()[-1] for line in nm.splitlines() if line.split()[1] == "T"} == FMI2_CS_FUNCTIONS


@needs_mingw
def test_two_platform_fmu_validates_and_says_how_each_binary_was_built(rnn_two, rnn_fmu):
    assert validate_fmu(str(rnn_two)) == []
    with zipfile.ZipFile(rnn_two) as zf:
        assert sorted(n for n in zf.namelist() if n.startswith("binaries/")) == [
            "binaries/linux64/rnn_controller.so", "binaries/win64/rnn_controller.dll"]
        md = ET.fromstring(zf.read("modelDescription.xml"))
        bd_bytes = zf.read("sources/buildDescription.xml")
        doc = zf.read("documentation/index.html").decode()
        so = zf.read("binaries/linux64/rnn_controller.so")
    with zipfile.ZipFile(rnn_fmu) as zf:  # the linux64-only build of the same model
        assert zf.read("binaries/linux64/rnn_controller.so") == so
        assert ET.fromstring(zf.read("modelDescription.xml")).get("guid") == md.get("guid")
    build = md.find("VendorAnnotations/Tool/Build")
    assert build.get("platform") == "linux64 win64" and "linux64 and win64" in md.get("description")
    binaries = {b.get("platform"): b.attrib for b in build.findall("Binary")}
    assert binaries["win64"]["file"] == "binaries/win64/rnn_controller.dll"
    assert "mingw32" in binaries["win64"]["compiler"] and "-DFTDT_NO_CLONES" in binaries["win64"]["cflags"]
    assert "-static-libgcc" in binaries["win64"]["ldflags"] and binaries["linux64"]["cflags"] == build.get("cflags")
    assert "binaries/win64/rnn_controller.dll" in doc

    from lxml import etree

    schema = Path(fmpy.__file__).parent / "schema" / "fmi3" / "fmi3BuildDescription.xsd"
    etree.XMLSchema(etree.parse(str(schema))).assertValid(etree.fromstring(bd_bytes))
    configs = ET.fromstring(bd_bytes).findall("BuildConfiguration")
    assert [c.get("platform") for c in configs] == [None, "x86_64-linux", "x86_64-windows"]
    windows = configs[2].find("SourceFileSet")
    assert windows.get("compiler") == "x86_64-w64-mingw32-gcc"
    assert [d.get("name") for d in windows.iter("PreprocessorDefinition")] == ["FTDT_NO_CLONES"]


def test_platforms_are_checked_before_anything_is_built(rnn_onnx, tmp_path, capsys):
    for bad in ("win64", "linux64,darwin64", "linux64,linux64"):
        assert build_fmu_main([str(rnn_onnx), "-o", str(tmp_path / "x.fmu"), "--platforms", bad]) == 2
        assert "linux64 always" in capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()


@needs_wine
@pytest.mark.slow  # the first start of wine in a new prefix takes about 10 s
@pytest.mark.parametrize("case", MODELS + SHIPPED, indirect=True)
def test_win64_dll_under_wine_matches_linux64(case, wine, tmp_path):
    master = cross.win64_master(tmp_path / "master.exe")
    ys = case.run([str(master)], case.dll, "win64", runner=wine.run)
    diff = float(np.abs(ys - case.reference).max())
    print(f"win64 {case.fmu.model_identifier}: max |win64 - linux64| = {diff:.2e} over {N_STEPS} steps")
    assert diff <= ATOL


@needs_wine
@pytest.mark.slow
def test_win64_dll_passes_the_c_masters_error_checks_under_wine(rnn_two, wine, tmp_path):
    """The bound, the error state and restored-state validation hold on Windows too (master errors)."""
    fmu = Unzipped(rnn_two, tmp_path / "fmu")
    master = cross.win64_master(tmp_path / "master.exe")
    dll = fmu.root / "binaries" / "win64" / "rnn_controller.dll"
    result = wine.run([str(master), *fmu.args("errors", dll), "6000"], cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().endswith("0 failed") and result.stdout.count("ok: ") >= 30


def _compile_as_described(sources: Path, cc: str, out: Path) -> Path:
    """sources/ built by the build description's platform-neutral configuration, the recipe of
    docs/fmu_controller.md: its source files and definitions, sources/ on the include path, libm."""
    [config] = [c for c in ET.parse(sources / "buildDescription.xml").findall("BuildConfiguration")
                if c.get("platform") is None]
    files = [str(sources / f.get("name")) for f in config.iter("SourceFile")]
    defines = [f"-D{d.get('name')}" for d in config.iter("PreprocessorDefinition")]
    subprocess.run([cc, "-O3", "-shared", "-fPIC", *defines, f"-I{sources}", *files, "-o", str(out), "-lm"],
                   check=True)
    return out


@needs_aarch64
@pytest.mark.parametrize("case", MODELS, indirect=True)
def test_sources_built_for_aarch64_match_linux64_under_qemu(case, tmp_path):
    lib = _compile_as_described(case.fmu.root / "sources", cross.AARCH64_CC, tmp_path / "controller_aarch64.so")
    header = subprocess.run(["readelf", "-h", str(lib)], capture_output=True, text=True, check=True).stdout
    assert "AArch64" in header
    master = cross.aarch64_master(tmp_path / "master_aarch64")
    qemu = [cross.QEMU_AARCH64, "-L", str(cross.AARCH64_SYSROOT), str(master)]
    ys = case.run(qemu, lib, "aarch64")
    diff = float(np.abs(ys - case.reference).max())
    print(f"aarch64 {case.fmu.model_identifier}: max |aarch64 - linux64| = {diff:.2e} over {N_STEPS} steps")
    assert diff <= ATOL
