"""Explicit test cases and sweeps in workflow files (issue 13): what they fly, how they are reported,
and the bad input they refuse with file:line:key (exit 2, nothing written)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from plant.episode import overshoot, settling_time_s
from workflows.cases import case_spec, expand
from workflows.cli import main
from workflows.schema import json_schema, load_workflow

CASES = """\
workflow: cases
steps: 300
controllers:
  - id: fcs
    kind: fcs
cases:
  - id: climb_then_turn
    initial: {h_ft: 12000, vt_fps: 300, psi_deg: 170}
    setpoints:
      - {time_s: 5, h_ft: 500, relative: true}
      - {time_s: 12, psi_deg: -150}
    faults:
      - {fault: thrust_loss, onset_s: 3, clear_s: 12, ramp_s: 4, severity: 0.8}
      - {fault: floating_rudder, onset_s: 14, clear_s: 26, intermittent: {period_s: 4, on_s: 1}}
    gusts: false
    sensor_noise: false
    seed: 3
sweep:
  - id: weak
    h_ft: [6000, 20000]
    vt_fps: [280, 355]
    case:
      faults: [{fault: thrust_loss, onset_s: 0}]
requirements:
  - {id: R-SWEEP, text: no crash over the sweep, metric: crash_rate, scenario: weak, controller: fcs, max: 0}
  - {id: R-CASE, text: heading after the turn, metric: rms_psi_deg, scenario: climb_then_turn, controller: fcs,
     max: 30, window: {event: setpoint, start_s: 7}}
  - {id: R-NOTRIM, text: a point without trim, metric: crash_rate, scenario: weak-h20000-v355, controller: fcs,
     max: 0}
  - {id: R-SETTLE, text: altitude settles, metric: settling_time_h_s, band: 50, scenario: climb_then_turn,
     controller: fcs, max: 60, window: {event: setpoint, start_s: 0}}
  - {id: R-OVERSHOOT, text: altitude overshoot, metric: overshoot_h_ft, scenario: climb_then_turn, controller: fcs,
     max: 1000, window: {event: setpoint, start_s: 0, end_s: 7}}
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "cases.yaml"
    p.write_text(text)
    return p


def test_sweep_expands_to_a_named_grid_and_cases_become_event_schedules(tmp_path):
    wf = load_workflow(str(_write(tmp_path, CASES)))[0]
    cases = expand(wf)
    assert [c.case.id for c in cases] == ["climb_then_turn", "weak-h6000-v280", "weak-h6000-v355",
                                          "weak-h20000-v280", "weak-h20000-v355"]
    assert cases[3].case.initial.h_ft == 20000 and cases[3].case.initial.vt_fps == 280 and cases[3].sweep == "weak"
    spec = case_spec(cases[0].case, 300)
    assert (spec.h_ft, spec.vt_fps, spec.psi_rad) == (12000.0, 300.0, pytest.approx(math.radians(170)))
    kinds = [(e.time_s, e.kind) for e in spec.events]
    assert kinds == [(5, "setpoint"), (12, "setpoint"), (3, "fault_on"), (12, "fault_off"), (14, "fault_on"),
                     (15, "fault_off"), (18, "fault_on"), (19, "fault_off"), (22, "fault_on"), (23, "fault_off")]
    assert spec.events[0].h_ft == 12500.0 and not spec.events[0].relative  # relative, made absolute
    assert spec.events[1].psi_rad == pytest.approx(math.radians(-150))
    assert spec.events[2].ramp_s == 4 and spec.events[2].severity == 0.8


def test_cases_fly_their_schedules_and_a_point_without_trim_is_reported_not_crashed(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(_write(tmp_path, CASES)), "--out", str(out), "--workers", "1"]) == 3  # R-NOTRIM fails
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenarios"] == {} and set(summary["sweeps"]) == {"weak"}
    no_trim = summary["cases"]["weak-h20000-v355"]["fcs"]
    assert no_trim["episodes"] == 0 and "thrust_loss" in no_trim["no_trim"] and "no trim" in no_trim["no_trim"]
    sweep = summary["sweeps"]["weak"]["fcs"]
    assert sweep["points"] == 4 and "weak-h20000-v355" in sweep["no_trim"] and sweep["episodes"] == 4 - len(
        sweep["no_trim"]) and sweep["crash_rate"] == 0.0
    assert summary["requirements"] == {"R-SWEEP": "pass", "R-CASE": "pass", "R-NOTRIM": "fail", "R-SETTLE": "pass",
                                       "R-OVERSHOOT": "pass"}
    ep = json.loads((out / "episodes" / "weak-h20000-v355__fcs__seed00000.json").read_text())
    assert ep["status"] == "no_trim" and not ep["crashed"]

    t = pq.read_table(out / "trajectories" / "climb_then_turn__fcs__seed00003.parquet").to_pydict()
    time, h_ref, psi_ref = (np.array(t[k]) for k in ("time_s", "h_ref_ft", "psi_ref_rad"))
    assert h_ref[time < 4.95].max() == 12000.0 and np.all(h_ref[time > 5.05] == 12500.0)  # relative climb
    assert psi_ref[time > 12.05][0] == pytest.approx(math.radians(-150))
    trace = {r["id"]: r for r in json.loads((out / "evidence" / "requirements_trace.json").read_text())}
    after = time >= 5.0 - 1e-9  # the step metrics from the first set-point change, read from the trajectory
    err = h_ref[after] - np.array(t["h_ft"])[after]
    assert trace["R-SETTLE"]["value"] == pytest.approx(settling_time_s(time[after], err, 50.0))
    first7 = (time >= 5.0 - 1e-9) & (time <= 12.0 + 1e-9)
    assert trace["R-OVERSHOOT"]["value"] == pytest.approx(overshoot(h_ref[first7] - np.array(t["h_ft"])[first7]))
    on = np.array(t["fault_active"])
    expect = ((time >= 2.95) & (time < 11.95)) | np.any([(time >= a - 0.05) & (time < a + 0.95)
                                                        for a in (14, 18, 22)], axis=0)
    np.testing.assert_array_equal(on.astype(bool), expect)  # onset, clear and the intermittent pulses

    report = (out / "report.md").read_text()
    assert "## Test cases" in report and "floating_rudder 14-26 s (on 1 s every 4 s)" in report
    assert "| weak-h20000-v355 |" in report and "no trim" in report and "| R-CASE |" in report
    assert "weak-h20000-v355" in capsys.readouterr().out


def test_same_cases_same_summary_rerun_resumes(tmp_path):
    text = CASES.replace("steps: 300", "steps: 150").replace("start_s: 7", "start_s: 0")
    a, b = tmp_path / "a", tmp_path / "b"
    p = _write(tmp_path, text)
    main(["run", str(p), "--out", str(a), "--workers", "1", "--no-gate"])
    main(["run", str(p), "--out", str(b), "--workers", "2", "--no-gate"])
    assert (a / "summary.json").read_bytes() == (b / "summary.json").read_bytes()
    before = (a / "episodes" / "climb_then_turn__fcs__seed00003.json").stat().st_mtime_ns
    main(["run", str(p), "--out", str(a), "--workers", "1", "--no-gate"])
    assert (a / "episodes" / "climb_then_turn__fcs__seed00003.json").stat().st_mtime_ns == before


def test_a_relative_turn_across_south_is_wrapped_like_the_seeded_headings(tmp_path):
    text = CASES.replace("{time_s: 12, psi_deg: -150}", "{time_s: 12, psi_deg: 60, relative: true}")
    spec = case_spec(expand(load_workflow(str(_write(tmp_path, text)))[0])[0].case, 300)
    assert spec.events[1].psi_rad == pytest.approx(math.radians(230 - 360))  # 170 + 60 deg


def test_severity_sweep_gives_every_fault_the_swept_severity(tmp_path):
    text = CASES.replace("    h_ft: [6000, 20000]\n    vt_fps: [280, 355]\n", "    severity: [0.25, 1]\n") \
        .replace("      faults: [{fault: thrust_loss, onset_s: 0}]",
                 "      initial: {h_ft: 9000, vt_fps: 300}\n      faults: [{fault: thrust_loss, onset_s: 2}]") \
        .replace("scenario: weak-h20000-v355", "scenario: weak-s0.25")
    cases = expand(load_workflow(str(_write(tmp_path, text)))[0])
    assert [(c.case.id, c.case.faults[0].severity) for c in cases[1:]] == [("weak-s0.25", 0.25), ("weak-s1", 1.0)]


BAD = [
    (("{time_s: 12, psi_deg: -150}", "{time_s: 5, psi_deg: -150}"), 11, "cases[0].setpoints[1].time_s: overlapping "
     "schedules"),
    (("onset_s: 14, clear_s: 26", "onset_s: 10, clear_s: 26"), 14, "cases[0].faults[1].onset_s: overlapping schedules: "
     "faults[0] (thrust_loss) clears at 12 s"),
    (("onset_s: 3, clear_s: 12, ramp_s: 4", "onset_s: 3, ramp_s: 4"), 14, "overlapping schedules: faults[0] "
     "(thrust_loss) never clears"),
    (("    h_ft: [6000, 20000]\n    vt_fps: [280, 355]\n", ""), 19, "sweep[0]: empty sweep 'weak'"),
    (("    h_ft: [6000, 20000]\n    vt_fps: [280, 355]\n", "    h_ft: []\n"), 19, "sweep[0]: empty sweep"),
    (("h_ft: 12000, vt_fps: 300", "h_ft: 30000, vt_fps: 300"), 8, "cases[0].initial.h_ft: 30000.0 ft is outside "
     "the envelope"),
    (("vt_fps: [280, 355]", "vt_fps: [280, 400]"), 21, "sweep[0].vt_fps[1]: 400.0 ft/s is outside the envelope"),
    (("{time_s: 5, h_ft: 500, relative: true}", "{time_s: 5, h_ft: 15000, relative: true}"), 10,
     "cases[0].setpoints[0].h_ft: 27000.0 ft (after this relative change) is outside the envelope"),
    (("ramp_s: 4, severity: 0.8", "ramp_s: 4, severity: 1.8"), 13,
     "cases[0].faults[0].severity: 1.8 is outside [0, 1]"),
    (("{fault: thrust_loss, onset_s: 0}", "{fault: thrust_gone, onset_s: 0}"), 23,
     "sweep[0].case.faults[0].fault: unknown fault 'thrust_gone'"),
    (("intermittent: {period_s: 4, on_s: 1}", "intermittent: {period_s: 4, on_s: 5}"), 14,
     "cases[0].faults[1].intermittent: needs 0 < on_s"),
    (("  - id: climb_then_turn\n", "  - id: weak\n"), 19, "sweep[0]: the name 'weak' is taken by cases[0]"),
    (("  - id: climb_then_turn\n", "  - id: nominal\n"), 7, "the name 'nominal' is taken by scenarios"),
    (("    seed: 3\n", "    seed: 3\n    speed: 4\n"), 18, "cases[0].speed: unknown key"),
    (("start_s: 7}", "start_s: 7, end_s: 1}"), 27, "requirements[1] (R-CASE).window.end_s"),
    (("scenario: weak, controller", "scenario: strong, controller"), 25,
     "requirements[0] (R-SWEEP).scenario: 'strong'"),
    (("{fault: thrust_loss, onset_s: 0}", "{fault: thrust_loss, onset_s: 0, severity: 1.2}"), 23,
     "sweep[0].case.faults[0].severity: 1.2 is outside [0, 1]"),
    (("metric: settling_time_h_s, band: 50,", "metric: settling_time_h_s,"), 30,
     "requirements[3] (R-SETTLE).band: settling_time_h_s needs a band > 0"),
    (("max: 1000, window: {event: setpoint, start_s: 0, end_s: 7}}", "max: 1000}"), 32,
     "requirements[4] (R-OVERSHOOT).metric: overshoot_h_ft is a step-response metric: it needs a window"),
    (("metric: overshoot_h_ft,", "metric: overshoot_h_ft, band: 3,"), 32,
     "requirements[4] (R-OVERSHOOT).band: only a settling_time metric has a band"),
]


@pytest.mark.parametrize("edit, line, needle", BAD)
def test_bad_cases_and_sweeps_exit_2_with_file_line_key_and_write_nothing(tmp_path, capsys, edit, line, needle):
    assert edit[0] in CASES
    p = _write(tmp_path, CASES.replace(*edit))
    out = tmp_path / "out"
    rc = main(["run", str(p), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err, err
    assert re.search(rf"{re.escape(str(p))}:{line}: ", err), err
    assert not out.exists()


def test_user_fault_errors_name_their_line_too(tmp_path, capsys):
    fault = "faults:\n  gone:\n    title: t\n    parameters: {engine.thrust_scal: 0.5}\n"
    text = CASES.replace("cases:\n", fault + "cases:\n")
    p = _write(tmp_path, text)
    assert main(["validate", str(p)]) == 2
    assert f"{p}:9: faults.gone.parameters.engine.thrust_scal: unknown" in capsys.readouterr().err


def test_json_schema_covers_cases_and_sweeps(tmp_path):
    import jsonschema
    import yaml

    schema = json_schema()
    doc = yaml.safe_load(CASES)
    jsonschema.validate(doc, schema)
    case = schema["properties"]["cases"]["items"]
    assert {"initial", "setpoints", "faults", "gusts", "sensor_noise", "seed"} <= set(case["properties"])
    assert schema["properties"]["sweep"]["items"]["properties"]["h_ft"]["minItems"] == 1
    doc["cases"][0]["faults"][0]["onset"] = 3
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc, schema)
    assert main(["validate", str(_write(tmp_path, CASES))]) == 0


def test_certification_example_runs_end_to_end_at_a_few_steps(tmp_path):
    """The shipped example, shortened to 6 s flights: every case and sweep point flies (or reports no trim)
    with the shipped DT FMU, the FCS and the anchored teacher; the report shows the cases and verdicts."""
    out = tmp_path / "cert"
    rc = main(["run", "certification_example.yaml", "--out", str(out), "--steps", "60", "--workers", "2"])
    wf = load_workflow("certification_example.yaml")[0]
    summary = json.loads((out / "summary.json").read_text())
    assert rc == (3 if any(v != "pass" for v in summary["requirements"].values()) else 0)
    names = [c.case.id for c in expand(wf)]
    assert len(names) == 5 + 6 + 3 + 4 and set(summary["cases"]) == set(names)
    assert {c.id for c in wf.controllers} == {"dt", "fcs", "teacher_anchored"}
    for name in names:
        assert set(summary["cases"][name]) == {"dt", "fcs", "teacher_anchored"}, name
    assert summary["sweeps"]["half_thrust_start"]["dt"]["no_trim"] == ["half_thrust_start-h8000-v350",
                                                                       "half_thrust_start-h20000-v350"]
    assert set(summary["requirements"]) == {r.id for r in wf.requirements}
    report = (out / "report.md").read_text()
    for needle in ("## Test cases", "## Sweeps", "climb_turn_thrust_loss", "thrust_loss from 5 s (ramp 10 s)",
                   "floating_rudder 10-46 s (on 2 s every 6 s)", "REQ-CERT-002", "after fault"):
        assert needle in report, needle
    assert "<h2>Test cases</h2>" in (out / "report.html").read_text()
    trace = json.loads((out / "evidence" / "requirements_trace.json").read_text())
    assert {r["id"]: r["test_cases"] for r in trace}["REQ-CERT-001"] == [
        f"envelope_slow_elevator-h{h}-v{v}__dt__seed00021" for h in (6000, 14000, 22000) for v in (275, 345)]
