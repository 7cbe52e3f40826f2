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
                                              (["--controller", "nope.txt"], "nope.txt")])
def test_cli_refuses_bad_input_naming_it(capsys, args, needle):
    base = {"--controller": "fcs", "--episodes": "1"}
    for k, v in zip(args[::2], args[1::2], strict=True):
        base[k] = v
    argv = ["label-gap"] + [x for kv in base.items() for x in kv]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err
