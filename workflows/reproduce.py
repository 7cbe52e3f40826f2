"""Is a run of a training pipeline reproducing the artifact its manifest records? ``workflows
reproduce-check PIPELINE.yaml`` compares the sha256 of every dataset the run has written so far (the
expert dataset, then each DAgger round's, flown by the student the run trained before it) with the
sha256 that the manifest entry of the pipeline's FMU records for it. Collection is deterministic for a
seed and the students' training is deterministic on the CPU, so a round whose data matches was flown
by the same student as the shipped run's: the evidence that a from-scratch run reaches the shipped
network, stage by stage, long before it ends. Reads manifests only; runs nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

from workflows.errors import UsageError
from workflows.pipeline import _resolve

MATCH, DIFFERS, NOT_RUN, IN_PROGRESS = "match", "differs", "not run", "in progress"


def _folder_sha(folder: Path) -> tuple[str | None, int | None, bool]:
    """(sha256, steps, complete) of the dataset in ``folder``; (None, None, False) before it is begun. The
    collection rewrites its manifest after every shard, so a dataset is complete when it lists them all."""
    m = folder / "manifest.json"
    if not m.is_file():
        return None, None, False
    try:
        d = json.loads(m.read_text())
        cfg = d["config"]
        complete = len(d["shards"]) >= -(-int(cfg["episodes"]) // int(cfg["episodes_per_shard"]))
        return d["dataset_sha256"], d.get("n_steps"), complete
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
        raise UsageError(f"{m}: not a dataset manifest ({e})") from None


def reproduce_check(pl, manifest_path: Path, base: Path) -> list[dict]:
    """One row per dataset the manifest entry of ``pl``'s FMU records: stage, folder, recorded and found
    sha256 (None while not written), status (match, differs, in progress: collecting, not run)."""
    if pl.dataset is None:
        raise UsageError(f"pipeline {pl.workflow!r} trains in the plant's env: it records no datasets to check")
    if not manifest_path.is_file():
        raise UsageError(f"{manifest_path}: no such manifest")
    try:
        arts = json.loads(manifest_path.read_text())["artifacts"]
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise UsageError(f"{manifest_path}: not an artifacts manifest ({e})") from None
    name = Path(pl.export.fmu).name
    if name not in arts:
        raise UsageError(f"{manifest_path}: no entry {name!r} (export.fmu of {pl.workflow!r}); it lists "
                         f"{', '.join(sorted(arts))}")
    entry = arts[name]
    wanted = [("expert dataset", _resolve(base, pl.dataset.out), entry.get("dataset_sha256"),
               entry.get("dataset_steps"))]
    if pl.dagger is not None:
        wanted += [(f"dagger round {r['round']}", _resolve(base, pl.dagger.out) / f"round-{r['round']}",
                    r.get("dataset_sha256"), r.get("steps")) for r in entry.get("dagger_rounds") or []]
    rows = []
    for stage, folder, recorded, steps in wanted:
        found, n, complete = _folder_sha(folder)
        status = (NOT_RUN if found is None else IN_PROGRESS if not complete
                  else MATCH if found == recorded else DIFFERS)
        rows.append({"stage": stage, "folder": str(folder), "recorded_sha256": recorded, "found_sha256": found,
                     "recorded_steps": steps, "found_steps": n, "status": status})
    return rows


def format_rows(rows: list[dict]) -> str:
    w = max(len(r["stage"]) for r in rows)
    lines = [f"{r['stage']:<{w}}  {r['status']:<11} recorded {(r['recorded_sha256'] or '-')[:16]}"
             + (f"  found {r['found_sha256'][:16]}" if r["found_sha256"] else "") for r in rows]
    n = {s: sum(r["status"] == s for r in rows) for s in (MATCH, DIFFERS, IN_PROGRESS, NOT_RUN)}
    lines.append(f"{n[MATCH]} match, {n[DIFFERS]} differ, {n[IN_PROGRESS]} in progress, {n[NOT_RUN]} not run yet")
    return "\n".join(lines)


__all__ = ["DIFFERS", "IN_PROGRESS", "MATCH", "NOT_RUN", "format_rows", "reproduce_check"]
