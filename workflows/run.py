"""``workflows run``: a campaign of seeded episodes over scenarios x controllers.

Every (scenario, controller, seed) episode flies on an executor (workflows/executors.py: local
worker processes or Ray); only this driver writes, each finished episode atomically, so a killed
run loses at most the episodes in flight and a rerun into the same folder repeats none. The summary
is computed from the episode files alone, sorted, without timestamps: same seeds, same summary,
whatever the executor.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import json
import os
import platform
import sys
import zipfile
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from plant.aircraft_data import AIRCRAFT_XML
from plant.episode import ENVELOPE_METRICS, STEP_METRICS
from plant.signals import CONTROL_PERIOD_S
from training.provenance import atomic_write_bytes, git, git_commit, sha256_file
from workflows.cases import Case, case_spec, event_times, expand
from workflows.errors import UsageError
from workflows.executors import EXECUTORS, Task, TaskFn, execute, import_ray, ray_session, run_task
from workflows.results import write_episode_files
from workflows.schema import Workflow, episode_stem, load_workflow


def _resolve_fmus(wf: Workflow, wf_path: Path) -> dict[str, str]:
    """{controller id: absolute FMU path}; UsageError naming every FMU that is not found."""
    bases = (wf_path.parent, Path.cwd(), Path(__file__).resolve().parents[1])
    found, missing = {}, []
    for c in wf.controllers:
        if c.kind != "fmu":
            continue
        hit = next((p for p in ((b / c.path).resolve() for b in bases) if p.is_file()), None)
        if hit is None:
            missing.append(f"controller {c.id!r}: FMU {c.path!r} not found")
        else:
            found[c.id] = str(hit)
    if missing:
        raise UsageError(f"{wf_path}: {'; '.join(missing)} (looked in "
                         f"{', '.join(str(b) for b in dict.fromkeys(bases))})")
    return found


def _done(out: Path, task: Task) -> bool:
    return (out / "episodes" / f"{task.stem}.json").exists()


def _remove_leftovers(out: Path) -> None:
    """Temporary files of a killed run (dot files: the writers' own temporary names)."""
    for sub in ("episodes", "trajectories"):
        d = out / sub
        if d.is_dir():
            for f in d.glob(".*"):
                if f.is_file():
                    f.unlink(missing_ok=True)


def _mean(values: list) -> float | None:
    """Mean over the values that exist (an episode lost with its worker has no tracking errors)."""
    vals = [v for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


def _worst(values: list, how: str) -> float | None:
    """The worst episode's envelope extreme (an episode lost with its worker, or from before the metric
    existed, has none)."""
    vals = [v for v in values if v is not None]
    return None if not vals else float(max(vals) if how == "max" else min(vals))


def _cell(rows: list[dict]) -> dict:
    """One summary cell: the metrics over the flown episodes of a scenario, case or sweep and controller."""
    ret = np.array([e["return"] for e in rows])
    return {
        "episodes": len(rows),
        "return_mean": float(ret.mean()),
        "return_std": float(ret.std()),
        "crash_rate": float(np.mean([e["crashed"] for e in rows])),
        "rms_h_ft": _mean([e["rms_h_ft"] for e in rows]),
        "rms_psi_deg": _mean([e["rms_psi_deg"] for e in rows]),
        "rms_vt_fps": _mean([e["rms_vt_fps"] for e in rows]),
        **{k: _worst([e.get(k) for e in rows], how) for k, (how, _) in ENVELOPE_METRICS.items()},
        "crash_reasons": sorted({e["crash_reason"] for e in rows if e["crash_reason"]}),
    }


def aggregate(wf: Workflow, episodes: dict[str, dict]) -> dict:
    scen: dict = {}
    for s in wf.scenarios:
        scen[s] = {}
        for c in wf.controllers:
            rows = [e for e in episodes.values() if e["scenario"] == s and e["controller"] == c.id]
            rows.sort(key=lambda e: e["seed"])
            if rows:
                scen[s][c.id] = _cell(rows)
    return scen


def _no_trim(e: dict) -> bool:
    return e.get("status") == "no_trim"


def aggregate_cases(wf: Workflow, cases: list[Case], episodes: dict[str, dict]) -> tuple[dict, dict]:
    """(cases, sweeps): a cell per case and controller (a case without a trim says so instead of metrics),
    and per sweep and controller over the points that trimmed, naming those that did not."""
    by_case: dict = {}
    for c in cases:
        by_case[c.case.id] = {}
        for ctl in wf.controllers:
            e = episodes.get(episode_stem(c.case.id, ctl.id, c.case.seed))
            if e is not None:
                by_case[c.case.id][ctl.id] = {"episodes": 0, "no_trim": e["trim_error"]} if _no_trim(e) else _cell([e])
    sweeps: dict = {}
    for sw in wf.sweep:
        sweeps[sw.id] = {}
        for ctl in wf.controllers:
            rows = [episodes[stem] for c in cases if c.sweep == sw.id
                    and (stem := episode_stem(c.case.id, ctl.id, c.case.seed)) in episodes]
            flown = [e for e in rows if not _no_trim(e)]
            sweeps[sw.id][ctl.id] = (_cell(flown) if flown else {"episodes": 0}) | {
                "points": len(rows), "no_trim": [e["scenario"] for e in rows if _no_trim(e)]}
    return by_case, sweeps


def _window_metric(r, cols: dict[str, np.ndarray]) -> float | None:
    """One flight's metric over the rows of a window: an RMS tracking error, an envelope extreme or a
    step-response metric."""
    from plant.episode import envelope, step_metric, tracking_rms

    if r.metric in STEP_METRICS:
        return step_metric(cols, r.metric, r.band)
    return envelope(cols)[r.metric] if r.metric in ENVELOPE_METRICS else tracking_rms(cols)[r.metric]


def _target_flights(wf: Workflow, target: str) -> list[tuple[str, int, dict[str, float | None]]]:
    """(name, seed, event times) of every flight a requirement on ``target`` reads: a scenario's seeded
    episodes, one case, or a sweep's points."""
    if target in wf.scenarios:
        times = {"start": 0.0, "fault": wf.fault_time_s, "setpoint": wf.setpoint_time_s}
        return [(target, wf.seed + i, times) for i in range(wf.episodes)]
    return [(c.case.id, c.case.seed, event_times(c.case)) for c in expand(wf) if target in (c.case.id, c.sweep)]


def windowed_value(out: Path, wf: Workflow, r, controller: str, no_trim: frozenset[str] = frozenset()) -> float | None:
    """The requirement's metric over its window of every flight of (r.scenario, controller), from the
    trajectories: the mean over flights of each one's RMS error in the window, or the worst flight's
    envelope extreme. None if a flight is missing or crashed before the window's end (no value). A
    sweep point without a trim (its stem in ``no_trim``) is not a flight."""
    import pyarrow.parquet as pq

    w = r.window
    end = wf.steps * CONTROL_PERIOD_S
    values = []
    for name, seed, times in _target_flights(wf, r.scenario):
        stem = episode_stem(name, controller, seed)
        if stem in no_trim:
            continue
        t_event = times[w.event]
        if t_event is None:
            return None
        lo, hi = t_event + w.start_s, (np.inf if w.end_s is None else t_event + w.end_s)
        f = out / "trajectories" / f"{stem}.parquet"
        if not f.is_file():
            return None
        t = pq.read_table(f).to_pydict()
        time = np.asarray(t["time_s"], dtype=float)
        if time[-1] + 1e-9 < min(hi, end):  # the flight ended (crashed) before the window did
            return None
        m = (time >= lo - 1e-9) & (time <= hi + 1e-9)
        if not m.any():
            return None
        values.append(_window_metric(r, {k: np.asarray(v, dtype=float)[m] for k, v in t.items()}))
    if not values or any(v is None for v in values):
        return None
    if r.metric in ENVELOPE_METRICS:
        return _worst(values, ENVELOPE_METRICS[r.metric][0])
    if r.metric in STEP_METRICS:  # the slowest, the largest excursion: a bound on every flight
        return _worst(values, "max")
    return float(np.mean(values))


def _requirement_metric(out: Path | None, wf: Workflow, r, controller: str, cell: dict | None,
                        no_trim: frozenset[str]) -> float | None:
    if cell is None:
        return None
    if r.window is None:
        return cell.get(r.metric)  # a case without a trim has no metrics
    return None if out is None else windowed_value(out, wf, r, controller, no_trim)


def evaluate_requirements(wf: Workflow, scen: dict, out: Path | None = None,
                          no_trim: frozenset[str] = frozenset()) -> list[dict]:
    """Verdicts of the workflow's requirements on ``scen`` (cells by scenario, case or sweep id, then
    controller); a windowed requirement reads the trajectories in ``out``."""
    res = []
    for r in wf.requirements:
        cells = scen.get(r.scenario, {})
        cell = cells.get(r.controller)

        value = _requirement_metric(out, wf, r, r.controller, cell, no_trim)
        hi, lo = r.max, r.min
        refs = {}
        for key, ref in (("max_of", r.max_of), ("min_of", r.min_of)):
            if ref is None:
                continue
            rv = _requirement_metric(out, wf, r, ref, cells.get(ref), no_trim)
            refs[key] = {"controller": ref, "factor": r.factor, "value": rv}
            bound = None if rv is None else r.factor * rv
            if key == "max_of":
                hi = bound if hi is None or bound is None else min(hi, bound)
            else:
                lo = bound if lo is None or bound is None else max(lo, bound)
        missing_ref = any(v["value"] is None for v in refs.values())
        ok = (value is not None and not missing_ref and (hi is None or value <= hi) and (lo is None or value >= lo))
        res.append({"id": r.id, "text": r.text, "metric": r.metric, "scenario": r.scenario,
                    "controller": r.controller, "max": hi, "min": lo, "relative_to": refs, "value": value,
                    "window": None if r.window is None else asdict(r.window),
                    "verdict": "pass" if ok else "fail",
                    "test_cases": [episode_stem(name, r.controller, seed)
                                   for name, seed, _ in _target_flights(wf, r.scenario)]})
    return res


def fmu_record(path: Path) -> dict:
    """sha256 of the FMU and of the ONNX models it carries in resources/, and its identity."""
    from fmpy import read_model_description

    md = read_model_description(str(path))
    with zipfile.ZipFile(path) as zf:
        onnx = {n: hashlib.sha256(zf.read(n)).hexdigest() for n in sorted(zf.namelist())
                if n.startswith("resources/") and n.endswith(".onnx")}
    return {"path": str(path), "sha256": sha256_file(path), "guid": md.guid,
            "model_identifier": md.coSimulation.modelIdentifier if md.coSimulation else None,
            "generation_tool": md.generationTool, "onnx": onnx}


def configuration_index(wf_path: Path, wf_sha: str, fmus: dict[str, str], campaign: dict | None = None) -> dict:
    """What a reviewer needs to know the run is the run: no timestamps, no host names."""
    pkgs = {}
    for name in ("jsbsim", "casadi", "fmpy", "gymnasium", "numpy", "onnx", "onnxruntime", "pyarrow", "ftdt"):
        try:
            pkgs[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pkgs[name] = None
    status = git("status", "--porcelain", "--untracked-files=no")
    return {
        "workflow_file": {"path": str(wf_path.resolve()), "sha256": wf_sha},
        "aircraft_file": {"path": str(AIRCRAFT_XML), "sha256": sha256_file(AIRCRAFT_XML)},
        "fmus": {cid: fmu_record(Path(p)) for cid, p in sorted(fmus.items())},
        "code_commit": git_commit(),
        "code_modified": None if status is None else bool(status),
        "campaign": campaign or {},
        "packages": pkgs,
    }


def check_fmus(fmus: dict[str, str]) -> None:
    """Refuse a corrupt or mismatched FMU, or one whose binary does not load, before anything runs."""
    from workflows.controllers import FmuController

    for cid, p in fmus.items():
        with FmuController(p, cid) as ctl:
            ctl.check_binary()


def run_workflow(name: str, out: Path, episodes: int | None = None, workers: int | None = None,
                 progress: bool = True, *, steps: int | None = None, executor: str = "local",
                 address: str | None = None) -> dict:
    """Run (or resume) the campaign ``name`` into ``out``; return the summary."""
    if executor not in EXECUTORS:
        raise UsageError(f"--executor {executor!r}: unknown executor (use one of {', '.join(EXECUTORS)})")
    if address is not None and executor != "ray":
        raise UsageError(f"--address {address!r} needs --executor ray")
    if workers is not None and workers < 1:
        raise UsageError(f"--workers {workers} must be >= 1")
    wf, wf_path, wf_sha = load_workflow(name)
    for flag, v in (("episodes", episodes), ("steps", steps)):
        if v is not None:
            if v < 1:
                raise UsageError(f"--{flag} {v} must be >= 1")
            wf = replace(wf, **{flag: v})
    if executor == "ray":
        import_ray()
    fmus = _resolve_fmus(wf, wf_path)
    check_fmus(fmus)
    config = json.dumps({"workflow_sha256": wf_sha, "episodes": wf.episodes, "steps": wf.steps}, sort_keys=True)
    config_sha = hashlib.sha256(config.encode()).hexdigest()

    marker = out / "run.json"
    if marker.exists():
        prev = json.loads(marker.read_text())
        if prev.get("config_sha256") != config_sha:
            raise UsageError(f"{out} holds a run of a different configuration ({prev.get('workflow')}); "
                             f"use another --out")
    tasks = [Task(s, c, fmus.get(c.id), wf.seed + i)
             for s in wf.scenarios for c in wf.controllers for i in range(wf.episodes)]
    tasks += [Task(k.case.id, c, fmus.get(c.id), k.case.seed, case_spec(k.case, wf.steps))
              for k in expand(wf) for c in wf.controllers]
    with contextlib.ExitStack() as stack:
        if executor == "ray" and not all(_done(out, t) for t in tasks):
            # before anything is written: a cluster that is not there is bad input (exit 2)
            stack.enter_context(ray_session(workers, address))
        out.mkdir(parents=True, exist_ok=True)
        if not marker.exists():
            atomic_write_bytes(marker, json.dumps({"workflow": wf.workflow, "config_sha256": config_sha}).encode())
        _remove_leftovers(out)
        run_tasks(out, wf, tasks, executor=executor, workers=workers, address=address, progress=progress)
    return finish(out, wf, wf_path, wf_sha, config_sha, fmus, tasks,
                  {"executor": executor, "workers": workers, "address": address})


def run_tasks(out: Path, wf: Workflow, tasks: list[Task], *, executor: str = "local", workers: int | None = None,
              address: str | None = None, progress: bool = True, fn: TaskFn = run_task) -> int:
    """Fly the tasks not yet done in ``out`` and write each as it finishes; return how many flew."""
    todo = [t for t in tasks if not _done(out, t)]
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=wf.workflow, unit="ep",
               disable=not progress, file=sys.stderr)
    try:
        for stem, summary, traj in execute(todo, wf, executor=executor, workers=workers, address=address, fn=fn):
            write_episode_files(out, stem, summary, traj)
            bar.update()
    finally:
        bar.close()
    return len(todo)


def finish(out: Path, wf: Workflow, wf_path: Path, wf_sha: str, config_sha: str, fmus: dict[str, str],
           tasks: list[Task], run_record: dict) -> dict:
    """summary.json, report and evidence from the episode files alone."""
    episodes_data = {t.stem: json.loads((out / "episodes" / f"{t.stem}.json").read_text()) for t in tasks}
    scen = aggregate(wf, episodes_data)
    summary = {"workflow": wf.workflow, "config_sha256": config_sha, "episodes_per_cell": wf.episodes,
               "scenarios": scen}
    targets = dict(scen)
    cases = expand(wf)
    if cases:  # keys only where the workflow has cases: a seeded campaign's summary stays what it was
        summary["cases"], sweeps = aggregate_cases(wf, cases, episodes_data)
        targets |= summary["cases"]
        if wf.sweep:
            summary["sweeps"] = sweeps
            targets |= sweeps
    no_trim = frozenset(stem for stem, e in episodes_data.items() if _no_trim(e))
    reqs = evaluate_requirements(wf, targets, out, no_trim)
    summary["requirements"] = {r["id"]: r["verdict"] for r in reqs}
    atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=1, sort_keys=True).encode())

    from workflows.report import fmu_validation_log, write_evidence, write_report

    campaign = {"config_sha256": config_sha, "episodes_per_cell": wf.episodes, "steps": wf.steps,
                "first_seed": wf.seed}
    write_evidence(out, wf, reqs, configuration_index(wf_path, wf_sha, fmus, campaign),
                   platform_record() | {"run": run_record}, fmu_validation_log(wf, fmus))
    write_report(out, wf, summary, reqs, wf_path.parent)
    return summary


def platform_record() -> dict:
    rec = {"python": sys.version, "platform": platform.platform(), "machine": platform.machine(),
           "cpu_count": os.cpu_count()}
    try:
        rec["ray"] = importlib.metadata.version("ray")
    except importlib.metadata.PackageNotFoundError:
        rec["ray"] = None
    return rec
