"""The report's DT attention maps: a tiny random DT flown as its FMU, its probe replaying the flights."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import onnx
import pytest

from tests.fmu_controller.dt_models import FEATURE_MEAN, FEATURE_STD
from training.attention import dt_attention_onnx
from training.dt_graph import DTGraphInputs, dt_step_onnx, random_dt_weights
from workflows.cli import main
from workflows.errors import UsageError
from workflows.report import attention_window_ends, write_report
from workflows.schema import load_workflow

WORKFLOW = """\
workflow: attention_tiny
scenarios: [nominal, damaged_wing]
controllers:
  - id: dt
    kind: fmu
    path: dt_tiny.fmu
  - id: fcs
    kind: fcs
episodes: 1
steps: 80
fault_time_s: 2.0
setpoint_time_s: 4.0
attention_onnx: dt_attention.onnx
attention_controller: dt
"""


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """A 2-layer, 16-wide DT with random weights (no torch): step model -> FMU, and its probe; flown."""
    from fmu_controller import build_fmu

    d = tmp_path_factory.mktemp("attention")
    w = random_dt_weights(d_model=16, n_layer=2, seed=0)
    inputs = DTGraphInputs(w, n_head=2, context_steps=4, obs_mean=FEATURE_MEAN, obs_std=FEATURE_STD, target_rtg=-0.2,
                           provenance={"weights": "random seed 0"})
    onnx.save(dt_step_onnx(inputs, controller_id="dt_tiny"), d / "dt_tiny.onnx")
    onnx.save(dt_attention_onnx(inputs), d / "dt_attention.onnx")
    build_fmu(d / "dt_tiny.onnx", d / "dt_tiny.fmu")
    (d / "wf.yaml").write_text(WORKFLOW)
    out = d / "out"
    assert main(["run", str(d / "wf.yaml"), "--out", str(out), "--workers", "1"]) == 0
    return d, out


def test_report_shows_attention_before_and_after_the_fault(campaign):
    import pyarrow.parquet as pq

    _, out = campaign
    md = (out / "report.md").read_text()
    section = md[md.index("## DT attention before and after the fault"):]
    assert "### damaged_wing" in section and "### nominal" not in section  # fault scenarios only
    assert "![damaged_wing: dt attention before and after the fault](attention/damaged_wing__dt.png)" in section
    assert (out / "attention" / "damaged_wing__dt.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "- before: window ends at 1.9 s" in section and "- after: window ends at 7.0 s" in section
    # the probe replays what the FMU computed, from the recorded controller inputs and commands
    errs = [float(x.split("= ")[1].split()[0]) for x in section.splitlines() if "replay |Δa| =" in x]
    assert len(errs) == 2 and max(errs) < 1e-5 and "does not replay" not in section
    page = (out / "report.html").read_text()
    assert page.count("damaged_wing: attention</h3><img") == 1 and "data:image/png;base64," in page
    # the inputs the controller read are in the trajectory, row by row with its commands
    t = pq.read_table(out / "trajectories" / "damaged_wing__dt__seed00000.parquet").to_pydict()
    assert np.allclose(t["in.h_ref_ft"], t["h_ref_ft"]) and np.isfinite(t["in.nz_g"]).all()


def test_attention_is_skipped_with_a_note(campaign):
    d, out = campaign
    wf, _, _ = load_workflow(str(d / "wf.yaml"))
    summary = json.loads((out / "summary.json").read_text())
    reqs = json.loads((out / "evidence" / "requirements_trace.json").read_text())

    def section(w) -> str:
        write_report(out, w, summary, reqs, d)
        md = (out / "report.md").read_text()
        return md[md.index("## DT attention"):]

    assert "No attention maps: the workflow sets no `attention_onnx`" in section(
        replace(wf, attention_onnx=None, attention_controller=None))
    assert "`missing.onnx` not found" in section(replace(wf, attention_onnx="missing.onnx"))
    late = section(replace(wf, fault_time_s=6.0))  # the after window would end at 11 s, the flight at 7.9 s
    assert "- after: skipped, the flight ended at 7.9 s, before the window's end at 11.0 s" in late
    assert "- before: window ends at 5.9 s" in late
    other = section(replace(wf, attention_controller="fcs"))  # the DT's probe on the FCS's flight
    assert "the probe does not replay `fcs`" in other


def test_window_ends_before_and_after_the_fault():
    t = np.arange(101) * 0.1
    assert attention_window_ends(t, 100, 2.0) == {"before": 19, "after": 70}
    crashed = attention_window_ends(t, 30, 2.0)  # commands in rows 0 .. 29: crashed at 3 s
    assert crashed["before"] == 19 and crashed["after"].startswith("the flight ended at 2.9 s")
    assert attention_window_ends(t, 100, 0.0)["before"] == "no step before the fault onset at 0 s"


@pytest.mark.parametrize("extra, needle", [
    ("attention_onnx: p.onnx\n", "attention_controller: attention_onnx needs the id"),
    ("attention_onnx: p.onnx\nattention_controller: lstm\n", "'lstm' is not among the workflow's controllers"),
    ("attention_controller: fcs\n", "has no effect without attention_onnx"),
])
def test_attention_keys_are_checked(tmp_path: Path, extra, needle):
    p = tmp_path / "wf.yaml"
    p.write_text(WORKFLOW.split("attention_onnx")[0] + extra)
    with pytest.raises(UsageError, match=needle):
        load_workflow(str(p))


def test_pipeline_attention_onnx_is_for_the_dt_only(tmp_path: Path):
    p = tmp_path / "p.yaml"
    p.write_text("workflow: m\nkind: pipeline\ndataset: {out: d}\ntrain: {out: t, model: mlp}\n"
                 "export: {controller_id: mlp, onnx: m.onnx, fmu: m.fmu, attention_onnx: a.onnx}\n")
    with pytest.raises(UsageError, match="export.attention_onnx: only a DT"):
        load_workflow(str(p))
