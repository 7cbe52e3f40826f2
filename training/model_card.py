"""Write artifacts/MODEL_CARD.md from the artifact manifest and a validation campaign's summary.

    python -m training.model_card --manifest artifacts/MANIFEST.json --summary runs/X/summary.json \
        [--ablation runs/Y/summary.json] --out artifacts/MODEL_CARD.md

Every number in the card comes from those files, so the card cannot drift from the artifacts.
``--ablation``: a lyapunov_ablation.yaml campaign's summary (controllers ``dt`` and
``dt_no_lyapunov``), tabulated as the card's Lyapunov ablation.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.signals import ACTION, CONTROLLER_INPUTS


def _cell(c: dict) -> str:
    return f"{c['return_mean']:.1f} ± {c['return_std']:.1f} ({100 * c['crash_rate']:.0f} %)"


def ablation_lines(ablation: dict, path: str) -> list[str]:
    """The Lyapunov ablation section: return and crash rate with and without the term per scenario."""
    arms = ("dt", "dt_no_lyapunov")
    rows = [(s, cells) for s, cells in ablation["scenarios"].items() if all(a in cells for a in arms)]
    if not rows:
        raise ValueError(f"{path}: no scenario has both controllers {arms[0]!r} and {arms[1]!r} "
                         "(a lyapunov_ablation.yaml campaign's summary.json)")
    better = sum(c["dt"]["return_mean"] > c["dt_no_lyapunov"]["return_mean"] for _, c in rows)
    lines = [f"## Lyapunov ablation (`{path}`, {ablation.get('episodes_per_cell', '?')} episodes per cell)", "",
             "The three-round form of the recipe trained with and without the Lyapunov term",
             "(train_dt_cpu1h.yaml and train_dt_cpu1h_nolyap.yaml, one training seed each; the shipped DT",
             "is the seven-round form), flown from the same test cases:", "",
             "| scenario | with the term | without |", "|---|---|---|"]
    lines += [f"| {s} | {_cell(c['dt'])} | {_cell(c['dt_no_lyapunov'])} |" for s, c in rows]
    lines += ["", f"With the term the return is higher in {better} of {len(rows)} scenarios."]
    return lines


def render(manifest: dict, summary: dict, summary_path: str, ablation: dict | None = None,
           ablation_path: str = "") -> str:
    arts = manifest["artifacts"]
    dt = arts.get("dt_controller.fmu") or next(iter(arts.values()))
    lines = [
        "# Model card: Decision Transformer fault-tolerant flight controller (`dt_controller.fmu`)",
        "",
        "## Intended use",
        "",
        "Model-in-the-loop research and evidence generation: an FMI 2.0 Co-Simulation controller for the",
        "FT-UAV JSBSim plant of this project, tracking altitude, heading and airspeed set-points and",
        "adapting in context to actuator faults and airframe damage. Not for flight: it has been",
        "validated only in simulation, on this project's airframe.",
        "",
        "## Operating envelope",
        "",
        f"- altitude {H_MIN_FT:,.0f} to {H_MAX_FT:,.0f} ft, true airspeed {VT_MIN_FPS:.0f} to {VT_MAX_FPS:.0f} ft/s;",
        "- set-point changes up to about 1,000 ft, 90 deg, 30 ft/s at a time (the training distribution);",
        "- 10 Hz: the FMU steps in multiples of 0.1 s; inputs are the set-points and measured signals:",
        "  " + ", ".join(f"`{s.name}` ({s.unit})" for s in CONTROLLER_INPUTS) + ";",
        "- outputs " + ", ".join(f"`{s.name}`" for s in ACTION) + ".",
        "",
        "## Data provenance and hashes",
        "",
        "| artifact | sha256 | workflow | dataset sha256 | dataset steps | training steps | commit |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, a in sorted(arts.items()):
        lines.append(f"| `{name}` | `{a['sha256'][:16]}…` | `{a['workflow']}` | `{a['dataset_sha256'][:16]}…` | "
                     f"{a['dataset_steps']:,} | {a['training_steps']:,} | `{(a.get('code_commit') or '-')[:10]}` |")
    teacher = dt.get("teacher", "ramp")
    how = ("no integrators, set-points shaped from the true state: no memory of its own flight"
           if teacher == "anchored" else "ramped set-points and integral action")
    lines += [
        "",
        f"The dataset: privileged-teacher (gain-scheduled LQR, preset `{teacher}`: {how}) episodes",
        "under the paper's domain",
        "randomization, gusts N(0, 2 ft/s) and 2 % sensor noise, with action-noise injection in half of",
        "the episodes (training/collect.py). Full provenance: `artifacts/MANIFEST.json` and the dataset's",
        "own manifest.",
        "",
    ]
    rounds = dt.get("dagger_rounds") or []
    if rounds:
        lines += [
            "DAgger rounds after the first training (the student flies, the teacher labels; the student's",
            "crashes are the states it had to learn to recover from):",
            "",
            "| round | teacher flies | episodes | of which the student crashed | steps | dataset sha256 |"
            " validation after the round | shipped |",
            "|---|---|---|---|---|---|---|---|",
        ]
        val = lambda v: "-" if not v else f"crash {100 * v['crash_rate']:.0f} %, return {v['return_mean']:.1f}"  # noqa: E731
        first = dt.get("first_training_validation")
        if first:
            shipped = not any(r.get("shipped") for r in rounds)
            lines.append(f"| 0 (first training) | - | - | - | - | - | {val(first)} | {'yes' if shipped else ''} |")
        lines += [f"| {r['round']} | {100 * r['teacher_fraction']:.1f} % | {r['episodes']} | {r['crashed_episodes']} | "
                  f"{r['steps']:,} | `{r['dataset_sha256'][:16]}…` | {val(r.get('validation'))} | "
                  f"{'yes' if r.get('shipped') else ''} |" for r in rounds]
        if first:
            n = first["episodes"]
            lines += ["", f"Validation: {n} cases (all scenarios, seeds from 100,000, apart from any campaign's), "
                      "training/validate.py; the candidate with the fewest crashes, then the best return, ships."]
        lines.append("")
    lines += [
        "## Training configuration",
        "",
        f"Workflow `{dt['workflow']}` (sha256 `{dt['workflow_sha256'][:16]}…`), command `{dt['command']}`.",
        "Paper-size DT (3 layers, 4 heads, 128 wide, 60-step context, ALiBi over a banded causal mask),",
        "return-to-go = mean reward over the next 5 s, Lyapunov loss through a learned one-step model",
        "(training/train_dt.py, training/lyapunov.py).",
        "",
        f"## Validation results (`{summary_path}`, {summary.get('episodes_per_cell', '?')} episodes per cell)",
        "",
    ]
    ctrls = sorted({c for cells in summary["scenarios"].values() for c in cells})
    lines.append("| scenario | " + " | ".join(f"{c} return (crash %)" for c in ctrls) + " |")
    lines.append("|---|" + "---|" * len(ctrls))
    for s, cells in summary["scenarios"].items():
        row = [s] + [_cell(cells[c]) if c in cells else "-" for c in ctrls]
        lines.append("| " + " | ".join(row) + " |")
    worse = [sc for sc, cells in summary["scenarios"].items()
             if "dt" in cells and "fcs" in cells and cells["dt"]["return_mean"] < cells["fcs"]["return_mean"]]
    if ablation is not None:
        lines += [""] + ablation_lines(ablation, ablation_path)
    lines += [
        "",
        "## Known limits",
        "",
    ]
    if worse:
        lines += [f"- Its mean return is below the baseline FCS's in {len(worse)} of {len(summary['scenarios'])} "
                  f"scenarios of the table ({', '.join(worse)}): it is not yet a better controller than the FCS."]
    failed = sorted(r for r, status in summary.get("requirements", {}).items() if status == "fail")
    if failed:
        lines += [f"- It fails {', '.join(failed)} of the campaign's requirements (their text and measured values "
                  "are in the campaign's report and evidence)."]
    lines += [
        "- Trained on a CPU budget (the workflow's header gives it): the paper trains on 2 M steps at",
        "  batch 256; the card's validation table is the measure of what that budget gives. Any",
        "  scenario with a crash rate above zero in the table is one the DT does not yet fly reliably:",
        "  do not use it there.",
        "- The teacher it imitates sees the true physical parameters; the DT has to infer them in context",
        "  from the flight so far, and it starts every flight from the average airframe of the training",
        "  randomization, not from the trim of the actual one.",
        "- Validated on this project's airframe and fault models only; the paper's fault values that the",
        "  paper leaves open are our choices (plant/faults.py notes).",
        "- Heading noise model, actuator lags and the thrust model are simulation choices (plant/).",
        "- No formal stability guarantee: the Lyapunov term shapes training; V(s) is reported, not proven.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--summary", required=True)
    ap.add_argument("--ablation", help="summary.json of a lyapunov_ablation.yaml campaign")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    ablation = json.loads(Path(a.ablation).read_text()) if a.ablation else None
    text = render(json.loads(Path(a.manifest).read_text()), json.loads(Path(a.summary).read_text()), a.summary,
                  ablation, a.ablation or "")
    Path(a.out).write_text(text)
    print(a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
