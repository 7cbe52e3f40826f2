"""workflows rebuild-fmus: a shipped FMU rebuilt around the network it carries, recorded in the manifest."""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

import pytest

from fmu_controller import BuildOptions, build_fmu
from fmu_controller.build import fmu_platforms
from tests.fmu_controller import models
from tests.fmu_controller.cross import needs_mingw
from workflows.cli import main
from workflows.errors import UsageError
from workflows.rebuild import rebuild_fmus


def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture
def shipped(tmp_path) -> Path:
    art = tmp_path / "artifacts"
    art.mkdir()
    onnx = models.save(models.recurrent_model(), tmp_path / "x_controller.onnx")
    fmu = art / "x_controller.fmu"
    build_fmu(onnx, fmu, options=BuildOptions(max_steps_per_call=40))  # an FMU of an older build
    (art / "MANIFEST.json").write_text(json.dumps({"artifacts": {
        "x_controller.fmu": {"path": "artifacts/x_controller.fmu", "sha256": _sha(fmu), "workflow": "train_x.yaml"},
        "x_controller.onnx": {"path": "runs/x_controller.onnx", "sha256": _sha(onnx), "workflow": "train_x.yaml"},
    }}))
    return tmp_path


def _limit(fmu: Path) -> str:
    with zipfile.ZipFile(fmu) as zf:
        return zf.read("modelDescription.xml").decode().split('maxModelStepsPerDoStep="')[1].split('"')[0]


def test_rebuild_keeps_the_network_and_records_the_rebuild(shipped):
    fmu, mpath = shipped / "artifacts" / "x_controller.fmu", shipped / "artifacts" / "MANIFEST.json"
    before = _sha(fmu)
    with zipfile.ZipFile(fmu) as zf:
        network = zf.read("resources/model.onnx")
    [rec] = rebuild_fmus(mpath, base=shipped)
    assert _limit(fmu) == "6000" and _sha(fmu) != before
    with zipfile.ZipFile(fmu) as zf:
        assert zf.read("resources/model.onnx") == network
    entry = json.loads(mpath.read_text())["artifacts"]["x_controller.fmu"]
    assert entry["sha256"] == _sha(fmu) == rec["sha256"] and entry["workflow"] == "train_x.yaml"
    assert entry["fmu_rebuilds"][0]["previous_sha256"] == before
    assert entry["fmu_rebuilds"][0]["network_sha256"] == hashlib.sha256(network).hexdigest()
    rebuild_fmus(mpath, ["x_controller.fmu"], base=shipped)  # the same build again: the same bytes
    entry = json.loads(mpath.read_text())["artifacts"]["x_controller.fmu"]
    assert entry["sha256"] == rec["sha256"] and len(entry["fmu_rebuilds"]) == 2


def test_rebuild_refuses_an_fmu_whose_network_is_not_the_manifests(shipped, monkeypatch, capsys):
    mpath = shipped / "artifacts" / "MANIFEST.json"
    m = json.loads(mpath.read_text())
    m["artifacts"]["x_controller.onnx"]["sha256"] = "0" * 64
    mpath.write_text(json.dumps(m))
    before = mpath.read_bytes()
    with pytest.raises(UsageError, match="is not x_controller.onnx of the manifest"):
        rebuild_fmus(mpath, base=shipped)
    assert mpath.read_bytes() == before  # nothing written
    monkeypatch.chdir(shipped)
    assert main(["rebuild-fmus", "--manifest", str(mpath), "nope.fmu"]) == 2
    assert "no FMU entry named nope.fmu" in capsys.readouterr().err


@needs_mingw
def test_rebuild_adds_platforms_and_then_keeps_them(shipped):
    """--platforms linux64,win64 adds the DLL; a later plain rebuild keeps both platforms (issue 17)."""
    fmu, mpath = shipped / "artifacts" / "x_controller.fmu", shipped / "artifacts" / "MANIFEST.json"
    [rec] = rebuild_fmus(mpath, base=shipped, platforms=("linux64", "win64"))
    assert fmu_platforms(fmu) == ("linux64", "win64") and rec["platforms"] == ["linux64", "win64"]
    assert "--platforms linux64,win64" in rec["command"]
    [again] = rebuild_fmus(mpath, base=shipped)
    assert fmu_platforms(fmu) == ("linux64", "win64") and again["sha256"] == rec["sha256"]  # the same bytes
    assert "--platforms" not in again["command"]


def test_rebuild_refuses_unknown_platforms_before_touching_anything(shipped, monkeypatch, capsys):
    fmu, mpath = shipped / "artifacts" / "x_controller.fmu", shipped / "artifacts" / "MANIFEST.json"
    before = fmu.read_bytes(), mpath.read_bytes()
    monkeypatch.chdir(shipped)
    assert main(["rebuild-fmus", "--manifest", str(mpath), "--platforms", "linux64,darwin64"]) == 2
    assert "linux64 always" in capsys.readouterr().err
    assert (fmu.read_bytes(), mpath.read_bytes()) == before
