"""The RL baselines trained with stable-baselines3 at toy size: the export contract of every policy kind
(ONNX against the torch policy over a flight), seeding, resume, and the tiny pipeline end to end through
its native FMU. Each training here is a few hundred steps: what is tested is the machinery, not learning."""

from __future__ import annotations

import json
import shutil
import zipfile
from dataclasses import replace

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

from training.configs import TrainRLConfig  # noqa: E402
from training.train_rl import export, flight_error, load_policy, read_checkpoint, train  # noqa: E402
from workflows.cli import main  # noqa: E402

TINY = dict(timesteps=192, episode_steps=200, normalization_episodes=2, learning_starts=64, batch_size=32,
            buffer_size=1000, hidden=32, lstm_hidden=16, n_steps=64, n_epochs=2, checkpoint_every=64)
KINDS = [("rl", "sac"), ("rl_dr", "recurrent_ppo"), ("fcs_rl", "recurrent_ppo"), ("fcs_rl", "sac")]


def _weights(out_dir) -> dict[str, np.ndarray]:
    model, _ = load_policy(out_dir)
    return {k: v.detach().numpy().copy() for k, v in model.policy.state_dict().items()}


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """One tiny training per policy kind, shared by the tests of this module."""
    runs = {}
    for agent, algorithm in KINDS:
        out = tmp_path_factory.mktemp(f"{agent}-{algorithm}")
        cfg = TrainRLConfig(agent=agent, algorithm=algorithm, **TINY)
        runs[agent, algorithm] = (out, cfg, train(out, cfg, log=lambda m: None, progress=False))
    return runs


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(k))
def test_export_flies_the_torch_policys_commands(trained, tmp_path, kind):
    out, cfg, res = trained[kind]
    assert res["timesteps"] >= cfg.timesteps and res["algorithm"] == kind[1]
    onnx_path = tmp_path / "policy.onnx"
    prov = export(out, onnx_path)  # raises if ONNX and torch differ by more than 1e-5 over 1,000 steps
    assert prov["verified"]["steps"] == 1000 and prov["verified"]["max_command_error"] <= 1e-5
    assert prov["agent"] == kind[0] and prov["algorithm"] == kind[1] and prov["training_timesteps"] == res["timesteps"]
    from fmu_controller.contract import read_contract

    contract = read_contract(onnx_path)
    n_lstm = 2 * TINY["lstm_hidden"] if kind[1] == "recurrent_ppo" else 0
    assert contract.controller_id == kind[0] and contract.state_size == 4 + (18 if kind[0] == "fcs_rl" else 0) + n_lstm
    assert contract.provenance["kind"] == kind[0]
    # the check can fail: the same graph with its output layer's bias moved (by 0.1 of a command, or of the
    # log2 gain scales by 0.5) is far from the torch policy
    import onnx
    from onnx import numpy_helper

    graph = onnx.load(onnx_path)
    head = "mu_b_" if kind[1] == "sac" else "action_net_b_"
    (bias,) = [t for t in graph.graph.initializer if t.name.startswith(head)]
    shift = np.float32(0.5 if kind[0] == "fcs_rl" else 0.1)
    bias.CopyFrom(numpy_helper.from_array(numpy_helper.to_array(bias) + shift, bias.name))
    onnx.save(graph, tmp_path / "moved.onnx")
    model, meta = load_policy(out)
    err, _ = flight_error(model, meta, tmp_path / "moved.onnx", steps=300)
    assert err > 1e-3, err


@pytest.mark.parametrize("algorithm", ["sac", "recurrent_ppo"])
def test_training_is_seeded(trained, tmp_path, algorithm):
    agent = "rl" if algorithm == "sac" else "rl_dr"
    first, cfg, res = trained[agent, algorithm]
    again = train(tmp_path / "again", cfg, log=lambda m: None, progress=False)
    a, b = _weights(first), _weights(tmp_path / "again")
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    assert read_checkpoint(first)["learning_curve"] == read_checkpoint(tmp_path / "again")["learning_curve"]
    assert again["learning_curve_tenths"] == res["learning_curve_tenths"]
    other = train(tmp_path / "other", replace(cfg, seed=1), log=lambda m: None, progress=False)
    c = _weights(tmp_path / "other")
    assert other["timesteps"] == res["timesteps"] and any(not np.array_equal(a[k], c[k]) for k in a)


@pytest.mark.parametrize("algorithm", ["sac", "recurrent_ppo"])
def test_a_run_resumes_from_its_checkpoint(trained, tmp_path, algorithm):
    agent = "rl" if algorithm == "sac" else "fcs_rl"
    done, cfg, res = trained[agent, algorithm]
    meta = read_checkpoint(done)
    assert (meta["timesteps"], meta["config"]["timesteps"]) == (res["timesteps"], cfg.timesteps)
    assert ("replay_buffer" in meta) == (algorithm == "sac")
    for i in range(2):  # the same checkpoint resumed twice: the same policy
        shutil.copytree(done, tmp_path / f"copy{i}")
        logs = []
        more = train(tmp_path / f"copy{i}", replace(cfg, timesteps=2 * cfg.timesteps), log=logs.append,
                     progress=False)
        assert f"resumed from {tmp_path / f'copy{i}' / 'checkpoint.json'} at {res['timesteps']} steps" in logs
        assert more["timesteps"] >= 2 * cfg.timesteps and more["episodes"] >= res["episodes"]
    before, a, b = _weights(done), _weights(tmp_path / "copy0"), _weights(tmp_path / "copy1")
    assert all(np.array_equal(a[k], b[k]) for k in a) and any(not np.array_equal(a[k], before[k]) for k in a)
    resumed = read_checkpoint(tmp_path / "copy0")
    assert resumed["learning_curve"][:len(meta["learning_curve"])] == meta["learning_curve"]
    assert sorted(p.name for p in (tmp_path / "copy0").glob("*.zip")) == [resumed["model"]]  # older ones removed
    if algorithm == "sac":  # the replay buffer came back with the model, and kept filling
        model, _ = load_policy(tmp_path / "copy0")
        model.load_replay_buffer(tmp_path / "copy0" / resumed["replay_buffer"])
        assert model.replay_buffer.size() == min(resumed["timesteps"], TINY["buffer_size"])
    # at its budget a rerun trains nothing; another configuration is refused
    assert train(tmp_path / "copy0", replace(cfg, timesteps=2 * cfg.timesteps), log=lambda m: None,
                 progress=False)["timesteps"] == resumed["timesteps"]
    with pytest.raises(ValueError, match="checkpoint.json was made with another configuration"):
        train(tmp_path / "copy0", replace(cfg, gamma=0.95), log=lambda m: None, progress=False)


@pytest.mark.slow  # two spawned workers each import torch and stable-baselines3
def test_two_environments_in_worker_processes_are_seeded(tmp_path):
    """n_envs > 1, as the full RecurrentPPO pipelines train: one spawned process per environment, each with
    its own seed, and still the same policy for the same configuration."""
    cfg = TrainRLConfig(agent="rl_dr", **{**TINY, "timesteps": 128, "n_envs": 2})
    runs = [train(tmp_path / name, cfg, log=lambda m: None, progress=False) for name in ("a", "b")]
    assert runs[0]["timesteps"] == runs[1]["timesteps"] == 128
    a, b = _weights(tmp_path / "a"), _weights(tmp_path / "b")
    assert all(np.array_equal(a[k], b[k]) for k in a)
    one_env = train(tmp_path / "one", replace(cfg, n_envs=1), log=lambda m: None, progress=False)
    c = _weights(tmp_path / "one")
    assert one_env["timesteps"] == 128 and any(not np.array_equal(a[k], c[k]) for k in a)


def _needed(so_path) -> set[str]:
    """The shared libraries an ELF object links (its DT_NEEDED entries), as tests/fmu_controller reads them."""
    import subprocess

    out = subprocess.run(["readelf", "-d", str(so_path)], capture_output=True, text=True, check=True).stdout
    return {line.split("[")[1].rstrip("]") for line in out.splitlines() if "(NEEDED)" in line}


def test_tiny_rl_pipeline_end_to_end(tmp_path, monkeypatch, capsys):
    """train_rl_tiny.yaml: FCS+RL trained, exported (checked against torch), built into a native FMU that
    flies a campaign episode; the manifest names every artifact; a rerun resumes and exports the same."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "train_rl_tiny.yaml"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads(printed.strip().splitlines()[-1])
    base = tmp_path / "runs/rl_tiny"
    assert "checkpoint at 128 steps" in printed and "checkpoint at 256 steps" in printed  # checkpoint_every: 128
    assert set(summary["artifacts"]) == {"fcs_rl_tiny.onnx", "fcs_rl_tiny.fmu"}
    assert summary["training"]["timesteps"] == 256 and summary["export_check"]["max_command_error"] <= 1e-5
    from training.provenance import sha256_file

    manifest = json.loads((base / "MANIFEST.json").read_text())["artifacts"]
    for name, sha in summary["artifacts"].items():
        entry = manifest[name]
        assert entry["sha256"] == sha == sha256_file(base / name) and entry["path"] == f"runs/rl_tiny/{name}"
        assert entry["command"] == "workflows run train_rl_tiny.yaml" and entry["workflow"] == "train_rl_tiny.yaml"
        assert (entry["agent"], entry["algorithm"], entry["training_timesteps"]) == ("fcs_rl", "recurrent_ppo", 256)
        assert entry["training_config"]["lstm_hidden"] == 16 and len(entry["learning_curve_tenths"]) == 10
    assert manifest["fcs_rl_tiny.fmu"]["platforms"] == ["linux64"]
    # the final checkpoint replaced the one of 128 steps
    assert read_checkpoint(base / "train")["timesteps"] == 256
    assert sorted(p.name for p in (base / "train").iterdir()) == ["checkpoint.json", "model-256.zip"]
    # a valid, native FMU: fmpy's validation is clean, the binary links neither Python nor onnxruntime
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(base / "fcs_rl_tiny.fmu")) == []
    with zipfile.ZipFile(base / "fcs_rl_tiny.fmu") as zf:
        so = next(n for n in zf.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so"))
        zf.extract(so, tmp_path / "fmu")
        assert "resources/model.onnx" in zf.namelist()
    libs = _needed(tmp_path / "fmu" / so)  # the C library and libm only: no Python, no onnxruntime
    assert {"libc.so.6", "libm.so.6"} <= libs <= {"libc.so.6", "libm.so.6", "ld-linux-x86-64.so.2"}, libs
    # it flies a campaign episode through the workflows' FMU controller
    assert main(["episode", "--controller", str(base / "fcs_rl_tiny.fmu"), "--scenario", "nominal", "--steps", "30",
                 "--json"]) == 0
    episode = json.loads(capsys.readouterr().out)
    assert episode["controller"] == "fcs_rl_tiny" and episode["steps"] >= 1
    # a rerun resumes at the budget (no training) and exports the same network
    assert main(["run", "train_rl_tiny.yaml"]) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["artifacts"]["fcs_rl_tiny.onnx"] == summary["artifacts"]["fcs_rl_tiny.onnx"]
