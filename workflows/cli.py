"""The ``workflows`` command line (one console script; see DESIGN.md "Command line").

Bad input exits with status 2 and a message naming the offending key, value or file; ``--json``
prints exactly one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from plant.errors import EnvelopeError, InvalidValueError, TrimError, UnknownParameterError, UnknownScenarioError
from workflows.errors import UsageError

EXIT_USAGE = 2
REQUIREMENTS_FAILED = 3
"""exit status of a campaign that ran to the end with at least one failed requirement (2 is bad input)"""
BAD_INPUT = (UsageError, UnknownScenarioError, UnknownParameterError, EnvelopeError, InvalidValueError)


def _print_json(obj: dict) -> None:
    sys.stdout.write(json.dumps(obj, indent=None, sort_keys=False, allow_nan=False) + "\n")


def cmd_trim(args: argparse.Namespace) -> int:
    from plant.trim import trim

    res = trim(args.altitude_ft, args.airspeed_fps, args.scenario, psi_rad=math.radians(args.heading_deg))
    out = res.to_json(with_matrices=True)
    if args.json:
        _print_json(out)
    else:
        print(f"trim: scenario {res.scenario}, h = {res.h_ft:g} ft, V_T = {res.vt_fps:g} ft/s")
        print(f"  alpha {math.degrees(res.alpha_rad):.3f} deg, beta {math.degrees(res.beta_rad):.3f} deg, "
              f"phi {math.degrees(res.state.phi_rad):.3f} deg, theta {math.degrees(res.state.theta_rad):.3f} deg")
        print("  controls " + ", ".join(f"{k} {v:.4f}" for k, v in out["controls"].items()))
        print("  JSBSim residuals " + ", ".join(f"{k} {v:.2e}" for k, v in out["residuals"].items()))
    return 0


def cmd_episode(args: argparse.Namespace) -> int:
    from plant.episode import run_episode, spec_from_seed
    from workflows.controllers import make_controller

    spec = spec_from_seed(args.scenario, args.seed, steps=args.steps)
    controller = make_controller(args.controller)
    try:
        res = run_episode(spec, controller)
    finally:
        controller.close()
    summary = res.summary()
    if args.out:
        from workflows.results import write_episode

        write_episode(Path(args.out), res)
    if args.json:
        _print_json(summary)
    else:
        print(f"{res.controller} on {res.scenario} (seed {res.seed}): return {res.ret:.2f} over {res.steps} steps, "
              f"{'CRASH: ' + str(res.crash_reason) if res.crashed else 'no crash'}")
        print(f"  RMS tracking error: h {res.rms_h_ft:.1f} ft, psi {res.rms_psi_deg:.2f} deg, "
              f"V_T {res.rms_vt_fps:.2f} ft/s")
    return 0


def cmd_label_gap(args: argparse.Namespace) -> int:
    from plant.faults import SCENARIO_NAMES, get_scenario
    from plant.properties import SURFACE_NAMES
    from workflows.label_gap import CHANNELS, gap_controller, label_gap

    scenarios = args.scenario or list(SCENARIO_NAMES)
    for s in scenarios:
        get_scenario(s)
    if args.episodes < 1:
        raise UsageError(f"--episodes {args.episodes}: must be >= 1")
    reference = None if args.no_reference else args.reference
    for c in (args.controller, reference):  # a bad controller fails here, before any worker starts
        if c is not None:
            gap_controller(c).close()
    rows = label_gap(args.controller, scenarios, args.episodes, steps=args.steps, seed=args.seed,
                     workers=args.workers, reference=reference, label_history=args.label_history)
    if args.json:
        _print_json({"controller": args.controller, "teacher": "teacher_anchored", "seed": args.seed,
                     **({"reference": reference} if reference is not None else {}),
                     "scenarios": {r.scenario: r.as_dict() for r in rows}})
    else:
        print(f"{'scenario':28s} {'aileron':>8s} {'elevator':>8s} {'rudder':>8s} {'throttle':>8s}  crashes"
              "   (label at a stop: share, gap there)")
        for r in rows:
            stops = ", ".join(f"{share:.0%} {gap:.3f}" for share, gap in zip(r.stop_share, r.stop_gap, strict=True)
                              if share > 0)
            print(f"{r.scenario:28s} " + " ".join(f"{x:8.3f}" for x in r.mean_abs) + f"  {r.crashes}/{r.episodes}"
                  + (f"   ({stops})" if stops else ""))
        if rows and rows[0].labeller is not None:
            lab = rows[0].labeller
            print("against the label it was trained against (the anchored teacher"
                  + (" plus its integral term along the flight" if lab["integral_action"] else "")
                  + (", a jammed surface's own label at its centre" if lab["jammed_label"] == "center" else "")
                  + "):")
            for r in rows:
                print(f"{r.scenario:28s} " + " ".join(f"{x:8.3f}" for x in r.mean_abs_trained))
        if rows and rows[0].mean_abs_flown is not None:
            print("on what the surfaces fly (both limited to the surface's travel under the fault; none on a jammed, "
                  "floating or run-away surface)   (label beyond the travel: share, gap there):")
            for r in rows:
                beyond = ", ".join(f"{c} {share:.0%} {gap:.3f}" for c, share, gap
                                   in zip(CHANNELS, r.beyond_share, r.beyond_gap, strict=True) if share > 0)
                print(f"{r.scenario:28s} " + " ".join(f"{x:8.3f}" for x in r.mean_abs_flown)
                      + (f"   ({beyond})" if beyond else ""))
        if rows and rows[0].mean_abs_label_history is not None:
            print("the same network fed the trained label as its command history (a shadow copy on the same inputs; "
                  "the flight its own), against the trained label:")
            for r in rows:
                print(f"{r.scenario:28s} " + " ".join(f"{x:8.3f}" for x in r.mean_abs_label_history))
        print("by phase of the flight (before the fault / fault to set-point change / the 40 s after the change "
              "/ settled), the largest gap of a surface the scenario does not jam:")
        for r in rows:
            jammed = get_scenario(r.scenario).jammed_surfaces
            cells = [max((x for k, x in zip(SURFACE_NAMES, c["mean_abs"][:3], strict=True)
                          if x is not None and k not in jammed), default=float("nan"))
                     for c in (r.by_phase or {}).values()]
            print(f"{r.scenario:28s} " + " ".join(f"{x:8.3f}" for x in cells))
        if reference is not None:
            print(f"tracking, RMS altitude ft / heading deg / airspeed ft/s, the controller (and {reference} on the "
                  "same cases), in the 40 s after the change and settled:")
            fmt = lambda e: " / ".join("-" if x is None else f"{x:.1f}" for x in e)  # noqa: E731
            for r in rows:
                cells = []
                for p in ("manoeuvre", "settled"):
                    c = (r.by_phase or {}).get(p, {})
                    own, ref = c.get("rms_error"), c.get("reference_rms_error")
                    cells.append(f"{fmt(own)} ({fmt(ref)})" if own and ref else "-")
                print(f"{r.scenario:28s} " + "   ".join(cells))
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    from plant.faults import ENGINE_ACTUATOR_SCENARIOS, HELD_OUT_SCENARIOS, SCENARIOS
    from workflows.controllers import BUILTIN_CONTROLLERS

    if args.what == "scenarios":
        for s in SCENARIOS.values():
            print(f"{s.name:28s} {s.description}")
        print("held out (never in training or its validation; workflows/library/unseen_faults.yaml):")
        for s in HELD_OUT_SCENARIOS.values():
            print(f"{s.name:28s} {s.description}")
        print("engine and actuator faults (examples of the kinds a workflow's faults: may set):")
        for s in ENGINE_ACTUATOR_SCENARIOS.values():
            print(f"{s.name:28s} {s.description}")
        if args.file:
            from workflows.schema import Workflow, load_workflow

            wf, path, _ = load_workflow(args.file)
            if not isinstance(wf, Workflow):
                raise UsageError(f"{path}: a pipeline defines no faults")
            print(f"defined in {path}:")
            for name, f in wf.faults.items():
                over = ", ".join(f"{k} = {v:g}" for k, v in f.parameters.items())
                sev = "" if f.severity == 1.0 else f" at severity {f.severity:g}"
                print(f"{name:28s} {f.title}: {over}{sev}")
    elif args.what == "controllers":
        for c in BUILTIN_CONTROLLERS:
            print(c)
        print("PATH.fmu   any controller FMU built by `workflows build-fmu`")
    elif args.what == "workflows":
        from workflows.schema import LIBRARY

        for f in sorted(LIBRARY.glob("*.yaml")):
            print(f.name)
    return 0


def cmd_rebuild_fmus(args: argparse.Namespace) -> int:
    from workflows.rebuild import rebuild_fmus

    platforms = tuple(p.strip() for p in args.platforms.split(",")) if args.platforms else None
    for r in rebuild_fmus(Path(args.manifest), args.fmus or None, platforms=platforms):
        print(f"{r['fmu']}: {r['previous_sha256'][:16]} -> {r['sha256'][:16]} (network {r['network_sha256'][:16]}, "
              f"{','.join(r['platforms'])})")
    return 0


def cmd_reproduce_check(args: argparse.Namespace) -> int:
    from workflows.reproduce import DIFFERS, format_rows, reproduce_check
    from workflows.schema import Workflow, load_workflow

    wf, path, _ = load_workflow(args.file)
    if isinstance(wf, Workflow):
        raise UsageError(f"{path}: a campaign, not a training pipeline (kind: pipeline)")
    rows = reproduce_check(wf, Path(args.manifest or wf.manifest), Path.cwd())
    print(json.dumps(rows, indent=1) if args.json else format_rows(rows))
    return 1 if any(r["status"] == DIFFERS for r in rows) else 0


def cmd_export_round(args: argparse.Namespace) -> int:
    from workflows.pipeline import export_round, parse_average
    from workflows.schema import Workflow, load_workflow

    wf, path, sha = load_workflow(args.file)
    if isinstance(wf, Workflow) or wf.rl is not None:
        raise UsageError(f"{path}: not a student's training pipeline (kind: pipeline with dataset: and train:)")
    platforms = tuple(p.strip() for p in args.platforms.split(",")) if args.platforms else None
    average = None
    if args.average is not None:
        if args.as_flown:
            raise UsageError(f"{path}: --as-flown is for a round; an average flies as its last round does")
        average = parse_average(wf, path, args.average)
    name = f"round{args.round}" if average is None else average.folder_name().replace("-", "_").replace(".", "_")
    out = Path(args.out) if args.out else Path("runs") / f"{path.stem}_{name}"
    r = export_round(wf, path, sha, args.round, out, as_flown=args.as_flown, platforms=platforms, average=average)
    print(json.dumps(r) if args.json else f"{r['fmu']} ({r['controller_id']}; manifest {r['manifest']})")
    return 0


def cmd_learning_curve(args: argparse.Namespace) -> int:
    from plant.faults import get_scenario
    from workflows.learning_curve import learning_curve
    from workflows.schema import Workflow, load_workflow

    wf, path, _ = load_workflow(args.file)
    if isinstance(wf, Workflow) or wf.rl is not None:
        raise UsageError(f"{path}: not a student's training pipeline (kind: pipeline with dataset: and train:)")
    if args.episodes < 1:
        raise UsageError(f"--episodes {args.episodes}: must be >= 1")
    for s in args.scenario or ():
        get_scenario(s)
    r = learning_curve(wf, Path.cwd(), args.episodes, seed=args.seed, steps=args.steps,
                       scenarios=tuple(args.scenario) if args.scenario else None, workers=args.workers)
    if args.json:
        _print_json(r)
        return 0
    print(f"{r['pipeline']}: {len(r['students'])} students of {r['train_out']}, {r['episodes_per_scenario']} "
          f"case(s) a scenario from seed {r['seed']} ({len(r['scenarios'])} scenarios)")
    print(f"{'student':16s} {'stage min':>10s} {'return':>9s} {'lost':>6s}   step model")
    for row in r["students"]:
        minutes = "-" if row["stage_minutes"] is None else f"{row['stage_minutes']:.1f}"
        lost = round(row["crash_rate"] * row["episodes"])
        print(f"{row['student']:16s} {minutes:>10s} {row['return_mean']:9.1f} {lost:>3d}/{row['episodes']:<3d}  "
              f"{row['step_model']}" + (f"  ({row['untimed_stages']} stages untimed)" if row["untimed_stages"] else ""))
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from training.configs import DEFAULT_ALGORITHM
    from workflows.schema import Workflow, load_workflow

    wf, path, sha = load_workflow(args.file)
    if not isinstance(wf, Workflow):
        if wf.rl is not None:
            algorithm = wf.rl.algorithm or DEFAULT_ALGORITHM[wf.rl.agent]
            print(f"{path}: valid pipeline {wf.workflow!r}: RL agent {wf.rl.agent} ({algorithm}), {wf.rl.timesteps} "
                  f"environment steps, exports {wf.export.onnx} and {wf.export.fmu}")
            return 0
        env = wf.export.envelope
        limits = "" if env is None else " with envelope protection (" + ", ".join(
            f"{k} {v:g}" for k, v in env.items()) + ")"
        print(f"{path}: valid pipeline {wf.workflow!r}: dataset {wf.dataset.episodes} episodes x {wf.dataset.steps} "
              f"steps, {wf.train.steps} training steps, exports {wf.export.onnx} and {wf.export.fmu}{limits}")
        return 0
    from workflows.cases import expand

    n_cases = len(expand(wf))
    n = (len(wf.scenarios) * wf.episodes + n_cases) * len(wf.controllers)
    print(f"{path}: valid workflow {wf.workflow!r}: ({len(wf.scenarios)} scenario(s) x {wf.episodes} episode(s) + "
          f"{n_cases} case(s)) x {len(wf.controllers)} controller(s) = {n} episodes, "
          f"{len(wf.requirements)} requirement(s)")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from workflows.run import run_workflow
    from workflows.schema import Workflow, load_workflow

    wf, path, sha = load_workflow(args.file)
    if not isinstance(wf, Workflow):
        from workflows.pipeline import run_pipeline

        summary = run_pipeline(wf, path, sha)
        print(json.dumps(summary))
        return 0
    out = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    summary = run_workflow(args.file, out, episodes=args.episodes, workers=args.workers, steps=args.steps,
                           executor=args.executor, address=args.address)
    for s, cells in (*summary["scenarios"].items(), *summary.get("cases", {}).items()):
        for c, cell in cells.items():
            print(f"{s:20s} {c:10s} " + (f"no trim ({cell['no_trim']})" if not cell["episodes"] else
                                         f"return {cell['return_mean']:8.1f} ± {cell['return_std']:6.1f}  "
                                         f"crash {100 * cell['crash_rate']:5.1f} %"))
    failed = [k for k, v in summary["requirements"].items() if v != "pass"]
    print(f"requirements: {len(summary['requirements']) - len(failed)} pass, {len(failed)} fail"
          + (f" ({', '.join(failed)})" if failed else ""))
    print(f"results in {out} (summary.json, report.html, report.md, evidence/)")
    if failed and args.gate:
        print(f"workflows run: exit status {REQUIREMENTS_FAILED}: {len(failed)} requirement(s) failed "
              "(--no-gate exits 0)", file=sys.stderr)
        return REQUIREMENTS_FAILED
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="workflows", description="Fault-tolerant flight control: MIL workflows")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a workflow campaign")
    r.add_argument("file", help="workflow YAML (a bare name resolves to the shipped library)")
    r.add_argument("--out", help="results folder (default runs/<workflow name>)")
    r.add_argument("--episodes", type=int, help="episodes per scenario and controller (overrides the file)")
    r.add_argument("--steps", type=int, help="episode length in 0.1 s steps (overrides the file)")
    r.add_argument("--executor", default="local",
                   help="local (worker processes on this machine, the default) or ray (tasks on a Ray cluster)")
    r.add_argument("--address", help="with --executor ray: address of a running Ray cluster (default: start a "
                                     "local Ray for this run and stop it at the end)")
    r.add_argument("--workers", type=int, help="worker processes, or CPUs of the local Ray (default: all cores)")
    r.add_argument("--no-gate", dest="gate", action="store_false",
                   help=f"exit 0 even if a requirement fails (default: exit {REQUIREMENTS_FAILED}, after writing "
                        "the summary, report and evidence; for exploratory runs)")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a workflow file against the schema; runs nothing")
    v.add_argument("file")
    v.set_defaults(func=cmd_validate)

    t = sub.add_parser("trim", help="casadi trim and linearization, verified in JSBSim")
    t.add_argument("--altitude-ft", type=float, required=True)
    t.add_argument("--airspeed-fps", type=float, required=True)
    t.add_argument("--heading-deg", type=float, default=0.0)
    t.add_argument("--scenario", default="nominal")
    t.add_argument("--json", action="store_true", help="print one JSON object (with A, B)")
    t.set_defaults(func=cmd_trim)

    e = sub.add_parser("episode", help="fly one seeded test episode")
    e.add_argument("--controller", required=True, help="fcs, teacher, teacher_anchored or PATH.fmu")
    e.add_argument("--scenario", required=True)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--steps", type=int, default=1000, help="episode length in 0.1 s steps")
    e.add_argument("--json", action="store_true")
    e.add_argument("--out", help="folder for the episode's trajectory (Parquet) and summary")
    e.set_defaults(func=cmd_episode)

    g = sub.add_parser("label-gap", help="mean |command - anchored teacher's label| along a controller's own flights")
    g.add_argument("--controller", required=True,
                   help="fcs, teacher, teacher_anchored, PATH.fmu, or a student's step model PATH.onnx (a gate "
                        "candidate's student_env.onnx)")
    g.add_argument("--scenario", action="append", help="scenario (repeatable; default: the eight of the matrix)")
    g.add_argument("--episodes", type=int, default=10, help="test cases per scenario (seeds from --seed)")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--steps", type=int, default=1000)
    g.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    g.add_argument("--reference", default="teacher_anchored",
                   help="controller flown on the same test cases for its tracking errors beside the controller's "
                        "(default: teacher_anchored)")
    g.add_argument("--no-reference", action="store_true", help="fly no reference controller")
    g.add_argument("--label-history", action="store_true",
                   help="a DT step model (PATH.onnx) only: also run a shadow copy fed the trained label as its "
                        "command history, and report its gap (how much of the gap its own history holds)")
    g.add_argument("--json", action="store_true")
    g.set_defaults(func=cmd_label_gap)

    ls = sub.add_parser("list", help="list scenarios or controllers")
    ls.add_argument("what", choices=("scenarios", "controllers", "workflows"))
    ls.add_argument("file", nargs="?", help="with scenarios: also the faults this workflow file defines")
    ls.set_defaults(func=cmd_list)

    from fmu_controller import cli as fmu_cli

    b = sub.add_parser("build-fmu", help="package an ONNX step model as an FMI 2.0 co-simulation FMU")
    fmu_cli.add_arguments(b)  # one command line: the same as python -m fmu_controller.cli
    b.set_defaults(func=fmu_cli.run)

    lc = sub.add_parser("learning-curve", help="closed-loop return of every student of a training pipeline's run "
                                               "against the stage minutes spent to reach it")
    lc.add_argument("file", help="a training pipeline (name in workflows/library or path)")
    lc.add_argument("--episodes", type=int, default=3, help="test cases per scenario (seeds from --seed)")
    lc.add_argument("--seed", type=int, default=0)
    lc.add_argument("--steps", type=int, default=1000)
    lc.add_argument("--scenario", action="append", help="scenario (repeatable; default: the eight of the matrix)")
    lc.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    lc.add_argument("--json", action="store_true")
    lc.set_defaults(func=cmd_learning_curve)
    rc = sub.add_parser("reproduce-check", help="compare the datasets a training pipeline's run has written with "
                                                "the sha256 its manifest records; runs nothing")
    rc.add_argument("file", help="the pipeline, e.g. train_dt.yaml")
    rc.add_argument("--manifest", default=None, help="default: the pipeline's manifest (artifacts/MANIFEST.json)")
    rc.add_argument("--json", action="store_true")
    rc.set_defaults(func=cmd_reproduce_check)

    xr = sub.add_parser("export-round", help="export one round of a training pipeline's run (any candidate, not "
                                             "only the one its gate shipped) as an ONNX step model and FMU")
    xr.add_argument("file", help="the pipeline, e.g. train_dt.yaml (its run's checkpoints must be there)")
    which = xr.add_mutually_exclusive_group(required=True)
    which.add_argument("--round", type=int, help="0: the first training; i: after DAgger round i")
    which.add_argument("--average", default=None, metavar="ROUND:WEIGHT,...",
                       help="one of the pipeline's dagger.validation_averages, e.g. 15:0.7,18:0.3")
    xr.add_argument("--as-flown", action="store_true",
                    help="with the change the next round flew it with (the integral action), as the gate's "
                         "candidate of that name")
    xr.add_argument("--out", default=None, help="folder for the ONNX, the FMU and their manifest (default "
                                                "runs/<pipeline>_round<i>, runs/<pipeline>_average_r<i>w<w>_...)")
    xr.add_argument("--platforms", default=None, help="comma-separated FMI platforms (default: the pipeline's)")
    xr.add_argument("--json", action="store_true")
    xr.set_defaults(func=cmd_export_round)

    rb = sub.add_parser("rebuild-fmus", help="rebuild a manifest's FMUs around the networks they carry (after a "
                                             "change of the FMI wrapper or builder), recorded in the manifest")
    rb.add_argument("fmus", nargs="*", help="FMU entries to rebuild (default: every FMU of the manifest)")
    rb.add_argument("--manifest", default="artifacts/MANIFEST.json")
    rb.add_argument("--platforms", default=None, help="comma-separated FMI platforms, e.g. linux64,win64 (default: "
                                                      "the platforms each FMU has)")
    rb.set_defaults(func=cmd_rebuild_fmus)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BAD_INPUT as e:
        print(f"workflows {args.command}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except TrimError as e:
        print(f"workflows {args.command}: no trim: {e}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    raise SystemExit(main())
