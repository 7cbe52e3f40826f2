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
