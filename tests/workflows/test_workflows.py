"""workflows CLI: schema errors, smoke run of the shipped workflow, determinism, resume."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from workflows.cli import main
from workflows.errors import UsageError
from workflows.schema import SCHEMA_FILE, json_schema, load_workflow

GOOD = """\
workflow: tiny
scenarios: [nominal, damaged_wing]
controllers:
  - id: fcs
    kind: fcs
episodes: 1
steps: 60
requirements:
  - id: R1
    text: no crash
    metric: crash_rate
    scenario: nominal
    controller: fcs
    max: 0.0
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "wf.yaml"
    p.write_text(text)
    return p


def test_valid_workflow_loads(tmp_path):
    wf, path, sha = load_workflow(str(_write(tmp_path, GOOD)))
    assert wf.scenarios == ["nominal", "damaged_wing"] and wf.controllers[0].kind == "fcs" and len(sha) == 64


@pytest.mark.parametrize(
    "text, needle",
    [
        (GOOD.replace("episodes: 1", "episodes: 1\nbogus: 3"), ":7: bogus: unknown key"),
        (GOOD.replace("steps: 60", "steps: sixty"), "steps: expected int"),
        (GOOD.replace("[nominal, damaged_wing]", "[nominal, wing_gone]"), "unknown scenario 'wing_gone'"),
        (GOOD.replace("kind: fcs", "kind: pid"), "controllers[0].kind"),
        (GOOD.replace("    kind: fcs\n", "    kind: fcs\n    gains: 3\n"), "controllers[0].gains: unknown key"),
        ("workflow: [unclosed\n", "malformed YAML"),
        (GOOD.replace("workflow: tiny\n", ""), "missing required key(s) workflow"),
        (GOOD.replace("metric: crash_rate", "metric: happiness"), "requirements[0] (R1).metric"),
    ],
)
def test_bad_workflow_is_refused_with_location(tmp_path, capsys, text, needle):
    p = _write(tmp_path, text)
    with pytest.raises(UsageError) as e:
        load_workflow(str(p))
    assert needle in str(e.value) and str(p) in str(e.value)
    assert main(["validate", str(p)]) == 2
    assert needle in capsys.readouterr().err


def test_run_refuses_bad_input_and_writes_nothing(tmp_path):
    p = _write(tmp_path, GOOD.replace("kind: fcs", "kind: fmu\n    path: missing.fmu"))
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out)]) == 2
    assert not out.exists()


def test_corrupt_fmu_is_refused(tmp_path):
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    p = _write(tmp_path, GOOD.replace("kind: fcs", f"kind: fmu\n    path: {bad}"))
    assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 2


def test_published_json_schema_is_current():
    assert json.loads(SCHEMA_FILE.read_text()) == json_schema()


def test_smoke_run_deterministic_and_resumes(tmp_path):
    p = _write(tmp_path, GOOD)
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["run", str(p), "--out", str(a), "--workers", "2"]) == 0
    assert main(["run", str(p), "--out", str(b), "--workers", "1"]) == 0
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa == sb
    assert set(sa["scenarios"]) == {"nominal", "damaged_wing"}
    cell = sa["scenarios"]["nominal"]["fcs"]
    assert cell["episodes"] == 1 and cell["crash_rate"] == 0.0 and -60 <= cell["return_mean"] <= 0
    for f in ("report.md", "report.html", "evidence/requirements_trace.json", "evidence/configuration_index.json"):
        assert (a / f).is_file(), f
    assert sa["requirements"] == {"R1": "pass"}
    # resume: drop one finished episode; the rerun recomputes only it and gives the same summary
    victim = a / "episodes" / "damaged_wing__fcs__seed00000.json"
    keep = a / "episodes" / "nominal__fcs__seed00000.json"
    mtime = keep.stat().st_mtime_ns
    victim.unlink()
    assert main(["run", str(p), "--out", str(a)]) == 0
    assert victim.is_file() and keep.stat().st_mtime_ns == mtime
    assert json.loads((a / "summary.json").read_text()) == sa
    # a different configuration into the same folder is refused
    assert main(["run", str(p), "--out", str(a), "--episodes", "2"]) == 2


def test_episode_json_is_one_object():
    r = subprocess.run([sys.executable, "-m", "workflows.cli", "episode", "--controller", "fcs", "--scenario",
                        "jammed_rudder", "--seed", "2", "--steps", "80", "--json"],
                       capture_output=True, text=True, check=True)
    d = json.loads(r.stdout)
    for k in ("scenario", "controller", "seed", "return", "crashed", "crash_reason", "steps", "rms_h_ft",
              "rms_psi_deg", "rms_vt_fps"):
        assert k in d
    assert d["scenario"] == "jammed_rudder" and d["steps"] == 80 and not d["crashed"]


def test_trim_json_and_errors(capsys):
    assert main(["trim", "--altitude-ft", "12000", "--airspeed-fps", "300", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["residuals"]) == {"udot_ft_s2", "vdot_ft_s2", "wdot_ft_s2", "pdot_deg_s2", "qdot_deg_s2",
                                   "rdot_deg_s2"}
    assert abs(d["residuals"]["qdot_deg_s2"]) < 0.5 and len(d["linearization"]["A"]) == 10
    assert main(["trim", "--altitude-ft", "4000", "--airspeed-fps", "360", "--scenario", "saturated_elevator"]) == 2
    assert "elevator" in capsys.readouterr().err
    assert main(["trim", "--altitude-ft", "30000", "--airspeed-fps", "300"]) == 2
    assert "altitude" in capsys.readouterr().err
    assert main(["episode", "--controller", "autopilot9000", "--scenario", "nominal"]) == 2
    assert "unknown controller" in capsys.readouterr().err
