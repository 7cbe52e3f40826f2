"""Is a run of a training pipeline reproducing the artifact its manifest records? ``workflows
reproduce-check PIPELINE.yaml`` compares every dataset the run has written so far (the expert
dataset, then each DAgger round's, flown by the student the run trained before it) with what the
manifest entry of the pipeline's FMU records for it: by content (the hash of the shards' columns,
training.dataset.table_content_sha256) where both sides record it, else by the files' sha256, which
also covers the parquet writer. Collection is deterministic for a seed and the students' training is
deterministic on one machine, so a round whose data matches was flown by the same student as the
shipped run's: the evidence that a from-scratch run reaches the shipped network, stage by stage, long
before it ends. Where a round differs and the manifest records the student that flew it, the row says
whether the students already differ (the runs parted in training before that round) or not (the same
network flew other flights). Reads manifests, and shards where a found dataset lacks the content hash
the manifest records; runs nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

from workflows.errors import UsageError
from workflows.pipeline import _resolve

MATCH, DIFFERS, NOT_RUN, IN_PROGRESS = "match", "differs", "not run", "in progress"


def _folder_sha(folder: Path, content_wanted: bool) -> dict | None:
    """What the dataset in ``folder`` is: sha256, content_sha256 (None where it records none and
    ``content_wanted`` is false; computed from its shards where it is true and the dataset is
    complete), steps, complete, the student that flew it; None before it is begun. The collection
    rewrites its manifest after every shard, so a dataset is complete when it lists them all."""
    from training.dataset import DatasetError, dataset_content_hash, shard_content_sha256

    m = folder / "manifest.json"
    if not m.is_file():
        return None
    try:
        d = json.loads(m.read_text())
        cfg = d["config"]
        complete = len(d["shards"]) >= -(-int(cfg["episodes"]) // int(cfg["episodes_per_shard"]))
        found = {"sha256": d["dataset_sha256"], "content_sha256": d.get("dataset_content_sha256"),
                 "steps": d.get("n_steps"), "complete": complete, "student_sha256": cfg.get("student_sha256")}
        names = [s["file"] for s in d["shards"]]
    except (json.JSONDecodeError, KeyError, TypeError, ValueError, AttributeError) as e:
        raise UsageError(f"{m}: not a dataset manifest ({e})") from None
    if found["content_sha256"] is None and content_wanted and complete:
        try:
            found["content_sha256"] = dataset_content_hash(
                {"shards": [{"file": n, "content_sha256": shard_content_sha256(folder / n)} for n in names]})
        except DatasetError as e:
            raise UsageError(str(e)) from None
    return found


def _compare(recorded: dict, found: dict | None) -> tuple[str, str | None]:
    """(status, what was compared: content, file or None)."""
    if found is None:
        return NOT_RUN, None
    if not found["complete"]:
        return IN_PROGRESS, None
    if recorded.get("content_sha256") and found["content_sha256"]:
        return (MATCH if found["content_sha256"] == recorded["content_sha256"] else DIFFERS), "content"
    return (MATCH if found["sha256"] == recorded["sha256"] else DIFFERS), "file"


def reproduce_check(pl, manifest_path: Path, base: Path) -> list[dict]:
    """One row per dataset the manifest entry of ``pl``'s FMU records: stage, folder, recorded and found
    sha256 (None while not written) and content sha256 (None where not recorded), what was compared,
    status (match, differs, in progress: collecting, not run) and, for a round, whether the student
    that flew it is the recorded one (None where the manifest does not record it)."""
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
    wanted = [("expert dataset", _resolve(base, pl.dataset.out),
               {"sha256": entry.get("dataset_sha256"), "content_sha256": entry.get("dataset_content_sha256"),
                "steps": entry.get("dataset_steps")})]
    if pl.dagger is not None:
        wanted += [(f"dagger round {r['round']}", _resolve(base, pl.dagger.out) / f"round-{r['round']}",
                    {"sha256": r.get("dataset_sha256"), "content_sha256": r.get("dataset_content_sha256"),
                     "steps": r.get("steps"), "student_sha256": r.get("student_sha256")})
                   for r in entry.get("dagger_rounds") or []]
    rows = []
    for stage, folder, recorded in wanted:
        found = _folder_sha(folder, bool(recorded["content_sha256"]))
        status, compared = _compare(recorded, found)
        student = None
        if found is not None and recorded.get("student_sha256") and found["student_sha256"]:
            student = "same" if found["student_sha256"] == recorded["student_sha256"] else "differs"
        rows.append({"stage": stage, "folder": str(folder), "recorded_sha256": recorded["sha256"],
                     "found_sha256": found and found["sha256"],
                     "recorded_content_sha256": recorded["content_sha256"],
                     "found_content_sha256": found and found["content_sha256"], "compared": compared,
                     "recorded_steps": recorded["steps"], "found_steps": found and found["steps"],
                     "status": status, "student": student})
    return rows


def format_rows(rows: list[dict]) -> str:
    w = max(len(r["stage"]) for r in rows)
    lines = [f"{r['stage']:<{w}}  {r['status']:<11} recorded {(r['recorded_sha256'] or '-')[:16]}"
             + (f"  found {r['found_sha256'][:16]}" if r["found_sha256"] else "") + _remark(r) for r in rows]
    n = {s: sum(r["status"] == s for r in rows) for s in (MATCH, DIFFERS, IN_PROGRESS, NOT_RUN)}
    lines.append(f"{n[MATCH]} match, {n[DIFFERS]} differ, {n[IN_PROGRESS]} in progress, {n[NOT_RUN]} not run yet")
    return "\n".join(lines)


def _remark(row: dict) -> str:
    """What a row adds to its hashes: content compared where the files differ; for a round that
    differs, whether its student already did."""
    notes = []
    if row["status"] == MATCH and row["compared"] == "content" and row["found_sha256"] != row["recorded_sha256"]:
        notes.append("same content, the files differ (another parquet writer)")
    if row["status"] == DIFFERS and row["student"] == "same":
        notes.append("same student: the flights differ")
    if row["status"] == DIFFERS and row["student"] == "differs":
        notes.append("another student: the training parted before this round")
    return f"  ({'; '.join(notes)})" if notes else ""


__all__ = ["DIFFERS", "IN_PROGRESS", "MATCH", "NOT_RUN", "format_rows", "reproduce_check"]
