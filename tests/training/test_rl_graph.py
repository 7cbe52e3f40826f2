"""The RL baselines' torch-free parts: the FCS as ONNX nodes against plant/fcs.py, the gain scheduler's
bounds, the crash scoring of the agents' environment, and the pipeline files (no torch imported)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import onnx
import onnxruntime as ort
import pytest

from plant.env import EnvConfig, FtUavEnv
from plant.fcs import CONTROL_DT_S, GAIN_LOOPS, engage_on_schedule, make_fcs, nominal_gains, scaled_gains
from plant.schedule import Event
from training.fcs_graph import N_FCS_STATE, fcs_step_onnx
from training.rl_env import (
    DirectCommands,
    GainScheduledFcs,
    StudentObservationEnv,
    crash_reward,
    gain_scales,
)
from training.rl_graph import rl_step_onnx
from workflows.cli import main

START = {"h_ft": 9000.0, "vt_fps": 290.0, "psi_rad": 3.0}
STEPS = (  # a climb, a turn through the +-180 deg wrap, an airspeed step; then back
    Event(20.0, "setpoint", h_ft=1000.0, psi_rad=math.radians(170.0), vt_fps=30.0, relative=True),
    Event(60.0, "setpoint", h_ft=-1000.0, psi_rad=math.radians(-90.0), vt_fps=-30.0, relative=True),
)


def _session(model: onnx.ModelProto, extra_output: str | None = None) -> ort.InferenceSession:
    if extra_output is not None:
        model = onnx.ModelProto.FromString(model.SerializeToString())
        model.graph.output.append(onnx.helper.make_tensor_value_info(extra_output, onnx.TensorProto.FLOAT, None))
    return ort.InferenceSession(model.SerializeToString(), providers=["CPUExecutionProvider"])


def test_onnx_fcs_reproduces_plant_fcs_over_a_flight():
    """At gain scale 1 the FCS graph is plant/fcs.py: within 1e-5 of CascadedPidFcs on the same (float32)
    inputs over 100 s of climbs, turns and speed changes, and within 1e-3 of the campaign's FCS, which is
    engaged at the episode's true trim instead of the schedule's."""
    session = _session(fcs_step_onnx())
    with FtUavEnv(EnvConfig(randomize=False, events=STEPS, episode_steps=1000)) as env:
        _, info = env.reset(seed=1, options=START)
        tp = env.trim_point
        campaign = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
        reference, state, err, err_campaign, flown = None, np.zeros((1, 4 + N_FCS_STATE), np.float32), 0.0, 0.0, []
        for _ in range(1000):
            x = info["controller_inputs"]
            x32 = x.astype(np.float32)
            reference = reference or engage_on_schedule(x32.astype(float))
            expected = reference.update(CONTROL_DT_S, x32.astype(float))
            action, state = session.run(None, {"obs": x32[None], "state": state})
            err = max(err, float(np.max(np.abs(action[0] - expected))))
            err_campaign = max(err_campaign, float(np.max(np.abs(action[0] - campaign.update(CONTROL_DT_S, x)))))
            flown.append(action[0])
            _, _, terminated, truncated, info = env.step(action[0].astype(float))
            assert not terminated, info["crash_reason"]
            if truncated:
                break
    assert err < 1e-5 and err_campaign < 1e-3, (err, err_campaign)
    assert np.ptp(np.array(flown), axis=0).min() > 1e-3  # every command moved: the comparison is not of constants
    np.testing.assert_array_equal(state[0, :4], action[0])  # the state starts with the last command


def _sac_weights(rng, hidden=8, n_out=6):
    return {"latent_pi.0.weight": rng.normal(size=(hidden, 21)), "latent_pi.0.bias": rng.normal(size=hidden),
            "mu.weight": rng.normal(size=(n_out, hidden)), "mu.bias": rng.normal(size=n_out)}


def _ppo_weights(rng, hidden=8, lstm=4, n_out=6):
    return {"lstm_actor.weight_ih_l0": rng.normal(size=(4 * lstm, 21)),
            "lstm_actor.weight_hh_l0": rng.normal(size=(4 * lstm, lstm)),
            "lstm_actor.bias_ih_l0": rng.normal(size=4 * lstm), "lstm_actor.bias_hh_l0": rng.normal(size=4 * lstm),
            "mlp_extractor.policy_net.0.weight": rng.normal(size=(hidden, lstm)),
            "mlp_extractor.policy_net.0.bias": rng.normal(size=hidden),
            "action_net.weight": rng.normal(size=(n_out, hidden)), "action_net.bias": rng.normal(size=n_out)}


@pytest.mark.parametrize("algorithm", ["sac", "recurrent_ppo"])
def test_gain_scales_never_leave_their_bounds_whatever_the_network_outputs(algorithm):
    rng = np.random.default_rng(0)
    # numpy (the training environment): huge, infinite and NaN actions
    wild = np.array([1e30, -1e30, np.inf, -np.inf, np.nan, 0.3])
    np.testing.assert_allclose(gain_scales(wild, 2.0), [2.0, 0.5, 2.0, 0.5, 1.0, 2.0 ** 0.3])
    # the graph (what flies): output layers pushed to +-1e30, +-inf and NaN, and a random net blown up 1e6 x
    head = "mu" if algorithm == "sac" else "action_net"
    mean, std = np.zeros(17), np.ones(17)
    inputs = rng.normal(size=(50, 19)).astype(np.float32) * 50.0
    for bias, expected in (([1e30] * 3 + [-1e30] * 3, [2.0] * 3 + [0.5] * 3),  # nan in expected: any in bounds
                           ([np.inf, -np.inf, np.nan, 0.0, np.inf, -np.inf], [2.0, 0.5, 1.0, np.nan, 2.0, 0.5]),
                           (None, [np.nan] * 6)):
        w = (_sac_weights if algorithm == "sac" else _ppo_weights)(rng)
        if bias is None:
            w = {k: v * 1e6 for k, v in w.items()}
        else:
            w[f"{head}.bias"] = np.asarray(bias)
        model = rl_step_onnx(w, algorithm=algorithm, agent="fcs_rl", obs_mean=mean, obs_std=std, provenance={},
                             controller_id="fcs_rl", fcs=(nominal_gains(), _schedule()), gain_scale_max=2.0)
        scales_out = next(n.output[0] for n in model.graph.node if n.op_type == "Exp")
        session = _session(model, scales_out)
        state = np.zeros((1, session.get_inputs()[1].shape[1]), np.float32)
        for x in inputs:
            _, state, scales = session.run(None, {"obs": x[None], "state": state})
            assert np.all((scales >= 0.5 * (1 - 1e-6)) & (scales <= 2.0 * (1 + 1e-6))), scales
            pinned = ~np.isnan(expected)
            np.testing.assert_allclose(scales[0][pinned], np.asarray(expected)[pinned], rtol=1e-6)


def _schedule():
    from plant.fcs import nominal_trim_schedule

    return nominal_trim_schedule()


def test_gain_scheduled_fcs_at_scale_one_is_the_fcs_and_scales_change_the_command():
    cmd = GainScheduledFcs(nominal_gains(), _schedule(), 2.0)
    with FtUavEnv(EnvConfig(randomize=False, events=STEPS, episode_steps=300)) as env:
        _, info = env.reset(seed=4, options=START)
        x = info["controller_inputs"].astype(np.float32).astype(float)
        twin = engage_on_schedule(x)
        doubled = engage_on_schedule(x, scaled_gains(nominal_gains(), np.full(len(GAIN_LOOPS), 2.0)))
        cmd.reset()
        seen = []
        for _ in range(250):
            x = info["controller_inputs"].astype(np.float32).astype(float)
            a = cmd.command(np.zeros(len(GAIN_LOOPS)), x)
            np.testing.assert_array_equal(a, twin.update(CONTROL_DT_S, x))
            seen.append(np.max(np.abs(doubled.update(CONTROL_DT_S, x) - a)))
            _, _, terminated, truncated, info = env.step(a)
            assert not terminated
    assert max(seen) > 1e-3  # doubled gains command otherwise


def test_a_crash_scores_every_step_left_as_the_campaigns_do():
    assert crash_reward(0.99, 0) == pytest.approx(-1.0)
    assert crash_reward(0.99, 3) == pytest.approx(-(1 + 0.99 + 0.99**2 + 0.99**3))
    assert crash_reward(0.5, 10_000) == pytest.approx(-2.0)
    env = StudentObservationEnv(EnvConfig(randomize=False, episode_steps=400), DirectCommands(), np.zeros(17),
                                np.full(17, 1000.0), gamma=0.99)
    try:
        obs, _ = env.reset(seed=2, options={"h_ft": 5000.0, "vt_fps": 300.0, "psi_rad": 0.0})
        assert obs.dtype == np.float32 and obs.shape == (21,) and not obs[17:].any()  # no command before the first
        rewards, dive = [], np.array([0.0, 1.0, 0.0, 1.0])  # full nose-down elevator at full power
        while True:
            obs, r, terminated, truncated, info = env.step(dive)
            rewards.append(r)
            if terminated or truncated:
                break
        np.testing.assert_array_equal(obs[17:], np.float32(dive))  # the previous command, as flown
    finally:
        env.close()
    assert terminated and info["crash_reason"] is not None
    steps_left = 400 - len(rewards)
    assert steps_left > 100 and rewards[-1] == pytest.approx(crash_reward(0.99, steps_left))
    assert all(-1.0 <= r <= 0.0 for r in rewards[:-1])
    assert info["episode_return"] == pytest.approx(sum(rewards[:-1]) - 1.0 - steps_left)  # plant/episode.py's score


RL_PIPELINES = ["train_rl.yaml", "train_rl_dr.yaml", "train_fcs_rl.yaml", "train_rl_tiny.yaml"]


def test_rl_workflows_validate_without_torch():
    """Reading the RL pipelines and the comparison loads no torch and no stable-baselines3 (the main job
    stays torch-free); each full pipeline ships its FMU to artifacts/, the tiny one writes under runs/."""
    code = ("import sys, json; from workflows.cli import main; "
            f"rcs = [main(['validate', n]) for n in {RL_PIPELINES + ['rl_comparison.yaml']!r}]; "
            "print(json.dumps([rcs, sorted(m for m in sys.modules if m.split('.')[0] in "
            "('torch', 'stable_baselines3', 'sb3_contrib'))]))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    rcs, heavy = json.loads(out.strip().splitlines()[-1])
    assert rcs == [0] * 5 and heavy == []
    from workflows.schema import load_workflow

    agents = []
    for name in RL_PIPELINES:
        pl = load_workflow(name)[0]
        agents.append(pl.rl.agent)
        if name != "train_rl_tiny.yaml":
            assert pl.export.fmu == f"artifacts/{pl.rl.agent}_controller.fmu"
            assert pl.manifest == "artifacts/MANIFEST.json" and pl.export.platforms == ["linux64", "win64"]
            assert pl.export.onnx == f"{pl.rl.out}/{pl.rl.agent}_controller.onnx" and pl.rl.out.startswith("runs/")
        else:
            assert pl.export.fmu.startswith("runs/") and pl.manifest.startswith("runs/")
    assert agents == ["rl", "rl_dr", "fcs_rl", "fcs_rl"]


@pytest.mark.parametrize("edit, needle", [
    (("agent: fcs_rl", "agent: dreamer"), "rl.agent 'dreamer' is not one of rl, rl_dr, fcs_rl"),
    (("timesteps: 256", "timesteps: 0"), "rl.timesteps = 0 must be >= 1"),
    (("  n_epochs: 2\n", "  n_epochs: 2\n  epochs: 3\n"), "rl.epochs: unknown key"),
    (("export:\n", "dataset:\n  out: runs/x\nexport:\n"), "dataset: an rl: pipeline trains in the plant's env"),
    (("  fmu: runs", "  attention_onnx: runs/a.onnx\n  fmu: runs"), "export.attention_onnx: only a DT pipeline"),
])
def test_rl_pipeline_refuses_bad_input(tmp_path, monkeypatch, capsys, edit, needle):
    from workflows.schema import LIBRARY

    monkeypatch.chdir(tmp_path)
    text = (LIBRARY / "train_rl_tiny.yaml").read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["run", str(bad)]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()  # refused before anything was written


def test_rl_comparison_flies_every_baseline_or_names_the_missing_fmus(tmp_path, capsys):
    from pathlib import Path

    from workflows.schema import load_workflow

    wf, _, _ = load_workflow("rl_comparison.yaml")
    assert [c.id for c in wf.controllers] == ["dt", "rl", "rl_dr", "fcs_rl", "fcs", "teacher_anchored"]
    assert wf.scenarios == ["nominal", "jammed_rudder", "broken_aileron", "saturated_elevator", "landing_gear",
                            "shifted_cg", "damaged_tail", "damaged_wing"]
    for c in wf.controllers:
        if c.kind == "fmu" and c.id != "dt":
            assert c.path == f"artifacts/{c.id}_controller.fmu" == load_workflow(f"train_{c.id}.yaml")[0].export.fmu
    root = Path(__file__).resolve().parents[2]
    missing = [c.path for c in wf.controllers if c.kind == "fmu" and not (root / c.path).is_file()]
    if missing:
        out = tmp_path / "out"
        assert main(["run", "rl_comparison.yaml", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert all(f"FMU {m!r}" in err for m in missing) and "not found" in err, err
        assert not out.exists()
