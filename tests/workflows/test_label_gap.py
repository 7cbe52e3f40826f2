"""The label-gap probe: distance of a controller's commands to the anchored teacher's labels along
its own flights (workflows/label_gap.py, `workflows label-gap`)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from workflows.cli import main
from workflows.label_gap import label_gap


def test_the_anchored_teacher_has_no_gap_to_its_own_labels_and_the_fcs_has_one():
    own, = label_gap("teacher_anchored", ["broken_aileron"], episodes=1, steps=150, workers=1)
    assert own.steps == 150 and own.crashes == 0
    assert np.allclose(own.mean_abs, 0.0, atol=1e-12)  # the same memoryless function of state and parameters
    fcs, = label_gap("fcs", ["broken_aileron"], episodes=1, steps=150, workers=1)
    assert fcs.controller == "fcs" and min(fcs.mean_abs[:3]) > 1e-3


def test_cli_prints_one_json_object_per_scenario(capsys):
    assert main(["label-gap", "--controller", "fcs", "--scenario", "nominal", "--scenario", "yaw_moment_bias",
                 "--episodes", "1", "--steps", "40", "--workers", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["scenarios"]) == {"nominal", "yaw_moment_bias"}
    cell = out["scenarios"]["nominal"]
    assert cell["steps"] == 40 and set(cell["mean_abs"]) == {"aileron", "elevator", "rudder", "throttle"}


@pytest.mark.parametrize(("args", "needle"), [(["--scenario", "wing_off"], "wing_off"),
                                              (["--episodes", "0"], "--episodes"),
                                              (["--controller", "nope.txt"], "nope.txt"),
                                              (["--reference", "nope.fmu"], "nope.fmu")])
def test_cli_refuses_bad_input_naming_it(capsys, args, needle):
    base = {"--controller": "fcs", "--episodes": "1"}
    for k, v in zip(args[::2], args[1::2], strict=True):
        base[k] = v
    argv = ["label-gap"] + [x for kv in base.items() for x in kv]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_the_gap_at_the_stops_is_taken_over_the_steps_whose_label_is_at_a_stop(capsys):
    """With the landing gear out the anchored teacher holds full throttle: its label is at the stop
    for a share of the steps and its own gap there is zero. A controller that never passes 0.9
    throttle is 0.1 short wherever the label is at full throttle, whatever it does elsewhere."""
    from plant.episode import run_episode, spec_from_seed
    from workflows.controllers import make_controller
    from workflows.label_gap import LabelGap, LabelProbe

    own, = label_gap("teacher_anchored", ["landing_gear"], episodes=1, steps=300, workers=1)
    assert 0.0 < own.stop_share[3] <= 1.0 and own.stop_gap[3] == pytest.approx(0.0, abs=1e-12)
    assert all(np.isnan(g) for s, g in zip(own.stop_share, own.stop_gap, strict=True) if s == 0.0)

    class Capped:
        def __init__(self):
            self.inner, self.name = make_controller("fcs"), "capped"

        def reset(self, trim):
            self.inner.reset(trim)

        def step(self, inputs, info):
            a = np.array(self.inner.step(inputs, info), dtype=float)
            a[3] = min(a[3], 0.9)
            return a

        def close(self):
            self.inner.close()

    probe = LabelProbe(Capped())
    res = run_episode(spec_from_seed("landing_gear", 0, steps=300), probe)
    row = LabelGap.from_flights("landing_gear", [(np.array(probe.gaps), res.crashed, "capped",
                                                  np.array(probe.at_stop))])
    assert row.stop_share[3] > 0.2 and row.stop_gap[3] == pytest.approx(0.1, abs=1e-9)
    d = row.as_dict()
    assert d["gap_at_stop"]["throttle"] == pytest.approx(0.1) and d["label_at_stop_share"]["throttle"] > 0.2
    assert all(v is None for c, v in d["gap_at_stop"].items() if d["label_at_stop_share"][c] == 0.0)


def test_the_gap_to_the_trained_labeller_adds_the_integral_term_and_centres_a_jammed_surface():
    """A controller that flies the anchored label plus the integral term of a recorded recipe, with a
    jammed rudder's command at 0, is the labeller it was trained against: no gap to it, a gap to the
    anchored teacher (the integral term, and the jam's position)."""
    from plant.episode import run_episode, spec_from_seed
    from workflows.controllers import make_controller
    from workflows.label_gap import LabelGap, LabelProbe, TrainedLabeller

    gains = np.zeros((4, 4))
    gains[0, 1], gains[2, 3], gains[3, 2] = 0.2, 0.3, 0.01  # heading -> aileron, sideslip -> rudder, airspeed
    recipe = {"gains": gains.tolist(), "limits": [50.0, 0.05, 5.0, 0.05], "tau_s": 60.0}

    class Trained:
        def __init__(self):
            from training.integral import IntegralAction

            self.inner, self.name, self.ia = make_controller("teacher_anchored"), "trained", IntegralAction.from_dict(
                recipe)

        def reset(self, trim):
            self.inner.reset(trim)
            self.i = np.zeros(4, np.float32)

        def step(self, inputs, info):
            label = np.array(self.inner.step(inputs, info), dtype=float)
            label[2] = 0.0 if info["privileged"][PARAMETER_NAMES.index("rudder.jam")] > 0.5 else label[2]
            self.i = self.ia.leak_step(self.i, np.asarray(inputs, np.float32))
            return self.ia.command(label, self.i).astype(float)

        def close(self):
            self.inner.close()

    from plant.parameters import PARAMETER_NAMES

    labeller = TrainedLabeller(recipe, centre_jammed=True)
    probe = LabelProbe(Trained(), labeller=labeller)
    res = run_episode(spec_from_seed("jammed_rudder", 0, steps=300), probe)
    row = LabelGap.from_flights("jammed_rudder", [(np.array(probe.gaps), res.crashed, "trained",
                                                   np.array(probe.at_stop), np.array(probe.trained_gaps))], labeller)
    assert row.steps == 300 and np.allclose(row.mean_abs_trained, 0.0, atol=1e-6)
    assert row.mean_abs[2] > 0.05 and row.mean_abs[0] > 1e-4  # the jam's position; the aileron's integral term
    d = row.as_dict()
    assert d["trained_labeller"] == {"integral_action": True, "jammed_label": "center"}
    assert set(d["mean_abs_trained"]) == {"aileron", "elevator", "rudder", "throttle"}


def test_the_labeller_is_read_from_the_fmus_step_model_and_a_broken_one_is_refused(tmp_path):
    from workflows.errors import UsageError
    from workflows.label_gap import trained_labeller

    assert not trained_labeller("fcs").differs
    from pathlib import Path

    shipped = trained_labeller(str(Path(__file__).parents[2] / "artifacts" / "dt_controller.fmu"))
    assert shipped.as_dict() == {"integral_action": True, "jammed_label": "center"}  # as train_dt.yaml's rounds 15-20
    assert len(shipped.integral_action["gains"]) == 4
    bad = tmp_path / "broken.fmu"
    bad.write_bytes(b"not a zip")
    with pytest.raises(UsageError, match="broken.fmu"):
        trained_labeller(str(bad))


def test_the_gap_is_split_by_phase_of_the_flight_and_the_phases_partition_it(capsys):
    """Before the fault, fault to set-point change, the 40 s manoeuvre after it, settled flight: the
    phases' steps add up to the flight's and their step-weighted means to the whole flight's gap; a
    phase the flight did not reach has no steps and no mean."""
    from plant.episode import spec_from_seed
    from workflows.label_gap import phase_bounds

    assert phase_bounds(spec_from_seed("nominal", 0)) == (("before_fault", 0, 100), ("fault_to_change", 100, 200),
                                                         ("manoeuvre", 200, 600), ("settled", 600, None))
    fcs, = label_gap("fcs", ["damaged_wing"], episodes=1, steps=250, workers=1)
    steps = {k: c["steps"] for k, c in fcs.by_phase.items()}
    assert steps == {"before_fault": 100, "fault_to_change": 100, "manoeuvre": 50, "settled": 0}
    assert fcs.by_phase["settled"]["mean_abs"] == [None] * 4
    weighted = sum(np.array(c["mean_abs"]) * c["steps"] for c in fcs.by_phase.values() if c["steps"]) / fcs.steps
    assert np.allclose(weighted, fcs.mean_abs, atol=1e-12)
    # the wing's damage needs a new aileron trim the FCS finds only by feedback: the gap grows after the fault
    assert fcs.by_phase["fault_to_change"]["mean_abs"][0] > fcs.by_phase["before_fault"]["mean_abs"][0]
    out = fcs.as_dict()["by_phase"]
    assert set(out) == {"before_fault", "fault_to_change", "manoeuvre", "settled"}
    assert set(out["manoeuvre"]["mean_abs"]) == {"aileron", "elevator", "rudder", "throttle"}
    assert main(["label-gap", "--controller", "fcs", "--scenario", "damaged_wing", "--episodes", "1",
                 "--steps", "250", "--workers", "1"]) == 0
    assert "by phase of the flight" in capsys.readouterr().out


def test_the_phase_line_leaves_out_the_surface_the_scenario_jams(capsys):
    """A jammed surface's command moves nothing: the text output's largest gap by phase, like the
    model card's table, is over the other surfaces."""
    from plant.faults import get_scenario

    assert get_scenario("jammed_rudder").jammed_surfaces == {"rudder"}
    assert get_scenario("nominal").jammed_surfaces == frozenset()
    fcs, = label_gap("fcs", ["jammed_rudder"], episodes=1, steps=150, workers=1)
    assert main(["label-gap", "--controller", "fcs", "--scenario", "jammed_rudder", "--episodes", "1",
                 "--steps", "150", "--workers", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    line = out[next(i for i, s in enumerate(out) if s.startswith("by phase")) + 1].split()
    assert line[0] == "jammed_rudder"
    for cell, c in zip(line[1:3], list(fcs.by_phase.values())[:2], strict=True):
        assert float(cell) == pytest.approx(max(c["mean_abs"][:2]), abs=6e-4)


def test_tracking_errors_are_set_point_minus_state_with_the_heading_wrapped():
    from plant.episode import tracking_error

    traj = {"h_ft": np.array([5000.0]), "psi_rad": np.radians([179.0]), "vt_fps": np.array([300.0]),
            "h_ref_ft": np.array([5100.0]), "psi_ref_rad": np.radians([-179.0]), "vt_ref_fps": np.array([290.0])}
    e = [float(tracking_error(traj, a)[0]) for a in ("h", "psi", "vt")]  # what label-gap records per step
    assert e == pytest.approx([100.0, 2.0, -10.0])  # -179 - 179 = -358 deg is 2 deg the short way


def test_the_reference_flies_the_same_cases_and_its_tracking_stands_beside_the_controllers(capsys):
    """The anchored teacher flown as controller and as reference: the same flights, so the same RMS
    errors in every phase, to the bit. The FCS against it after the jammed rudder: it has a large label
    gap and loses the heading once settled, where the teacher holds it; the JSON and the text say both."""
    own, = label_gap("teacher_anchored", ["jammed_rudder"], episodes=1, steps=700, workers=2)
    assert own.reference == "teacher_anchored" and own.reference_crashes == 0
    assert own.rms_error == own.reference_rms_error and min(own.rms_error) > 0.0
    for c in own.by_phase.values():
        assert c["rms_error"] == c["reference_rms_error"] and c["reference_steps"] == c["steps"]
    assert main(["label-gap", "--controller", "fcs", "--scenario", "jammed_rudder", "--episodes", "1",
                 "--steps", "700", "--workers", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reference"] == "teacher_anchored"
    cell = out["scenarios"]["jammed_rudder"]
    settled = cell["by_phase"]["settled"]
    assert set(settled["rms_error"]) == {"h_ft", "psi_deg", "vt_fps"} and settled["reference_steps"] == 100
    assert settled["rms_error"]["psi_deg"] > 10.0 * settled["reference_rms_error"]["psi_deg"]
    expected = dict(zip(("h_ft", "psi_deg", "vt_fps"), own.rms_error, strict=True))
    assert cell["reference_rms_error"] == pytest.approx(expected)
    assert main(["label-gap", "--controller", "fcs", "--scenario", "jammed_rudder", "--episodes", "1",
                 "--steps", "700", "--workers", "2"]) == 0
    assert "tracking, RMS altitude" in capsys.readouterr().out
    assert main(["label-gap", "--controller", "fcs", "--scenario", "nominal", "--episodes", "1", "--steps", "40",
                 "--workers", "1", "--no-reference", "--json"]) == 0
    cell = json.loads(capsys.readouterr().out)["scenarios"]["nominal"]
    assert "reference" not in cell and "reference_rms_error" not in cell["by_phase"]["before_fault"]
    assert "rms_error" in cell


def test_a_step_model_flies_as_its_fmu_and_a_broken_one_is_refused(tmp_path, capsys):
    """--controller PATH.onnx: the shipped step model gives the shipped FMU's gaps (the FMU runs the
    same graph) and reads the same trained labeller; a file that is no step model is named."""
    from pathlib import Path

    from workflows.label_gap import trained_labeller

    art = Path(__file__).parents[2] / "artifacts"
    onnx_path, fmu_path = str(art / "dt_controller.onnx"), str(art / "dt_controller.fmu")
    assert trained_labeller(onnx_path) == trained_labeller(fmu_path)
    a, b = (label_gap(c, ["damaged_wing"], 1, steps=300, workers=1, reference=None)[0]
            for c in (onnx_path, fmu_path))
    assert a.steps == b.steps == 300 and a.mean_abs_trained is not None
    # the same graph under two runtimes: float rounding apart, which 300 steps after the semi-wing damage
    # grows to a few 1e-4 (the gaps themselves are 0.04-0.13)
    np.testing.assert_allclose(a.mean_abs, b.mean_abs, atol=1e-3)
    np.testing.assert_allclose(a.mean_abs_trained, b.mean_abs_trained, atol=1e-3)
    bad = tmp_path / "broken.onnx"
    bad.write_bytes(b"not a model")
    assert main(["label-gap", "--controller", str(bad), "--episodes", "1"]) == 2
    assert "broken.onnx" in capsys.readouterr().err


def test_the_flown_gap_limits_both_commands_to_the_travel_and_leaves_out_a_surface_that_does_not_follow():
    """After the saturated elevator the anchored teacher asks for more elevator than the +-0.05 travel in
    the manoeuvre. A controller that flies its label limited to the travel flies the same surfaces: its
    gap to the label is the label's excess beyond the travel, and its gap on what flies is zero. After a
    jammed rudder the rudder's command moves nothing, so the FCS's rudder gap on what flies is zero there."""
    from plant.episode import run_episode, spec_from_seed
    from plant.parameters import PARAMETER_NAMES
    from workflows.controllers import make_controller
    from workflows.label_gap import LabelGap, LabelProbe, surface_travel

    class Limited:
        def __init__(self):
            self.inner, self.name = make_controller("teacher_anchored"), "limited"

        def reset(self, trim):
            self.inner.reset(trim)

        def step(self, inputs, info):
            lo, hi, _ = surface_travel(dict(zip(PARAMETER_NAMES, map(float, info["privileged"]), strict=True)))
            return np.clip(np.array(self.inner.step(inputs, info), dtype=float), lo, hi)

        def close(self):
            self.inner.close()

    def fly(controller, scenario):
        probe = LabelProbe(controller)
        res = run_episode(spec_from_seed(scenario, 0, steps=400), probe)
        return probe, LabelGap.from_flights(scenario, [(np.array(probe.gaps), res.crashed, controller.name,
                                                        np.array(probe.at_stop), np.array(probe.trained_gaps),
                                                        np.zeros((len(probe.gaps), 3)), np.array(probe.flown_gaps),
                                                        np.array(probe.beyond_travel))])

    probe, row = fly(Limited(), "saturated_elevator")
    assert row.crashes == 0 and 0.0 < row.beyond_share[1] < 1.0 and row.beyond_share[0] == row.beyond_share[2] == 0.0
    assert row.mean_abs[1] > 0.005 and row.mean_abs_flown[1] == pytest.approx(0.0, abs=1e-12)
    gaps, beyond = np.array(probe.gaps), np.array(probe.beyond_travel)
    assert np.all(gaps[beyond[:, 1], 1] > 0.0) and np.all(gaps[~beyond[:, 1], 1] < 1e-12)  # the excess alone
    assert row.beyond_gap[1] == pytest.approx(gaps[beyond[:, 1], 1].mean()) and np.isnan(row.beyond_gap[0])
    d = row.as_dict()
    assert d["mean_abs_flown"]["elevator"] == pytest.approx(0.0, abs=1e-12)
    assert d["gap_beyond_travel"]["aileron"] is None
    assert d["label_beyond_travel_share"]["elevator"] == pytest.approx(row.beyond_share[1])

    probe, row = fly(make_controller("fcs"), "jammed_rudder")
    flown, gaps = np.array(probe.flown_gaps), np.array(probe.gaps)
    jammed = np.flatnonzero(flown[:, 2] == 0.0)
    assert len(jammed) > 100 and gaps[jammed, 2].mean() > 0.05  # the jam's position against the label
    assert row.mean_abs_flown[2] < row.mean_abs[2] and row.mean_abs_flown[0] == pytest.approx(row.mean_abs[0])


def test_the_cli_prints_the_flown_gap_beside_the_gap(capsys):
    argv = ["label-gap", "--controller", "fcs", "--scenario", "saturated_elevator", "--episodes", "1", "--steps", "400",
            "--workers", "1", "--no-reference"]
    assert main(argv + ["--json"]) == 0
    cell = json.loads(capsys.readouterr().out)["scenarios"]["saturated_elevator"]
    assert cell["mean_abs_flown"]["elevator"] < cell["mean_abs"]["elevator"]
    assert cell["label_beyond_travel_share"]["elevator"] > 0.0 and cell["gap_beyond_travel"]["elevator"] > 0.0
    assert set(cell["by_phase"]["manoeuvre"]["mean_abs_flown"]) == {"aileron", "elevator", "rudder", "throttle"}
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "on what the surfaces fly" in text and "(elevator " in text.split("on what the surfaces fly")[1]


def test_the_label_history_shadow_flies_nothing_and_conditions_on_the_trained_label(tmp_path, capsys):
    """--label-history: a shadow copy of a DT step model on the same inputs, its previous command overwritten
    by the previous step's trained label: the flight (and so every other gap) is the controller's own; the
    shadow commands what the controller does at the first step, where no history exists yet, and other
    commands after it; the JSON has its gap overall and by phase; a controller without a DT's command
    history (an FMU, the FCS) is refused by name."""
    from pathlib import Path

    from plant.episode import run_episode, spec_from_seed
    from training.collect import StudentStepModel
    from training.provenance import sha256_file
    from workflows.label_gap import LabelProbe, gap_controller, trained_labeller

    art = Path(__file__).parents[2] / "artifacts"
    onnx_path = str(art / "dt_controller.onnx")
    plain, shadowed = (label_gap(onnx_path, ["nominal"], 1, steps=120, workers=1, reference=None,
                                 label_history=h)[0] for h in (False, True))
    assert plain.mean_abs == shadowed.mean_abs and plain.mean_abs_trained == shadowed.mean_abs_trained
    assert plain.mean_abs_label_history is None and shadowed.mean_abs_label_history is not None
    assert shadowed.mean_abs_label_history != shadowed.mean_abs_trained
    d = shadowed.as_dict()
    assert set(d["mean_abs_label_history"]) == {"aileron", "elevator", "rudder", "throttle"}
    assert all("mean_abs_label_history" in p for p in d["by_phase"].values() if p["steps"])
    probe = LabelProbe(gap_controller(onnx_path), labeller=trained_labeller(onnx_path),
                       shadow=StudentStepModel(onnx_path, sha256_file(onnx_path)))
    run_episode(spec_from_seed("nominal", 0, steps=5), probe)
    np.testing.assert_array_equal(probe.history_gaps[0], probe.trained_gaps[0])
    assert any(not np.array_equal(a, b) for a, b in zip(probe.history_gaps[1:], probe.trained_gaps[1:], strict=True))
    import zipfile

    lstm = tmp_path / "lstm.onnx"
    lstm.write_bytes(zipfile.ZipFile(art / "lstm_controller.fmu").read("resources/model.onnx"))
    for controller, needle in ((str(art / "dt_controller.fmu"), "is not a step model"), ("fcs", "is not a step"),
                               (str(lstm), "is not a DT step model")):
        assert main(["label-gap", "--controller", controller, "--episodes", "1", "--steps", "10",
                     "--label-history"]) == 2
        assert needle in capsys.readouterr().err
