"""workflows CLI: schema errors, smoke runs of the shipped workflows, determinism, resume after a
kill, executors (local, Ray), FMUs that are broken or fail mid-episode, evidence."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.workflows.fmus import build_test_fmu
from workflows.cli import main
from workflows.errors import UsageError
from workflows.schema import LIBRARY, SCHEMA_FILE, json_schema, load_workflow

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
        (GOOD.replace("    max: 0.0", "    max_of: pid"), "requirements[0] (R1).max_of: 'pid' is not among"),
        (GOOD.replace("    max: 0.0", "    min_of: fcs"), "min_of: 'fcs' is the requirement's own controller"),
        (GOOD.replace("    max: 0.0", "    max: 0.0\n    factor: -1"), "requirements[0] (R1).factor"),
        (GOOD.replace("    max: 0.0\n", ""), "needs a threshold"),
    ],
)
def test_bad_workflow_is_refused_with_location(tmp_path, capsys, text, needle):
    p = _write(tmp_path, text)
    with pytest.raises(UsageError) as e:
        load_workflow(str(p))
    assert needle in str(e.value) and str(p) in str(e.value)
    assert main(["validate", str(p)]) == 2
    assert needle in capsys.readouterr().err


def test_relative_requirements_compare_with_another_controller_on_the_same_cases():
    from workflows.run import evaluate_requirements

    text = GOOD.replace("  - id: fcs\n    kind: fcs\n",
                        "  - id: fcs\n    kind: fcs\n  - id: teacher\n    kind: teacher\n")
    text += ("  - {id: R2, text: t, metric: rms_psi_deg, scenario: nominal, controller: fcs, max_of: teacher}\n"
             "  - {id: R3, text: t, metric: return_mean, scenario: nominal, controller: fcs, min_of: teacher}\n"
             "  - {id: R4, text: t, metric: return_mean, scenario: nominal, controller: fcs, min_of: teacher,"
             " factor: 1.1}\n"
             "  - {id: R5, text: t, metric: return_mean, scenario: damaged_wing, controller: fcs, min_of: teacher}\n")
    wf = load_workflow_text(text)
    cells = {"nominal": {"fcs": {"crash_rate": 0.0, "rms_psi_deg": 4.0, "return_mean": -110.0},
                         "teacher": {"crash_rate": 0.0, "rms_psi_deg": 5.0, "return_mean": -100.0}},
             "damaged_wing": {"fcs": {"crash_rate": 0.0, "rms_psi_deg": 4.0, "return_mean": -110.0}}}
    got = {r["id"]: r for r in evaluate_requirements(wf, cells)}
    assert got["R2"]["verdict"] == "pass" and got["R2"]["max"] == 5.0  # 4 deg <= the teacher's 5
    assert got["R3"]["verdict"] == "fail" and got["R3"]["min"] == -100.0  # -110 < -100
    assert got["R4"]["verdict"] == "pass" and got["R4"]["min"] == pytest.approx(-110.0)  # -110 >= 1.1 x -100
    assert got["R5"]["verdict"] == "fail"  # no reference cell: a requirement never passes on missing evidence
    assert got["R2"]["relative_to"] == {"max_of": {"controller": "teacher", "factor": 1.0, "value": 5.0}}


def load_workflow_text(text: str):
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        return load_workflow(str(_write(Path(d), text)))[0]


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
    # the configuration index is the same file byte for byte, nothing ignored
    index = (a / "evidence" / "configuration_index.json").read_bytes()
    assert index == (b / "evidence" / "configuration_index.json").read_bytes()
    assert json.loads(index)["campaign"]["config_sha256"] == sa["config_sha256"]
    assert (a / "evidence" / "fmu_validation.log").read_text().splitlines()[-1] == \
        "no FMU controllers in workflow 'tiny'"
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
    assert (a / "evidence" / "configuration_index.json").read_bytes() == index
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


# --------------------------------------------------------------------------------- executors


def _err_run(capsys, *argv) -> tuple[int, str]:
    rc = main(["run", *argv])
    return rc, capsys.readouterr().err


ENVELOPE = GOOD + """\
  - id: R2
    text: bank within 0.001 deg (fails)
    metric: max_bank_deg
    scenario: damaged_wing
    controller: fcs
    max: 0.001
  - id: R3
    text: never below sea level
    metric: min_h_ft
    scenario: nominal
    controller: fcs
    min: 0.0
"""


def test_envelope_metrics_and_a_failed_requirement_exit_3_with_everything_written(tmp_path, capsys):
    p, out = _write(tmp_path, ENVELOPE), tmp_path / "out"
    rc, err = _err_run(capsys, str(p), "--out", str(out))
    assert rc == 3 and "exit status 3: 1 requirement(s) failed" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["requirements"] == {"R1": "pass", "R2": "fail", "R3": "pass"}
    assert (out / "report.html").is_file() and (out / "evidence").is_dir()
    for scen in ("nominal", "damaged_wing"):
        ep = json.loads((out / "episodes" / f"{scen}__fcs__seed00000.json").read_text())
        cell = summary["scenarios"][scen]["fcs"]
        assert 0 < ep["max_bank_deg"] < 90 and -10 < ep["max_alpha_deg"] < 30
        assert ep["min_nz_g"] <= 1.0 <= ep["max_nz_g"] and ep["min_h_ft"] > 1000
        for k in ("max_bank_deg", "max_alpha_deg", "max_nz_g", "min_nz_g", "min_h_ft"):
            assert cell[k] == ep[k]  # one episode: the worst case is that episode's
    report = (out / "report.md").read_text()
    assert "## Flight envelope" in report and f"{summary['scenarios']['nominal']['fcs']['min_h_ft']:.0f}" in report
    assert main(["run", str(p), "--out", str(out), "--no-gate"]) == 0


def test_unknown_executor_or_misplaced_address_is_refused(tmp_path, capsys):
    p, out = _write(tmp_path, GOOD), tmp_path / "out"
    rc, err = _err_run(capsys, str(p), "--out", str(out), "--executor", "dask")
    assert rc == 2 and "--executor 'dask': unknown executor (use one of local, ray)" in err
    rc, err = _err_run(capsys, str(p), "--out", str(out), "--address", "127.0.0.1:6379")
    assert rc == 2 and "--address '127.0.0.1:6379' needs --executor ray" in err
    rc, err = _err_run(capsys, str(p), "--out", str(out), "--workers", "0")
    assert rc == 2 and "--workers 0" in err
    assert not out.exists()


def test_local_executor_never_imports_ray(tmp_path):
    p = _write(tmp_path, GOOD.replace("steps: 60", "steps: 10"))
    code = ("import sys; from workflows.cli import main; "
            f"rc = main(['run', {str(p)!r}, '--out', {str(tmp_path / 'o')!r}, '--workers', '1']); "
            "assert rc == 0 and 'ray' not in sys.modules, sorted(m for m in sys.modules if 'ray' in m)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


# --------------------------------------------------------------------------------- FMUs


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict[str, Path]:
    """Hand-written test FMUs (tests/workflows/fmus.py), compiled once for this module."""
    d = tmp_path_factory.mktemp("fmus")
    from plant.signals import ACTION_NAMES

    return {
        "ok": build_test_fmu(d / "ok.fmu"),
        "status": build_test_fmu(d / "status.fmu", mode="status", fail_after=5),
        "nan": build_test_fmu(d / "nan.fmu", mode="nan", fail_after=8),
        "segfault": build_test_fmu(d / "segfault.fmu", mode="segfault", fail_after=3),
        "no_binary": build_test_fmu(d / "no_binary.fmu", with_binary=False),
        "renamed": build_test_fmu(d / "renamed.fmu", outputs=tuple(n.replace("_cmd_norm", "") for n in ACTION_NAMES)),
        "wrong_guid": build_test_fmu(d / "wrong_guid.fmu", xml_guid="{not-the-binary-s-guid}"),
    }


def _fmu_workflow(tmp_path: Path, fmu_paths: dict[str, Path], episodes: int = 1, steps: int = 40,
                  with_fcs: bool = True) -> Path:
    ctl = "".join(f"  - id: {cid}\n    kind: fmu\n    path: {p}\n" for cid, p in fmu_paths.items())
    if with_fcs:
        ctl = "  - id: fcs\n    kind: fcs\n" + ctl
    return _write(tmp_path, f"workflow: fmu_test\nscenarios: [nominal]\ncontrollers:\n{ctl}"
                            f"episodes: {episodes}\nsteps: {steps}\n")


@pytest.mark.parametrize("which, needle", [
    ("no_binary", "has no binary for this platform (linux64; it has: none)"),
    ("renamed", "does not match the plant's signals: missing inputs [], missing outputs ['aileron_cmd_norm'"),
    ("wrong_guid", "the binary does not load or instantiate"),
])
def test_broken_fmu_is_refused_at_start(tmp_path, capsys, fmus, which, needle):
    out = tmp_path / "out"
    rc, err = _err_run(capsys, str(_fmu_workflow(tmp_path, {"x": fmus[which]})), "--out", str(out))
    assert rc == 2 and needle in err and str(fmus[which]) in err
    assert not out.exists()


def test_fmu_failing_mid_episode_is_recorded_and_the_campaign_goes_on(tmp_path, fmus):
    p = _fmu_workflow(tmp_path, {k: fmus[k] for k in ("ok", "status", "nan")})
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out), "--workers", "1"]) == 0
    cells = json.loads((out / "summary.json").read_text())["scenarios"]["nominal"]
    assert cells["fcs"]["crash_rate"] == 0.0 and cells["ok"]["crash_rate"] == 0.0
    # status: the 6th fmi2DoStep fails, 5 steps flown; nan: the 8th step's outputs are NaN, 7 flown
    for cid, flown, needle in (("status", 5, "doStep failed"), ("nan", 7, "non-finite outputs")):
        ep = json.loads((out / "episodes" / f"nominal__{cid}__seed00000.json").read_text())
        assert ep["crashed"] and ep["crash_reason"].startswith("controller_error") and needle in ep["crash_reason"]
        assert ep["steps"] == flown and ep["return"] <= -(40 - flown)
        assert cells[cid]["crash_reasons"] == [ep["crash_reason"]]
    log = (out / "evidence" / "fmu_validation.log").read_text()
    assert log.count("result: PASS, no problems found") == 3 and str(fmus["nan"]) in log
    index = json.loads((out / "evidence" / "configuration_index.json").read_text())
    assert sorted(index["fmus"]) == ["nan", "ok", "status"] and len(index["fmus"]["ok"]["sha256"]) == 64


TINY_CASES = """\
cases:
  - id: tiny
    initial: {h_ft: 9000, vt_fps: 290, psi_deg: 45}
    setpoints: [{time_s: 1.0, psi_deg: 10, relative: true}]
    faults: [{fault: thrust_loss, onset_s: 0.5, clear_s: 3.0, ramp_s: 1.0}]
    seed: 7
sweep:
  - id: corner
    vt_fps: [300, 358]
    case:
      initial: {h_ft: 23000}
      faults: [{fault: thrust_loss, onset_s: 0}]
"""


def test_ray_executor_gives_the_same_summary_as_local(tmp_path, fmus):
    """Also with an FMU that kills its worker: recorded as a controller error by both executors; and with
    explicit cases, one of them a sweep point without a trim."""
    ray = pytest.importorskip("ray")
    p = _fmu_workflow(tmp_path, {"seg": fmus["segfault"]}, episodes=2)
    p.write_text(p.read_text() + TINY_CASES)
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    assert main(["run", str(p), "--out", str(local), "--workers", "2"]) == 0
    assert main(["run", str(p), "--out", str(on_ray), "--executor", "ray", "--workers", "2"]) == 0
    assert not ray.is_initialized()  # the Ray this run started is shut down
    assert (on_ray / "summary.json").read_bytes() == (local / "summary.json").read_bytes()
    for f in ("evidence/configuration_index.json", "evidence/fmu_validation.log"):
        assert (on_ray / f).read_bytes() == (local / f).read_bytes(), f
    cells = json.loads((local / "summary.json").read_text())["scenarios"]["nominal"]
    assert cells["fcs"]["crash_rate"] == 0.0 and cells["seg"]["crash_rate"] == 1.0
    assert cells["seg"]["crash_reasons"] == ["controller_error: the worker process died while controller FMU "
                                             "'seg' flew this episode"]
    summary = json.loads((local / "summary.json").read_text())
    assert summary["cases"]["tiny"]["fcs"]["episodes"] == 1 and summary["cases"]["tiny"]["seg"]["crash_rate"] == 1.0
    assert summary["sweeps"]["corner"]["fcs"]["no_trim"] == ["corner-v358"]


def test_ray_address_without_a_cluster_is_refused(tmp_path, capsys, monkeypatch):
    ray = pytest.importorskip("ray")
    if ray.is_initialized():
        pytest.skip("a Ray session is open in this process")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    out = tmp_path / "out"
    rc, err = _err_run(capsys, str(_write(tmp_path, GOOD)), "--out", str(out), "--executor", "ray",
                       "--address", "auto")
    if rc == 0:
        pytest.skip("a Ray cluster is running on this machine")
    assert rc == 2 and "--address 'auto': no Ray cluster there" in err
    assert not out.exists()


def _dies_on_seed_1(args):
    """A task function for spawned workers: seed 1 kills its process, the others return at once."""
    task, wf = args
    if task.seed == 1:
        os._exit(70)
    return task.stem, {"seed": task.seed}, {}


def test_dead_worker_flying_the_fcs_stops_the_campaign_after_isolating_it():
    from workflows.errors import WorkflowError
    from workflows.executors import Task, execute
    from workflows.schema import ControllerSpec

    wf, _, _ = load_workflow("fault_matrix.yaml")
    tasks = [Task("nominal", ControllerSpec("fcs", "fcs"), None, seed) for seed in (0, 1, 2)]
    got = []
    with pytest.raises(WorkflowError, match=r"nominal__fcs__seed00001: the worker process died"):
        for outcome in execute(tasks, wf, workers=2, fn=_dies_on_seed_1):
            got.append(outcome[0])
    assert "nominal__fcs__seed00000" in got  # flown before or in isolation, never lost


# --------------------------------------------------------------------------------- kill and resume

KILLED = GOOD.replace("[nominal, damaged_wing]", "[nominal]").replace("episodes: 1", "episodes: 6") \
    .replace("steps: 60", "steps: 150")


def test_killed_run_resumes_without_recomputing_or_losing_episodes(tmp_path):
    p = _write(tmp_path, KILLED)
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "workflows.cli", "run", str(p), "--out", str(out),
                             "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # its own process group: the kill takes its workers too
    episodes = out / "episodes"
    try:
        deadline = time.monotonic() + 120
        while not any(episodes.glob("*.json")):
            assert proc.poll() is None, "the run ended before its first episode was written"
            assert time.monotonic() < deadline, "no episode written within 120 s"
            time.sleep(0.02)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:  # already gone: the asserts above say why
            pass
        proc.wait()
    finished = [f.stem for f in episodes.glob("*.json")]  # the JSON marks an episode done
    assert 1 <= len(finished) < 6, finished
    done = {f: f.stat().st_mtime_ns for stem in finished
            for f in (episodes / f"{stem}.json", out / "trajectories" / f"{stem}.parquet")}
    assert not (out / "summary.json").exists()

    assert main(["run", str(p), "--out", str(out), "--workers", "2"]) == 0
    assert len(list(episodes.glob("*.json"))) == 6 and len(list((out / "trajectories").glob("*.parquet"))) == 6
    assert not [f for d in ("episodes", "trajectories") for f in (out / d).glob(".*")]  # no temporary leftovers
    for f, mtime in done.items():
        assert f.stat().st_mtime_ns == mtime, f"{f.name} was recomputed"
    clean = tmp_path / "clean"
    assert main(["run", str(p), "--out", str(clean), "--workers", "1"]) == 0
    assert (out / "summary.json").read_bytes() == (clean / "summary.json").read_bytes()


def test_a_killed_campaign_leaves_no_fmu_extraction_behind(tmp_path, fmus):
    """Issue 15, point 4: SIGKILL mid-campaign, then a resumed run: no extraction folder is left."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    p = _fmu_workflow(tmp_path, {"a": fmus["ok"], "b": fmus["ok"]}, episodes=4, steps=1000, with_fcs=False)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "workflows.cli", "run", str(p), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                            start_new_session=True)
    root = tmp / "ftdt-fmu"
    try:
        deadline = time.monotonic() + 120
        # kill mid-episode: after a finished episode, while an FMU is extracted (an episode lasts ~1 s)
        while not (any((out / "episodes").glob("*.json")) and root.is_dir() and any(root.iterdir())):
            assert proc.poll() is None, "the run ended before it was killed"
            assert time.monotonic() < deadline, "no episode written within 120 s"
            time.sleep(0.01)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    time.sleep(0.5)  # let the killed workers' process entries go
    left = list(root.iterdir())
    assert left and all(d.name.split("-")[0].isdigit() for d in left)  # what a kill leaves: named by pid
    assert not list(tmp.glob("ftdt-fmu-*"))  # and nothing beside the root
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    assert len(list((out / "episodes").glob("*.json"))) == 8
    assert not list(root.iterdir()), ([d.name for d in root.iterdir()], [d.name for d in left])


def test_a_zombie_process_counts_as_gone(tmp_path):
    """A killed campaign's workers can stay zombies (unreaped) for a while: their extraction folders
    are stale all the same, and the sweep removes them."""
    from workflows.controllers import _process_alive, sweep_stale_extractions

    child = subprocess.Popen(["true"])
    try:
        deadline = time.monotonic() + 10
        stat = Path(f"/proc/{child.pid}/stat")
        while stat.read_text().rsplit(")", 1)[-1].split()[0] != "Z":  # exited, not reaped: a zombie
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert not _process_alive(child.pid)
        (tmp_path / f"{child.pid}-abc").mkdir()
        (tmp_path / f"{os.getppid()}-def").mkdir()  # a live process's folder stays
        assert sweep_stale_extractions(tmp_path) == [tmp_path / f"{child.pid}-abc"]
        assert [d.name for d in tmp_path.iterdir()] == [f"{os.getppid()}-def"]
    finally:
        child.wait()


def test_sweep_keeps_the_folders_of_live_processes(tmp_path):
    from workflows.controllers import sweep_stale_extractions

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    for name in (f"{dead.pid}-abc", f"{os.getppid()}-def", f"{os.getpid()}-own", "not-a-pid"):
        (tmp_path / name).mkdir()
    removed = sweep_stale_extractions(tmp_path)
    assert [d.name for d in removed] == [f"{dead.pid}-abc"]
    assert sorted(d.name for d in tmp_path.iterdir()) == sorted([f"{os.getppid()}-def", f"{os.getpid()}-own",
                                                                "not-a-pid"])


# --------------------------------------------------------------------------------- shipped workflows

SHIPPED = sorted(f.name for f in LIBRARY.glob("*.yaml"))


def test_library_holds_the_shipped_workflows():
    assert {"fault_matrix.yaml", "student_comparison.yaml", "lyapunov_ablation.yaml", "train_dt.yaml",
            "train_dt_tiny.yaml", "train_dt_cpu1h.yaml", "train_dt_cpu1h_nolyap.yaml", "train_lstm.yaml",
            "train_tcn.yaml", "train_mlp.yaml", "certification_example.yaml", "fault_in_manoeuvre.yaml",
            "sensor_actuator_faults.yaml"} <= set(SHIPPED)


def test_auxiliary_head_arms_change_only_what_their_headers_say():
    """train_dt_aux.yaml is train_dt_fe.yaml with the head (train.aux_weight) in folders of its own;
    train_dt_aux_ail.yaml is train_dt_aux.yaml with rounds 16-18 putting 30 % of the jams on the
    aileron (its range set in the dataset stage, which leaves the expert data's keys as they are);
    train_dt_aux_dih.yaml is train_dt_aux_ail.yaml with dihedral faults in rounds 16-20; train_dt.yaml
    (ships artifacts/) is its run with a weight average and a polish in the gate, which validates rounds 15-20
    on the matrix and the fault families beyond it that the rounds train."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys

    ship, aux, ail = (asdict(load_workflow(n)[0]) for n in ("train_dt_fe.yaml", "train_dt_aux.yaml",
                                                             "train_dt_aux_ail.yaml"))
    assert {k for k in aux["train"] if aux["train"][k] != ship["train"][k]} == {"out", "aux_weight"}
    assert {k for k in aux["dagger"] if aux["dagger"][k] != ship["dagger"][k]} == {"out"}
    assert aux["dataset"] == ship["dataset"] and aux["train"]["aux_weight"] == 0.1
    assert {k for k in ail["train"] if ail["train"][k] != aux["train"][k]} == {"out"}
    assert {k for k in ail["dagger"] if ail["dagger"][k] != aux["dagger"][k]} == {
        "out", "rounds", "airframe_jam_aileron", "airframe_jam_aileron_from_round"}
    assert {k for k in ail["dataset"] if ail["dataset"][k] != aux["dataset"][k]} == {"airframe_jam_aileron_max_norm"}
    pl_aux, pl_ail = load_workflow("train_dt_aux.yaml")[0], load_workflow("train_dt_aux_ail.yaml")[0]
    assert pl_ail.dataset.airframe_keys() == pl_aux.dataset.airframe_keys()  # the same expert data
    for i in range(1, 16):  # rounds 1-15 draw what train_dt_aux.yaml's drew
        assert _round_airframe_keys(pl_ail.dagger, pl_ail.dataset, i) == _round_airframe_keys(
            pl_aux.dagger, pl_aux.dataset, i)
    r16 = _round_airframe_keys(pl_ail.dagger, pl_ail.dataset, 16)
    assert (ail["dagger"]["rounds"], r16["airframe_jam_aileron"], r16["airframe_jam_aileron_max_norm"]) == (18, 0.3, 0.25)
    # train_dt_aux_dih.yaml: train_dt_aux_ail.yaml plus dihedral faults in rounds 16-20
    dih = asdict(load_workflow("train_dt_aux_dih.yaml")[0])
    assert dih["train"] == {**ail["train"], "out": "runs/train/dt_dih"} and dih["dataset"] == ail["dataset"]
    assert {k for k in dih["dagger"] if dih["dagger"][k] != ail["dagger"][k]} == {
        "out", "rounds", "airframe_dihedral", "airframe_dihedral_from_round"}
    pl_dih = load_workflow("train_dt_aux_dih.yaml")[0]
    for i in range(1, 16):
        assert _round_airframe_keys(pl_dih.dagger, pl_dih.dataset, i) == _round_airframe_keys(
            pl_aux.dagger, pl_aux.dataset, i)
    r16 = _round_airframe_keys(pl_dih.dagger, pl_dih.dataset, 16)
    assert r16 == {**_round_airframe_keys(pl_ail.dagger, pl_ail.dataset, 16), "airframe_dihedral": 0.5,
                   "airframe_dihedral_min_scale": -1.5} and dih["dagger"]["rounds"] == 20
    # train_dt.yaml: train_dt_aux_dih.yaml's run (the same folders) with weight averages and extra scenarios in its gate
    ship = asdict(load_workflow("train_dt_dih.yaml")[0])
    assert ship["train"] == dih["train"] and ship["dataset"] == dih["dataset"]
    assert {k for k in ship["dagger"] if ship["dagger"][k] != dih["dagger"][k]} == {
        "validation_averages", "validation_from_round", "validation_final_rounds", "validation_extra_scenarios",
        "validation_envelope", "validation_final_episodes", "polish"}
    assert ship["dagger"]["validation_averages"] == [{"rounds": [15, 18], "weights": [0.3, 0.7]}]
    # the gate's best polished: a tenth of the rounds' rate, as many steps as a round, the hinge at the label;
    # every command fits
    assert ship["dagger"]["polish"] == [{"steps": 300, "lr": 3e-05, "lyapunov_reference": "label",
                                         "kept_commands": [], "kept_weight": 1.0, "self_history": 0.0,
                                         "history_dropout": 0.0}]
    assert (ship["dagger"]["steps"], ship["train"]["lr"]) == (300, 3e-04)
    # the families its rounds train beyond the matrix: aileron jams (16-20), engine faults (12-20)
    assert ship["dagger"]["validation_extra_scenarios"] == ["jammed_aileron", "thrust_loss", "engine_out"]
    assert ship["dagger"]["validation_envelope"] is True  # the candidates fly as they ship
    assert (ship["dagger"]["validation_from_round"], ship["dagger"]["validation_final_rounds"],
            ship["dagger"]["validation_final_top"], ship["dagger"]["validation_final_episodes"]) == (15, [], 1, 50)
    assert ship["export"]["fmu"] == "runs/dih/dt_controller.fmu" and ship["manifest"] == "runs/dih/MANIFEST.json"
    assert ship["export"]["platforms"] == ["linux64", "win64"] and ship["export"]["controller_id"] == "dt"
    for arm in (aux, ail, dih):
        assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if isinstance(v, str))
        assert not arm["manifest"].startswith("artifacts/")


def test_the_shipped_recipe_is_the_kept_polish_arm_exported_into_artifacts():
    """train_dt.yaml: train_dt_ail0_keep.yaml's recipe (train_dt_dih.yaml, the recipe shipped before, with a
    stuck aileron's own command untaught from round 16, 50 semi-wing cases in the gate and its three best
    to the 550, then the full polish and the kept polishes of 300 and 900 steps), in the same folders, with
    its exports and manifest in artifacts/."""
    from dataclasses import asdict

    ship, keep = (asdict(load_workflow(n)[0]) for n in ("train_dt.yaml", "train_dt_ail0_keep.yaml"))
    assert ship["dataset"] == keep["dataset"] and ship["train"] == keep["train"]
    assert ship["dagger"] == keep["dagger"]
    assert ship["export"] == {**keep["export"], **{k: f"artifacts/{v.split('/')[-1]}" for k, v in keep["export"].items()
                                                  if isinstance(v, str) and v.startswith("runs/ail0_keep/")}}
    assert ship["manifest"] == "artifacts/MANIFEST.json" and ship["export"]["fmu"] == "artifacts/dt_controller.fmu"


def test_the_own_history_arm_is_the_shipped_recipe_with_two_more_polishes():
    """train_dt_own.yaml: train_dt.yaml's keys and folders, and two more polishes that learn on histories
    carrying the network's own errors (the full polish's keys and the shipped kept polish's, at 900 steps,
    self_history 0.5); it exports outside artifacts/, into a manifest of its own."""
    from dataclasses import asdict

    ship, own = (asdict(load_workflow(n)[0]) for n in ("train_dt.yaml", "train_dt_own.yaml"))
    assert own["dataset"] == ship["dataset"] and own["train"] == ship["train"]
    assert {k for k in ship["dagger"] if ship["dagger"][k] != own["dagger"][k]} == {"polish"}
    assert own["dagger"]["polish"][:3] == ship["dagger"]["polish"]
    full, kept = own["dagger"]["polish"][3:]
    assert full == {**ship["dagger"]["polish"][0], "steps": 900, "self_history": 0.5}
    assert kept == {**ship["dagger"]["polish"][2], "self_history": 0.5}
    assert all(v.startswith("runs/own/") for v in own["export"].values() if isinstance(v, str) and "/" in v)
    assert own["manifest"] == "runs/own/MANIFEST.json"


def test_the_dropped_history_arm_is_the_shipped_recipe_with_one_more_polish():
    """train_dt_drop.yaml: train_dt.yaml's keys and folders, and one more polish that drops a fifth of the
    command tokens (the full polish's keys at 900 steps, history_dropout 0.2); it exports outside
    artifacts/, into a manifest of its own."""
    from dataclasses import asdict

    ship, drop = (asdict(load_workflow(n)[0]) for n in ("train_dt.yaml", "train_dt_drop.yaml"))
    assert drop["dataset"] == ship["dataset"] and drop["train"] == ship["train"]
    assert {k for k in ship["dagger"] if ship["dagger"][k] != drop["dagger"][k]} == {"polish"}
    assert drop["dagger"]["polish"][:3] == ship["dagger"]["polish"]
    assert drop["dagger"]["polish"][3:] == [{**ship["dagger"]["polish"][0], "steps": 900, "history_dropout": 0.2}]
    assert all(v.startswith("runs/drop/") for v in drop["export"].values() if isinstance(v, str) and "/" in v)
    assert drop["manifest"] == "runs/drop/MANIFEST.json"


def test_wing_arm_is_the_shipped_recipe_with_two_rounds_of_semi_wing_damage():
    """train_dt_wing.yaml: train_dt.yaml's keys but for its folder, two more rounds (21-22) that damage a
    semi-wing in 45 % of the randomized flights and weigh their data ten times, the first flown by the shipped
    recipe's gate average; rounds 1-20 draw what the shipped recipe's drew, and it exports outside artifacts/."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, wing = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_wing.yaml"))
    a, b = asdict(ship), asdict(wing)
    assert b["dataset"] == a["dataset"] and {k for k in a["train"] if a["train"][k] != b["train"][k]} == {"out"}
    assert {k for k in a["dagger"] if a["dagger"][k] != b["dagger"][k]} == {
        "rounds", "airframe_wing", "airframe_wing_from_round", "part_weight", "part_weight_from_round",
        "restart_from", "restart_round", "lyapunov_reference", "lyapunov_reference_from_round"}
    assert (b["dagger"]["lyapunov_reference"], b["dagger"]["lyapunov_reference_from_round"]) == ("label", 21)
    # round 21 flies and continues the gate's average of the shipped recipe (its data on that network's states)
    assert (b["dagger"]["restart_from"], b["dagger"]["restart_round"]) == (a["dagger"]["validation_averages"][0], 21)
    assert (b["dagger"]["rounds"], b["dagger"]["airframe_wing"], b["dagger"]["part_weight"]) == (22, 0.45, 10.0)
    assert b["dagger"]["out"] == a["dagger"]["out"]  # rounds 1-20's data are the shipped recipe's
    for i in range(1, 21):
        assert _round_airframe_keys(wing.dagger, wing.dataset, i) == _round_airframe_keys(ship.dagger, ship.dataset, i)
        assert _round_train_config(wing.dagger, _dt_config(ship), i) == _round_train_config(
            ship.dagger, _dt_config(ship), i)
    r21 = _round_airframe_keys(wing.dagger, wing.dataset, 21)
    assert r21 == {**_round_airframe_keys(ship.dagger, ship.dataset, 20), "airframe_wing": 0.45,
                   "airframe_wing_min_loss": 0.06, "airframe_wing_max_loss": 0.36}
    assert all(not str(v).startswith("artifacts/") for v in b["export"].values() if isinstance(v, str))
    assert not b["manifest"].startswith("artifacts/")


def test_wing_alone_arm_flies_the_family_in_a_round_of_its_own():
    """train_dt_wing_alone.yaml: train_dt_wing.yaml but for its folders and rounds 21-22's mixes: round 21
    damages a semi-wing in 60 % of the randomized flights and draws no other fault, round 22 flies round
    20's mix again; rounds 1-20 draw what the shipped recipe's drew, and it exports outside artifacts/."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, wing, alone = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_wing.yaml",
                                                        "train_dt_wing_alone.yaml"))
    b, c = asdict(wing), asdict(alone)
    assert c["dataset"] == b["dataset"] and {k for k in b["train"] if b["train"][k] != c["train"][k]} == {"out"}
    assert {k for k in b["dagger"] if b["dagger"][k] != c["dagger"][k]} == {
        "out", "airframe_wing", "airframe_wing_from_round", "round_airframes"}
    for i in range(1, 23):
        assert _round_train_config(alone.dagger, _dt_config(ship), i) == _round_train_config(
            wing.dagger, _dt_config(ship), i)
    for i in range(1, 21):
        assert _round_airframe_keys(alone.dagger, alone.dataset, i) == _round_airframe_keys(ship.dagger, ship.dataset, i)
    r20 = _round_airframe_keys(ship.dagger, ship.dataset, 20)
    assert _round_airframe_keys(alone.dagger, alone.dataset, 21) == {
        **{k: r20[k] for k in ("airframe_design", "airframe_sparse", "airframe_sparse_rows")},
        "airframe_wing": 0.6, "airframe_wing_min_loss": 0.06, "airframe_wing_max_loss": 0.36}
    assert _round_airframe_keys(alone.dagger, alone.dataset, 22) == r20
    assert all(not str(v).startswith("artifacts/") for v in c["export"].values() if isinstance(v, str))
    assert not c["manifest"].startswith("artifacts/") and c["dagger"]["out"] != b["dagger"]["out"]


def test_wing_keep_arm_keeps_the_family_in_round_22_and_widens_the_gate():
    """train_dt_wing_keep.yaml: train_dt_wing_alone.yaml but for its folders, round 22 (round 20's mix with
    30 % semi-wing damage drawn first), two more averages with round 21, the gate's three best flying the
    second stage and 50 semi-wing cases in every stage; rounds 1-21 are the wing-alone arm's."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, alone, keep = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_wing_alone.yaml",
                                                        "train_dt_wing_keep.yaml"))
    c, d = asdict(alone), asdict(keep)
    assert d["dataset"] == c["dataset"] and {k for k in c["train"] if c["train"][k] != d["train"][k]} == {"out"}
    assert {k for k in c["dagger"] if c["dagger"][k] != d["dagger"][k]} == {
        "out", "round_airframes", "validation_averages", "validation_final_top", "validation_scenario_episodes"}
    assert d["dagger"]["validation_scenario_episodes"] == {"damaged_wing": 50}
    assert d["dagger"]["validation_final_top"] == 3
    assert d["dagger"]["validation_averages"][0] == c["dagger"]["validation_averages"][0]
    assert [a["rounds"] for a in d["dagger"]["validation_averages"][1:]] == [[15, 18, 21], [18, 21]]
    for i in range(1, 23):
        assert _round_train_config(keep.dagger, _dt_config(ship), i) == _round_train_config(
            alone.dagger, _dt_config(ship), i)
    for i in range(1, 22):
        assert _round_airframe_keys(keep.dagger, keep.dataset, i) == _round_airframe_keys(alone.dagger, alone.dataset, i)
    assert _round_airframe_keys(keep.dagger, keep.dataset, 22) == {
        **_round_airframe_keys(ship.dagger, ship.dataset, 20), "airframe_wing": 0.3, "airframe_wing_min_loss": 0.06,
        "airframe_wing_max_loss": 0.36}
    assert all(not str(v).startswith("artifacts/") for v in d["export"].values() if isinstance(v, str))
    assert not d["manifest"].startswith("artifacts/") and d["dagger"]["out"] != c["dagger"]["out"]


def _arm_changes(ship: dict, arm: dict) -> set[str]:
    """The dagger keys an arm of train_dt.yaml (both as dataclasses.asdict) changes; asserts it keeps the
    dataset and every train key but its folder, and exports and writes its manifest outside artifacts/."""
    assert arm["dataset"] == ship["dataset"]
    assert {k for k in ship["train"] if ship["train"][k] != arm["train"][k]} == {"out"}
    assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if isinstance(v, str))
    assert not arm["manifest"].startswith("artifacts/")
    return {k for k in ship["dagger"] if ship["dagger"][k] != arm["dagger"][k]}


def test_nodih_arm_is_the_shipped_recipe_without_dihedral_rounds():
    """train_dt_nodih.yaml: train_dt.yaml but for its folders, no dihedral faults in rounds 16-20 and a gate
    with 50 semi-wing cases and three finalists; rounds 1-15 are the shipped recipe's, and rounds 16-20
    draw its jams and engine faults; it exports outside artifacts/."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, nodih = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_nodih.yaml"))
    a, b = asdict(ship), asdict(nodih)
    assert _arm_changes(a, b) == {
        "out", "airframe_dihedral", "airframe_dihedral_from_round", "validation_final_top",
        "validation_scenario_episodes"}
    assert b["dagger"]["airframe_dihedral"] is None and b["dagger"]["validation_scenario_episodes"] == {
        "damaged_wing": 50}
    for i in range(1, 21):
        assert _round_train_config(nodih.dagger, _dt_config(ship), i) == _round_train_config(
            ship.dagger, _dt_config(ship), i)
        keys = _round_airframe_keys(ship.dagger, ship.dataset, i)
        keys = {k: v for k, v in keys.items() if not k.startswith("airframe_dihedral")}
        assert _round_airframe_keys(nodih.dagger, nodih.dataset, i) == keys


def test_noail_arm_is_the_shipped_recipe_without_aileron_jam_rounds():
    """train_dt_noail.yaml: train_dt.yaml but for its folders, no aileron jams in rounds 16-20 (their jams are
    rudder jams) and train_dt_nodih.yaml's gate; rounds 1-15 are the shipped recipe's, and rounds 16-20
    draw its dihedral and engine faults; it exports outside artifacts/."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, noail, nodih = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_noail.yaml",
                                                        "train_dt_nodih.yaml"))
    a, b = asdict(ship), asdict(noail)
    assert _arm_changes(a, b) == {
        "out", "airframe_jam_aileron", "airframe_jam_aileron_from_round", "validation_final_top",
        "validation_scenario_episodes"}
    assert b["dagger"]["airframe_jam_aileron"] is None
    gate = ("validation_scenario_episodes", "validation_final_top", "validation_final_episodes", "polish")
    assert all(b["dagger"][k] == asdict(nodih)["dagger"][k] for k in gate)
    for i in range(1, 21):
        assert _round_train_config(noail.dagger, _dt_config(ship), i) == _round_train_config(
            ship.dagger, _dt_config(ship), i)
        keys = _round_airframe_keys(ship.dagger, ship.dataset, i)
        assert _round_airframe_keys(noail.dagger, noail.dataset, i) == (
            keys if i < 16 else {k: v for k, v in keys.items() if not k.startswith("airframe_jam_aileron")})


def test_auxid_arm_is_the_shipped_recipe_with_weighed_parameters_from_round_16():
    """train_dt_auxid.yaml: train_dt.yaml but for its folders, the auxiliary head's per-parameter weights in
    rounds 16-20 and train_dt_nodih.yaml's gate; rounds 1-15 are the shipped recipe's."""
    from dataclasses import asdict, replace

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, auxid = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_auxid.yaml"))
    a, b = asdict(ship), asdict(auxid)
    assert _arm_changes(a, b) == {
        "out", "aux_parameter_weights", "aux_parameter_weights_from_round", "validation_final_top",
        "validation_scenario_episodes"}
    weights = {"aileron.jam": 20.0, "scale.Clda": 10.0, "scale.Clb": 10.0}
    for i in range(1, 21):
        mine, theirs = (_round_train_config(pl.dagger, _dt_config(ship), i) for pl in (auxid, ship))
        assert mine.aux_parameter_weights == (weights if i >= 16 else {})
        assert replace(mine, aux_parameter_weights={}) == theirs
        assert (_round_airframe_keys(auxid.dagger, auxid.dataset, i)
                == _round_airframe_keys(ship.dagger, ship.dataset, i))


def test_ail0_arm_is_the_shipped_recipe_with_the_stuck_aileron_untaught_from_round_16():
    """train_dt_ail0.yaml: train_dt.yaml but for its folders, the stuck aileron's own label at weight 0 in
    rounds 16-20 (the stuck rudder's still centred) and train_dt_nodih.yaml's gate; rounds 1-15 are the
    shipped recipe's, and every round flies the shipped recipe's airframes."""
    from dataclasses import asdict, replace

    from workflows.pipeline import _round_airframe_keys, _round_train_config

    ship, ail0, nodih = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_ail0.yaml",
                                                       "train_dt_nodih.yaml"))
    a, b = asdict(ship), asdict(ail0)
    assert _arm_changes(a, b) == {
        "out", "jammed_label_weights", "jammed_label_weights_from_round", "validation_final_top",
        "validation_scenario_episodes"}
    gate = ("validation_scenario_episodes", "validation_final_top", "validation_final_episodes", "polish")
    assert all(b["dagger"][k] == asdict(nodih)["dagger"][k] for k in gate)
    for i in range(1, 21):
        mine, theirs = (_round_train_config(pl.dagger, _dt_config(ship), i) for pl in (ail0, ship))
        assert mine.jammed_label_weights == ({"aileron": 0.0} if i >= 16 else {})
        assert mine.jammed_label == theirs.jammed_label and replace(mine, jammed_label_weights={}) == theirs
        assert (_round_airframe_keys(ail0.dagger, ail0.dataset, i)
                == _round_airframe_keys(ship.dagger, ship.dataset, i))


def test_ail0_keep_arm_is_the_ail0_arm_with_two_more_polishes_that_keep_three_commands():
    """train_dt_ail0_keep.yaml: train_dt_ail0.yaml's rounds, folders and gate (it resumes that arm), with
    the same polish and two more, 300 and 900 steps, that keep the aileron, rudder and throttle at 4x
    their weight."""
    from dataclasses import asdict

    from workflows.pipeline import Polish

    ail0, keep = (load_workflow(n)[0] for n in ("train_dt_ail0.yaml", "train_dt_ail0_keep.yaml"))
    a, b = asdict(ail0), asdict(keep)
    assert a["dataset"] == b["dataset"] and a["train"] == b["train"]
    assert {k for k in a["dagger"] if a["dagger"][k] != b["dagger"][k]} == {"polish"}
    assert keep.dagger.polish == [ail0.dagger.polish[0]] + [
        Polish(steps=n, lr=3e-5, lyapunov_reference="label", kept_commands=["aileron", "rudder", "throttle"],
               kept_weight=4.0) for n in (300, 900)]
    assert all(str(v).startswith("runs/ail0_keep/") for v in b["export"].values()
               if isinstance(v, str) and v.endswith((".onnx", ".fmu")))
    assert keep.manifest == "runs/ail0_keep/MANIFEST.json"


def test_longpolish_arm_is_the_shipped_recipe_with_two_polishes_under_the_semi_wing_gate():
    """train_dt_longpolish.yaml: train_dt.yaml's rounds (the same train and dagger keys) with
    train_dt_nodih.yaml's gate and polishes of 300 and 1500 steps at 3e-5."""
    from dataclasses import asdict

    ship, lp, nodih = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt_longpolish.yaml",
                                                     "train_dt_nodih.yaml"))
    a, b = asdict(ship), asdict(lp)
    assert _arm_changes(a, b) == {
        "out", "validation_final_top", "validation_scenario_episodes", "polish"}
    assert [(p["steps"], p["lr"]) for p in b["dagger"]["polish"]] == [(300, 3e-5), (1500, 3e-5)]
    assert all(b["dagger"][k] == asdict(nodih)["dagger"][k] for k in ("validation_scenario_episodes",
                                                                      "validation_final_top"))


def _dt_config(pl):
    from workflows.pipeline import _learner

    return _learner(pl)[1]


def test_aux_ablation_flies_the_shipped_dt_beside_each_step_that_led_to_it():
    """aux_ablation.yaml: the shipped DT, the DT shipped before it (train_dt_fe.yaml's export) and the
    rounds the README names, each where `workflows export-round PIPELINE --round I` (or `--average`, for the
    weighting the matrix-only gate shipped) writes it; every DT
    arm is one the model card can name."""
    from training.model_card import TRAINING_ARMS

    fmus = {c.id: c.path for c in load_workflow("aux_ablation.yaml")[0].controllers if c.kind == "fmu"}

    def round_fmu(name: str, i: int) -> str:
        return f"runs/{Path(name).stem}_round{i}/{load_workflow(name)[0].export.controller_id}_round{i}.fmu"

    assert fmus == {"dt": load_workflow("train_dt.yaml")[0].export.fmu,
                    "dt_avg37": "runs/train_dt_average_r15w0_3_r18w0_7/dt_average_r15w0_3_r18w0_7.fmu",
                    "dt_fe": load_workflow("train_dt_fe.yaml")[0].export.fmu,
                    "dt_aux_round15": round_fmu("train_dt_aux.yaml", 15),
                    "dt_ail_round18": round_fmu("train_dt_aux_ail.yaml", 18),
                    "dt_dih_round18": round_fmu("train_dt_aux_dih.yaml", 18)}
    assert set(fmus) <= {a for a, _ in TRAINING_ARMS}


def test_baselines_learn_from_the_dts_data_and_fly_its_last_rounds_faults():
    """train_{lstm,tcn,mlp}.yaml: the expert data and the 20 DAgger rounds of train_dt_dih.yaml, the recipe
    shipped before (the shipped recipe's expert data and rounds 1-15; its rounds 16-20 draw the same airframes),
    then rounds of their own that draw the airframes of the DT's last rounds (the same shares)."""
    from dataclasses import asdict

    from workflows.pipeline import _round_airframe_keys

    pl, ship = (load_workflow(n)[0] for n in ("train_dt_dih.yaml", "train_dt.yaml"))
    assert asdict(pl.dataset) == asdict(ship.dataset)
    for i in range(1, 21):
        assert _round_airframe_keys(pl.dagger, pl.dataset, i) == _round_airframe_keys(ship.dagger, ship.dataset, i)
    last = _round_airframe_keys(pl.dagger, pl.dataset, pl.dagger.rounds)
    assert last["airframe_jam_aileron"] == 0.3 and last["airframe_dihedral"] == 0.5
    for student in ("lstm", "tcn", "mlp"):
        st = load_workflow(f"train_{student}.yaml")[0]
        assert asdict(st.dataset) == asdict(pl.dataset)
        assert st.train.include == [f"{pl.dagger.out}/round-{i}" for i in range(1, pl.dagger.rounds + 1)]
        for i in range(1, st.dagger.rounds + 1):
            assert _round_airframe_keys(st.dagger, st.dataset, i) == last
        assert st.export.fmu == f"artifacts/{student}_controller.fmu" and st.export.platforms == ["linux64", "win64"]


def test_nointegral_arm_is_the_shipped_recipe_to_round_14_without_the_integral_action():
    """train_dt_fe.yaml's round 15 flies with the integral action (joint gate, release 5 s) and round 14 flies its
    large validation stage whatever its rank; train_dt_nointegral.yaml resumes the same folders to
    round 14, without it, and exports outside artifacts/, into a manifest of its own; integral_ablation.yaml
    flies the two."""
    from dataclasses import asdict

    ship, arm = (asdict(load_workflow(n)[0]) for n in ("train_dt_fe.yaml", "train_dt_nointegral.yaml"))
    assert ship["dataset"] == arm["dataset"] and ship["train"] == arm["train"]
    changed = {k for k in arm["dagger"] if arm["dagger"][k] != ship["dagger"][k]}
    assert changed == {"rounds", "integral_action", "integral_action_from_round", "validation_final_rounds"}
    dg = ship["dagger"]
    assert (dg["rounds"], arm["dagger"]["rounds"], dg["integral_action_from_round"], dg["validation_final_rounds"]) == (
        15, 14, 15, [14])
    assert arm["dagger"]["integral_action"] is None
    assert (dg["integral_action"]["gain_scale"], dg["integral_action"]["release_tau_s"], dg["integral_action"]["gate"]) == (
        0.5, 5.0, "all")
    assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if isinstance(v, str))
    assert arm["manifest"] == "runs/nointegral/MANIFEST.json"
    fmus = {c.id: c.path for c in load_workflow("integral_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt": ship["export"]["fmu"], "dt_nointegral": arm["export"]["fmu"]}


def test_paper_airframe_pipelines_differ_only_where_documented():
    """train_dt_paper_airframes.yaml (the recipe of the DT shipped before the airframe mixture) is
    train_dt_cpu1h.yaml's recipe with more DAgger rounds, run in folders of its own; the ablation twin
    changes only the Lyapunov weight, its own training folders and where it exports."""
    from dataclasses import asdict

    full, arm, abl = (asdict(load_workflow(n)[0]) for n in
                      ("train_dt_paper_airframes.yaml", "train_dt_cpu1h.yaml", "train_dt_cpu1h_nolyap.yaml"))

    def but(d, *keys):
        return {k: v for k, v in d.items() if k not in keys}

    assert but(full["dataset"], "out") == but(arm["dataset"], "out") and arm["dataset"] == abl["dataset"]
    assert but(full["train"], "out") == but(arm["train"], "out")
    assert but(full["dagger"], "rounds", "out") == but(arm["dagger"], "rounds", "out")
    assert full["dagger"]["rounds"] > arm["dagger"]["rounds"] == abl["dagger"]["rounds"]
    folders = [(w["dataset"]["out"], w["train"]["out"], w["dagger"]["out"]) for w in (full, arm, abl)]
    assert not set(folders[0]) & set(folders[1] + folders[2])  # the full run resumes nothing of the ablation's
    assert full["dataset"]["airframe_design"] == full["dataset"]["airframe_sparse"] == 0.0  # the paper's draws
    assert full["train"]["action_tokens"] is False
    assert all(not str(v).startswith("artifacts/") for v in full["export"].values() if v)
    assert arm["manifest"] == abl["manifest"] == "runs/ablation/MANIFEST.json"
    assert arm["train"]["lyapunov_gamma"] > 0 and abl["train"]["lyapunov_gamma"] == 0
    assert {k for k in arm["train"] if arm["train"][k] != abl["train"][k]} == {"lyapunov_gamma", "out"}
    assert {k for k in arm["dagger"] if arm["dagger"][k] != abl["dagger"][k]} == {"out"}
    assert abl["export"]["controller_id"] == "dt_no_lyapunov"


def test_plain_dt_pipeline_is_the_jam_recipe_with_three_rounds_flown_half_jammed():
    """train_dt_plain.yaml (shipped before train_dt.yaml) is train_dt_jam.yaml with three more DAgger rounds that jam
    the rudder in half of their randomized flights, in the same folders (its first seven rounds are
    the jam arm's); the jam arm is the no-jam recipe plus jams; the jam-windows arm continues the
    shipped recipe in the same folders and exports elsewhere."""
    from dataclasses import asdict

    ship, jam, nojam, windows = (asdict(load_workflow(n)[0]) for n in
                                 ("train_dt_plain.yaml", "train_dt_jam.yaml", "train_dt_nojam.yaml",
                                  "train_dt_jam_windows.yaml"))

    def diff(a, b):
        return {k for k in a if a[k] != b[k]}

    assert ship["dataset"] == jam["dataset"] and ship["train"] == jam["train"]
    assert diff(ship["dagger"], jam["dagger"]) == {"rounds", "airframe_jam", "airframe_jam_from_round",
                                                   "validation_final_episodes"}
    assert ship["dagger"]["validation_final_episodes"] == 100 and ship["dagger"]["validation_final_top"] == 3
    assert (jam["dagger"]["rounds"], ship["dagger"]["rounds"]) == (7, 10)
    assert ship["dagger"]["airframe_jam_from_round"] == 8 and ship["dagger"]["airframe_jam"] == 0.5
    assert diff(jam["dataset"], nojam["dataset"]) == {"out", "airframe_jam"} and jam["dataset"]["airframe_jam"] == 0.2
    assert diff(jam["train"], nojam["train"]) == {"out"} and diff(jam["dagger"], nojam["dagger"]) == {"out"}
    assert ship["export"]["fmu"] == "runs/plain/dt_controller.fmu" and ship["manifest"] == "runs/plain/MANIFEST.json"
    assert windows["dataset"] == ship["dataset"] and windows["train"] == ship["train"]
    assert diff(windows["dagger"], ship["dagger"]) == {"rounds", "jam_window_fraction", "jam_window_from_round",
                                                       "validation_final_episodes"}
    assert windows["dagger"]["jam_window_from_round"] == ship["dagger"]["rounds"] + 1
    for arm in (ship, jam, nojam, windows):
        assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if v)
        assert arm["manifest"].startswith("runs/")


def test_margin_arm_is_the_plain_recipe_under_the_command_margin():
    """train_dt_margin.yaml shares the plain recipe's data and first training configuration and
    changes only its folders, the command margin of its ten rounds and where it exports."""
    from dataclasses import asdict

    ship, arm = (asdict(load_workflow(n)[0]) for n in ("train_dt_plain.yaml", "train_dt_margin.yaml"))

    def diff(a, b):
        return {k for k in a if a[k] != b[k]}

    assert arm["dataset"] == ship["dataset"] and diff(arm["train"], ship["train"]) == {"out"}
    assert diff(arm["dagger"], ship["dagger"]) == {"out", "command_margin"}
    assert (arm["dagger"]["rounds"], arm["dagger"]["command_margin"], arm["dagger"]["command_margin_from_round"],
            arm["dagger"]["validation_final_top"]) == (10, 0.1, 1, 3)
    assert ship["dagger"]["command_margin"] is None and ship["train"]["command_margin"] == 0.0
    assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if v)
    assert arm["manifest"].startswith("runs/")
    fmus = {c.id: c.path for c in load_workflow("margin_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt_plain": ship["export"]["fmu"], "dt_margin": arm["export"]["fmu"]}


def test_engine_arm_is_the_margin_arm_plus_three_engine_fault_rounds():
    """train_dt_engine.yaml shares the margin arm's folders (so each resumes the other's rounds 1-10),
    adds rounds 11-13 that draw engine faults and may ship only one of them."""
    from dataclasses import asdict

    margin, arm = (asdict(load_workflow(n)[0]) for n in ("train_dt_margin.yaml", "train_dt_engine.yaml"))
    assert arm["dataset"] == margin["dataset"] and arm["train"] == margin["train"]
    assert {k for k in arm["dagger"] if arm["dagger"][k] != margin["dagger"][k]} == {
        "rounds", "airframe_jam_to_round", "airframe_engine", "airframe_engine_from_round", "validation_final_episodes",
        "validation_from_round"}
    dg = arm["dagger"]
    assert (dg["rounds"], dg["airframe_engine_from_round"], dg["validation_from_round"], dg["airframe_jam_to_round"]) == (
        13, 11, 11, 10)
    assert all(arm["export"][k].startswith("runs/engine/") for k in ("onnx", "fmu", "lyapunov_onnx", "attention_onnx"))
    fmus = {c.id: c.path for c in load_workflow("engine_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt_plain": "runs/plain/dt_controller.fmu", "dt_margin": "runs/margin10/dt_controller.fmu",
                    "dt_engine": arm["export"]["fmu"]}


def test_fe_dt_pipeline_is_the_margin_arm_plus_centred_label_and_fine_error_rounds():
    """train_dt_fe.yaml (shipped artifacts/ until 2026-12-24, now runs/fe/): the margin arm's data and first
    training, its rounds 1-10 (in folders of its own), then rounds 11-15 with the jammed surface's label
    centred (12-15 with engine faults, 13-15 with the fine error features); only rounds 13-15 may ship,
    the best of the first stage flies 800 cases. train_dt_jamlabel.yaml (whose round 12 shipped before) and
    train_dt_rounds.yaml are the same recipe without the fine error features, in folders of their own."""
    from dataclasses import asdict

    margin, ship, r13, rounds = (asdict(load_workflow(n)[0]) for n in (
        "train_dt_margin.yaml", "train_dt_fe.yaml", "train_dt_jamlabel.yaml", "train_dt_rounds.yaml"))
    assert ship["dataset"] == margin["dataset"]
    assert {k for k in ship["train"] if ship["train"][k] != margin["train"][k]} == {"out"}
    assert {k for k in ship["dagger"] if ship["dagger"][k] != margin["dagger"][k]} == {
        "out", "rounds", "airframe_engine", "airframe_engine_from_round", "jammed_label", "jammed_label_from_round",
        "fine_errors", "fine_errors_from_round", "validation_final_top", "validation_from_round", "integral_action",
        "integral_action_from_round", "validation_final_rounds"}
    dg = ship["dagger"]
    assert (dg["rounds"], dg["jammed_label"], dg["jammed_label_from_round"], dg["airframe_engine_from_round"],
            dg["fine_errors"], dg["fine_errors_from_round"], dg["validation_from_round"],
            dg["validation_final_episodes"], dg["validation_final_top"]) == (
        15, "center", 11, 12, [20.0, 0.035, 4.0], 13, 13, 100, 1)
    assert ship["export"]["fmu"] == "runs/fe/dt_controller.fmu" and ship["manifest"] == "runs/fe/MANIFEST.json"
    for arm in (r13, rounds):
        assert arm["dataset"] == ship["dataset"] and arm["dagger"]["fine_errors"] is None
    assert {k for k in rounds["dagger"] if rounds["dagger"][k] != ship["dagger"][k]} == {
        "out", "fine_errors", "fine_errors_from_round", "validation_from_round", "validation_final_episodes",
        "integral_action", "integral_action_from_round", "validation_final_rounds"}
    assert (r13["dagger"]["rounds"], r13["dagger"]["airframe_jam_to_round"]) == (13, 12)
    assert all(r13["export"][k].startswith("runs/jamlabel/") for k in ("onnx", "fmu", "lyapunov_onnx",
                                                                        "attention_onnx"))
    fmus = {c.id: c.path for c in load_workflow("jam_label_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt_round12": r13["export"]["fmu"], "dt_plain": load_workflow("train_dt_plain.yaml")[0].export.fmu,
                    "dt_margin": "runs/margin10/dt_controller.fmu",
                    "dt_engine": load_workflow("train_dt_engine.yaml")[0].export.fmu}
    fmus = {c.id: c.path for c in load_workflow("fine_errors_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt": ship["export"]["fmu"], "dt_round12": r13["export"]["fmu"],
                    "dt_engine": load_workflow("train_dt_engine.yaml")[0].export.fmu}


def test_no_jam_dt_pipeline_differs_from_the_paper_airframes_recipe_where_documented():
    """train_dt_nojam.yaml (shipped until 2026-12-16) changes the airframe distribution, turns the
    command tokens on, flies fewer design-airframe DAgger flights and validates on 80 cases; its
    no-command-tokens arm changes only the tokens and its folders."""
    from dataclasses import asdict

    ship, paper, notok = (asdict(load_workflow(n)[0]) for n in
                          ("train_dt_nojam.yaml", "train_dt_paper_airframes.yaml", "train_dt_no_command_tokens.yaml"))

    def diff(a, b):
        return {k for k in a if a[k] != b[k]}

    assert diff(ship["dataset"], paper["dataset"]) == {"out", "airframe_design", "airframe_sparse"}
    assert 0 < ship["dataset"]["airframe_design"] and 0 < ship["dataset"]["airframe_sparse"]
    assert ship["dataset"]["airframe_design"] + ship["dataset"]["airframe_sparse"] < 1  # all-rows draws stay
    assert diff(ship["train"], paper["train"]) == {"out", "action_tokens"} and ship["train"]["action_tokens"]
    assert diff(ship["dagger"], paper["dagger"]) == {"out", "nominal_fraction", "validation_episodes"}
    assert ship["dagger"]["validation_episodes"] == 10
    assert ship["export"]["fmu"] == "runs/nojam/dt_controller.fmu" and ship["manifest"] == "runs/nojam/MANIFEST.json"
    assert notok["dataset"] == ship["dataset"]  # the arm resumes the shipped run's expert data
    assert diff(notok["train"], ship["train"]) == {"out", "action_tokens"} and not notok["train"]["action_tokens"]
    assert diff(notok["dagger"], ship["dagger"]) == {"out"}
    assert all(not str(v).startswith("artifacts/") for v in notok["export"].values() if v)
    assert notok["manifest"].startswith("runs/")



def test_distribution_arm_changes_only_the_airframe_mixture_and_its_folders():
    from dataclasses import asdict

    ship, arm = (asdict(load_workflow(n)[0]) for n in ("train_dt_nojam.yaml", "train_dt_allrows40.yaml"))
    diff = lambda a, b: {k for k in a if a[k] != b[k]}  # noqa: E731
    assert diff(arm["dataset"], ship["dataset"]) == {"out", "airframe_design", "airframe_sparse"}
    assert arm["dataset"]["airframe_design"] + arm["dataset"]["airframe_sparse"] == pytest.approx(0.6)
    assert diff(arm["train"], ship["train"]) == {"out"} and diff(arm["dagger"], ship["dagger"]) == {"out"}
    assert all(not str(v).startswith("artifacts/") for v in arm["export"].values() if v)
    fmus = {c.id: c.path for c in load_workflow("training_ablation.yaml")[0].controllers if c.kind == "fmu"}
    assert fmus == {"dt_plain": load_workflow("train_dt_plain.yaml")[0].export.fmu, "dt_nojam": ship["export"]["fmu"],
                    "dt_jam": load_workflow("train_dt_jam.yaml")[0].export.fmu,
                    "dt_paper_airframes": load_workflow("train_dt_paper_airframes.yaml")[0].export.fmu}


def test_long_training_experiment_is_the_paper_airframes_recipe_with_more_steps_apart_from_artifacts():
    """train_dt_long.yaml changes only the training budget and the validation size of the paper-airframes
    recipe, shares its expert dataset folder, resumes nothing else of its run, never writes artifacts/."""
    from dataclasses import asdict

    full, long = (asdict(load_workflow(n)[0]) for n in ("train_dt_paper_airframes.yaml", "train_dt_long.yaml"))
    assert long["dataset"] == full["dataset"]
    assert {k for k in full["train"] if full["train"][k] != long["train"][k]} == {"out", "steps"}
    assert {k for k in full["dagger"] if full["dagger"][k] != long["dagger"][k]} == {"out", "steps",
                                                                                      "validation_episodes"}
    assert long["train"]["steps"] == 3 * full["train"]["steps"]
    assert long["dagger"]["steps"] == 2 * full["dagger"]["steps"]
    assert not {full["train"]["out"], full["dagger"]["out"]} & {long["train"]["out"], long["dagger"]["out"]}
    assert long["manifest"] == "runs/long/MANIFEST.json"
    assert all(not str(v).startswith("artifacts/") for v in long["export"].values())


def test_lyapunov_ablation_flies_the_two_arms_or_names_the_missing_fmus(tmp_path, capsys):
    wf, _, _ = load_workflow("lyapunov_ablation.yaml")
    arms = {c.id: c.path for c in wf.controllers if c.kind == "fmu"}
    assert arms == {"dt": "runs/ablation/dt_controller.fmu",
                    "dt_no_lyapunov": "runs/ablation/dt_no_lyapunov_controller.fmu"}
    for arm, pipeline in (("dt", "train_dt_cpu1h.yaml"), ("dt_no_lyapunov", "train_dt_cpu1h_nolyap.yaml")):
        assert load_workflow(pipeline)[0].export.fmu == arms[arm]
    root = Path(__file__).resolve().parents[2]
    missing = [p for p in arms.values() if not (root / p).is_file()]
    if missing:
        rc, err = _err_run(capsys, "lyapunov_ablation.yaml", "--out", str(tmp_path / "out"))
        assert rc == 2 and all(f"FMU {m!r}" in err for m in missing) and "not found" in err, err


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_workflow_validates(name, capsys):
    assert main(["validate", name]) == 0
    out = capsys.readouterr().out
    assert ("valid pipeline" if name.startswith("train_") else "valid workflow") in out


def test_student_comparison_runs_or_names_the_missing_fmus(tmp_path, capsys):
    wf, path, _ = load_workflow("student_comparison.yaml")
    assert {c.id for c in wf.controllers} == {"dt", "lstm", "tcn", "mlp", "fcs"}
    assert wf.scenarios == ["nominal", "damaged_wing"]
    root = Path(__file__).resolve().parents[2]
    missing = [c.path for c in wf.controllers if c.kind == "fmu" and not (root / c.path).is_file()]
    out = tmp_path / "out"
    if not missing:  # the shipped student FMUs fly it at tiny size
        assert main(["run", "student_comparison.yaml", "--out", str(out), "--episodes", "1", "--steps", "30",
                     "--workers", "2"]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert set(summary["scenarios"]["nominal"]) == {"dt", "lstm", "tcn", "mlp", "fcs"}
        assert (out / "attention").is_dir() or "attention" in (out / "report.md").read_text()
        return
    rc, err = _err_run(capsys, "student_comparison.yaml", "--out", str(out))
    assert rc == 2 and all(f"FMU {m!r}" in err for m in missing) and "not found" in err, err
    assert not out.exists()


def test_fault_in_manoeuvre_flies_the_matrix_faults_inside_the_manoeuvre_on_other_seeds(tmp_path):
    """fault_in_manoeuvre.yaml: the matrix's scenarios and controllers, the fault after the set-point
    change and before the manoeuvre ends (workflows.label_gap.SETTLE_S), seeds apart from the
    matrix's; its flights carry that timing, and every scenario has a crash and a return requirement."""
    from workflows.label_gap import SETTLE_S

    wf, _, _ = load_workflow("fault_in_manoeuvre.yaml")
    fm, _, _ = load_workflow("fault_matrix.yaml")
    assert wf.scenarios == fm.scenarios
    assert {c.id for c in wf.controllers} == {"dt", "fcs", "teacher_anchored"}
    assert wf.setpoint_time_s < wf.fault_time_s < wf.setpoint_time_s + SETTLE_S
    assert fm.fault_time_s < fm.setpoint_time_s  # the matrix's order, reversed here
    assert not set(range(wf.seed, wf.seed + wf.episodes)) & set(range(fm.seed, fm.seed + fm.episodes))
    by = {(r.scenario, r.metric) for r in wf.requirements if r.controller == "dt"}
    assert by == {(s, m) for s in wf.scenarios for m in ("crash_rate", "return_mean")}
    out = tmp_path / "fim"
    assert main(["run", "fault_in_manoeuvre.yaml", "--out", str(out), "--episodes", "1", "--steps", "400",
                 "--workers", "2", "--no-gate"]) == 0
    ep = json.loads((out / "episodes" / f"broken_aileron__fcs__seed{wf.seed:05d}.json").read_text())
    assert (ep["spec"]["fault_time_s"], ep["spec"]["setpoint_time_s"], ep["spec"]["seed"]) == (35.0, 20.0, wf.seed)


def test_fault_matrix_runs_at_tiny_size(tmp_path):
    out = tmp_path / "fm"
    rc = main(["run", "fault_matrix.yaml", "--out", str(out), "--episodes", "1", "--steps", "120", "--workers", "2"])
    summary = json.loads((out / "summary.json").read_text())
    failed = [k for k, v in summary["requirements"].items() if v != "pass"]
    assert failed and rc == 3  # 12 s flights fail the return requirements: the gate's status, all written
    assert main(["run", "fault_matrix.yaml", "--out", str(out), "--episodes", "1", "--steps", "120",
                 "--workers", "2", "--no-gate"]) == 0  # resumed: nothing to fly, same verdicts, exit 0
    assert json.loads((out / "summary.json").read_text())["requirements"] == summary["requirements"]
    wf, _, _ = load_workflow("fault_matrix.yaml")
    assert set(summary["scenarios"]) == set(wf.scenarios) and len(wf.scenarios) == 8
    for s in wf.scenarios:
        ep = json.loads((out / "episodes" / f"{s}__fcs__seed00000.json").read_text())
        assert ep["spec"]["steps"] == 120 and (ep["steps"] == 120 or ep["crashed"])
    assert set(summary["requirements"]) == {r.id for r in wf.requirements}
    assert (out / "report.html").is_file() and (out / "evidence" / "fmu_validation.log").is_file()


# --------------------------------------------------------------------------------- Ray session, unit


class _FakeRay:
    def __init__(self):
        self.calls: list = []
        self.up = False

    def is_initialized(self):
        return self.up

    def init(self, **kw):
        self.calls.append(("init", kw))
        self.up = True

    def shutdown(self):
        self.calls.append(("shutdown",))
        self.up = False


def test_ray_session_starts_local_ray_and_shuts_it_down_on_interrupt(monkeypatch):
    from workflows.executors import ray_session

    fake = _FakeRay()
    monkeypatch.setitem(sys.modules, "ray", fake)
    with pytest.raises(KeyboardInterrupt), ray_session(workers=2):
        raise KeyboardInterrupt
    assert fake.calls == [("init", {"num_cpus": 2, "include_dashboard": False}), ("shutdown",)]
    fake.calls.clear()
    with ray_session(address="127.0.0.1:6379"):
        pass
    assert fake.calls == [("init", {"address": "127.0.0.1:6379"}), ("shutdown",)]
    fake.calls.clear()
    fake.up = True  # the caller's own ray.init(): used, never shut down
    with ray_session(workers=2):
        pass
    assert fake.calls == []


def test_report_plots_lyapunov_energy(tmp_path):
    import onnx
    from onnx import TensorProto, helper

    # V(s) = sum(s^2): a stand-in with the contract of training/lyapunov.py (input s [1, 7], output V [1])
    g = helper.make_graph([helper.make_node("Mul", ["s", "s"], ["sq"]),
                           helper.make_node("ReduceSum", ["sq"], ["V"], keepdims=0)], "V",
                          [helper.make_tensor_value_info("s", TensorProto.FLOAT, [1, 7])],
                          [helper.make_tensor_value_info("V", TensorProto.FLOAT, [1])])
    onnx.save(helper.make_model(g, opset_imports=[helper.make_opsetid("", 13)]), tmp_path / "V.onnx")
    p = _write(tmp_path, GOOD + "lyapunov_onnx: V.onnx\nfault_time_s: 2.0\nsetpoint_time_s: 3.0\n")
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out), "--workers", "1"]) == 0
    page = (out / "report.html").read_text()
    assert page.count("Lyapunov energy</h3>") == 2  # one per scenario
    md = (out / "report.md").read_text()
    table = md[md.index("## Lyapunov energy after the fault"):].split("\n\n")[2].splitlines()[2:]
    assert len(table) == 2  # a row per scenario and controller (one controller here)
    assert all(float(row.split("|")[4]) > 0 and row.split("|")[5].strip().endswith("%") for row in table)


def test_energy_after_the_fault():
    from workflows.report import energy_after_fault

    t = np.arange(6) * 0.1
    mean, share = energy_after_fault(t, np.array([9.0, 9.0, 4.0, 3.0, 5.0, 1.0]), fault_time_s=0.2)
    assert mean == pytest.approx(13.0 / 4) and share == pytest.approx(2 / 3)  # 4 -> 3 -> 5 -> 1
    assert energy_after_fault(t[:2], np.array([1.0, 2.0]), fault_time_s=0.2) is None  # lost before the fault


def test_lyapunov_energy_along_a_trajectory():
    from workflows.report import lyapunov_energy

    class SquareNorm:  # an onnxruntime-like session computing V = ||s||^2
        def get_inputs(self):
            return [type("I", (), {"name": "s"})()]

        def run(self, _, feeds):
            return [np.array([float(np.sum(feeds["s"] ** 2))])]

    traj = {"h_ref_ft": [100.0, 0.0], "h_ft": [0.0, 0.0], "psi_ref_rad": [3.0, 0.0], "psi_rad": [-3.0, 0.0],
            "vt_ref_fps": [0.0, 0.0], "vt_fps": [0.0, 0.0], "phi_rad": [0.0, 0.0], "p_rad_s": [0.0, 0.0],
            "q_rad_s": [0.0, 0.0], "r_rad_s": [0.0, 1.0]}
    v = lyapunov_energy(traj, SquareNorm())
    wrapped = 6.0 - 2 * np.pi  # heading error wraps to [-pi, pi)
    np.testing.assert_allclose(v, [100.0**2 + wrapped**2, 1.0], rtol=1e-5)


# --------------------------------------------------------------------------------- windowed requirements

WINDOWED = GOOD.replace("steps: 60", "steps: 300") + """\
  - id: W1
    text: heading error from 2 s after the fault to 5 s after it
    metric: rms_psi_deg
    scenario: damaged_wing
    controller: fcs
    max: 90.0
    window: {event: fault, start_s: 2.0, end_s: 5.0}
  - id: W2
    text: bank after the set-point change
    metric: max_bank_deg
    scenario: damaged_wing
    controller: fcs
    max: 0.0001
    window: {event: setpoint, start_s: 0.0}
"""


def test_windowed_requirements_read_the_window_of_each_flight(tmp_path, capsys):
    import pyarrow.parquet as pq

    p, out = _write(tmp_path, WINDOWED), tmp_path / "out"
    rc, _ = _err_run(capsys, str(p), "--out", str(out))
    assert rc == 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["requirements"] == {"R1": "pass", "W1": "pass", "W2": "fail"}
    trace = json.loads((out / "evidence" / "requirements_trace.json").read_text())
    w1 = next(r for r in (trace if isinstance(trace, list) else trace["requirements"]) if r["id"] == "W1")
    t = pq.read_table(out / "trajectories" / "damaged_wing__fcs__seed00000.parquet").to_pydict()
    time = np.array(t["time_s"])
    m = (time >= 12.0 - 1e-9) & (time <= 15.0 + 1e-9)
    e = np.degrees((np.array(t["psi_ref_rad"]) - np.array(t["psi_rad"]) + np.pi) % (2 * np.pi) - np.pi)[m]
    assert w1["value"] == pytest.approx(float(np.sqrt(np.mean(e * e))), rel=1e-12)
    assert w1["value"] != summary["scenarios"]["damaged_wing"]["fcs"]["rms_psi_deg"]
    assert w1["window"] == {"event": "fault", "start_s": 2.0, "end_s": 5.0}
    assert "rms_psi_deg from 2 s to 5 s after fault" in (out / "report.md").read_text()


def test_a_flight_that_ends_before_its_window_has_no_value(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from workflows.run import windowed_value
    from workflows.schema import Requirement, Window

    wf = load_workflow(str(_write(tmp_path, WINDOWED)))[0]
    (tmp_path / "trajectories").mkdir()
    n = 80  # crashed at 8 s: before the window (12-15 s) ends
    cols = {k: np.zeros(n) for k in ("h_ft", "psi_rad", "vt_fps", "alpha_rad", "phi_rad", "nz_g", "h_ref_ft",
                                     "psi_ref_rad", "vt_ref_fps")}
    cols["time_s"] = np.arange(n) * 0.1
    pq.write_table(pa.table(cols), tmp_path / "trajectories" / "damaged_wing__fcs__seed00000.parquet")
    r = Requirement("X", "x", "rms_psi_deg", "damaged_wing", "fcs", max=1.0, window=Window("fault", 2.0, 5.0))
    assert windowed_value(tmp_path, wf, r, "fcs") is None


@pytest.mark.parametrize("window, metric, needle", [
    ("{event: fault, start_s: 1.0}", "crash_rate", "metric 'crash_rate' has no windowed form"),
    ("{event: landing, start_s: 1.0}", "rms_psi_deg", "window.event: 'landing' is not one of start, fault, setpoint"),
    ("{event: fault, start_s: 5.0, end_s: 2.0}", "rms_psi_deg", "window.end_s: 2.0 must be a finite time > start_s"),
    ("{event: fault, start_s: 500.0}", "rms_psi_deg", "starts at 510 s, after the flights end (30 s)"),
    ("{event: fault, begin: 1.0}", "rms_psi_deg", "window.begin: unknown key"),
])
def test_bad_windows_are_refused_with_their_key(tmp_path, capsys, window, metric, needle):
    text = WINDOWED.replace("window: {event: fault, start_s: 2.0, end_s: 5.0}", f"window: {window}") \
        .replace("metric: rms_psi_deg", f"metric: {metric}")
    out = tmp_path / "out"
    rc, err = _err_run(capsys, str(_write(tmp_path, text)), "--out", str(out))
    assert rc == 2 and needle in err and "requirements" in err
    assert not out.exists()


# --------------------------------------------------------------------------------- user-defined faults

USER_FAULTS = """\
workflow: user_faults
episodes: 1
steps: 300
scenarios: [nominal, half_rudder_jam, weak_elevator, weak_engine, rudder_hardover, thrust_loss]
faults:
  weak_engine:
    title: Engine at 30 % thrust
    parameters: {engine.thrust_scale: 0.3}
  rudder_hardover:
    title: Rudder runs away to 10 % of its travel on a slow servo
    parameters: {rudder.runaway: 1, rudder.runaway_norm: 0.1, rudder.rate_scale: 0.5}
  half_rudder_jam:
    title: Rudder jammed at 5 deg
    parameters: {rudder.jam: 1.0, rudder.jam_norm: 0.2}
    notes: a user's fault
  weak_elevator:
    title: Elevator at 40 % effectiveness, half severity
    parameters: {scale.Cmde: 0.4, scale.CLde: 0.4}
    severity: 0.5
controllers:
  - id: fcs
    kind: fcs
"""


def test_user_defined_faults_fly_beside_the_built_in_ones(tmp_path, capsys):
    from plant.faults import get_scenario

    p = _write(tmp_path, USER_FAULTS)
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out), "--workers", "2"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    ret = {s: summary["scenarios"][s]["fcs"]["return_mean"] for s in summary["scenarios"]}
    assert ret["half_rudder_jam"] < ret["nominal"] - 1.0  # the jam costs the FCS return after 10 s
    assert ret["weak_engine"] < ret["nominal"] and ret["rudder_hardover"] < ret["nominal"]  # engine, actuator kinds
    assert ret["thrust_loss"] != ret["nominal"]  # a built-in example of the kind, beside the user's
    assert dict(get_scenario("weak_elevator").parameters) == {"scale.Cmde": 0.7, "scale.CLde": 0.7}  # severity 0.5
    assert main(["list", "scenarios", str(p)]) == 0
    listed = capsys.readouterr().out
    assert "half_rudder_jam" in listed and "rudder.jam_norm = 0.2" in listed and "at severity 0.5" in listed
    assert "rudder.runaway_norm = 0.1" in listed


@pytest.mark.parametrize("edit, needle", [
    (("engine.thrust_scale: 0.3", "engine.thrust_scale: 2.0"),
     "faults.weak_engine.parameters.engine.thrust_scale: physical parameter 'engine.thrust_scale' = 2.0 is outside"),
    (("rudder.rate_scale: 0.5", "rudder.rate_scale: 0"), "faults.rudder_hardover.parameters.rudder.rate_scale"),
    (("rudder.runaway: 1,", "rudder.run_away: 1,"), "faults.rudder_hardover.parameters.rudder.run_away: unknown"),
    (("rudder.jam_norm: 0.2", "rudder.jam_nrm: 0.2"), "faults.half_rudder_jam.parameters.rudder.jam_nrm: unknown"),
    (("rudder.jam_norm: 0.2", "rudder.jam_norm: 1.5"), "faults.half_rudder_jam.parameters.rudder.jam_norm"),
    (("scale.Cmde: 0.4", "scale.Cmde: .nan"), "faults.weak_elevator.parameters.scale.Cmde"),
    (("severity: 0.5", "severity: 2.0"), "faults.weak_elevator: fault 'weak_elevator': severity = 2.0 is outside"),
    (("  weak_elevator:\n", "  damaged_wing:\n"), "faults.damaged_wing: fault 'damaged_wing' is a built-in"),
    (("[nominal, half_rudder_jam", "[nominal, half_rudder_jamm"), "unknown scenario 'half_rudder_jamm'"),
    (("    title: Rudder jammed at 5 deg\n", ""), "faults.half_rudder_jam: missing required key(s) title"),
])
def test_bad_user_faults_are_refused_with_their_key(tmp_path, capsys, edit, needle):
    p = _write(tmp_path, USER_FAULTS.replace(*edit))
    out = tmp_path / "out"
    rc, err = _err_run(capsys, str(p), "--out", str(out))
    assert rc == 2 and needle in err and str(p) in err, err
    assert not out.exists()


SENSOR_FAULTS = """\
workflow: sensor_faults
episodes: 1
steps: 300
scenarios: [nominal, heading_bias, airspeed_dropout]
faults:
  heading_bias:
    title: Heading reads 10 deg high
    sensors: [{signal: psi_rad, kind: bias, value: 0.1745}]
  airspeed_dropout:
    title: Airspeed lost
    sensors: [{signal: vt_fps, kind: dropout}]
controllers:
  - id: fcs
    kind: fcs
  - id: teacher
    kind: teacher
"""


def test_sensor_faults_mislead_the_controller_but_not_the_teacher_or_the_metrics(tmp_path):
    p = _write(tmp_path, SENSOR_FAULTS)
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out), "--workers", "2"]) == 0
    cells = json.loads((out / "summary.json").read_text())["scenarios"]
    teacher = {s: cells[s]["teacher"]["return_mean"] for s in cells}
    assert teacher["heading_bias"] == teacher["nominal"] == teacher["airspeed_dropout"]  # reads the truth
    assert cells["heading_bias"]["fcs"]["return_mean"] < cells["nominal"]["fcs"]["return_mean"] - 1.0
    assert cells["airspeed_dropout"]["fcs"]["return_mean"] != cells["nominal"]["fcs"]["return_mean"]


@pytest.mark.parametrize("edit, needle", [
    (("signal: psi_rad", "signal: heading"), "faults.heading_bias.sensors[0]: sensor fault on 'heading': not a "
                                              "measured signal"),
    (("kind: dropout", "kind: lost"), "faults.airspeed_dropout.sensors[0]: sensor fault kind 'lost'"),
    (("value: 0.1745", "valu: 0.1745"), "faults.heading_bias.sensors[0].valu: unknown key"),
])
def test_bad_sensor_faults_are_refused_with_their_key(tmp_path, capsys, edit, needle):
    p = _write(tmp_path, SENSOR_FAULTS.replace(*edit))
    rc, err = _err_run(capsys, str(p), "--out", str(tmp_path / "out"))
    assert rc == 2 and needle in err, err


def test_layers_import_downward_only():
    """plant -> training -> workflows: no module of a lower layer imports a higher one, not even inside
    a function (the arrow training/validate.py once ran back up to workflows.episode)."""
    import re

    root = Path(__file__).resolve().parents[2]
    order = {"plant": 0, "fmu_controller": 0, "training": 1, "workflows": 2}
    for pkg, level in order.items():
        for f in (root / pkg).rglob("*.py"):
            for m in re.finditer(r"^\s*(?:from|import) (plant|fmu_controller|training|workflows)\b", f.read_text(),
                                 re.MULTILINE):
                dep = m.group(1)
                assert dep == pkg or order[dep] < level, f"{f.relative_to(root)} imports {dep}"


def test_sensor_actuator_faults_holds_out_its_faults_and_flies_them(tmp_path):
    """sensor_actuator_faults.yaml: ten faults apart from the matrix and unseen_faults.yaml, six of them
    defined in the file (three sensor faults among them), on seeds no other campaign flies; a crash
    requirement for the DT on each controllable fault; its flights run, and a fault acts: two scenarios
    flown from the same seed (same start, gusts and noise) give the FCS other flights."""
    from plant.faults import HELD_OUT_SCENARIOS, SCENARIO_NAMES

    wf, _, _ = load_workflow("sensor_actuator_faults.yaml")
    assert len(wf.scenarios) == 10 and not set(wf.scenarios) & (set(SCENARIO_NAMES) | set(HELD_OUT_SCENARIOS))
    text = (LIBRARY / "sensor_actuator_faults.yaml").read_text()
    assert text.count("sensors: [{signal:") == 3
    seeds = set(range(wf.seed, wf.seed + wf.episodes))
    for other in ("fault_matrix.yaml", "unseen_faults.yaml", "fault_in_manoeuvre.yaml"):
        o, _, _ = load_workflow(other)
        assert not seeds & set(range(o.seed, o.seed + o.episodes)), other
    assert {c.id for c in wf.controllers} == {"dt", "fcs"}
    assert {(r.scenario, r.metric, r.controller, r.max) for r in wf.requirements} == {
        (s, "crash_rate", "dt", 0.0) for s in ("bank_sensor_bias", "sideslip_sensor_bias", "airspeed_scale",
                                              "weak_engine_slow_aileron", "slow_elevator", "sluggish_aileron",
                                              "floating_rudder")}
    out = tmp_path / "saf"
    assert main(["run", "sensor_actuator_faults.yaml", "--out", str(out), "--episodes", "1", "--steps", "150",
                 "--workers", "2", "--no-gate"]) == 0
    ep = lambda s: json.loads((out / "episodes" / f"{s}__fcs__seed02000.json").read_text())  # noqa: E731
    assert ep("bank_sensor_bias")["spec"]["h_ft"] == ep("airspeed_scale")["spec"]["h_ft"]
    assert ep("bank_sensor_bias")["return"] != ep("airspeed_scale")["return"]


def test_long_mission_flies_an_hour_of_manoeuvres_with_a_late_fault(tmp_path):
    """long_mission.yaml: eight one-hour cases (four sweeps of two points), each with twelve set-point
    changes five minutes apart and, but for the nominal sweep, one fault at 630 s that stays; the same
    five requirements on every sweep; a shortened run flies all three controllers on every case."""
    from workflows.cases import expand

    wf, _, _ = load_workflow("long_mission.yaml")
    cases = expand(wf)
    assert wf.steps == 36000 and not wf.scenarios and len(cases) == 8
    assert {c.sweep for c in cases} == {"mission_nominal", "mission_jammed_rudder", "mission_damaged_wing",
                                        "mission_yaw_moment_bias"}
    for c in cases:
        times = [s.time_s for s in c.case.setpoints]
        assert len(times) == 12 and times == sorted(times) and times[-1] < 3600
        assert [(f.fault, f.onset_s, f.clear_s) for f in c.case.faults] == (
            [] if c.sweep == "mission_nominal" else [(c.sweep.removeprefix("mission_"), 630.0, None)])
    by_sweep = {}
    for r in wf.requirements:
        by_sweep.setdefault(r.scenario, set()).add(r.metric)
    assert by_sweep == {s: {"crash_rate", "return_mean", "rms_psi_deg", "rms_h_ft", "rms_vt_fps"}
                        for s in {c.sweep for c in cases}}
    out = tmp_path / "lm"
    assert main(["run", "long_mission.yaml", "--out", str(out), "--steps", "100", "--workers", "2",
                 "--no-gate"]) == 0
    flown = json.loads((out / "summary.json").read_text())["cases"]
    assert set(flown) == {c.case.id for c in cases}
    assert all(set(flown[c]) == {"dt", "fcs", "teacher_anchored"} for c in flown)
