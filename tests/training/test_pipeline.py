"""Smoke run of the shipped tiny training pipeline: dataset -> DT -> ONNX -> FMU -> manifest."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

torch = pytest.importorskip("torch")

from workflows.cli import main  # noqa: E402


def test_tiny_pipeline_end_to_end(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "train_dt_tiny.yaml"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["dataset_steps"] == 80 and set(summary["artifacts"]) == {"dt_tiny.onnx", "dt_tiny.fmu",
                                                                              "lyapunov_tiny.onnx",
                                                                              "dt_attention_tiny.onnx"}
    manifest = json.loads((tmp_path / "runs/tiny/MANIFEST.json").read_text())
    entry = manifest["artifacts"]["dt_tiny.fmu"]
    assert entry["dataset_sha256"] == summary["dataset_sha256"] and entry["workflow"] == "train_dt_tiny.yaml"
    (rnd,) = entry["dagger_rounds"]  # one DAgger round: the student flew, the teacher labelled
    assert rnd["round"] == 1 and 1 <= rnd["episodes"] <= 2 and rnd["steps"] >= 2 and rnd["teacher_fraction"] == 0.5
    # the round records the student that flew it and its data's content; the entry the machine it was made on
    from training.provenance import sha256_file

    assert rnd["student_sha256"] == sha256_file(tmp_path / "runs/tiny/train/round-1/student.onnx")
    round_manifest = json.loads((tmp_path / "runs/tiny/dagger/round-1/manifest.json").read_text())
    assert rnd["dataset_content_sha256"] == round_manifest["dataset_content_sha256"]
    assert entry["dataset_content_sha256"] != rnd["dataset_content_sha256"]
    assert entry["machine"]["torch_cpu_capability"] and entry["machine"]["packages"]["torch"].startswith("2.13")
    assert (tmp_path / "runs/tiny/train/round-1/checkpoint.pt").is_file()
    # every stage was timed (the record in the training folder, its summary in the manifest)
    timings = json.loads((tmp_path / "runs/tiny/train/timings.json").read_text())
    stages = [t["stage"] for t in timings["stages"]]
    assert stages[:4] == ["dataset", "first training", "dagger round 1: export and collect",
                          "dagger round 1: fine-tune"]
    assert stages[-2:] == ["export", "FMU build"] and any(s.startswith("final validation of round") for s in stages)
    # the gate's candidate exports are timed too, ahead of the flights they serve
    assert stages.index("validation exports") < min(k for k, s in enumerate(stages) if s.startswith("validation of"))
    assert entry["stage_timings"] == {**{k: timings[k] for k in ("total_seconds", "stages_timed",
                                                                 "stages_interrupted", "stages_killed_untimed")},
                                      "file": "runs/tiny/train/timings.json"}
    assert timings["stages_interrupted"] == 0 and timings["total_seconds"] > 0
    # the shipped step model carries the envelope protection (export.envelope), recorded twice
    from fmu_controller import read_contract

    assert entry["envelope"] == {"alpha_max_deg": 12.0, "alpha_gain": 3.0, "bank_max_deg": 45.0, "bank_gain": 4.0,
                                 "roll_rate_gain": 0.5, "speed_min_fps": 200.0, "speed_gain": 0.01}
    assert read_contract(tmp_path / "runs/tiny/dt_tiny.onnx").provenance["envelope"] == entry["envelope"]
    assert "aux_weight" not in entry  # trained without the auxiliary head
    # the round fine-tuned under the command margin (dagger.command_margin_from_round: 1), the first
    # training without; the round's student clips its stretched squash in the graph
    import onnx
    import torch

    margins = [torch.load(tmp_path / f"runs/tiny/train/{d}checkpoint.pt", weights_only=False)["model_args"]
               ["command_margin"] for d in ("", "round-1/")]
    assert margins == [0.0, 0.1]
    ops = {n.op_type for n in onnx.load(tmp_path / "runs/tiny/train/round-1/student_out.onnx").graph.node}
    assert {"Min", "Max"} <= ops
    assert "Max" not in {n.op_type for n in onnx.load(tmp_path / "runs/tiny/train/round-1/student.onnx").graph.node}
    from fmu_controller import build_fmu

    build_fmu(tmp_path / "runs/tiny/train/round-1/student_out.onnx", tmp_path / "margin.fmu")  # native, clipped
    assert main(["episode", "--controller", str(tmp_path / "margin.fmu"), "--scenario", "nominal", "--steps", "20",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"] >= 1
    # both candidates (first training, round 1) flew the 8 validation cases; the better one shipped
    assert rnd["validation"]["episodes"] == 8 and 0.0 <= rnd["validation"]["crash_rate"] <= 1.0
    assert isinstance(rnd["shipped"], bool)
    assert entry["training_steps"] == 4 + (2 if rnd["shipped"] else 0)
    # both then flew the second stage's 16 cases, and the better one there shipped
    assert rnd["validation_final"]["episodes"] == 16
    from training.provenance import sha256_file

    cache = json.loads((tmp_path / "runs/tiny/train/validation.json").read_text())
    assert len(cache) == 4
    first, last = (cache[f"{sha256_file(tmp_path / 'runs/tiny/train/round-1' / f)}:2x20"]
                   for f in ("student.onnx", "student_out.onnx"))
    assert last == rnd["validation_final"]
    assert rnd["shipped"] == ((last["crash_rate"], -last["return_mean"]) < (first["crash_rate"], -first["return_mean"]))
    # the anchored teacher flew the expert data and labelled the DAgger round
    for data in ("runs/tiny/data", "runs/tiny/dagger/round-1"):
        m = json.loads((tmp_path / data / "manifest.json").read_text())
        assert m["config"]["teacher"] == "anchored" and m["teacher_config"]["integral"] is False
        # and both flew the pipeline's airframe mixture
        assert (m["config"]["airframe_design"], m["config"]["airframe_sparse"], m["config"]["airframe_sparse_rows"],
                m["config"]["airframe_jam"]) == (0.3, 0.5, 2, 0.5)
    assert entry["airframes"] == {"design": 0.3, "sparse": 0.5, "sparse_rows": 2, "jam": 0.5, "jam_max_norm": 0.7}
    # the loader marks the jammed steps from the privileged columns
    import numpy as np
    import pyarrow.parquet as pq

    from training.dataset import load_dataset

    ds = load_dataset(tmp_path / "runs/tiny/data")
    t = pq.read_table(tmp_path / "runs/tiny/data/shard-00000.parquet")
    order = np.lexsort((t.column("step").to_numpy(), t.column("episode").to_numpy()))
    assert ds.jammed.dtype == bool and len(ds.jammed) == ds.n_steps
    np.testing.assert_array_equal(ds.jammed, t.column("priv.rudder.jam").to_numpy()[order] > 0.5)
    assert entry["teacher"] == "anchored" and entry["first_training_validation"]["episodes"] == 8
    # the FMU it built flies an episode through the workflow master
    assert main(["episode", "--controller", str(tmp_path / "runs/tiny/dt_tiny.fmu"), "--scenario", "nominal",
                 "--steps", "20", "--json"]) == 0
    ep = json.loads(capsys.readouterr().out)
    assert ep["steps"] >= 1 and ep["controller"] == "dt_tiny"
    # rerun resumes every stage (dataset complete, checkpoint at its budget) and gives the same dataset
    assert main(["run", "train_dt_tiny.yaml"]) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["dataset_sha256"] == summary["dataset_sha256"]
    # export-round: any candidate as an FMU, with the pipeline's envelope; the shipped one flies as the
    # pipeline's own export does, step for step
    shipped_round = 1 if rnd["shipped"] else 0
    assert main(["export-round", "train_dt_tiny.yaml", "--round", str(shipped_round), "--platforms", "linux64",
                 "--out", "runs/xr", "--json"]) == 0
    xr = json.loads(capsys.readouterr().out)
    assert xr["controller_id"] == f"dt_tiny_round{shipped_round}" and Path(xr["fmu"]).is_file()
    import onnxruntime as ort

    runs = [ort.InferenceSession(str(f), providers=["CPUExecutionProvider"])
            for f in (tmp_path / "runs/tiny/dt_tiny.onnx", Path(xr["onnx"]))]
    rng = np.random.default_rng(0)
    states = [np.zeros([1, *[d if isinstance(d, int) else 1 for d in r.get_inputs()[1].shape[1:]]], np.float32)
              for r in runs]
    for _ in range(5):
        obs = rng.standard_normal((1, 19)).astype(np.float32)
        outs = [r.run(None, {"obs": obs, "state": st}) for r, st in zip(runs, states, strict=True)]
        np.testing.assert_array_equal(outs[0][0], outs[1][0])
        states = [o[1] for o in outs]
    xm = json.loads((tmp_path / "runs/xr/MANIFEST.json").read_text())["artifacts"][f"dt_tiny_round{shipped_round}.fmu"]
    assert xm["round"] == shipped_round and xm["envelope"] == entry["envelope"] and xm["platforms"] == ["linux64"]
    assert xm["command"] == f"workflows export-round train_dt_tiny.yaml --round {shipped_round}"
    assert xm["checkpoint"] == ("runs/tiny/train/round-1/checkpoint.pt" if shipped_round else
                                "runs/tiny/train/checkpoint.pt")
    # the learning curve: the first training's student, as round 1 flew it, on two scenarios' cases, with the
    # stage minutes recorded up to the end of the first training
    assert main(["learning-curve", "train_dt_tiny.yaml", "--episodes", "1", "--steps", "20", "--scenario", "nominal",
                 "--scenario", "jammed_rudder", "--json"]) == 0
    lc = json.loads(capsys.readouterr().out)
    assert [r["student"] for r in lc["students"]] == ["first training"]
    row = lc["students"][0]
    assert row["step_model"] == "runs/tiny/train/round-1/student.onnx" and row["episodes"] == 2
    assert set(row["by_scenario"]) == {"nominal", "jammed_rudder"}
    recorded = json.loads((tmp_path / "runs/tiny/train/timings.json").read_text())["stages"]
    first = next(k for k, e in enumerate(recorded) if e["stage"] == "first training")
    assert recorded[1]["stage"] == "first training" and recorded[1]["seconds"] > 0
    assert row["stage_minutes"] == round(sum(e["seconds"] or 0.0 for e in recorded[:first + 1]) / 60.0, 2)
    assert np.isfinite(row["return_mean"]) and 0.0 <= row["crash_rate"] <= 1.0
    assert main(["learning-curve", "train_dt_tiny.yaml", "--episodes", "1", "--steps", "20", "--scenario",
                 "nominal"]) == 0
    assert "first training" in capsys.readouterr().out
    # a round the run does not have, or an --as-flown that no round flew, is refused by name
    assert main(["export-round", "train_dt_tiny.yaml", "--round", "2"]) == 2
    assert "--round 2: the pipeline has rounds 0 (the first training) to 1" in capsys.readouterr().err
    assert main(["export-round", "train_dt_tiny.yaml", "--round", "1", "--as-flown"]) == 2
    assert "--as-flown: round 1 is the last; no round flew it" in capsys.readouterr().err


def test_the_learning_curves_compute_is_the_stage_minutes_up_to_each_students_training(tmp_path, monkeypatch,
                                                                                       capsys):
    """curve_points: round i's folder keeps the student that flew it (the first training's, then round i-1's);
    its compute is every stage's recorded minutes up to the first end of the training that made it (a try
    killed outright or interrupted before it counts, untimed as 0 and reported; a resumed run's repeat of a
    done stage, recorded after the stages that followed it, does not move it); the first round not yet
    flown ends the curve; a run not yet started, or a campaign, is refused by name."""
    from workflows.learning_curve import curve_points

    run = tmp_path / "train"
    for i in (1, 2, 4):
        (run / f"round-{i}").mkdir(parents=True)
        (run / f"round-{i}" / "student.onnx").write_bytes(b"x")
    stages = [("dataset", 60.0), ("first training", 120.0), ("dagger round 1: export and collect", 30.0),
              ("dagger round 1: fine-tune", None), ("dagger round 1: fine-tune", 90.0),
              ("dagger round 2: export and collect", 30.0)]
    (run / "timings.json").write_text(json.dumps({"stages": [{"stage": n, "seconds": t} for n, t in stages]}))
    pts = curve_points(run, rounds=4)
    assert [(p.student, p.stage) for p in pts] == [("first training", "first training"),
                                                   ("round 1", "dagger round 1: fine-tune")]
    assert pts[0].minutes == 3.0 and pts[0].untimed_stages == 0
    assert pts[1].minutes == 5.0 and pts[1].untimed_stages == 1
    # resumed after round 2: the done stages are recorded again (seconds each), after what followed them;
    # an interrupted try of a training is no end of it
    stages += [("dataset", 0.0), ("first training", 6.0), ("dagger round 1: export and collect", 0.0),
               ("dagger round 1: fine-tune", 3.0)]
    entries = [{"stage": n, "seconds": t} for n, t in stages]
    entries[1] = {"stage": "first training", "seconds": 30.0, "interrupted": True}
    entries.insert(2, {"stage": "first training", "seconds": 90.0})
    (run / "timings.json").write_text(json.dumps({"stages": entries}))
    pts = curve_points(run, rounds=4)
    assert pts[0].minutes == 3.0 and pts[1].minutes == 5.0
    monkeypatch.chdir(tmp_path)
    assert main(["learning-curve", "train_dt_tiny.yaml"]) == 2
    assert "runs/tiny/train: no run there yet" in capsys.readouterr().err
    assert main(["learning-curve", "fault_matrix.yaml"]) == 2
    assert "not a student's training pipeline" in capsys.readouterr().err


def test_pipeline_refuses_an_unknown_teacher(tmp_path, monkeypatch, capsys):
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text((LIBRARY / "train_dt_tiny.yaml").read_text().replace("teacher: anchored", "teacher: dreamer"))
    assert main(["run", str(bad)]) == 2
    assert "dataset.teacher: 'dreamer' is not one of ramp, anchored" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()  # refused before anything was written


def test_model_card_carries_the_manifest_and_the_results():
    from training.model_card import render

    manifest = {"artifacts": {"dt_controller.fmu": {
        "sha256": "ab" * 32, "workflow": "train_dt.yaml", "workflow_sha256": "cd" * 32,
        "command": "workflows run train_dt.yaml", "code_commit": "0123456789abcdef", "dataset_sha256": "ef" * 32,
        "dataset_steps": 2000000, "training_steps": 3000, "controller_id": "dt",
        "teacher": "anchored",
        "first_training_validation": {"crash_rate": 1.0, "return_mean": -900.0, "episodes": 24},
        "dagger_rounds": [{"round": 1, "teacher_fraction": 0.5, "episodes": 150, "crashed_episodes": 116,
                           "steps": 87809, "dataset_sha256": "12" * 32, "shipped": True,
                           "validation": {"crash_rate": 0.125, "return_mean": -300.04, "episodes": 24}}]}}}
    summary = {"episodes_per_cell": 20, "scenarios": {
        "nominal": {"dt": {"return_mean": -120.0, "return_std": 10.0, "crash_rate": 0.0},
                    "fcs": {"return_mean": -150.0, "return_std": 17.5, "crash_rate": 0.05}}}}
    card = render(manifest, summary, "runs/x/summary.json")
    assert "`abababababababab…`" in card and "2,000,000" in card and "3,000" in card
    assert "| nominal | -120.0 ± 10.0 (0 %) | -150.0 ± 17.5 (5 %) |" in card
    assert "## Known limits" in card and "## Intended use" in card
    assert "| 1 | 50.0 % | 150 | 116 | 87,809 | `1212121212121212…` | crash 12 %, return -300.0 | yes |" in card
    assert "| 0 (first training) | - | - | - | - | - | crash 100 %, return -900.0 |  |" in card
    assert "preset `anchored`" in card and "Validation: 24 cases" in card
    assert "below the baseline FCS" not in card  # the DT's return beats the FCS's here
    summary["scenarios"]["nominal"]["dt"]["return_mean"] = -200.0
    assert "below the baseline FCS's in 1 of 1 scenarios of the table (nominal)" in render(manifest, summary, "s")
    assert "## Lyapunov ablation" not in card
    assert "requirements" not in card
    summary["requirements"] = {"REQ-DT-003": "fail", "REQ-DT-001": "pass", "REQ-FCS-001": "fail"}
    assert "It fails REQ-DT-003, REQ-FCS-001 of the campaign's requirements" in render(manifest, summary, "s")
    ablation = {"episodes_per_cell": 10, "scenarios": {
        "nominal": {"dt": {"return_mean": -380.0, "return_std": 50.0, "crash_rate": 0.0},
                    "dt_no_lyapunov": {"return_mean": -310.0, "return_std": 100.0, "crash_rate": 0.1}},
        "damaged_wing": {"dt": {"return_mean": -500.0, "return_std": 30.0, "crash_rate": 0.0},
                         "dt_no_lyapunov": {"return_mean": -520.0, "return_std": 90.0, "crash_rate": 0.0}}}}
    with_ablation = render(manifest, summary, "s", ablation, "runs/abl/summary.json")
    assert "## Lyapunov ablation (`runs/abl/summary.json`, 10 episodes per cell)" in with_ablation
    assert "| nominal | -380.0 ± 50.0 (0 %) | -310.0 ± 100.0 (10 %) |" in with_ablation
    assert "higher in 1 of 2 scenarios" in with_ablation
    with pytest.raises(ValueError, match="dt_no_lyapunov"):
        render(manifest, summary, "s", {"scenarios": {"nominal": {"dt": ablation["scenarios"]["nominal"]["dt"]}}}, "a")


def test_model_card_tabulates_the_training_ablation_the_label_gap_and_the_airframes():
    from training.model_card import render

    entry = {"sha256": "ab" * 32, "workflow": "train_dt.yaml", "workflow_sha256": "cd" * 32,
             "command": "workflows run train_dt.yaml", "code_commit": "0123456789abcdef", "dataset_sha256": "ef" * 32,
             "dataset_steps": 600000, "training_steps": 2000, "controller_id": "dt", "teacher": "anchored",
             "airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3}}
    manifest = {"artifacts": {"dt_controller.fmu": entry}}
    cell = lambda r, c=0.0: {"return_mean": r, "return_std": 5.0, "crash_rate": c}  # noqa: E731
    summary = {"scenarios": {"nominal": {"dt": cell(-120.0), "fcs": cell(-150.0)}}}
    abl = {"episodes_per_cell": 10, "scenarios": {
        "nominal": {"dt": cell(-120.0), "dt_paper_airframes": cell(-250.0), "fcs": cell(-150.0)},
        "yaw_moment_bias": {"dt": cell(-400.0, 0.1), "dt_paper_airframes": cell(-390.0, 0.3), "fcs": cell(-290.0)}}}
    gap = {"scenarios": {"nominal": {"episodes": 10, "crashes": 0, "steps": 10000,
                                     "mean_abs": {"aileron": 0.021, "elevator": 0.012, "rudder": 0.044,
                                                  "throttle": 0.07}},
                         "jammed_rudder": {"episodes": 10, "crashes": 0, "steps": 10000,
                                           "mean_abs": {"aileron": 0.03, "elevator": 0.01, "rudder": 1.3,
                                                        "throttle": 0.1}}}}
    card = render(manifest, summary, "s", training_ablation=abl, training_ablation_path="runs/ta/summary.json",
                  label_gap=gap, label_gap_path="runs/gap.json")
    assert "15 % design airframe, 65 % sparse draws of 1 to 3 rows of the table, 20 % the paper's all-rows" in card
    assert "## Training ablation (`runs/ta/summary.json`, 10 episodes per cell)" in card
    assert "| yaw_moment_bias (*held out*) | -400.0 ± 5.0 (10 %) | -390.0 ± 5.0 (30 %) | -290.0 ± 5.0 (0 %) |" in card
    assert "| `dt` | `dt_paper_airframes` | `fcs` |" in card and "`dt_no_command_tokens`" not in card
    assert "at least the FCS's in 1 of 2 scenarios" in card
    assert "it loses control more often than the FCS in yaw_moment_bias (10 % against 0 %)" in card
    assert "| nominal | 0.021 | 0.012 | 0.044 | 0.070 | 0/10 |" in card
    assert "| jammed_rudder | 0.030 | 0.010 | 1.300 (jammed) | 0.100 | 0/10 |" in card
    assert "Largest surface gap in the table: 0.044 (rudder, nominal;" in card  # the jammed rudder's 1.3 says nothing
    for r, trained in zip(gap["scenarios"].values(), (0.02, 0.01), strict=True):  # the label it was trained against
        r["mean_abs_trained"] = {k: trained for k in ("aileron", "elevator", "rudder", "throttle")}
        r["trained_labeller"] = {"integral_action": True, "jammed_label": "center"}
    card = render(manifest, summary, "s", label_gap=gap, label_gap_path="runs/gap.json")
    ours, anchored = card.index("Against the label it was trained against"), card.index("Against the anchored")
    assert ours < card.index("| nominal | 0.020 | 0.020 | 0.020 | 0.020 | 0/10 |") < anchored
    assert "its integral term added along the flight and a jammed surface's own label at its centre" in card
    assert "0.020 (aileron, nominal; the goal: at most 0.03); 2 of 2 scenarios meet 0.03" in card
    assert "0.044 (rudder, nominal; the goal: at most 0.03); 0 of 2 scenarios meet 0.03" in card
    assert "## Deviations from the paper" in card and "DAgger" in card
    assert "on what the surfaces fly" not in card  # a probe from before the flown gap: no such table
    for r, flown in zip(gap["scenarios"].values(), (0.015, 0.02), strict=True):
        r["mean_abs_flown"] = {k: flown for k in ("aileron", "elevator", "rudder", "throttle")}
        r["label_beyond_travel_share"] = {"aileron": 0.0, "elevator": 0.114, "rudder": 0.0, "throttle": 0.0}
        r["gap_beyond_travel"] = {"aileron": None, "elevator": 0.158, "rudder": None, "throttle": None}
    card = render(manifest, summary, "s", label_gap=gap, label_gap_path="runs/gap.json")
    flown_at = card.index("on what the surfaces fly")
    assert card.index("Against the anchored") < flown_at
    assert "| nominal | 0.015 | 0.015 | 0.015 | 0.015 | 0/10 | elevator 11.4%, 0.158 |" in card[flown_at:]
    assert "| jammed_rudder | 0.020 | 0.020 | 0.020 (jammed) | 0.020 | 0/10 | elevator 11.4%, 0.158 |" in card
    assert "0.020 (aileron, jammed_rudder; the goal, set on the commands (the table above): at most 0.03); 2 of" in card
    del entry["airframes"]  # an artifact from before the mixture: the paper's draws
    assert "the paper's domain randomization (every row" in render(manifest, summary, "s")
    with pytest.raises(ValueError, match="training_ablation.yaml"):
        render(manifest, summary, "s", training_ablation={"scenarios": {"nominal": {"dt": cell(-1.0)}}})
    with pytest.raises(ValueError, match="label-gap"):
        render(manifest, summary, "s", label_gap={"scenarios": {}})
    unseen = {"episodes_per_cell": 10, "scenarios": {
        "yaw_moment_bias": {"dt": cell(-180.0), "fcs": cell(-300.0)},
        "jammed_aileron": {"dt": cell(-700.0, 1.0), "fcs": cell(-800.0, 1.0)}}}
    held = render(manifest, summary, "s", held_out=unseen, held_out_path="runs/u/summary.json")
    assert "## Held-out faults (`runs/u/summary.json`, 10 episodes per cell)" in held
    assert "| yaw_moment_bias | -180.0 ± 5.0 (0 %) | -300.0 ± 5.0 (0 %) |" in held
    assert "at least the FCS's in 2 of 2 held-out faults; it crashes in none where the FCS crashes in none" in held
    unseen["scenarios"]["yaw_moment_bias"]["dt"]["crash_rate"] = 0.1
    assert "it crashes where the FCS does not in yaw_moment_bias" in render(manifest, summary, "s", held_out=unseen)
    with pytest.raises(ValueError, match="unseen_faults.yaml"):
        render(manifest, summary, "s", held_out={"scenarios": {"nominal": {"dt": cell(-1.0)}}})


def _mlp_pipeline(name: str, tag: str, seed: int, train_extra: str) -> str:
    """A tiny MLP pipeline writing runs/d<tag>, runs/t<tag>, runs/mlp<tag>.{onnx,fmu} (id mlp<tag>)."""
    return (f"workflow: {name}\nkind: pipeline\nmanifest: runs/M.json\n"
            f"dataset: {{out: runs/d{tag}, episodes: 2, steps: 30, episodes_per_shard: 2, seed: {seed}}}\n"
            f"train: {{out: runs/t{tag}, model: mlp, steps: 2, batch_size: 4{train_extra}}}\n"
            f"export: {{controller_id: mlp{tag}, onnx: runs/mlp{tag}.onnx, fmu: runs/mlp{tag}.fmu}}\n")


def test_student_pipeline_mlp(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text(_mlp_pipeline("mlp_tiny", "", 4, ""))
    assert main(["run", "p.yaml"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(summary["artifacts"]) == {"mlp.onnx", "mlp.fmu"}
    # a baseline on the same data as a DT: its own dataset plus folders already collected
    (tmp_path / "p2.yaml").write_text(_mlp_pipeline("mlp_more", "2", 9, ", include: [runs/d]"))
    assert main(["run", "p2.yaml"]) == 0
    capsys.readouterr()
    entry = json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp2.fmu"]
    assert entry["included_datasets"] == ["runs/d"]
    assert entry["training_dataset_sha256"] != entry["dataset_sha256"]
    ck = torch.load(tmp_path / "runs/t2/checkpoint.pt", weights_only=False)
    assert ck["dataset_sha256"] == entry["training_dataset_sha256"] and len(ck["dataset_dir"]) == 2
    p2 = (tmp_path / "p2.yaml").read_text()
    for model, folder, err in (("mlp", "runs/nowhere", "train.include: runs/nowhere: no dataset there"),
                               ("dt", "runs/d", "train.include: extra datasets are for the students")):
        (tmp_path / "p3.yaml").write_text(p2.replace("model: mlp", f"model: {model}")
                                          .replace("include: [runs/d]", f"include: [{folder}]"))
        assert main(["run", "p3.yaml"]) == 2
        assert err in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text((tmp_path / "p.yaml").read_text().replace("model: mlp", "model: gru"))
    assert main(["run", str(bad)]) == 2
    assert "train.model" in capsys.readouterr().err
    # an FMU platform that cannot be built is refused before anything is collected or trained
    bad.write_text((tmp_path / "p.yaml").read_text().replace("fmu: runs/mlp.fmu}", "fmu: runs/mlp.fmu, platforms: [linux64, macos]}"))
    assert "platforms" in bad.read_text()
    assert main(["run", str(bad)]) == 2
    assert "export.platforms: platforms 'linux64,macos'" in capsys.readouterr().err


def test_student_pipeline_flies_dagger_rounds_of_its_own(tmp_path, monkeypatch, capsys):
    """A baseline's dagger: stage flies the baseline itself, fine-tunes it from the previous round's
    weights and normalization on everything so far, and ships the best on validation; the DT's own
    keys are refused for it, named, before anything runs."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d.yaml").write_text(_mlp_pipeline("mlp_tiny", "", 4, ""))
    assert main(["run", "d.yaml"]) == 0
    capsys.readouterr()
    dagger = ("dagger: {out: runs/dg, rounds: 1, episodes: 2, steps: 3, seed: 700000, validation_episodes: 1, "
              "validation_steps: 20}\n")
    (tmp_path / "p.yaml").write_text(_mlp_pipeline("mlp_dagger", "2", 9, ", include: [runs/d]") + dagger)
    assert main(["run", "p.yaml"]) == 0
    capsys.readouterr()
    entry = json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp2.fmu"]
    (rnd,) = entry["dagger_rounds"]
    assert rnd["round"] == 1 and rnd["episodes"] == 2 and rnd["validation"]["episodes"] == 8
    assert "fine_errors" not in rnd and "command_margin" not in rnd
    assert entry["training_steps"] == 2 + (3 if rnd["shipped"] else 0)
    m = json.loads((tmp_path / "runs/dg/round-1/manifest.json").read_text())
    from training.provenance import sha256_file

    assert m["config"]["student_sha256"] == sha256_file(tmp_path / "runs/t2/round-1/student.onnx")
    assert m["config"]["seed"] == 710000
    base = torch.load(tmp_path / "runs/t2/checkpoint.pt", weights_only=False)
    ck = torch.load(tmp_path / "runs/t2/round-1/checkpoint.pt", weights_only=False)
    assert ck["kind"] == "mlp" and ck["step"] == 3 and ck["init_checkpoint"].endswith("runs/t2/checkpoint.pt")
    assert len(ck["dataset_dir"]) == 3  # its own data, the included folder and its round
    import numpy as np

    np.testing.assert_array_equal(ck["obs_mean"], base["obs_mean"])  # the weights' normalization, kept
    np.testing.assert_array_equal(ck["obs_std"], base["obs_std"])
    from training.train_student import TrainStudentConfig, train

    with pytest.raises(ValueError, match="a mlp checkpoint cannot start a tcn run"):
        train([tmp_path / "runs/d2"], tmp_path / "runs/x", TrainStudentConfig(kind="tcn", steps=1),
              init_checkpoint=tmp_path / "runs/t2/checkpoint.pt")
    bad = tmp_path / "bad.yaml"
    for key, value in (("fine_errors", "[20.0, 0.035, 4.0]"), ("command_margin", "0.1")):
        bad.write_text((tmp_path / "p.yaml").read_text().replace("dagger: {", f"dagger: {{{key}: {value}, "))
        assert main(["validate", str(bad)]) == 2
        err = capsys.readouterr().err
        assert f"dagger.{key}: {value}" in err and "for the DT's rounds only" in err
    # the jammed label is the baselines' too (train.jammed_label, dagger.jammed_label); a bad one is named
    bad.write_text((tmp_path / "p.yaml").read_text().replace("dagger: {", "dagger: {jammed_label: center, "))
    assert main(["validate", str(bad)]) == 0
    capsys.readouterr()
    bad.write_text((tmp_path / "p.yaml").read_text().replace("train: {", "train: {jammed_label: middle, "))
    assert main(["validate", str(bad)]) == 2
    assert "train.jammed_label: 'middle' is not one of teacher, center" in capsys.readouterr().err
    # the integral action is the baselines' too: round 1 flies the first training with it, and round 1's
    # checkpoint keeps it, so that its export flies with it
    import onnx

    (tmp_path / "pi.yaml").write_text((tmp_path / "p.yaml").read_text().replace("dagger: {out: runs/dg,", (
        "dagger: {integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, "
        "release_tau_s: 5.0}, out: runs/dgi,")).replace("runs/t2", "runs/t2i").replace("mlp2.", "mlp2i."))
    assert main(["run", "pi.yaml"]) == 0
    capsys.readouterr()
    (rnd,) = json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp2i.fmu"]["dagger_rounds"]
    assert rnd["integral_action"]["release_tau_s"] == 5.0
    has = lambda f: any(t.name.startswith("integral_leak") for t in onnx.load(f).graph.initializer)  # noqa: E731
    assert has(tmp_path / "runs/t2i/round-1/student.onnx") and has(tmp_path / "runs/t2i/round-1/student_out.onnx")
    assert torch.load(tmp_path / "runs/t2i/round-1/checkpoint.pt", weights_only=False)["config"]["integral_action"]
    assert not has(tmp_path / "runs/t2/round-1/student_out.onnx")
    # round 1 flew the first training with the term, so the first training is two candidates: its own
    # export (without) and the file round 1 flew (with); both flew the validation cases
    assert not has(tmp_path / "runs/t2i/student_out.onnx")
    first = json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp2i.fmu"]["first_training_validation"]
    assert first["episodes"] == 8 and first["as_flown"]["validation"]["episodes"] == 8
    first_ships = not json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp2i.fmu"][
        "dagger_rounds"][0]["shipped"]
    assert has(tmp_path / "runs/mlp2i.onnx") == (not first_ships or bool(first.get("shipped_as_flown")))


def test_pipeline_fmu_carries_the_export_platforms(tmp_path, monkeypatch, capsys):
    from fmu_controller.build import fmu_platforms
    from tests.fmu_controller import cross

    if cross.MINGW_CC is None:
        pytest.skip("x86_64-w64-mingw32-gcc not installed")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text(_mlp_pipeline("mlp_tiny", "", 4, "").replace(
        "fmu: runs/mlp.fmu}", "fmu: runs/mlp.fmu, platforms: [linux64, win64]}"))
    assert main(["run", "p.yaml"]) == 0
    capsys.readouterr()
    assert fmu_platforms(tmp_path / "runs/mlp.fmu") == ("linux64", "win64")
    assert json.loads((tmp_path / "runs/M.json").read_text())["artifacts"]["mlp.fmu"]["platforms"] == ["linux64", "win64"]


def test_dagger_rounds_switch_to_their_own_jam_share():
    from workflows.pipeline import DaggerStage, DatasetStage, _round_airframe_keys

    d = DatasetStage(out="x", airframe_design=0.15, airframe_sparse=0.65, airframe_jam=0.2)
    dg = DaggerStage(out="y", rounds=10, airframe_jam=0.5, airframe_jam_from_round=8)
    assert _round_airframe_keys(dg, d, 7) == d.airframe_keys()
    assert _round_airframe_keys(dg, d, 8) == {**d.airframe_keys(), "airframe_jam": 0.5}
    # a window of rounds: after airframe_jam_to_round the dataset's share again
    window = DaggerStage(out="y", rounds=12, airframe_jam=0.5, airframe_jam_from_round=8, airframe_jam_to_round=10)
    assert [_round_airframe_keys(window, d, i)["airframe_jam"] for i in (7, 8, 10, 11, 12)] == [0.2, 0.5, 0.5, 0.2, 0.2]
    # engine faults from their own round on, beside the jams
    eng = DaggerStage(out="y", rounds=12, airframe_jam=0.5, airframe_jam_from_round=8, airframe_engine=0.3,
                      airframe_engine_from_round=11)
    assert "airframe_engine" not in _round_airframe_keys(eng, d, 10)
    assert _round_airframe_keys(eng, d, 11) == {**d.airframe_keys(), "airframe_jam": 0.5, "airframe_engine": 0.3,
                                                "airframe_engine_max_scale": 0.7}
    # aileron jams: a share of the jams, from their own round on; absent from the keys while 0
    ail = DaggerStage(out="y", rounds=12, airframe_jam=0.5, airframe_jam_from_round=8, airframe_jam_aileron=0.3,
                      airframe_jam_aileron_from_round=10)
    assert "airframe_jam_aileron" not in _round_airframe_keys(ail, d, 9)
    assert _round_airframe_keys(ail, d, 10) == {**d.airframe_keys(), "airframe_jam": 0.5, "airframe_jam_aileron": 0.3,
                                                "airframe_jam_aileron_max_norm": 0.3}
    assert "airframe_jam_aileron" not in d.airframe_keys()
    assert DatasetStage(out="x", airframe_jam=0.2, airframe_jam_aileron=0.4,
                        airframe_jam_aileron_max_norm=0.25).airframe_keys()["airframe_jam_aileron_max_norm"] == 0.25
    # dihedral faults: from their own round on; absent from the keys while 0
    dih = DaggerStage(out="y", rounds=12, airframe_dihedral=0.5, airframe_dihedral_from_round=11)
    assert "airframe_dihedral" not in _round_airframe_keys(dih, d, 10) and "airframe_dihedral" not in d.airframe_keys()
    assert _round_airframe_keys(dih, d, 11) == {**d.airframe_keys(), "airframe_dihedral": 0.5,
                                                "airframe_dihedral_min_scale": -1.5}
    # semi-wing damage: from its own round on, with its loss range; absent from the keys while 0
    wing = DaggerStage(out="y", rounds=12, airframe_wing=0.45, airframe_wing_from_round=11)
    assert "airframe_wing" not in _round_airframe_keys(wing, d, 10) and "airframe_wing" not in d.airframe_keys()
    assert _round_airframe_keys(wing, d, 11) == {**d.airframe_keys(), "airframe_wing": 0.45,
                                                "airframe_wing_min_loss": 0.06, "airframe_wing_max_loss": 0.36}
    # a recipe without jams keeps its keys (and so its rounds' data) as they were
    plain = DatasetStage(out="x")
    assert _round_airframe_keys(DaggerStage(out="y"), plain, 3) == plain.airframe_keys()
    assert "airframe_jam" not in plain.airframe_keys() and "airframe_engine" not in plain.airframe_keys()


def test_dagger_rounds_switch_to_their_own_command_margin():
    from training.dt import DTConfig
    from training.train_dt import TrainDTConfig
    from workflows.pipeline import DaggerStage, _round_train_config

    cfg = TrainDTConfig(steps=500, warmup_steps=200, model=DTConfig(d_model=32))
    dg = DaggerStage(out="y", rounds=10, steps=300, command_margin=0.1, command_margin_from_round=9,
                     jam_window_fraction=0.25, jam_window_from_round=10)
    r8, r9, r10 = (_round_train_config(dg, cfg, i) for i in (8, 9, 10))
    assert r8.model == cfg.model and r8.model.command_margin == 0.0
    assert r9.model.command_margin == r10.model.command_margin == 0.1 and r9.model.d_model == 32
    assert (r9.steps, r9.warmup_steps, r9.start_windows) == (300, 20, "all")
    assert (r9.jam_window_fraction, r10.jam_window_fraction) == (0.0, 0.25)
    assert _round_train_config(DaggerStage(out="y"), cfg, 5).model == cfg.model  # None: the first training's


def test_model_card_tabulates_the_aux_ablation_arms_in_the_order_of_the_recipe():
    """aux_ablation.yaml's arms (the DT shipped before, the head's and the fault rounds' rounds) are named
    in the card, after the shipped DT and in the order in which the recipe grew."""
    from training.model_card import render

    entry = {"sha256": "ab" * 32, "workflow": "train_dt.yaml", "workflow_sha256": "cd" * 32, "command": "c",
             "code_commit": "0123456789abcdef", "dataset_sha256": "ef" * 32, "dataset_steps": 600000,
             "training_steps": 2000, "controller_id": "dt", "teacher": "anchored"}
    cell = lambda r, c=0.0: {"return_mean": r, "return_std": 5.0, "crash_rate": c}  # noqa: E731
    abl = {"episodes_per_cell": 10, "scenarios": {
        "damaged_wing": {"dt": cell(-136.6), "dt_dih_round18": cell(-159.4), "dt_fe": cell(-150.6),
                         "dt_aux_round15": cell(-135.9), "fcs": cell(-168.7)},
        "jammed_aileron": {"dt": cell(-680.4, 0.3), "dt_dih_round18": cell(-559.6, 0.5), "dt_fe": cell(-574.3, 0.2),
                           "dt_aux_round15": cell(-783.3, 0.8), "fcs": cell(-838.7, 1.0)}}}
    card = render({"artifacts": {"dt_controller.fmu": entry}}, {"scenarios": {}}, "s", training_ablation=abl,
                  training_ablation_path="runs/aux_abl/summary.json")
    assert "| scenario | `dt` | `dt_fe` | `dt_aux_round15` | `dt_dih_round18` | `fcs` |" in card
    assert "`dt_fe` the same data without the head, fifteen DAgger rounds" in card
    assert "`dt_fe` has a higher return than the shipped DT in 1 of 2 scenarios and more crashes in 0." in card
    assert "`dt_aux_round15` has a higher return than the shipped DT in 1 of 2 scenarios and more crashes in 1." in card


def test_model_card_tabulates_the_label_gap_by_phase_leaving_a_jammed_surface_out():
    from training.model_card import render

    entry = {"sha256": "ab" * 32, "workflow": "train_dt.yaml", "workflow_sha256": "cd" * 32,
             "command": "workflows run train_dt.yaml", "code_commit": "0123456789abcdef", "dataset_sha256": "ef" * 32,
             "dataset_steps": 600000, "training_steps": 2000, "controller_id": "dt", "teacher": "anchored"}
    summary = {"scenarios": {"nominal": {"dt": {"return_mean": -1.0, "return_std": 0.0, "crash_rate": 0.0}}}}
    ch = lambda a, e, r: {"aileron": a, "elevator": e, "rudder": r, "throttle": 0.5}  # noqa: E731
    phases = lambda *cells: {p: {"steps": 100, "mean_abs": c} for p, c in  # noqa: E731
                             zip(("before_fault", "fault_to_change", "manoeuvre", "settled"), cells, strict=True)}
    gap = {"scenarios": {
        "damaged_wing": {"episodes": 1, "crashes": 0, "steps": 400, "mean_abs": ch(0.1, 0.02, 0.05),
                         "by_phase": phases(ch(0.01, 0.02, 0.0), ch(0.2, 0.01, 0.05), ch(0.15, 0.02, 0.1),
                                            ch(0.02, 0.025, 0.01))},
        "jammed_rudder": {"episodes": 1, "crashes": 0, "steps": 400, "mean_abs": ch(0.1, 0.02, 0.9),
                          "by_phase": phases(ch(0.01, 0.02, 0.0), ch(0.05, 0.01, 0.9), ch(0.04, 0.02, 0.9),
                                             ch(0.04, 0.01, 0.9))}}}
    card = render({"artifacts": {"dt_controller.fmu": entry}}, summary, "s", label_gap=gap, label_gap_path="g.json")
    assert ("| scenario | before the fault | fault to set-point change | 40 s after the change | settled (to the end) |"
            in card)
    assert "| damaged_wing | 0.020 (elevator) | 0.200 (aileron) | 0.150 (aileron) | 0.025 (elevator) |" in card
    assert "| jammed_rudder | 0.020 (elevator) | 0.050 (aileron) | 0.040 (aileron) | 0.040 (aileron) |" in card
    assert "In settled flight 1 of 2 scenarios meet 0.03 on every working surface." in card
    assert "Tracking along the same flights" not in card  # no reference flown: no tracking table
    trk = lambda h, p, v: {"h_ft": h, "psi_deg": p, "vt_fps": v}  # noqa: E731
    for s, own, ref in (("damaged_wing", trk(12.0, 1.5, 2.0), trk(10.0, 1.0, 2.5)),
                        ("jammed_rudder", trk(2.6, 0.6, 3.0), trk(5.7, 0.9, 2.0))):
        for c in gap["scenarios"][s]["by_phase"].values():
            c.update(rms_error=own, reference_rms_error=ref, reference_steps=100)
    gap["reference"] = "teacher_anchored"
    card = render({"artifacts": {"dt_controller.fmu": entry}}, summary, "s", label_gap=gap, label_gap_path="g.json")
    assert "| jammed_rudder | 2.6 / 0.6 / 3.0 (5.7 / 0.9 / 2.0) | 2.6 / 0.6 / 3.0 (5.7 / 0.9 / 2.0) |" in card
    assert ("In settled flight the DT's RMS error is at most teacher_anchored's in 1 of 2 scenarios in altitude, "
            "1 in heading and 1 in airspeed.") in card
    del gap["scenarios"]["damaged_wing"]["by_phase"]  # a label-gap file from before the phases: no such table
    assert "By phase of the flight" not in render({"artifacts": {"dt_controller.fmu": entry}}, summary, "s",
                                                  label_gap=gap, label_gap_path="g.json")


def test_model_card_names_each_jam_share_of_the_training_data():
    from training.model_card import jam_deviation

    dt = {"airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3, "jam": 0.2},
          "dagger_rounds": [{"round": 1, "airframe_jam": 0.2}, {"round": 2, "airframe_jam": 0.2},
                            {"round": 3, "airframe_jam": 0.5}]}
    text = jam_deviation(dt)
    assert ("20 % of the randomized episodes of the expert data, 20 % in DAgger rounds 1-2, "
            "50 % in DAgger round 3") in text
    # rounds of a manifest from before the per-round share draw the expert data's
    del dt["dagger_rounds"][2]["airframe_jam"]
    assert "20 % in DAgger rounds 1-3" in jam_deviation(dt)


def test_model_card_brings_the_jammed_aileron_into_training_only_with_aileron_jams():
    from training.model_card import _airframes, held_out_lines, jam_deviation, trained_scenarios

    rudder_only = {"airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3, "jam": 0.2},
                   "dagger_rounds": [{"round": i, "airframe_jam": 0.5} for i in (1, 2, 3)]}
    assert "aileron jams stay unseen" in jam_deviation(rudder_only)
    assert trained_scenarios(rudder_only) == frozenset() and "aileron" not in _airframes(rudder_only)
    rounds = {**rudder_only, "dagger_rounds": [{"round": 1, "airframe_jam": 0.5},
                                               {"round": 2, "airframe_jam": 0.5, "airframe_jam_aileron": 0.3},
                                               {"round": 3, "airframe_jam": 0.5, "airframe_jam_aileron": 0.3}]}
    text = jam_deviation(rounds)
    assert "up to 30 % of the jams are on the aileron (DAgger rounds 2-3)" in text and "stay unseen" not in text
    assert trained_scenarios(rounds) == frozenset({"jammed_aileron"})
    data = {**rudder_only, "airframes": {**rudder_only["airframes"], "jam_aileron": 0.4, "jam_aileron_max_norm": 0.25}}
    assert "(the expert data)" in jam_deviation(data)
    assert "40 % of those jams on the aileron instead (0.1-0.25 of its travel)" in _airframes(data)
    cell = {"return_mean": -500.0, "return_std": 10.0, "crash_rate": 0.2}
    fcs = {"return_mean": -800.0, "return_std": 10.0, "crash_rate": 1.0}
    campaign = {"episodes_per_cell": 10, "scenarios": {
        "jammed_aileron": {"dt": cell, "fcs": fcs},
        "heavy_aft_cg": {"dt": {**cell, "crash_rate": 0.1}, "fcs": {**fcs, "crash_rate": 0.0}}}}
    plain = "\n".join(held_out_lines(campaign, "u.json"))
    assert "| jammed_aileron |" in plain and "in 2 of 2 held-out faults;" in plain
    marked = "\n".join(held_out_lines(campaign, "u.json", trained_scenarios(rounds)))
    assert "| jammed_aileron (*aileron jam, in training for this DT*) |" in marked
    assert "in 1 of 1 held-out faults outside its training (jammed_aileron is inside it)" in marked
    assert "crashes where the FCS does not in heavy_aft_cg" in marked


def test_part_weight_weighs_its_rounds_in_their_fine_tunes_and_in_the_polish():
    """dagger.part_weight: round i >= part_weight_from_round fine-tunes with its rounds from that one on as the
    late parts (TrainDTConfig.late_parts = i - from + 1); the polish, on every round, with all of them; rounds
    before it, and a recipe without it, configure what they did before (no late parts)."""
    from training.train_dt import TrainDTConfig
    from workflows.pipeline import DaggerStage, Polish, _dt_learner, _round_train_config

    cfg = TrainDTConfig(steps=500, batch_size=16, lr=3e-4)
    dg = DaggerStage(out="y", rounds=22, part_weight=10.0, part_weight_from_round=21)
    assert _round_train_config(dg, cfg, 20).late_parts == 0
    assert [(_round_train_config(dg, cfg, i).late_parts, _round_train_config(dg, cfg, i).late_part_weight)
            for i in (21, 22)] == [(1, 10.0), (2, 10.0)]
    learner = _dt_learner(dg, cfg)
    polish = learner.polish_config(learner.round_config(18), Polish(steps=300, lr=3e-5))
    assert (polish.late_parts, polish.late_part_weight, polish.lr) == (2, 10.0, 3e-5)
    plain = DaggerStage(out="y", rounds=22)
    assert _round_train_config(plain, cfg, 22) == _round_train_config(DaggerStage(out="y", rounds=22,
                                                                                  part_weight_from_round=3), cfg, 22)
    assert _dt_learner(plain, cfg).polish_config(cfg, Polish(steps=300, lr=3e-5)).late_parts == 0
    assert learner.round_notes(_round_train_config(dg, cfg, 22))["late_parts"] == 2
    assert "late_parts" not in learner.round_notes(_round_train_config(dg, cfg, 20))


@pytest.mark.parametrize("keys, match", [({"part_weight": 0.0}, "dagger.part_weight: 0.0"),
                                         ({"part_weight": float("nan")}, "dagger.part_weight: nan"),
                                         ({"part_weight": 5.0, "part_weight_from_round": 16},
                                          "dagger.part_weight_from_round: 16")])
def test_a_bad_part_weight_is_refused_before_anything_runs(tmp_path, capsys, keys, match):
    import yaml

    doc = yaml.safe_load((Path(__file__).parents[2] / "workflows/library/train_dt_fe.yaml").read_text())
    doc["dagger"].update(keys)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["validate", str(path)]) == 2
    assert match in capsys.readouterr().err


def test_model_card_names_the_wing_damage_rounds_and_only_when_there_are_some():
    from training.model_card import _airframes, wing_deviation

    plain = {"airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3, "jam": 0.2},
             "dagger_rounds": [{"round": i, "airframe_jam": 0.5} for i in (1, 2, 3)]}
    assert wing_deviation(plain) == "" and "semi-wing" not in _airframes(plain)
    rounds = {**plain, "dagger_rounds": [{"round": 1, "airframe_jam": 0.5}] + [
        {"round": i, "airframe_jam": 0.5, "airframe_wing": 0.45, "airframe_wing_min_loss": 0.06,
         "airframe_wing_max_loss": 0.36, "late_parts": i - 1, "late_part_weight": 10.0} for i in (2, 3)]}
    text = wing_deviation(rounds)
    assert "45 % of them in DAgger rounds 2-3" in text and "0.06-0.36" in text and "damaged_wing" in text
    assert "trained fault kind" in text and "Round 3 fine-tunes with its 2 newest rounds' data weighed 10 times" in text
    data = {**plain, "airframes": {**plain["airframes"], "wing": 0.2, "wing_max_loss": 0.3}}
    assert "20 % of the randomized episodes in the expert data" in wing_deviation(data)
    assert "lift loss 0.06-0.3" in _airframes(data)


def test_model_card_names_the_dihedral_fault_rounds_and_only_when_there_are_some():
    from training.model_card import _airframes, dihedral_deviation

    plain = {"airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3, "jam": 0.2},
             "dagger_rounds": [{"round": i, "airframe_jam": 0.5} for i in (1, 2, 3)]}
    assert dihedral_deviation(plain) == "" and "dihedral" not in _airframes(plain)
    rounds = {**plain, "dagger_rounds": [{"round": 1, "airframe_jam": 0.5}] + [
        {"round": i, "airframe_jam": 0.5, "airframe_dihedral": 0.5, "airframe_dihedral_min_scale": -1.5}
        for i in (2, 3)]}
    text = dihedral_deviation(rounds)
    assert "50 % of those in DAgger rounds 2-3" in text and "[-1.5, 0.5]" in text and "damaged_wing" in text
    data = {**plain, "airframes": {**plain["airframes"], "dihedral": 0.2, "dihedral_min_scale": -1.0}}
    assert "20 % of the randomized episodes without another fault in the expert data" in dihedral_deviation(data)
    assert "[-1, 0.5]" in _airframes(data)


def test_model_card_names_the_engine_fault_rounds_and_only_when_there_are_some():
    from training.model_card import engine_deviation

    dt = {"airframes": {"design": 0.15, "sparse": 0.65, "sparse_rows": 3, "jam": 0.2},
          "dagger_rounds": [{"round": i, "airframe_jam": 0.2} for i in range(1, 11)]}
    assert engine_deviation(dt) == ""
    dt["dagger_rounds"] += [{"round": i, "airframe_jam": 0.2, "airframe_engine": 0.6} for i in (11, 12, 13)]
    text = engine_deviation(dt)
    assert "60 % of those in DAgger rounds 11-13" in text and "engine_out" in text
    assert "expert data" not in text and "[0, 0.7]" in text  # rounds that predate the recorded scale
    dt["dagger_rounds"][-1]["airframe_engine_max_scale"] = 0.4
    assert "[0, 0.4 / 0.7]" in engine_deviation(dt)


def test_model_card_names_the_envelope_protection_and_the_stage_times_only_when_recorded():
    from training.model_card import envelope_deviation, render, timing_line

    assert envelope_deviation({}) == "" and timing_line({}) == ""
    dt = {"envelope": {"alpha_max_deg": 12.0, "alpha_gain": 3.0},
          "stage_timings": {"total_seconds": 10830.0, "stages_timed": 19, "stages_interrupted": 2,
                            "stages_killed_untimed": 1, "file": "runs/train/dt_fe/timings.json"}}
    assert "3 x max(0, alpha - 12 deg)" in envelope_deviation(dt) and "|phi|" not in envelope_deviation(dt)
    both = {"envelope": {**dt["envelope"], "bank_max_deg": 45.0, "bank_gain": 4.0, "roll_rate_gain": 0.5}}
    assert "4 x max(0, |phi| - 45 deg)" in envelope_deviation(both) and "0.5 per rad/s" in envelope_deviation(both)
    speed = {"envelope": {**dt["envelope"], "speed_min_fps": 200.0, "speed_gain": 0.01}}
    assert "0.01 x max(0, 200 ft/s - V)" in envelope_deviation(speed) and "|phi|" not in envelope_deviation(speed)
    line = timing_line(dt)
    assert "180.5 min over 19 stages, 2 of them interrupted" in line and "1 killed outright" in line
    assert "runs/train/dt_fe/timings.json" in line
    entry = {"sha256": "ab" * 32, "workflow": "train_dt.yaml", "workflow_sha256": "cd" * 32, "command": "c",
             "controller_id": "dt", **dt}
    card = render({"artifacts": {"dt_controller.fmu": entry}}, {"scenarios": {}}, "s")
    deviations = card.split("## Deviations from the paper")[1].split("## Known limits")[0]
    assert "Envelope protection" in deviations and "180.5 min over 19 stages" in card
    del entry["envelope"], entry["stage_timings"]
    card = render({"artifacts": {"dt_controller.fmu": entry}}, {"scenarios": {}}, "s")
    assert "Envelope protection" not in card and "Stage times" not in card


def test_a_pipeline_with_the_auxiliary_head_records_it_and_the_card_names_it(tmp_path, monkeypatch, capsys):
    from training.model_card import aux_deviation, render
    from workflows import pipeline
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    wf = tmp_path / "tiny_aux.yaml"
    wf.write_text((LIBRARY / "train_dt_tiny.yaml").read_text().replace("\ntrain:\n", "\ntrain:\n  aux_weight: 0.05\n"))
    monkeypatch.setattr(pipeline, "_validation", lambda cache, path, onnx_file, episodes, steps, extra=(), more=None: {
        "crash_rate": 0.0, "return_mean": -100.0, "episodes": 8 * episodes})
    assert main(["run", str(wf)]) == 0
    capsys.readouterr()
    entry = json.loads((tmp_path / "runs/tiny/MANIFEST.json").read_text())["artifacts"]["dt_tiny.fmu"]
    assert entry["aux_weight"] == 0.05
    assert "weight 0.05" in aux_deviation(entry) and aux_deviation({}) == ""
    card = render({"artifacts": {"dt_controller.fmu": entry}}, {"scenarios": {}}, "s")
    assert "Auxiliary head" in card.split("## Deviations from the paper")[1]
    del entry["aux_weight"]
    assert "Auxiliary head" not in render({"artifacts": {"dt_controller.fmu": entry}}, {"scenarios": {}}, "s")


def test_train_stage_keys_reach_the_trainer_configs_by_name():
    from dataclasses import fields

    from training.dt import DTConfig
    from training.lyapunov import LyapunovConfig
    from training.train_dt import TrainDTConfig
    from training.train_student import TrainStudentConfig
    from workflows.pipeline import TRAINER_KEYS, TrainStage, _config

    t = TrainStage(out="x", steps=7, batch_size=3, lr=2e-3, weight_decay=0.5, lyapunov_gamma=0.2, context_steps=9,
                   d_model=64, n_layer=2, n_head=8, action_tokens=False, start_windows="long", burn_in_weight=0.3,
                   lr_schedule="cosine", lr_min_ratio=0.2, ema_decay=0.9, seed=5, command_margin=0.1)
    cfg = _config(TrainDTConfig, t, lyapunov=LyapunovConfig(steps=4), model=_config(DTConfig, t))
    for f in fields(t):
        for target in (cfg, cfg.model):
            if f.name in {g.name for g in fields(target)} and f.name not in ("model", "out"):
                assert getattr(target, f.name) == getattr(t, f.name), f.name
    assert (cfg.model.d_model, cfg.model.action_tokens, cfg.lyapunov.steps, cfg.ema_decay) == (64, False, 4, 0.9)
    assert cfg.model.command_margin == 0.1
    s = _config(TrainStudentConfig, TrainStage(out="x", model="tcn", steps=11, lr=1e-3, seed=2), kind="tcn")
    assert (s.kind, s.steps, s.lr, s.seed) == ("tcn", 11, 1e-3, 2)
    # each trainer key is declared once, in training/configs.py: the stage takes its default from there,
    # and the students' trainer shares the keys it has with the same defaults
    stage = {f.name: f.default for f in fields(TrainStage)}
    for key, home, name in TRAINER_KEYS:
        assert stage[key] == next(f.default for f in fields(home) if f.name == name), key
    student = {f.name: f.default for f in fields(TrainStudentConfig)}
    shared = set(student) & set(stage) - {"model"}
    assert shared == {"steps", "batch_size", "lr", "weight_decay", "seed", "jammed_label"}
    assert all(student[k] == stage[k] for k in shared)


def test_tiny_pipeline_ships_a_checkpoint_with_the_next_rounds_integral_action(tmp_path, monkeypatch, capsys):
    """Round 2 adds the integral action and flies round 1's student with it; when that candidate
    validates best, the pipeline ships round 1's checkpoint with the action: the exported step model
    and the FMU carry the integrals, and the manifest says so."""
    import onnx

    from fmu_controller import read_contract
    from workflows import pipeline
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    text = (LIBRARY / "train_dt_tiny.yaml").read_text().replace("  rounds: 1\n", "  rounds: 2\n").replace(
        "\ndagger:\n", "\ndagger:\n  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], "
        "gain_scale: 0.5, release_tau_s: 5.0}\n  integral_action_from_round: 2\n  validation_final_rounds: [0]\n")
    wf = tmp_path / "tiny_int.yaml"
    wf.write_text(text)
    flown = []

    def validation(cache, path, onnx_file, episodes, steps, extra=(), more=None):  # the checkpoints with the action fly best
        with_action = any(t.name.startswith("integral_leak") for t in onnx.load(onnx_file).graph.initializer)
        flown.append((onnx_file.parent.name, onnx_file.name, with_action, episodes))
        ret = -100.0 if onnx_file.parent.name == "round-2" and onnx_file.name == "student.onnx" else (
            -150.0 if with_action else -200.0)
        return {"crash_rate": 0.0, "return_mean": ret, "episodes": 8 * episodes}

    monkeypatch.setattr(pipeline, "_validation", validation)
    assert main(["run", str(wf)]) == 0
    capsys.readouterr()
    # candidates: the first training, round 1's own export, round 1 as round 2 flew it, round 2
    assert [f[:3] for f in flown if f[3] == 1] == [("round-1", "student.onnx", False),
                                                   ("round-1", "student_out.onnx", False),
                                                   ("round-2", "student.onnx", True),
                                                   ("round-2", "student_out.onnx", True)]
    entry = json.loads((tmp_path / "runs/tiny/MANIFEST.json").read_text())["artifacts"]["dt_tiny.fmu"]
    r1, r2 = entry["dagger_rounds"]
    assert r1["shipped"] and r1["shipped_as_flown"] and not r2["shipped"]
    assert r1["validation_as_flown"]["return_mean"] == -100.0 and r1["validation"]["return_mean"] == -200.0
    shipped, plain = (read_contract(tmp_path / p) for p in ("runs/tiny/dt_tiny.onnx",
                                                            "runs/tiny/train/round-1/student_out.onnx"))
    assert shipped.state_size == plain.state_size + 4
    assert main(["episode", "--controller", str(tmp_path / "runs/tiny/dt_tiny.fmu"), "--scenario", "nominal",
                 "--steps", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"] >= 1


def _three_rounds(tmp_path: Path) -> None:
    """A run folder of three DAgger rounds for the gate's tests: round i's folder with the student it flew
    (the one before it, ``student before round i``) and round 3's own export (``student after round 3``)."""
    for i in range(1, 4):
        (tmp_path / f"round-{i}").mkdir()
        (tmp_path / f"round-{i}" / "student.onnx").write_bytes(f"student before round {i}".encode())
    (tmp_path / "round-3" / "student_out.onnx").write_bytes(b"student after round 3")


def test_with_validation_envelope_the_candidates_fly_as_they_would_ship(tmp_path, monkeypatch, capsys):
    """dagger.validation_envelope: each candidate from validation_from_round on is exported once more with the
    export envelope (and the change it ships with) and flies that file; the pick follows those flights, not
    the rounds' own students'. Without an export.envelope the key is refused by name."""
    from workflows import pipeline
    from workflows.pipeline import DaggerStage, _select_round

    _three_rounds(tmp_path)
    exported = []

    def export(folder, path, controller_id, **kw):
        exported.append((folder.name, kw))
        path.write_bytes(f"{folder.name} with the envelope".encode())

    # without the envelope round 3 flies best; with it round 2 does
    scores = {"student before round 3": -150.0, "student after round 3": -140.0,
              "round-2 with the envelope": -145.0, "round-3 with the envelope": -160.0}
    flown = []

    def validation(cache, path, onnx_file, episodes, steps, extra=(), more=None):
        flown.append(onnx_file.name)
        return {"crash_rate": 0.0, "return_mean": scores[onnx_file.read_text()], "episodes": 8 * episodes}

    monkeypatch.setattr(pipeline, "_validation", validation)
    learner = pipeline._Learner(None, export, lambda i: None)
    dg = DaggerStage(out="x", rounds=3, validation_episodes=1, validation_from_round=2, validation_envelope=True)
    parts = [{"round": i} for i in range(1, 4)]
    envelope = {"alpha_max_deg": 12.0, "alpha_gain": 3.0}
    folder, shipped, _, kwargs = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts,
                                               log=lambda m: None, envelope=envelope)
    assert (folder, shipped, kwargs) == (tmp_path / "round-2", 2, {})
    assert exported == [("round-2", {"envelope": envelope}), ("round-3", {"envelope": envelope})]
    assert flown == ["student_env.onnx", "student_env.onnx"]
    assert parts[1]["validation"]["return_mean"] == -145.0
    folder, shipped, _, _ = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped) == (tmp_path / "round-3", 3)  # no envelope given: the rounds' own students fly
    text = (Path(__file__).parents[2] / "workflows/library/train_dt.yaml").read_text()
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace("  envelope: {alpha_max_deg", "  # envelope: {alpha_max_deg"))
    assert main(["validate", str(path)]) == 2
    assert "dagger.validation_envelope: true needs export.envelope" in capsys.readouterr().err


def test_validation_from_round_ships_only_the_later_rounds(tmp_path, monkeypatch):
    from workflows import pipeline
    from workflows.pipeline import DaggerStage, _select_round

    _three_rounds(tmp_path)
    # the first training flies best, then round 1; round 3 is the best from round 2 on
    scores = {"student before round 1": -100.0, "student before round 2": -120.0,
              "student before round 3": -300.0, "student after round 3": -200.0}
    monkeypatch.setattr(pipeline, "_validation", lambda cache, path, onnx_file, episodes, steps, extra=(), more=None: {
        "crash_rate": 0.0, "return_mean": scores[onnx_file.read_text()], "episodes": 8 * episodes})
    learner = pipeline._Learner(None, None, lambda i: None)  # every student file exists: nothing is exported
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, _ = _select_round(DaggerStage(out="x", rounds=3, validation_episodes=1), learner, tmp_path,
                                       tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped) == (tmp_path, 0)
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, _ = _select_round(DaggerStage(out="x", rounds=3, validation_episodes=1, validation_from_round=2),
                                       learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped) == (tmp_path / "round-3", 3)
    assert "validation" not in parts[0] and parts[1]["validation"]["return_mean"] == -300.0
    assert [p["shipped"] for p in parts] == [False, False, True]


def test_a_named_round_flies_the_final_stage_whatever_its_first_stage_rank(tmp_path, monkeypatch):
    """validation_final_rounds: the round shipped before an arm flies the large stage beside the first
    stage's best, and keeps the ship when the newer round loses there what it won on the small stage."""
    from workflows import pipeline
    from workflows.pipeline import DaggerStage, _select_round

    _three_rounds(tmp_path)
    small = {"student before round 2": -150.0, "student before round 3": -200.0, "student after round 3": -100.0}
    large = {"student before round 2": (0.0, -160.0), "student after round 3": (0.02, -140.0)}  # round 3 crashes
    flown = []

    def validation(cache, path, onnx_file, episodes, steps, extra=(), more=None):
        flown.append((onnx_file.read_text(), episodes))
        crash, ret = (0.0, small[onnx_file.read_text()]) if episodes == 1 else large[onnx_file.read_text()]
        return {"crash_rate": crash, "return_mean": ret, "episodes": 8 * episodes}

    monkeypatch.setattr(pipeline, "_validation", validation)
    learner = pipeline._Learner(None, None, lambda i: None)
    dg = dict(out="x", rounds=3, validation_episodes=1, validation_from_round=1, validation_final_episodes=10,
              validation_final_top=1)
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, _ = _select_round(DaggerStage(**dg), learner, tmp_path, tmp_path / "round-3", parts,
                                       log=lambda m: None)
    assert shipped == 3 and ("student before round 2", 10) not in flown  # without the key: the best of the small stage
    flown.clear()
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, _ = _select_round(DaggerStage(**dg, validation_final_rounds=[1]), learner, tmp_path,
                                       tmp_path / "round-3", parts, log=lambda m: None)
    assert [f for f in flown if f[1] == 10] == [("student after round 3", 10), ("student before round 2", 10)]
    assert (folder, shipped) == (tmp_path / "round-1", 1) and parts[0]["validation_final"]["return_mean"] == -160.0


def test_a_round_flown_with_the_next_rounds_change_is_two_candidates(tmp_path, monkeypatch):
    """Round 3 adds the integral action and flies round 2's student with it; round 2 is then two
    candidates: its own export, and its checkpoint with round 3's change (the file round 3 flew), which
    ships with that change."""
    from workflows import pipeline
    from workflows.pipeline import DaggerStage, _select_round

    _three_rounds(tmp_path)
    exported = []

    def export(folder, path, controller_id, **kw):
        exported.append((folder.name, kw))
        path.write_bytes(f"own export of {folder.name}".encode())

    scores = {"student before round 2": -200.0, "student before round 3": -100.0,  # round 2 + round 3's action
              "own export of round-2": -150.0, "student after round 3": -190.0}
    monkeypatch.setattr(pipeline, "_validation", lambda cache, path, onnx_file, episodes, steps, extra=(), more=None: {
        "crash_rate": 0.0, "return_mean": scores[onnx_file.read_text()], "episodes": 8 * episodes})
    learner = pipeline._Learner(None, export, lambda i: i, flight_export=lambda i: {"integral_action": 1} if i >= 3 else {})
    parts = [{"round": i} for i in range(1, 4)]
    dg = DaggerStage(out="x", rounds=3, validation_episodes=1, validation_from_round=1)
    folder, shipped, _, kwargs = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert exported == [("round-2", {})]
    assert (folder, shipped, kwargs) == (tmp_path / "round-2", 2, {"integral_action": 1})
    assert parts[1]["validation"]["return_mean"] == -150.0 and parts[1]["validation_as_flown"]["return_mean"] == -100.0
    assert parts[1]["shipped"] and parts[1]["shipped_as_flown"] and not parts[2]["shipped"]
    scores["student before round 3"] = -180.0  # with the change it flies worse than its own export: that ships
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, kwargs = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped, kwargs) == (tmp_path / "round-2", 2, {}) and "shipped_as_flown" not in parts[1]


def test_pipeline_refuses_a_validation_round_out_of_range(tmp_path, monkeypatch, capsys):
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    text = (LIBRARY / "train_dt_tiny.yaml").read_text()
    assert "\ndagger:\n" in text
    bad.write_text(text.replace("\ndagger:\n", "\ndagger:\n  validation_from_round: 7\n"))
    assert main(["run", str(bad)]) == 2
    assert "dagger.validation_from_round: 7 must be in 0..1" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()
    bad.write_text(text.replace("\ndagger:\n", "\ndagger:\n  validation_final_rounds: [5]\n"))
    assert main(["run", str(bad)]) == 2
    assert "dagger.validation_final_rounds: 5 must be a candidate that may ship, in 0..1" in capsys.readouterr().err


def test_validation_names_the_scenarios_where_control_was_lost(monkeypatch):
    from training import validate

    # a fake flight: crashes in seed 100,001 of damaged_wing only; the return is the seed's offset
    monkeypatch.setattr(validate, "map_on_cores", lambda fn, tasks, workers=None: [
        (t[2] == "damaged_wing" and t[3] == validate.VALIDATION_SEED + 1, -float(t[3] - validate.VALIDATION_SEED))
        for t in tasks])
    monkeypatch.setattr("training.provenance.sha256_file", lambda p: "0" * 64)
    v = validate.validate_student("student.onnx", 3, scenarios=("nominal", "damaged_wing"))
    assert (v.episodes, v.crash_rate, v.return_mean) == (6, 1 / 6, -1.0)
    assert v.by_scenario == {"nominal": {"crashes": 0, "episodes": 3, "return_mean": -1.0},
                             "damaged_wing": {"crashes": 1, "episodes": 3, "return_mean": -1.0}}
    assert v.as_dict()["by_scenario"]["damaged_wing"]["crashes"] == 1


def test_dagger_rounds_take_the_jammed_label_from_their_round_on(tmp_path, monkeypatch, capsys):
    """dagger.jammed_label applies to the rounds from jammed_label_from_round on; an unknown value is
    refused, named, before anything runs."""
    from training.configs import TrainDTConfig
    from workflows.pipeline import DaggerStage, _round_train_config

    dg = DaggerStage(out="x", rounds=3, jammed_label="center", jammed_label_from_round=2)
    assert [_round_train_config(dg, TrainDTConfig(), i).jammed_label for i in (1, 2, 3)] == ["teacher", "center",
                                                                                              "center"]
    assert _round_train_config(DaggerStage(out="x"), TrainDTConfig(), 2).jammed_label == "teacher"
    monkeypatch.chdir(tmp_path)
    err = _tiny_dagger_refused(tmp_path, capsys, "jammed_label: zero", "run")
    assert "dagger.jammed_label: 'zero' is not one of teacher, center" in err
    assert not (tmp_path / "runs").exists()


def test_dagger_rounds_take_the_lyapunov_reference_from_their_round_on():
    """dagger.lyapunov_reference applies to the rounds from lyapunov_reference_from_round on, and the
    round's manifest notes name it; a polish takes its own reference, or its round's."""
    from training.configs import TrainDTConfig
    from workflows.pipeline import DaggerStage, Polish, _dt_learner, _dt_round_notes, _round_train_config

    dg = DaggerStage(out="x", rounds=3, lyapunov_reference="label", lyapunov_reference_from_round=2)
    cfgs = [_round_train_config(dg, TrainDTConfig(), i) for i in (1, 2, 3)]
    assert [c.lyapunov_reference for c in cfgs] == ["none", "label", "label"]
    assert "lyapunov_reference" not in _dt_round_notes(cfgs[0])
    assert _dt_round_notes(cfgs[1])["lyapunov_reference"] == "label"
    learner = _dt_learner(dg, TrainDTConfig())
    own = learner.polish_config(cfgs[0], Polish(steps=7, lr=1e-5, lyapunov_reference="label"))
    assert (own.steps, own.lr, own.lyapunov_reference) == (7, 1e-5, "label")
    assert learner.polish_config(cfgs[1], Polish(steps=7)).lyapunov_reference == "label"  # the round's
    assert learner.polish_config(cfgs[0], Polish(steps=7)).lyapunov_reference == "none"
    kept = Polish(steps=7, lyapunov_reference="label", kept_commands=["aileron", "rudder"])
    assert learner.polish_config(cfgs[0], kept).kept_commands == ("aileron", "rudder")
    assert learner.polish_config(cfgs[0], Polish(steps=7)).kept_commands == ()
    assert kept.folder_tag() == "s7-lr3e-05-label-keep-aileron-keep-rudder"
    assert Polish(steps=7, lyapunov_reference="label").folder_tag() == "s7-lr3e-05-label"  # as before
    assert kept.as_dict()["kept_commands"] == ["aileron", "rudder"]
    assert kept.label() == "polish (7 steps at 3e-05, Lyapunov reference label, keeping the aileron, rudder commands)"
    strong = Polish(steps=7, lyapunov_reference="label", kept_commands=["rudder"], kept_weight=4.0)
    assert learner.polish_config(cfgs[0], strong).kept_command_weight == 4.0
    assert learner.polish_config(cfgs[0], kept).kept_command_weight == 1.0
    assert strong.folder_tag() == "s7-lr3e-05-label-keep-rudder-x4"
    assert strong.as_dict()["kept_weight"] == 4.0 and "kept_weight" not in kept.as_dict()
    assert strong.label().endswith("keeping the rudder commands at 4x weight)")


def test_model_card_names_the_margin_and_centred_label_rounds_and_only_when_there_are_some():
    from training.model_card import round_deviations

    dt = {"dagger_rounds": [{"round": i, "airframe_jam": 0.2} for i in range(1, 11)]}
    assert round_deviations(dt) == ()
    for r in dt["dagger_rounds"]:
        r["command_margin"] = 0.1
    dt["dagger_rounds"] += [{"round": i, "command_margin": 0.1, "jammed_label": "center"} for i in (11, 12, 13)]
    margin, centred = round_deviations(dt)
    assert "DAgger rounds 1-13" in margin and "1.1 times" in margin
    assert "DAgger rounds 11-13" in centred and "yaw-moment bias" in centred
    for r in dt["dagger_rounds"][-2:]:  # rounds 12-13 leave a stuck aileron's own command untaught
        r["jammed_label_weights"] = {"aileron": 0.0}
    margin, centred, untaught = round_deviations(dt)
    assert untaught.startswith("Jammed-label weights (DAgger rounds 12-13)") and "a stuck aileron's at 0;" in untaught


def test_model_card_names_where_the_shipped_round_lost_control_in_validation():
    from training.model_card import validation_lines

    by = {"nominal": {"crashes": 0, "episodes": 100}, "jammed_rudder": {"crashes": 5, "episodes": 100}}
    dt = {"dagger_rounds": [{"round": 1, "shipped": False},
                            {"round": 2, "shipped": True, "validation": {"episodes": 16, "by_scenario": {}},
                             "validation_final": {"episodes": 200, "by_scenario": by}}]}
    (line,) = validation_lines(dt)
    assert "200 cases" in line and "lost control in 5: jammed_rudder 5 of 100" in line and "nominal" not in line
    by["jammed_rudder"]["crashes"] = 0
    assert validation_lines(dt) == [] and validation_lines({}) == []


def test_training_ablation_marks_the_engine_faults_the_shipped_dt_trained_on():
    from training.model_card import training_ablation_lines

    cell = {"return_mean": -200.0, "return_std": 5.0, "crash_rate": 0.0}
    abl = {"scenarios": {"engine_out": {"dt": cell, "dt_plain": cell},
                         "rudder_runaway": {"dt": cell, "dt_plain": cell}}}
    held = "\n".join(training_ablation_lines(abl, "p"))
    assert "| engine_out (*held out, engine/actuator*) |" in held
    trained = "\n".join(training_ablation_lines(abl, "p", frozenset({"engine_out"})))
    assert "| engine_out (*engine, in training*) |" in trained
    assert "| rudder_runaway (*held out, engine/actuator*) |" in trained and "`dt_plain` the same data" in trained


def test_dagger_rounds_take_the_fine_error_features_from_their_round_on(tmp_path, monkeypatch, capsys):
    """dagger.fine_errors widens the rounds from fine_errors_from_round on; bad scales are refused by
    ``workflows validate``, named, before anything runs; the model card names the rounds."""
    from training.configs import TrainDTConfig
    from training.model_card import round_deviations
    from workflows.pipeline import DaggerStage, _round_train_config

    dg = DaggerStage(out="x", rounds=3, fine_errors=[20.0, 0.035, 4.0], fine_errors_from_round=3)
    assert [_round_train_config(dg, TrainDTConfig(), i).model.fine_errors for i in (1, 2, 3)] == [
        (), (), (20.0, 0.035, 4.0)]
    card = round_deviations({"dagger_rounds": [{"round": 3, "fine_errors": [20.0, 0.035, 4.0]}]})
    assert len(card) == 1 and "DAgger round 3" in card[0] and "2.01 deg" in card[0]
    err = _tiny_dagger_refused(tmp_path, capsys, "fine_errors: [20.0, -1.0, 4.0]", "validate")
    assert "dagger.fine_errors [20.0, -1.0, 4.0] must be empty or 3 positive finite scales" in err
    assert "dagger.jammed_label: 'zero'" in _tiny_dagger_refused(tmp_path, capsys, "jammed_label: zero", "validate")


def test_dagger_rounds_take_the_integral_action_from_their_round_on(tmp_path, capsys):
    """dagger.integral_action gives the rounds from integral_action_from_round on the teacher's integral
    gains at the recipe's scale; the round that adds it flies the previous round's student with it; bad
    recipes are refused by ``workflows validate``, named, before anything runs; the model card names
    the rounds."""
    from training.configs import TrainDTConfig
    from training.integral import IntegralRecipe
    from training.model_card import round_deviations
    from workflows.pipeline import DaggerStage, _dt_learner, _round_train_config

    recipe = IntegralRecipe(gain_scale=0.5, tau_s=60.0, limits=[50.0, 0.05, 5.0, 0.05])
    dg = DaggerStage(out="x", rounds=3, integral_action=recipe, integral_action_from_round=2)
    got = [_round_train_config(dg, TrainDTConfig(), i).model.integral_action for i in (1, 2, 3)]
    assert got[0] is None and got[1] == got[2] == recipe.action().as_dict()
    learner = _dt_learner(dg, TrainDTConfig())
    assert learner.flight_export(learner.round_config(1)) == {}
    assert learner.flight_export(learner.round_config(2)) == {"integral_action": got[1]}
    card = round_deviations({"dagger_rounds": [{"round": 2, "integral_action": got[1]},
                                               {"round": 3, "integral_action": got[2]}]})
    assert len(card) == 1 and "Integral action (DAgger rounds 2-3)" in card[0] and "leak 60 s" in card[0]
    err = _tiny_dagger_refused(tmp_path, capsys, "integral_action: {tau_s: 60, limits: [50, 0.05, 5]}", "validate")
    assert "dagger.integral_action limits [50.0, 0.05, 5.0] must be 4 positive finite numbers" in err
    err = _tiny_dagger_refused(tmp_path, capsys, "integral_action: {tau: 60, limits: [50, 0.05, 5, 0.05]}",
                               "validate")
    assert "dagger.integral_action.tau: unknown key" in err


def test_tiny_gate_with_the_envelope_an_extra_scenario_and_a_polish(tmp_path, monkeypatch, capsys):
    """train_dt_tiny.yaml with the shipped DT's gate keys (validation_envelope, validation_extra_scenarios)
    and a polish: the candidates fly with the envelope, the manifest records the gate, the first stage's
    best is polished, flown on both stages and recorded, and every stage of it is timed."""
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    keys = ("  validation_extra_scenarios: [engine_out]\n  validation_envelope: true\n"
            "  polish: [{steps: 2, lr: 0.00003, lyapunov_reference: label}]\n")
    wf = tmp_path / "tiny_gate.yaml"
    wf.write_text((LIBRARY / "train_dt_tiny.yaml").read_text().replace("\ndagger:\n", f"\ndagger:\n{keys}"))
    assert main(["run", str(wf)]) == 0
    capsys.readouterr()
    entry = json.loads((tmp_path / "runs/tiny/MANIFEST.json").read_text())["artifacts"]["dt_tiny.fmu"]
    assert entry["validation_gate"] == {"extra_scenarios": ["engine_out"], "envelope": True}
    assert all((tmp_path / "runs/tiny/train" / f / "student_env.onnx").is_file() for f in ("", "round-1"))
    first, (rnd,) = entry["first_training_validation"], entry["dagger_rounds"]
    assert rnd["validation"]["episodes"] == 9 and rnd["validation"]["by_scenario"]["engine_out"]["episodes"] == 1
    # the polish is of the first stage's best: the first training's record holds it, or round 1's
    record = first if "polishes" in first else rnd
    (polish,) = record["polishes"]
    assert "polishes" not in (rnd if record is first else first)
    assert {k: polish[k] for k in ("of", "steps", "lr", "lyapunov_reference")} == {
        "of": "first training" if record is first else "round 1", "steps": 2, "lr": 3e-05,
        "lyapunov_reference": "label"}
    assert polish["validation"]["episodes"] == 9 and polish["validation_final"]["episodes"] == 18
    shipped_polish = record.get("shipped_polish")
    assert shipped_polish in (None, {"steps": 2, "lr": 3e-05, "lyapunov_reference": "label"})
    base = 4 + (2 if rnd.get("shipped") else 0)
    assert entry["training_steps"] == base + (2 if shipped_polish else 0)
    stages = [t["stage"] for t in json.loads((tmp_path / "runs/tiny/train/timings.json").read_text())["stages"]]
    assert any(s.startswith("polish (2 steps at 3e-05, Lyapunov reference label) of ") for s in stages)
    assert any(s.startswith("final validation of the polish (2 steps") for s in stages)


def _tiny_dagger_refused(tmp_path, capsys, line: str, command: str) -> str:
    """``workflows COMMAND`` on train_dt_tiny.yaml with ``line`` added to its dagger: stage must exit 2;
    returns its stderr."""
    from workflows.schema import LIBRARY

    bad = tmp_path / "bad.yaml"
    bad.write_text((LIBRARY / "train_dt_tiny.yaml").read_text().replace("\ndagger:\n", f"\ndagger:\n  {line}\n"))
    assert main([command, str(bad)]) == 2
    return capsys.readouterr().err


def test_stage_clock_keeps_a_record_across_an_interrupted_run(tmp_path):
    """A run killed inside a stage leaves that stage's entry open (not counted); the resumed run appends its
    own entries to the same record; a file that is not a record is refused by name."""
    from workflows.errors import UsageError
    from workflows.pipeline import StageClock

    path = tmp_path / "timings.json"
    clock = StageClock(path)
    with clock("dataset"):
        pass
    with pytest.raises(KeyboardInterrupt):
        with clock("first training"):
            time.sleep(0.05)
            raise KeyboardInterrupt  # Ctrl-C: the time so far counts
    killed = json.loads(path.read_text())
    killed["stages"].append({"stage": "dagger round 1: fine-tune", "started_utc": "x", "seconds": None})
    path.write_text(json.dumps(killed))  # then a run killed outright inside a stage: its entry stays open
    resumed = StageClock(path)
    with resumed("dagger round 1: fine-tune"):
        pass
    record = json.loads(path.read_text())
    assert [e["stage"] for e in record["stages"]] == ["dataset", "first training", "dagger round 1: fine-tune",
                                                      "dagger round 1: fine-tune"]
    assert record["stages"][1]["interrupted"] and record["stages"][1]["seconds"] >= 0.05
    assert record["stages"][2]["seconds"] is None and record["stages"][3]["seconds"] >= 0.0
    assert (record["stages_timed"], record["stages_interrupted"], record["stages_killed_untimed"]) == (3, 2, 1)
    assert record["total_seconds"] >= 0.05
    assert resumed.summary() == {k: record[k] for k in ("total_seconds", "stages_timed", "stages_interrupted",
                                                        "stages_killed_untimed")}
    path.write_text("[1, 2]")
    with pytest.raises(UsageError, match="timings.json: not a stage-timings file"):
        StageClock(path)


def test_a_baselines_rounds_take_the_jammed_label_and_its_trainer_centres_the_jammed_surface():
    """dagger.jammed_label applies to a baseline's rounds as to the DT's; the label fitted for a jammed
    surface's own command is then 0, every other label the teacher's."""
    import numpy as np

    from training.dataset import Dataset, training_labels
    from training.train_student import TrainStudentConfig
    from workflows.pipeline import DaggerStage, _student_learner

    learner = _student_learner(DaggerStage(out="x", rounds=3, jammed_label="center", jammed_label_from_round=2),
                               TrainStudentConfig(kind="mlp"))
    assert [learner.round_config(i).jammed_label for i in (1, 2, 3)] == ["teacher", "center", "center"]
    assert learner.round_notes(learner.round_config(2)) == {"jammed_label": "center"}
    assert learner.round_notes(learner.round_config(1)) == {}
    n = 3
    labels = np.full((n, 4), 0.4, np.float32)
    jammed = np.zeros((n, 4), bool)
    jammed[1, 2] = True  # the rudder is jammed at the second step
    ds = Dataset(np.zeros((n, 19), np.float32), labels, labels.copy(), np.zeros(n, np.float32),
                 np.zeros((n, 7), np.float32), np.zeros(n, np.int64), np.array([0, n]), {}, "x", jammed_channels=jammed)
    centred = training_labels(ds, "center")
    assert centred[1, 2] == 0.0 and np.count_nonzero(centred == 0.4) == 4 * n - 1
    assert training_labels(ds, "teacher") is ds.labels
    with pytest.raises(ValueError, match="jammed_label 'zero' is not one of teacher, center"):
        TrainStudentConfig(kind="mlp", jammed_label="zero")


def test_a_pipeline_stopped_by_sigterm_records_the_stage_it_stopped(tmp_path):
    """SIGTERM inside the pipeline is an interruption like Ctrl-C: the stage's time so far is kept."""
    import os
    import signal

    from workflows.pipeline import StageClock, _sigterm_as_interrupt

    clock = StageClock(tmp_path / "timings.json")
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"), _sigterm_as_interrupt():
        with clock("dataset"):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler raises before this ends
    (entry,) = json.loads((tmp_path / "timings.json").read_text())["stages"]
    assert entry["interrupted"] and entry["seconds"] < 5
    assert signal.getsignal(signal.SIGTERM) is before  # restored


def test_workflows_validate_names_the_envelope_protection(capsys):
    from workflows.schema import LIBRARY

    assert main(["validate", str(LIBRARY / "train_dt.yaml")]) == 0
    out = capsys.readouterr().out
    assert "with envelope protection (alpha_max_deg 12, alpha_gain 3, speed_min_fps 200, speed_gain 0.01)" in out
    assert main(["validate", str(LIBRARY / "train_dt_plain.yaml")]) == 0
    assert "envelope" not in capsys.readouterr().out


@pytest.mark.parametrize(("envelope", "needle"), [
    ("{alpha_max_deg: 12.0, gain: 3.0}", "export.envelope has unknown keys ['gain']"),
    ("{bank_max_deg: 45.0}", "export.envelope gives ['bank_max_deg'] but lacks ['bank_gain']"),
    ("{alpha_max_deg: 40.0, alpha_gain: 3.0}", "export.envelope alpha_max_deg 40.0 must be a number in (0, 30]")])
def test_a_bad_envelope_is_refused_by_workflows_validate(tmp_path, capsys, envelope, needle):
    from workflows.schema import LIBRARY

    text = (LIBRARY / "train_dt_tiny.yaml").read_text()
    line = next(x for x in text.splitlines() if x.startswith("  envelope:"))
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace(line, f"  envelope: {envelope}"))
    assert main(["validate", str(bad)]) == 2
    assert needle in capsys.readouterr().err


def test_manifest_paths_stay_relative_when_runs_is_a_link_to_another_disk(tmp_path):
    from workflows.pipeline import _relative

    checkout, disk = tmp_path / "checkout", tmp_path / "disk"
    (disk / "train").mkdir(parents=True)
    checkout.mkdir()
    (checkout / "runs").symlink_to(disk)
    assert _relative(checkout / "runs/train/timings.json", checkout) == "runs/train/timings.json"
    assert _relative(checkout / "artifacts/x.fmu", checkout) == "artifacts/x.fmu"
    outside = tmp_path / "elsewhere/y.json"
    assert _relative(outside, checkout) == str(outside)  # outside the checkout: kept as given


@pytest.mark.parametrize("stage, key, value, where", [
    ("dataset", "airframe_jam_aileron", 1.5, "dataset"),
    ("dataset", "airframe_jam_aileron_max_norm", 0.0, "dataset"),
    ("dagger", "airframe_jam_aileron", -0.2, "dagger round 9"),
    ("dagger", "airframe_jam", 2.0, "dagger round 8"),
    ("dataset", "airframe_dihedral_min_scale", 0.7, "dataset"),
    ("dagger", "airframe_dihedral", 1.5, "dagger round 9"),
    ("dataset", "airframe_wing_max_loss", 0.9, "dataset"),
    ("dagger", "airframe_wing", 1.2, "dagger round 9"),
])
def test_a_bad_airframe_share_is_refused_before_anything_runs(tmp_path, capsys, stage, key, value, where):
    """workflows validate names the stage, the first round and the key of an airframe mixture that no
    collection could draw, instead of failing at that round's collection hours later."""
    from pathlib import Path

    import yaml

    doc = yaml.safe_load((Path(__file__).parents[2] / "workflows/library/train_dt_fe.yaml").read_text())
    if stage == "dagger":
        doc["dagger"][key] = value
        doc["dagger"].setdefault(f"{key}_from_round", 9)
    else:
        doc["dataset"][key] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{where}: airframe mix: {key.removeprefix('airframe_')} = {value!r}" in err and str(path) in err


def test_a_weight_average_of_rounds_is_a_gate_candidate_and_ships_where_it_flies_best(tmp_path, monkeypatch):
    """dagger.validation_averages: the mean of rounds 2 and 3's weights is validated beside the rounds;
    where it flies best it ships, from its own folder, and the last round's manifest entry names it."""
    import torch

    from workflows import pipeline
    from workflows.pipeline import DaggerStage, WeightAverage, _select_round

    _three_rounds(tmp_path)
    for i in range(1, 4):
        torch.save({"model": {"w": torch.full((2,), float(i)), "steps": torch.tensor(i)}, "obs_mean": [0.0, 1.0]},
                   tmp_path / f"round-{i}" / "checkpoint.pt")
    exported = []

    def export(folder, path, controller_id, **kw):
        exported.append((folder.name, kw))
        path.write_bytes(f"own export of {folder.name}".encode())

    scores = {"student before round 2": -150.0, "student before round 3": -140.0, "student after round 3": -145.0,
              "own export of average-r2w0.25-r3w0.75": -130.0}
    monkeypatch.setattr(pipeline, "_validation", lambda cache, path, onnx_file, episodes, steps, extra=(), more=None: {
        "crash_rate": 0.0, "return_mean": scores[onnx_file.read_text()], "episodes": 8 * episodes})
    learner = pipeline._Learner(None, export, lambda i: i)
    avg = WeightAverage(rounds=[2, 3], weights=[0.25, 0.75])
    dg = DaggerStage(out="x", rounds=3, validation_episodes=1, validation_from_round=1, validation_averages=[avg])
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, kwargs = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped, kwargs) == (tmp_path / "average-r2w0.25-r3w0.75", 3, {})
    ck = torch.load(folder / "checkpoint.pt", weights_only=False)
    assert torch.allclose(ck["model"]["w"], torch.full((2,), 0.25 * 2 + 0.75 * 3))
    assert int(ck["model"]["steps"]) == 3  # integer entries are the last round's
    assert [e["weight"] for e in ck["averaged_from"]] == [0.25, 0.75]
    assert parts[2]["shipped"] and parts[2]["shipped_average"] == {"rounds": [2, 3], "weights": [0.25, 0.75]}
    assert parts[2]["averages"][0]["validation"]["return_mean"] == -130.0
    assert parts[2]["validation"]["return_mean"] == -145.0  # the round's own result stays its own
    # where the average flies worse, the best round ships and nothing names the average as shipped
    scores["own export of average-r2w0.25-r3w0.75"] = -160.0
    parts = [{"round": i} for i in range(1, 4)]
    folder, shipped, _, _ = _select_round(dg, learner, tmp_path, tmp_path / "round-3", parts, log=lambda m: None)
    assert (folder, shipped) == (tmp_path / "round-2", 2) and not any("shipped_average" in p for p in parts)
    assert exported.count(("average-r2w0.25-r3w0.75", {})) == 1  # exported once, then kept


def test_a_restart_flies_and_continues_a_weight_average_of_earlier_rounds(tmp_path, monkeypatch):
    """dagger.restart_from: round 3 is flown by the average of rounds 1 and 2 (its student exported from the
    average's folder) and fine-tunes from its checkpoint; round 4 continues round 3; the round's manifest
    entry names the average; without it each round continues the one before."""
    import torch

    import training.collect
    from workflows import pipeline
    from workflows.pipeline import DaggerStage, DatasetStage, WeightAverage

    exported, inits = [], []

    def export(folder, path, controller_id, **kw):
        exported.append(Path(folder).name)
        path.write_bytes(f"student of {Path(folder).name}".encode())

    def train(folders, out, cfg, log=None, init_checkpoint=None):
        inits.append(Path(init_checkpoint).parent.name)
        torch.save({"model": {"w": torch.full((2,), float(len(folders)))}}, Path(out) / "checkpoint.pt")
        return {}

    monkeypatch.setattr(training.collect, "collect", lambda cfg, out, command=None: {
        "n_steps": 10, "n_episodes": 1, "shards": [], "dataset_sha256": "0" * 64})
    learner = pipeline._Learner(train, export, lambda i: None)
    torch.save({"model": {"w": torch.zeros(2)}}, tmp_path / "checkpoint.pt")
    d = DatasetStage(out="data", steps=20)
    avg = WeightAverage(rounds=[1, 2], weights=[0.5, 0.5])
    dg = DaggerStage(out="dagger", rounds=4, restart_from=avg, restart_round=3)
    _, _, parts, _, _, _ = pipeline._dagger_rounds(dg, learner, d, [tmp_path / "data"], tmp_path, tmp_path,
                                                   tmp_path / "x.yaml", log=lambda m: None)
    assert exported == [tmp_path.name, "round-1", "average-r1w0.5-r2w0.5", "round-3"]
    assert inits == [tmp_path.name, "round-1", "average-r1w0.5-r2w0.5", "round-3"]
    ck = torch.load(tmp_path / "average-r1w0.5-r2w0.5" / "checkpoint.pt", weights_only=False)
    assert torch.allclose(ck["model"]["w"], torch.full((2,), 0.5 * 2 + 0.5 * 3))  # rounds 1 and 2 trained on 2, 3
    assert parts[2]["restarted_from"] == {"rounds": [1, 2], "weights": [0.5, 0.5]}
    assert not any("restarted_from" in p for i, p in enumerate(parts) if i != 2)
    exported.clear()
    inits.clear()
    other = tmp_path / "plain"
    other.mkdir()
    torch.save({"model": {"w": torch.zeros(2)}}, other / "checkpoint.pt")
    pipeline._dagger_rounds(DaggerStage(out="dagger2", rounds=3), learner, d, [other / "data"], other, other,
                            other / "x.yaml", log=lambda m: None)
    assert exported == ["plain", "round-1", "round-2"] and inits == exported


def _assert_refused_by_validate(tmp_path, capsys, keys, message):
    """train_dt_fe.yaml with ``keys`` added to its dagger: stage: `workflows validate` refuses it, naming
    the file and ``message``."""
    text = (Path(__file__).parents[2] / "workflows/library/train_dt_fe.yaml").read_text()
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace("\ndagger:\n", "\ndagger:\n  " + keys + "\n"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and str(path) in err


@pytest.mark.parametrize("keys, message", [
    ("restart_from: {rounds: [13, 14], weights: [0.5, 0.5]}\n  restart_round: 1", "restart_round: 1"),
    ("restart_from: {rounds: [13, 14], weights: [0.5, 0.5]}\n  restart_round: 14", "rounds before restart_round"),
    ("restart_from: {rounds: [13, 14], weights: [0.5, 0.6]}\n  restart_round: 15", "sum to 1"),
    ("restart_from: {rounds: [13, 14], weights: [0.5, 0.5]}\n  restart_round: 15", "with and without the integral"),
    ("restart_round: 15", "needs dagger.restart_from"),
])
def test_a_bad_restart_is_refused_before_anything_runs(tmp_path, capsys, keys, message):
    _assert_refused_by_validate(tmp_path, capsys, keys, message)


def test_export_round_exports_a_declared_weight_average_as_the_gate_flies_it(tmp_path, monkeypatch, capsys):
    """export-round --average 15:0.3,18:0.7: the average of train_dt.yaml's gate, its checkpoint averaged in
    the training folder (as the gate averages it), exported with the pipeline's envelope into an FMU with a
    manifest that names the average and the command; an undeclared or malformed average, --as-flown with
    one, or a round without its checkpoint is refused by name."""
    import torch

    from workflows import pipeline
    from workflows.pipeline import export_round, parse_average
    from workflows.schema import load_workflow

    monkeypatch.chdir(tmp_path)
    assert main(["export-round", "train_dt.yaml", "--average", "15:0.6,18:0.4"]) == 2
    assert "--average '15:0.6,18:0.4' is not one of its dagger.validation_averages (15:0.3,18:0.7)" \
        in capsys.readouterr().err
    assert main(["export-round", "train_dt.yaml", "--average", "15-0.3"]) == 2
    assert "expected ROUND:WEIGHT,ROUND:WEIGHT" in capsys.readouterr().err
    assert main(["export-round", "train_dt.yaml", "--average", "15:0.3,18:0.7", "--as-flown"]) == 2
    assert "--as-flown is for a round" in capsys.readouterr().err
    assert main(["export-round", "train_dt.yaml", "--average", "15:0.3,18:0.7"]) == 2
    err = capsys.readouterr().err
    assert "--average: round 15 has no checkpoint at runs/train/dt_ail0/round-15/checkpoint.pt" in err
    run_dir = tmp_path / "runs/train/dt_ail0"
    for r in (15, 18):
        (run_dir / f"round-{r}").mkdir(parents=True)
        torch.save({"model": {"w": torch.full((2,), float(r))}, "obs_mean": [0.0]},
                   run_dir / f"round-{r}/checkpoint.pt")
    exported = []

    def export(folder, path, controller_id, **kw):
        exported.append((folder.name, controller_id, kw))
        path.write_bytes(b"step model")

    monkeypatch.setattr(pipeline, "_learner", lambda pl: (pipeline._Learner(None, export, lambda i: i), None))
    monkeypatch.setattr(pipeline, "_build_fmu", lambda e, onnx_path, fmu_path: fmu_path.write_bytes(b"fmu"))
    pl, path, sha = load_workflow("train_dt.yaml")
    r = export_round(pl, path, sha, None, tmp_path / "out", average=parse_average(pl, path, "15:0.3,18:0.7"),
                     platforms=("linux64",), base=tmp_path)
    cid = "dt_average_r15w0_3_r18w0_7"
    assert r["controller_id"] == cid and r["average"] == {"rounds": [15, 18], "weights": [0.3, 0.7]}
    assert exported == [("average-r15w0.3-r18w0.7", cid, {"envelope": pl.export.envelope})]
    ck = torch.load(run_dir / "average-r15w0.3-r18w0.7/checkpoint.pt", weights_only=False)
    assert torch.allclose(ck["model"]["w"], torch.full((2,), 0.3 * 15 + 0.7 * 18))
    m = json.loads((tmp_path / "out/MANIFEST.json").read_text())["artifacts"][f"{cid}.fmu"]
    assert m["command"] == "workflows export-round train_dt.yaml --average 15:0.3,18:0.7"
    assert m["average"] == r["average"] and m["platforms"] == ["linux64"] and "round" not in m
    assert m["checkpoint"] == "runs/train/dt_ail0/average-r15w0.3-r18w0.7/checkpoint.pt"


def test_average_checkpoints_refuses_what_cannot_be_averaged(tmp_path):
    import torch

    from training.average import average_checkpoints

    a, b, c = tmp_path / "a.pt", tmp_path / "b.pt", tmp_path / "c.pt"
    torch.save({"model": {"w": torch.zeros(2)}, "obs_mean": [0.0]}, a)
    torch.save({"model": {"w": torch.ones(2)}, "obs_mean": [0.0]}, b)
    torch.save({"model": {"w": torch.ones(2)}, "obs_mean": [5.0]}, c)
    with pytest.raises(ValueError, match="obs_mean"):
        average_checkpoints([a, c], [0.5, 0.5], tmp_path / "out.pt")
    with pytest.raises(ValueError, match="sum to 1"):
        average_checkpoints([a, b], [0.5, 0.6], tmp_path / "out.pt")
    with pytest.raises(ValueError, match="2 or more"):
        average_checkpoints([a], [1.0], tmp_path / "out.pt")
    torch.save({"model": {"w": torch.ones(3)}, "obs_mean": [0.0]}, c)
    with pytest.raises(ValueError, match="another shape"):
        average_checkpoints([a, c], [0.5, 0.5], tmp_path / "out.pt")
    assert not (tmp_path / "out.pt").exists()


@pytest.mark.parametrize("avg, message", [
    ("{rounds: [14], weights: [1.0]}", "two or more rounds"),
    ("{rounds: [13, 14], weights: [0.5, 0.6]}", "must be positive and sum to 1"),
    ("{rounds: [14, 13], weights: [0.5, 0.5]}", "distinct and increasing"),
    ("{rounds: [14, 15], weights: [0.5, 0.5]}", "with and without the integral action"),
    ("{rounds: [13, 99], weights: [0.5, 0.5]}", "must be distinct and increasing, in 13..15"),
    ("{rounds: [12, 14], weights: [0.5, 0.5]}", "must be distinct and increasing, in 13..15"),
])
def test_a_bad_weight_average_is_refused_before_anything_runs(tmp_path, capsys, avg, message):
    from pathlib import Path

    text = (Path(__file__).parents[2] / "workflows/library/train_dt_fe.yaml").read_text()
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace("\ndagger:\n", f"\ndagger:\n  validation_averages: [{avg}]\n"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "dagger.validation_averages[0]" in err and message in err and str(path) in err


@pytest.mark.parametrize("names, message", [
    ("[nominal]", "must be a scenario outside the fault matrix's eight"),
    ("[no_such_fault]", "must be a scenario outside the fault matrix's eight, one of jammed_aileron"),
    ("[jammed_aileron, engine_out, jammed_aileron]", "named twice"),
])
def test_bad_extra_validation_scenarios_are_refused_before_anything_runs(tmp_path, capsys, names, message):
    text = (Path(__file__).parents[2] / "workflows/library/train_dt.yaml").read_text()
    shipped = "  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]\n"
    assert shipped in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(shipped, f"  validation_extra_scenarios: {names}\n"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "dagger.validation_extra_scenarios[" in err and message in err and str(path) in err
    path.write_text(text.replace(shipped, "  validation_extra_scenarios: [jammed_aileron]\n"))
    assert main(["validate", str(path)]) == 0


def test_extra_validation_scenarios_fly_only_their_own_cases_and_merge_with_the_matrixs(tmp_path, monkeypatch):
    """A gate that also validates a fault family beyond the matrix reuses the matrix's cached cases and
    flies each extra scenario once; the merged result counts every case."""
    import training.validate
    from training.provenance import sha256_file
    from training.validate import Validation
    from workflows.pipeline import _validation

    onnx = tmp_path / "student.onnx"
    onnx.write_bytes(b"weights")
    sha = sha256_file(onnx)
    flown = []

    def fly(path, episodes, steps=1000, scenarios=None):
        flown.append(scenarios)
        return Validation(crash_rate=0.5, return_mean=-600.0, episodes=episodes * len(scenarios),
                          by_scenario={s: {"crashes": episodes // 2, "episodes": episodes, "return_mean": -600.0}
                                       for s in scenarios})

    monkeypatch.setattr(training.validate, "validate_student", fly)
    cache = {f"{sha}:10x1000": {"crash_rate": 0.0, "return_mean": -140.0, "episodes": 80,
                                "by_scenario": {"nominal": {"crashes": 0, "episodes": 10, "return_mean": -120.0}}}}
    cache_path = tmp_path / "validation.json"
    v = _validation(cache, cache_path, onnx, 10, 1000, ("jammed_aileron",))
    assert flown == [("jammed_aileron",)]  # the matrix's 80 cases came from the cache
    assert v["episodes"] == 90 and v["crash_rate"] == pytest.approx(5 / 90)
    assert v["return_mean"] == pytest.approx((80 * -140.0 + 10 * -600.0) / 90)
    assert set(v["by_scenario"]) == {"nominal", "jammed_aileron"}
    assert json.loads(cache_path.read_text())[f"{sha}:10x1000:jammed_aileron"]["episodes"] == 10
    assert _validation(cache, cache_path, onnx, 10, 1000, ("jammed_aileron",)) == v and len(flown) == 1
    assert _validation(cache, cache_path, onnx, 10, 1000) == cache[f"{sha}:10x1000"]  # none named: as before


def test_a_scenario_given_more_cases_flies_them_on_its_own_or_reads_them_from_a_larger_stage(tmp_path, monkeypatch):
    """dagger.validation_scenario_episodes: the semi-wing damage at 50 cases in a 10-case stage replaces its
    10 cases by 50 flown as a part of their own (the stage's seeds and more), the rest of the stage kept;
    the merged result counts every case, its losses and returns weighed by their cases; cached, it flies
    nothing again; a candidate whose 50-case stage of the matrix was already flown reads them from it; a
    stage of 50 cases flies nothing more."""
    import training.validate
    from training.provenance import sha256_file
    from training.validate import Validation
    from workflows.pipeline import _validation

    flown = []

    def fly(path, episodes, steps=1000, scenarios=None):
        flown.append((scenarios, episodes))
        return Validation(crash_rate=0.1, return_mean=-300.0, episodes=episodes * len(scenarios),
                          by_scenario={s: {"crashes": episodes // 10, "episodes": episodes, "return_mean": -300.0}
                                       for s in scenarios})

    monkeypatch.setattr(training.validate, "validate_student", fly)
    onnx = tmp_path / "student.onnx"
    onnx.write_bytes(b"weights")
    sha = sha256_file(onnx)
    ten = {"nominal": {"crashes": 0, "episodes": 10, "return_mean": -120.0},
           "damaged_wing": {"crashes": 0, "episodes": 10, "return_mean": -140.0}}
    cache = {f"{sha}:10x1000": {"crash_rate": 0.0, "return_mean": -130.0, "episodes": 20, "by_scenario": ten}}
    cache_path = tmp_path / "validation.json"
    more = {"damaged_wing": 50}
    v = _validation(cache, cache_path, onnx, 10, 1000, (), more)
    assert flown == [(("damaged_wing",), 50)]
    assert v["episodes"] == 60 and v["crash_rate"] == pytest.approx(5 / 60)
    assert v["return_mean"] == pytest.approx((10 * -120.0 + 50 * -300.0) / 60)
    assert v["by_scenario"]["damaged_wing"] == {"crashes": 5, "episodes": 50, "return_mean": -300.0}
    assert v["by_scenario"]["nominal"] == ten["nominal"]
    assert json.loads(cache_path.read_text())[f"{sha}:50x1000:damaged_wing"]["episodes"] == 50
    assert _validation(cache, cache_path, onnx, 10, 1000, (), more) == v and len(flown) == 1
    assert _validation(cache, cache_path, onnx, 10, 1000) == cache[f"{sha}:10x1000"]  # none asked: as before
    # another candidate, its 50-case stage already flown (a final stage): read from there, nothing flown
    other = tmp_path / "other.onnx"
    other.write_bytes(b"other weights")
    osha = sha256_file(other)
    cache[f"{osha}:10x1000"] = cache[f"{sha}:10x1000"]
    cache[f"{osha}:50x1000"] = {"crash_rate": 0.01, "return_mean": -150.0, "episodes": 100, "by_scenario": {
        "nominal": {"crashes": 0, "episodes": 50, "return_mean": -118.0},
        "damaged_wing": {"crashes": 1, "episodes": 50, "return_mean": -182.0}}}
    w = _validation(cache, cache_path, other, 10, 1000, (), more)
    assert len(flown) == 1 and w["by_scenario"]["damaged_wing"]["crashes"] == 1 and w["episodes"] == 60
    assert _validation(cache, cache_path, other, 50, 1000, (), more) == cache[f"{osha}:50x1000"]


@pytest.mark.parametrize("keys, message", [
    ("validation_scenario_episodes: {damaged_wing: 10}", "damaged_wing: 10 cases must be more than "
                                                         "validation_episodes (10) and at most "
                                                         "validation_final_episodes (100)"),
    ("validation_scenario_episodes: {damaged_wing: 200}", "at most validation_final_episodes (100)"),
    ("validation_scenario_episodes: {engine_out: 50}", "validation_scenario_episodes.engine_out: not a "
                                                       "scenario the gate flies"),
    ("validation_scenario_episodes: {damaged_wing: 5.5}", "expected int"),
])
def test_a_bad_scenario_case_count_is_refused_before_anything_runs(tmp_path, capsys, keys, message):
    _assert_refused_by_validate(tmp_path, capsys, keys, message)


def test_with_extra_scenarios_the_gate_ranks_the_matrixs_losses_first_then_the_pooled_return():
    """A candidate that loses one matrix case ranks below one that loses none, however much better the first
    flies the rest; among matrix equals the mean return over all their cases decides, so an extra scenario's
    losses count through their returns (more stuck-aileron losses, but better flights elsewhere, can rank
    first). Without extras: losses, then return."""
    from workflows.pipeline import _rank

    def v(matrix_lost, matrix_ret, jam_lost, jam_ret):
        return {"crash_rate": (matrix_lost + jam_lost) / 90, "return_mean": (80 * matrix_ret + 10 * jam_ret) / 90,
                "by_scenario": {"nominal": {"crashes": matrix_lost, "episodes": 80, "return_mean": matrix_ret},
                                "jammed_aileron": {"crashes": jam_lost, "episodes": 10, "return_mean": jam_ret}}}

    extra = ["jammed_aileron"]
    lost_one, fewer_kept, keeps_both, poor_jam = v(1, -130.0, 0, -300.0), v(0, -139.0, 4, -560.0), \
        v(0, -150.0, 1, -480.0), v(0, -140.0, 1, -700.0)
    ranked = sorted([_rank(lost_one, 0, extra), _rank(fewer_kept, 1, extra), _rank(keeps_both, 2, extra),
                     _rank(poor_jam, 3, extra)])
    assert [r[-1] for r in ranked] == [1, 2, 3, 0]  # pooled -185.8, -186.7, -202.2; the matrix loss last
    assert min(_rank(lost_one, 0, []), _rank(fewer_kept, 1, []))[-1] == 0  # pooled losses: 1 of 90 against 4


def test_model_card_names_a_gate_beyond_the_matrix_and_the_manifest_records_it():
    """The manifest's validation_gate (extra scenarios, envelope) becomes a deviation bullet; a gate on the
    matrix alone without the envelope has none."""
    from dataclasses import asdict

    from training.model_card import gate_deviation
    from workflows.schema import load_workflow

    dg = asdict(load_workflow("train_dt.yaml")[0].dagger)
    gate = {"extra_scenarios": dg["validation_extra_scenarios"], "envelope": dg["validation_envelope"]}
    text = gate_deviation({"validation_gate": gate})
    assert "flies jammed_aileron, thrust_loss, engine_out beside the fault matrix's eight" in text
    assert "exported with the envelope protection" in text
    assert "envelope" not in gate_deviation({"validation_gate": {"extra_scenarios": ["engine_out"],
                                                                 "envelope": False}})
    assert gate_deviation({}) == "" and gate_deviation({"validation_gate": {"extra_scenarios": []}}) == ""


def test_model_card_names_a_shipped_weight_average_and_its_validation():
    from training.model_card import average_deviation, validation_lines

    rounds = [{"round": 15, "shipped": False, "validation": {"crash_rate": 0.0, "return_mean": -144.8, "episodes": 80}},
              {"round": 18, "shipped": True, "shipped_average": {"rounds": [15, 18], "weights": [0.7, 0.3]},
               "validation_final": {"crash_rate": 0.0, "return_mean": -150.0, "episodes": 800},
               "averages": [{"rounds": [15, 18], "weights": [0.7, 0.3], "validation_final": {
                   "crash_rate": 0.00125, "return_mean": -140.0, "episodes": 800,
                   "by_scenario": {"jammed_rudder": {"crashes": 1, "episodes": 100, "return_mean": -200.0}}}}]}]
    dt = {"dagger_rounds": rounds}
    assert "average of rounds 15 (0.7), 18 (0.3)" in average_deviation(dt)
    assert average_deviation({"dagger_rounds": rounds[:1]}) == ""
    text = "\n".join(validation_lines(dt))
    assert "800 cases" in text and "jammed_rudder 1 of 100" in text  # the average's own result, not round 18's


def test_model_card_names_a_shipped_polish_with_every_polish_flown_and_its_parent():
    from training.model_card import polish_deviation, validation_lines

    val = lambda r, n=110, by=None: {"crash_rate": 0.0, "return_mean": r, "episodes": n, "by_scenario": by or {}}  # noqa: E731
    avg = {"rounds": [15, 18], "weights": [0.3, 0.7], "validation": val(-209.4)}
    label = {"of": "average of rounds 15 (0.3), 18 (0.7)", "steps": 300, "lr": 3e-05, "lyapunov_reference": "label",
             "validation": val(-183.6),
             "validation_final": val(-130.0, 1100, {"jammed_aileron": {"crashes": 3, "episodes": 100}})}
    plain = {"of": label["of"], "steps": 300, "lr": 3e-05, "validation": val(-185.3)}
    rnd = {"round": 18, "shipped": True, "shipped_average": {"rounds": [15, 18], "weights": [0.3, 0.7]},
           "shipped_polish": {"steps": 300, "lr": 3e-05, "lyapunov_reference": "label"},
           "validation": val(-210.5), "averages": [avg], "polishes": [plain, label]}
    text = polish_deviation({"dagger_rounds": [rnd]})
    assert ("average of rounds 15 (0.3), 18 (0.7), fine-tuned 300 more steps at a learning rate of 3e-05, the "
            "Lyapunov hinge's reference label," in text)
    assert "return there -209.4 over 110 cases" in text  # the average's, not round 18's own -210.5
    assert "300 steps at 3e-05: return -185.3" in text and "Lyapunov reference label: return -183.6" in text
    assert "no worse than the teacher's label" in text
    lines = "\n".join(validation_lines({"dagger_rounds": [rnd]}))
    assert "1100 cases" in lines and "jammed_aileron 3 of 100" in lines  # the polish's own large stage
    assert "kept as the candidate commanded them" not in text  # every command fits
    keep = {**label, "kept_commands": ["aileron", "rudder", "throttle"], "kept_weight": 4.0, "validation": val(-158.0)}
    rnd["polishes"].append(keep)
    rnd["shipped_polish"] = {k: keep[k] for k in ("steps", "lr", "lyapunov_reference", "kept_commands", "kept_weight")}
    text = polish_deviation({"dagger_rounds": [rnd]})
    assert ("with the aileron, rudder, throttle commands kept as the candidate commanded them (their labels its own "
            "commands on the same windows, a frozen copy of it, at 4 times their loss weights)" in text)
    assert "keeping the aileron, rudder, throttle commands at 4x weight: return -158.0" in text
    del rnd["shipped_polish"]
    assert polish_deviation({"dagger_rounds": [rnd]}) == ""


@pytest.mark.parametrize("line, message", [
    ("polish: [{steps: 0}]", "dagger.polish[0].steps: 0 must be a positive number of steps"),
    ("polish: [{steps: 2, lr: 2.0}]", "dagger.polish[0].lr: 2.0 must be in (0, 1)"),
    ("polish: [{steps: 2, lyapunov_reference: target}]",
     "dagger.polish[0].lyapunov_reference: 'target' is not one of none, label"),
    ("polish: [{steps: 2}, {steps: 2}]", "dagger.polish[1]: {'steps': 2, 'lr': 3e-05} is named twice"),
    ("polish: [{steps: 2, kept_commands: [flaps]}]",
     "dagger.polish[0].kept_commands: 'flaps' is not one of aileron, elevator, rudder, throttle"),
    ("polish: [{steps: 2, kept_commands: [aileron, elevator, rudder, throttle]}]",
     "dagger.polish[0].kept_commands: every command kept leaves nothing to learn"),
    ("polish: [{steps: 2, kept_commands: [rudder], kept_weight: 0}]",
     "dagger.polish[0].kept_weight: 0.0 must be > 0 and finite"),
    ("polish: [{steps: 2, kept_weight: 4}]",
     "dagger.polish[0].kept_weight: 4.0 weighs the kept commands; it needs kept_commands"),
    ("lyapunov_reference: target", "dagger.lyapunov_reference: 'target' is not one of none, label"),
])
def test_bad_polish_and_lyapunov_reference_keys_are_refused_by_name(tmp_path, monkeypatch, capsys, line, message):
    monkeypatch.chdir(tmp_path)
    assert message in _tiny_dagger_refused(tmp_path, capsys, line, "validate")


def test_a_polish_needs_the_gate_and_its_lyapunov_reference_is_the_dts(tmp_path, monkeypatch, capsys):
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    text = (LIBRARY / "train_dt_tiny.yaml").read_text()
    bad.write_text(text.replace("  validation_episodes: 1\n", "  polish: [{steps: 2}]\n"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0]: polishes the gate's best candidate; it needs a validation stage" \
        in capsys.readouterr().err
    lstm = (LIBRARY / "train_lstm.yaml").read_text()
    bad.write_text(lstm.replace("  polish: [{steps: 300, lr: 0.00003}]",
                                "  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0].lyapunov_reference: 'label' is for the DT only (train.model: lstm)" \
        in capsys.readouterr().err
    bad.write_text(lstm.replace("  polish: [{steps: 300, lr: 0.00003}]",
                                "  polish: [{steps: 300, lr: 0.00003, kept_commands: [rudder]}]"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0].kept_commands: ['rudder'] is for the DT only (train.model: lstm)" \
        in capsys.readouterr().err


def test_a_polish_on_its_own_histories_is_the_dts_and_names_its_folder(tmp_path, monkeypatch, capsys):
    """dagger.polish[].self_history: the share of the polish's windows whose command history carries the
    network's own errors; in its folder's tag and label, refused out of [0, 1] and for a baseline by name."""
    from workflows.pipeline import Polish
    from workflows.schema import LIBRARY

    po = Polish(steps=900, lr=3e-5, lyapunov_reference="label", self_history=0.5)
    assert po.folder_tag().endswith("-own0.5") and "its own errors in 0.5 of the histories" in po.label()
    assert Polish(steps=900, lr=3e-5).folder_tag() == "s900-lr3e-05" and "self_history" not in Polish().as_dict()
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    text = (LIBRARY / "train_dt_tiny.yaml").read_text()
    bad.write_text(text.replace("  validation_episodes: 1\n", "  validation_episodes: 1\n  polish: [{steps: 2, "
                                "self_history: 1.5}]\n"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0].self_history: 1.5 is not in [0, 1]" in capsys.readouterr().err
    bad.write_text(text.replace("  validation_episodes: 1\n", "  validation_episodes: 1\n  polish: [{steps: 2, "
                                "self_history: 0.5}]\n"))
    assert main(["validate", str(bad)]) == 0
    capsys.readouterr()
    lstm = (LIBRARY / "train_lstm.yaml").read_text()
    bad.write_text(lstm.replace("  polish: [{steps: 300, lr: 0.00003}]",
                                "  polish: [{steps: 300, lr: 0.00003, self_history: 0.5}]"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0].self_history: 0.5 is for the DT only (train.model: lstm)" in capsys.readouterr().err


def test_a_polish_that_drops_command_tokens_is_the_dts_and_names_its_folder(tmp_path, monkeypatch, capsys):
    """dagger.polish[].history_dropout: the probability that each command token of the polish's windows is
    dropped; in its folder's tag and label, passed to the polish's training config, refused out of [0, 1)
    and for a baseline by name."""
    from training.configs import TrainDTConfig
    from workflows.pipeline import DaggerStage, Polish, _dt_learner
    from workflows.schema import LIBRARY

    po = Polish(steps=900, lr=3e-5, lyapunov_reference="label", history_dropout=0.2)
    assert po.folder_tag().endswith("-drop0.2") and "0.2 of the command tokens dropped" in po.label()
    assert po.as_dict()["history_dropout"] == 0.2 and "history_dropout" not in Polish().as_dict()
    assert Polish(steps=900, lr=3e-5).folder_tag() == "s900-lr3e-05"
    learner = _dt_learner(DaggerStage(out="x", rounds=2), TrainDTConfig())
    assert learner.polish_config(TrainDTConfig(), po).history_dropout == 0.2
    assert learner.polish_config(TrainDTConfig(), Polish(steps=7)).history_dropout == 0.0
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    text = (LIBRARY / "train_dt_tiny.yaml").read_text()
    for value, rc, message in (("1.0", 2, "dagger.polish[0].history_dropout: 1.0 is not in [0, 1)"),
                               ("-0.1", 2, "dagger.polish[0].history_dropout: -0.1 is not in [0, 1)"),
                               ("0.2", 0, "")):
        bad.write_text(text.replace("  validation_episodes: 1\n", "  validation_episodes: 1\n  polish: [{steps: 2, "
                                    f"history_dropout: {value}}}]\n"))
        assert main(["validate", str(bad)]) == rc
        assert message in capsys.readouterr().err
    lstm = (LIBRARY / "train_lstm.yaml").read_text()
    bad.write_text(lstm.replace("  polish: [{steps: 300, lr: 0.00003}]",
                                "  polish: [{steps: 300, lr: 0.00003, history_dropout: 0.2}]"))
    assert main(["validate", str(bad)]) == 2
    assert "dagger.polish[0].history_dropout: 0.2 is for the DT only (train.model: lstm)" in capsys.readouterr().err


def test_the_training_precision_is_checked_by_name_and_is_the_dts(tmp_path, monkeypatch, capsys):
    """train.precision: fp32 or bf16, refused otherwise by workflows validate; bf16 is the DT's only (the
    baselines' trainer has no bfloat16 path)."""
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.yaml"
    tiny = (LIBRARY / "train_dt_tiny.yaml").read_text()
    assert "\ntrain:\n" in tiny
    bad.write_text(tiny.replace("\ntrain:\n", "\ntrain:\n  precision: fp16\n", 1))
    assert main(["validate", str(bad)]) == 2
    assert "train.precision: 'fp16' is not one of fp32, bf16" in capsys.readouterr().err
    bad.write_text(tiny.replace("\ntrain:\n", "\ntrain:\n  precision: bf16\n", 1))
    assert main(["validate", str(bad)]) == 0
    capsys.readouterr()
    lstm = (LIBRARY / "train_lstm.yaml").read_text()
    bad.write_text(lstm.replace("\ntrain:\n", "\ntrain:\n  precision: bf16\n", 1))
    assert main(["validate", str(bad)]) == 2
    assert "train.precision: 'bf16' is for the DT only (train.model: lstm" in capsys.readouterr().err
    from training.configs import DTConfig, TrainDTConfig
    from workflows.pipeline import _config, _round_train_config
    from workflows.schema import load_workflow

    bad.write_text(tiny.replace("\ntrain:\n", "\ntrain:\n  precision: bf16\n", 1))
    pl = load_workflow(str(bad))[0]
    first = _config(TrainDTConfig, pl.train, model=_config(DTConfig, pl.train))
    assert first.precision == "bf16" and _round_train_config(pl.dagger, first, 1).precision == "bf16"


def test_a_round_of_its_own_fault_shares():
    """dagger.round_airframes: a round flies the shares it names in place of the other keys', the rounds
    around it as those keys say (train_dt.yaml's round-20 mix, then a round of the wing family alone,
    then the mix again)."""
    from workflows.pipeline import DaggerStage, DatasetStage, RoundAirframes, _round_airframe_keys

    d = DatasetStage(out="x", airframe_design=0.15, airframe_sparse=0.65, airframe_jam=0.2,
                     airframe_jam_aileron_max_norm=0.25)
    mix = dict(airframe_jam=0.5, airframe_jam_from_round=8, airframe_jam_aileron=0.3, airframe_jam_aileron_from_round=16,
               airframe_engine=0.3, airframe_engine_from_round=12, airframe_dihedral=0.5, airframe_dihedral_from_round=16)
    alone = RoundAirframes(round=21, airframe_jam=0.0, airframe_engine=0.0, airframe_dihedral=0.0, airframe_wing=0.6)
    dg = DaggerStage(out="y", rounds=22, round_airframes=[alone], **mix)
    r20, r21, r22 = (_round_airframe_keys(dg, d, i) for i in (20, 21, 22))
    assert r20 == r22 == _round_airframe_keys(DaggerStage(out="y", rounds=22, **mix), d, 20)
    assert {"airframe_jam", "airframe_jam_aileron", "airframe_engine", "airframe_dihedral"} <= set(r20)
    assert r21 == {"airframe_design": 0.15, "airframe_sparse": 0.65, "airframe_sparse_rows": 3,
                   "airframe_wing": 0.6, "airframe_wing_min_loss": 0.06, "airframe_wing_max_loss": 0.36}
    # a share not named keeps the round's value
    half = DaggerStage(out="y", rounds=22, round_airframes=[RoundAirframes(round=20, airframe_dihedral=0.0)], **mix)
    assert _round_airframe_keys(half, d, 20) == {k: v for k, v in r20.items() if "dihedral" not in k}


@pytest.mark.parametrize("keys, message", [
    ("round_airframes: [{round: 0, airframe_wing: 0.5}]", "round_airframes[0].round: 0 must be a round, in 1..15"),
    ("round_airframes: [{round: 16, airframe_wing: 0.5}]", "round_airframes[0].round: 16 must be a round"),
    ("round_airframes: [{round: 3, airframe_wing: 0.5}, {round: 3, airframe_jam: 0}]",
     "round_airframes[1].round: round 3 is given twice"),
    ("round_airframes: [{round: 3}]", "round_airframes[0]: gives no share"),
    ("round_airframes: [{round: 3, airframe_wing: 1.5}]", "dagger round 3: airframe mix: wing = 1.5"),
    ("round_airframes: [{round: 3, airframe_wings: 0.5}]", "round_airframes[0].airframe_wings: unknown key"),
])
def test_a_bad_round_of_its_own_is_refused_before_anything_runs(tmp_path, capsys, keys, message):
    _assert_refused_by_validate(tmp_path, capsys, keys, message)


def test_aux_parameter_weights_configure_their_rounds_and_are_recorded():
    """dagger.aux_parameter_weights: the rounds from aux_parameter_weights_from_round on fine-tune with them
    (and record them); the rounds before, and a recipe without them, with every parameter alike."""
    from training.train_dt import TrainDTConfig
    from workflows.pipeline import DaggerStage, _dt_learner, _round_train_config

    cfg = TrainDTConfig(steps=500, batch_size=16, lr=3e-4, aux_weight=0.1)
    w = {"aileron.jam": 20.0, "scale.Clda": 20.0}
    dg = DaggerStage(out="y", rounds=20, aux_parameter_weights=w, aux_parameter_weights_from_round=16)
    assert _round_train_config(dg, cfg, 15).aux_parameter_weights == {}
    assert _round_train_config(dg, cfg, 16).aux_parameter_weights == w
    learner = _dt_learner(dg, cfg)
    assert learner.round_notes(_round_train_config(dg, cfg, 20))["aux_parameter_weights"] == w
    assert "aux_parameter_weights" not in learner.round_notes(_round_train_config(dg, cfg, 15))
    assert _round_train_config(DaggerStage(out="y", rounds=20), cfg, 20) == _round_train_config(
        DaggerStage(out="y", rounds=20, aux_parameter_weights_from_round=3), cfg, 20)


@pytest.mark.parametrize("keys, train, match", [
    ({"aux_parameter_weights": {"aileron.jammed": 5.0}}, {}, "dagger.aux_parameter_weights: 'aileron.jammed'"),
    ({"aux_parameter_weights": {"aileron.jam": -5.0}}, {}, "aileron.jam: -5.0 must be >= 0"),
    ({"aux_parameter_weights": {"aileron.jam": 5.0}, "aux_parameter_weights_from_round": 21}, {},
     "dagger.aux_parameter_weights_from_round: 21"),
    ({"aux_parameter_weights": {"aileron.jam": 5.0}}, {"aux_weight": 0.0}, "train.aux_weight is 0.0"),
])
def test_bad_aux_parameter_weights_are_refused_before_anything_runs(tmp_path, capsys, keys, train, match):
    import yaml

    doc = yaml.safe_load((Path(__file__).parents[2] / "workflows/library/train_dt.yaml").read_text())
    doc["dagger"].update(keys)
    doc["train"].update(train)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["validate", str(path)]) == 2
    assert match in capsys.readouterr().err


def test_jammed_label_weights_configure_their_rounds_and_are_recorded():
    """dagger.jammed_label_weights: the rounds from jammed_label_weights_from_round on fine-tune with them
    (and record them); the rounds before, and a recipe without them, weigh every label alike."""
    from training.train_dt import TrainDTConfig
    from workflows.pipeline import DaggerStage, _dt_learner, _round_train_config

    cfg = TrainDTConfig(steps=500, batch_size=16, lr=3e-4)
    w = {"aileron": 0.0}
    dg = DaggerStage(out="y", rounds=20, jammed_label_weights=w, jammed_label_weights_from_round=16)
    assert _round_train_config(dg, cfg, 15).jammed_label_weights == {}
    assert _round_train_config(dg, cfg, 16).jammed_label_weights == w
    learner = _dt_learner(dg, cfg)
    assert learner.round_notes(_round_train_config(dg, cfg, 20))["jammed_label_weights"] == w
    assert "jammed_label_weights" not in learner.round_notes(_round_train_config(dg, cfg, 15))
    assert _round_train_config(DaggerStage(out="y", rounds=20), cfg, 20) == _round_train_config(
        DaggerStage(out="y", rounds=20, jammed_label_weights_from_round=3), cfg, 20)


@pytest.mark.parametrize("keys, message", [
    ("jammed_label_weights: {throttle: 0.0}", "dagger.jammed_label_weights: 'throttle' is not one of"),
    ("jammed_label_weights: {aileron: 1.5}", "dagger.jammed_label_weights: aileron: 1.5 is not in [0, 1]"),
    ("jammed_label_weights: {aileron: 0.0}\n  jammed_label_weights_from_round: 0",
     "dagger.jammed_label_weights_from_round: 0"),
])
def test_bad_jammed_label_weights_are_refused_before_anything_runs(tmp_path, capsys, keys, message):
    _assert_refused_by_validate(tmp_path, capsys, keys, message)


def test_jammed_label_weights_are_the_dts_alone(tmp_path, capsys):
    """A baseline's rounds have no per-surface label weights: the key is refused by name for one."""
    import yaml

    doc = yaml.safe_load((Path(__file__).parents[2] / "workflows/library/train_lstm.yaml").read_text())
    doc["dagger"]["jammed_label_weights"] = {"aileron": 0.0}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["validate", str(path)]) == 2
    assert "dagger.jammed_label_weights: {'aileron': 0.0} is for the DT's rounds only" in capsys.readouterr().err
