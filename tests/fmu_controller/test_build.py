"""The built FMU as a file: validation, dependencies, layout, modelDescription, builder errors."""

from __future__ import annotations

import json
import subprocess
import zipfile
from xml.etree import ElementTree as ET

import fmpy
import onnx
import pytest
from fmpy.validation import validate_fmu
from onnx import helper

from fmu_controller import FmuBuildError, build_fmu
from fmu_controller.cli import build_fmu_main
from tests.fmu_controller import models


@pytest.mark.parametrize("which", ["rnn_fmu", "mlp_fmu", "rnn_init_fmu"])
def test_fmpy_validate_reports_no_problem(which, request):
    assert validate_fmu(str(request.getfixturevalue(which))) == []


def _extract_binary(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as zf:
        names = [n for n in zf.namelist() if n.startswith("binaries/")]
        assert names == ["binaries/linux64/rnn_controller.so"]
        zf.extract(names[0], tmp_path)
    return tmp_path / names[0]


def test_binary_depends_on_libc_and_libm_only(rnn_fmu, tmp_path):
    so = _extract_binary(rnn_fmu, tmp_path)
    ldd = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True).stdout
    assert "python" not in ldd.lower() and "onnxruntime" not in ldd.lower()
    needed = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    libs = {line.split("[")[1].rstrip("]") for line in needed.splitlines() if "(NEEDED)" in line}
    # the C library, libm and the C library's dynamic loader (thread-local storage) only
    assert libs <= {"libc.so.6", "libm.so.6", "ld-linux-x86-64.so.2"} and {"libc.so.6", "libm.so.6"} <= libs


def test_binary_exports_only_fmi_functions(rnn_fmu, tmp_path):
    so = _extract_binary(rnn_fmu, tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.split()[1] in "TtDdRrBb"}
    assert exported and all(name.startswith("fmi2") for name in exported), exported
    assert {"fmi2Instantiate", "fmi2DoStep", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"} <= exported


def test_fmu_layout_and_model_description(rnn_fmu, rnn_onnx):
    with zipfile.ZipFile(rnn_fmu) as zf:
        names = set(zf.namelist())
        assert {
            "modelDescription.xml",
            "resources/model.onnx",
            "sources/buildDescription.xml",
            "sources/ftdt_fmi2.c",
            "sources/ftdt_net.c",
            "sources/ftdt_net_build.c",
            "sources/ftdt_model_config.h",
            "sources/fmi2Functions.h",
            "documentation/index.html",
        } <= names
        assert zf.read("resources/model.onnx") == rnn_onnx.read_bytes()
        root = ET.fromstring(zf.read("modelDescription.xml"))
        build = ET.fromstring(zf.read("sources/buildDescription.xml"))
    cs = root.find("CoSimulation")
    assert cs.get("canGetAndSetFMUstate") == "true" and cs.get("canSerializeFMUstate") == "true"
    assert root.find("DefaultExperiment").get("stepSize") == "0.1"
    assert root.find("VendorAnnotations/Tool/Build").get("isaBaseline") == "x86-64-v2"
    assert "x86-64-v2" in root.get("description")
    variables = root.findall("ModelVariables/ScalarVariable")
    assert [v.get("causality") for v in variables] == ["input"] * 19 + ["output"] * 4
    assert variables[1].get("name") == "in_1" and variables[1].find("Real").get("unit") == "rad"
    assert variables[1].get("description") == "test input 1"
    assert all(v.find("Real").get("start") == "0.0" for v in variables)
    assert variables[19].get("name") == "aileron_cmd_norm" and variables[19].get("valueReference") == "19"
    units = {u.get("name"): u.find("BaseUnit") for u in root.findall("UnitDefinitions/Unit")}
    assert units["ft"].get("factor") == "0.3048" and units["rad/s"].get("s") == "-1"
    assert [f.get("name") for f in build.iter("SourceFile")] == ["ftdt_fmi2.c", "ftdt_net_build.c"]
    md = fmpy.read_model_description(str(rnn_fmu))
    assert len(md.outputs) == 4 and all(u.dependencies == [] for u in md.outputs)


def test_sources_rebuild_the_binary(rnn_fmu, tmp_path):
    """sources/ is complete: the listed files compile to a working binary with the FMU's own headers."""
    with zipfile.ZipFile(rnn_fmu) as zf:
        zf.extractall(tmp_path)
    src = tmp_path / "sources"
    files = [str(src / f.get("name")) for f in ET.parse(src / "buildDescription.xml").iter("SourceFile")]
    so = tmp_path / "rebuilt.so"
    subprocess.run(["gcc", "-O1", "-shared", "-fPIC", f"-I{src}", *files, "-o", str(so), "-lm"], check=True)
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    assert "fmi2DoStep" in out


def test_same_model_same_guid(rnn_onnx, tmp_path):
    a = build_fmu(rnn_onnx, tmp_path / "a" / "rnn_controller.fmu")
    b = build_fmu(rnn_onnx, tmp_path / "b" / "rnn_controller.fmu")
    assert a.guid == b.guid
    assert fmpy.read_model_description(str(a.fmu_path)).guid == a.guid


def test_cli_builds_and_prints_json(rnn_onnx, tmp_path, capsys):
    out = tmp_path / "cli.fmu"
    assert build_fmu_main([str(rnn_onnx), "-o", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["fmu"] == str(out) and info["model_identifier"] == "cli" and info["state_size"] == 16
    assert validate_fmu(str(out)) == []


def test_generator_failure_is_reported(tmp_path):
    model = models.mlp_model()
    for node in model.graph.node:
        if node.op_type == "Identity":  # state -> state_out through an operator no generator knows
            node.op_type, node.domain = "Frobnicate", "com.example"
    model.opset_import.append(helper.make_opsetid("com.example", 1))
    path = tmp_path / "frob.onnx"
    onnx.save(model, path)
    with pytest.raises(FmuBuildError, match="could not translate the model to C") as info:
        build_fmu(path, tmp_path / "frob.fmu")
    assert "Frobnicate" in str(info.value)
    assert not (tmp_path / "frob.fmu").exists()


def test_bad_output_name_and_identifier(rnn_onnx, tmp_path):
    with pytest.raises(FmuBuildError, match="must end in .fmu"):
        build_fmu(rnn_onnx, tmp_path / "x.zip")
    with pytest.raises(FmuBuildError, match="not a C identifier"):
        build_fmu(rnn_onnx, tmp_path / "x.fmu", model_identifier="bad-name")
