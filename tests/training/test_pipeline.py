"""Smoke run of the shipped tiny training pipeline: dataset -> DT -> ONNX -> FMU -> manifest."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("torch")

from workflows.cli import main  # noqa: E402


def test_tiny_pipeline_end_to_end(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "train_dt_tiny.yaml"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["dataset_steps"] == 80 and set(summary["artifacts"]) == {"dt_tiny.onnx", "dt_tiny.fmu",
                                                                              "lyapunov_tiny.onnx"}
    manifest = json.loads((tmp_path / "runs/tiny/MANIFEST.json").read_text())
    entry = manifest["artifacts"]["dt_tiny.fmu"]
    assert entry["dataset_sha256"] == summary["dataset_sha256"] and entry["workflow"] == "train_dt_tiny.yaml"
    # the FMU it built flies an episode through the workflow master
    assert main(["episode", "--controller", str(tmp_path / "runs/tiny/dt_tiny.fmu"), "--scenario", "nominal",
                 "--steps", "20", "--json"]) == 0
    ep = json.loads(capsys.readouterr().out)
    assert ep["steps"] >= 1 and ep["controller"] == "dt_tiny"
    # rerun resumes every stage (dataset complete, checkpoint at its budget) and gives the same dataset
    assert main(["run", "train_dt_tiny.yaml"]) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["dataset_sha256"] == summary["dataset_sha256"]
