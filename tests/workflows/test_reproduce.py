"""``workflows reproduce-check``: each dataset a pipeline's run has written against the sha256 its
manifest records, stage by stage; a difference exits 1, bad input 2 with the file named."""

from __future__ import annotations

import json
from pathlib import Path

from workflows.cli import main
from workflows.schema import LIBRARY

TINY = LIBRARY / "train_dt_tiny.yaml"


def _dataset(folder: Path, sha: str, steps: int = 10, shards: int = 2) -> None:
    """A dataset manifest of 2 shards of 5 episodes each; fewer ``shards``: still being collected."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "manifest.json").write_text(json.dumps({
        "dataset_sha256": sha, "n_steps": steps, "config": {"episodes": 10, "episodes_per_shard": 5},
        "shards": [{"file": f"shard-{i:05d}.parquet"} for i in range(shards)]}))


def _setup(tmp_path: Path, monkeypatch) -> Path:
    import yaml

    monkeypatch.chdir(tmp_path)
    pl = yaml.safe_load(TINY.read_text())
    fmu = Path(pl["export"]["fmu"]).name
    manifest = tmp_path / "MANIFEST.json"
    manifest.write_text(json.dumps({"artifacts": {fmu: {
        "dataset_sha256": "a" * 64, "dataset_steps": 10,
        "dagger_rounds": [{"round": 1, "dataset_sha256": "b" * 64, "steps": 5},
                          {"round": 2, "dataset_sha256": "c" * 64, "steps": 5}]}}}))
    _dataset(tmp_path / pl["dataset"]["out"], "a" * 64)
    _dataset(tmp_path / pl["dagger"]["out"] / "round-1", "b" * 64)
    return manifest


def test_finished_stages_match_and_the_rest_are_not_run_yet(tmp_path, monkeypatch, capsys):
    manifest = _setup(tmp_path, monkeypatch)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 0
    out = capsys.readouterr().out
    assert "expert dataset  match" in out and "dagger round 1  match" in out and "dagger round 2  not run" in out
    assert "2 match, 0 differ, 0 in progress, 1 not run yet" in out
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in rows] == ["match", "match", "not run"] and rows[2]["found_sha256"] is None


def test_a_round_whose_data_differs_exits_1(tmp_path, monkeypatch, capsys):
    import yaml

    manifest = _setup(tmp_path, monkeypatch)
    _dataset(tmp_path / yaml.safe_load(TINY.read_text())["dagger"]["out"] / "round-2", "d" * 64)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 1
    out = capsys.readouterr().out
    assert "dagger round 2  differs     recorded cccccccccccccccc  found dddddddddddddddd" in out


def test_a_round_still_being_collected_is_in_progress_not_a_difference(tmp_path, monkeypatch, capsys):
    import yaml

    manifest = _setup(tmp_path, monkeypatch)
    _dataset(tmp_path / yaml.safe_load(TINY.read_text())["dagger"]["out"] / "round-2", "d" * 64, shards=1)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 0
    assert "dagger round 2  in progress" in capsys.readouterr().out


def test_bad_input_is_named(tmp_path, monkeypatch, capsys):
    import yaml

    manifest = _setup(tmp_path, monkeypatch)
    corrupt = tmp_path / yaml.safe_load(TINY.read_text())["dagger"]["out"] / "round-1" / "manifest.json"
    corrupt.write_text("{not json")
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 2
    assert f"{corrupt}: not a dataset manifest" in capsys.readouterr().err
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"artifacts": {"x.fmu": {}}}))
    assert main(["reproduce-check", str(TINY), "--manifest", str(other)]) == 2
    err = capsys.readouterr().err
    assert "no entry 'dt_tiny.fmu'" in err and "it lists x.fmu" in err
    assert main(["reproduce-check", str(TINY), "--manifest", str(tmp_path / "none.json")]) == 2
    assert "none.json: no such manifest" in capsys.readouterr().err
    assert main(["reproduce-check", "fault_matrix.yaml"]) == 2
    assert "a campaign, not a training pipeline" in capsys.readouterr().err


def _record(manifest: Path, **round2) -> None:
    """Give the manifest's round 2 the content hash and student ``round2`` names."""
    m = json.loads(manifest.read_text())
    (entry,) = m["artifacts"].values()
    entry["dagger_rounds"][1].update(round2)
    manifest.write_text(json.dumps(m))


def _round2(tmp_path: Path, sha: str, content: str | None, student: str) -> None:
    import yaml

    folder = tmp_path / yaml.safe_load(TINY.read_text())["dagger"]["out"] / "round-2"
    _dataset(folder, sha)
    m = json.loads((folder / "manifest.json").read_text())
    m["config"]["student_sha256"] = student
    if content is not None:
        m["dataset_content_sha256"] = content
    (folder / "manifest.json").write_text(json.dumps(m))


def test_content_decides_where_both_sides_record_it(tmp_path, monkeypatch, capsys):
    """Files of another parquet writer (other sha256) with the recorded content match; other content
    differs, and the row tells whether the student that flew the round was already another."""
    manifest = _setup(tmp_path, monkeypatch)
    _record(manifest, dataset_content_sha256="e" * 64, student_sha256="5" * 64)
    _round2(tmp_path, "d" * 64, "e" * 64, "5" * 64)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 0
    assert ("dagger round 2  match       recorded cccccccccccccccc  found dddddddddddddddd  (same content, "
            "the files differ (another parquet writer))") in capsys.readouterr().out
    _round2(tmp_path, "d" * 64, "f" * 64, "5" * 64)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest), "--json"]) == 1
    row = json.loads(capsys.readouterr().out)[2]
    assert (row["status"], row["compared"], row["student"]) == ("differs", "content", "same")
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 1
    assert "(same student: the flights differ)" in capsys.readouterr().out
    _round2(tmp_path, "d" * 64, "f" * 64, "6" * 64)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 1
    assert "(another student: the training parted before this round)" in capsys.readouterr().out
    # without a recorded content hash the files' sha256 decide, as before
    _record(manifest, dataset_content_sha256=None)
    _round2(tmp_path, "c" * 64, "f" * 64, "5" * 64)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[2]["compared"] == "file"


def test_content_is_read_from_the_shards_of_a_dataset_that_does_not_record_it(tmp_path, monkeypatch, capsys):
    """A dataset written before manifests recorded content (no content_sha256 anywhere) is hashed from
    its shards when the shipped manifest records the content; an unreadable shard is named."""
    import numpy as np
    import yaml

    from training.dataset import arrow_schema, dataset_content_hash, write_shard

    manifest = _setup(tmp_path, monkeypatch)
    folder = tmp_path / yaml.safe_load(TINY.read_text())["dagger"]["out"] / "round-2"
    folder.mkdir(parents=True)
    shards = []
    for i in range(2):
        cols = {f.name: np.full(5, i, dtype=f.type.to_pandas_dtype()) for f in arrow_schema()}
        shards.append(write_shard(folder / f"shard-{i:05d}.parquet", cols))
    content = dataset_content_hash({"shards": shards})
    for s in shards:
        del s["content_sha256"]
    (folder / "manifest.json").write_text(json.dumps({
        "dataset_sha256": "d" * 64, "n_steps": 10, "config": {"episodes": 10, "episodes_per_shard": 5},
        "shards": shards}))
    _record(manifest, dataset_content_sha256=content)
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)[2]
    assert (row["status"], row["compared"], row["found_content_sha256"]) == ("match", "content", content)
    (folder / "shard-00001.parquet").write_bytes(b"not parquet")
    assert main(["reproduce-check", str(TINY), "--manifest", str(manifest)]) == 2
    assert f"{folder / 'shard-00001.parquet'}: unreadable shard" in capsys.readouterr().err
