"""Regression: a controller FMU that hangs inside fmi2DoStep used to hang the whole campaign.

The driver now gives each episode ``episode_timeout_s`` of wall time, kills the worker that overruns
it and records the episode as a controller error; every other episode flies as before.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest

from tests.workflows.fmus import build_test_fmu
from workflows.cli import main
from workflows.errors import UsageError
from workflows.schema import load_workflow

TIMEOUT_S = 8
REASON = f"controller_error: timeout: episode did not finish within {TIMEOUT_S} s"
RUN_LIMIT_S = 60
"""a run that takes longer than this hangs (it needs about TIMEOUT_S plus worker start-up)"""


def _run_bounded(*argv: str) -> int:
    """main(argv), failing the test instead of hanging it if the run never returns."""
    rc: list[int] = []
    runner = threading.Thread(target=lambda: rc.append(main(list(argv))), daemon=True)
    runner.start()
    runner.join(RUN_LIMIT_S)
    assert not runner.is_alive(), f"the campaign did not finish within {RUN_LIMIT_S} s"
    return rc[0]


@pytest.mark.parametrize("value, needle", [("0", "episode_timeout_s: 0.0 must be > 0"),
                                           ("soon", "episode_timeout_s: expected float, got 'soon'")])
def test_episode_timeout_must_be_a_positive_number(tmp_path, value, needle):
    p = tmp_path / "wf.yaml"
    text = "workflow: t\nscenarios: [nominal]\ncontrollers:\n  - id: fcs\n    kind: fcs\n"
    p.write_text(text)
    assert load_workflow(str(p))[0].episode_timeout_s == 300.0
    p.write_text(text + f"episode_timeout_s: {value}\n")
    with pytest.raises(UsageError, match=needle):
        load_workflow(str(p))


@pytest.fixture(scope="module")
def hang_workflow(tmp_path_factory) -> Path:
    """fcs and an FMU whose fmi2DoStep never returns from step 3 on, 2 episodes each."""
    d = tmp_path_factory.mktemp("hang")
    fmu = build_test_fmu(d / "hang.fmu", mode="hang", fail_after=3)
    p = d / "wf.yaml"
    p.write_text(f"workflow: hang_test\nscenarios: [nominal]\ncontrollers:\n  - id: fcs\n    kind: fcs\n"
                 f"  - id: hang\n    kind: fmu\n    path: {fmu}\nepisodes: 2\nsteps: 40\n"
                 f"episode_timeout_s: {TIMEOUT_S}\n")
    return p


@pytest.fixture(scope="module")
def local_run(hang_workflow) -> tuple[Path, float]:
    """(output folder, wall seconds) of the campaign on the local executor."""
    out = hang_workflow.parent / "local"
    t0 = time.monotonic()
    assert _run_bounded("run", str(hang_workflow), "--out", str(out), "--workers", "2") == 0
    return out, time.monotonic() - t0


def test_hanging_fmu_episodes_time_out_as_crashes_and_the_campaign_goes_on(local_run):
    out, wall_s = local_run
    cells = json.loads((out / "summary.json").read_text())["scenarios"]["nominal"]
    assert cells["fcs"]["episodes"] == 2 and cells["fcs"]["crash_rate"] == 0.0 and cells["fcs"]["crash_reasons"] == []
    assert cells["hang"]["episodes"] == 2 and cells["hang"]["crash_rate"] == 1.0
    assert cells["hang"]["crash_reasons"] == [REASON]
    for seed in (0, 1):
        ep = json.loads((out / "episodes" / f"nominal__hang__seed{seed:05d}.json").read_text())
        assert ep["crashed"] and ep["crash_reason"] == REASON and ep["steps"] == 0 and ep["return"] == -40.0
        fcs = json.loads((out / "episodes" / f"nominal__fcs__seed{seed:05d}.json").read_text())
        assert not fcs["crashed"] and fcs["steps"] == 40
    assert wall_s >= TIMEOUT_S  # the clock ran out: the episodes were not lost some other way
    assert not mp.active_children()  # the hung workers were killed, the others shut down


def test_built_in_controller_that_hangs_stops_the_campaign():
    from workflows.errors import WorkflowError
    from workflows.executors import Task, execute
    from workflows.schema import ControllerSpec

    wf, _, _ = load_workflow("fault_matrix.yaml")
    wf = replace(wf, episode_timeout_s=1.0)
    tasks = [Task("nominal", ControllerSpec("fcs", "fcs"), None, seed) for seed in (0, 1, 2)]
    got = []
    with pytest.raises(WorkflowError, match=r"nominal__fcs__seed00001: the episode did not finish within 1 s "
                                            r"\(episode_timeout_s\) flying the built-in 'fcs' controller"):
        for outcome in execute(tasks, wf, workers=2, fn=_hangs_on_seed_1):
            got.append(outcome[0])
    assert sorted(got) == ["nominal__fcs__seed00000", "nominal__fcs__seed00002"]  # flown beside it, kept
    assert not mp.active_children()


def _hangs_on_seed_1(args):
    """A task function for spawned workers: seed 1 never returns, the others return at once."""
    task, wf = args
    while task.seed == 1:
        time.sleep(60)
    return task.stem, {"seed": task.seed}, {}


def test_ray_executor_times_out_the_same_episodes(local_run, hang_workflow):
    ray = pytest.importorskip("ray")
    local, _ = local_run
    on_ray = hang_workflow.parent / "ray"
    assert _run_bounded("run", str(hang_workflow), "--out", str(on_ray), "--executor", "ray", "--workers", "2") == 0
    assert not ray.is_initialized()
    assert (on_ray / "summary.json").read_bytes() == (local / "summary.json").read_bytes()
    for seed in (0, 1):
        name = f"episodes/nominal__hang__seed{seed:05d}.json"
        assert (on_ray / name).read_bytes() == (local / name).read_bytes()
