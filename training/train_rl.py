"""Train the paper's RL baselines with stable-baselines3 / sb3-contrib, and export them as step models.

Algorithms (TrainRLConfig.algorithm; the agent's default from training.configs.DEFAULT_ALGORITHM):
- rl: SAC (stable-baselines3), a memoryless MLP policy. The nominal airframe without randomization is
  the paper's MDP setting: the observation (with the previous command) is nearly the whole state, and
  an off-policy agent reuses every transition from its replay buffer, the most learning per simulated
  step on a CPU budget. The paper's agent is DreamerV3, a model-based learner with a recurrent state;
  no maintained PyPI implementation of it runs on torch, and what "RL" tests is training without
  randomization, which SAC does in the same setting.
- rl_dr and fcs_rl: RecurrentPPO (sb3-contrib), an LSTM policy. Under randomization the airframe is
  hidden and redrawn every 20 s, a POMDP: the policy must infer the airframe from the history, as the
  DT does in its context; the LSTM's state plays the role of DreamerV3's recurrent state. On-policy
  PPO trains the recurrent policy on whole sequences from its own rollouts (no replay of stale hidden
  states) and is robust to its hyperparameters.

The agents' environments, observation and reward: training/rl_env.py. The graphs: training/rl_graph.py.

Runs are seeded (the same configuration gives the same policy, bit for bit on one machine), show a
progress bar, and resume: ``OUT/checkpoint.json`` names the last checkpoint (SB3's model zip, with the
replay buffer for SAC), the resolved configuration, the observation normalization, the FCS an fcs_rl
agent schedules, and the learning curve so far. A rerun continues from it to ``timesteps`` and refuses
a checkpoint of another configuration. The episode in flight at a checkpoint is not saved (JSBSim's
state is not), so a resumed run restarts its environments with seeds drawn from the checkpoint's step:
resuming the same checkpoint twice gives the same policy, though not the one an uninterrupted run gives.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
from collections import deque
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
from tqdm import tqdm

from training.checkpoint import resumable
from training.configs import TrainRLConfig
from training.export_students import VERIFY_ATOL
from training.fcs_graph import fcs_from_provenance, fcs_provenance
from training.provenance import atomic_write_bytes, code_state
from training.rl_env import env_config, feature_statistics, make_commander, make_env, student_observation

CHECKPOINT = "checkpoint.json"
NORMALIZATION_SEED = 1_000_000
"""the normalization flights' seeds start here, apart from the training episodes' (seed + i)"""
VERIFY_SEED = 2_000_000
"""the export check's flights' seeds start here"""
RESUME_KEYS = {"timesteps", "checkpoint_every", "device"}
"""keys that may change between a run and its resumption: the budget, how often it saves, where it runs"""


def algorithm_class(name: str) -> type[BaseAlgorithm]:
    if name == "sac":
        return SAC
    from sb3_contrib import RecurrentPPO

    return RecurrentPPO


def _vec_env(cfg: TrainRLConfig, meta: dict):
    factory = functools.partial(make_env, cfg.agent, cfg.episode_steps, np.asarray(meta["obs_mean"]),
                                np.asarray(meta["obs_std"]), cfg.gamma, cfg.gain_scale_max, _fcs(meta))
    fns = [factory] * cfg.n_envs
    return DummyVecEnv(fns) if cfg.n_envs == 1 else SubprocVecEnv(fns, start_method="spawn")


def _fcs(meta: dict):
    return fcs_from_provenance(meta["fcs"]) if meta.get("fcs") else None


def build_model(cfg: TrainRLConfig, env) -> BaseAlgorithm:
    """A fresh SAC or RecurrentPPO for the configuration, seeded."""
    common = dict(learning_rate=cfg.learning_rate, gamma=cfg.gamma, batch_size=cfg.batch_size, seed=cfg.seed,
                  device=cfg.device, verbose=0)
    if cfg.resolved_algorithm == "sac":
        return SAC("MlpPolicy", env, buffer_size=cfg.buffer_size, learning_starts=cfg.learning_starts, tau=cfg.tau,
                   train_freq=cfg.train_freq, gradient_steps=cfg.gradient_steps,
                   policy_kwargs={"net_arch": [cfg.hidden, cfg.hidden]}, **common)
    cls = algorithm_class("recurrent_ppo")
    return cls("MlpLstmPolicy", env, n_steps=cfg.n_steps, n_epochs=cfg.n_epochs, gae_lambda=cfg.gae_lambda,
               clip_range=cfg.clip_range, ent_coef=cfg.ent_coef,
               policy_kwargs={"lstm_hidden_size": cfg.lstm_hidden, "log_std_init": cfg.log_std_init}, **common)


class _Progress(BaseCallback):
    """Progress bar, learning curve (one entry per finished training episode) and checkpoints, taken at
    the start of a rollout: after the last gradient step, at a whole number of environment steps."""

    def __init__(self, total: int, start: int, every: int, curve: list, save, progress: bool):
        super().__init__()
        self.total, self.every, self.curve, self.save = total, every, curve, save
        self.next_save = (start // every + 1) * every
        self.recent: deque = deque([c for c in curve[-20:]], maxlen=20)
        self.bar = tqdm(total=total, initial=start, desc="rl", unit="step", disable=not progress, file=sys.stderr)
        self.last = start

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "episode_return" in info:
                entry = {"timesteps": int(self.num_timesteps), "return": round(float(info["episode_return"]), 4),
                         "steps": int(info["episode_steps"]), "crashed": info["crash_reason"] is not None}
                self.curve.append(entry)
                self.recent.append(entry)
        self.bar.update(self.num_timesteps - self.last)
        self.last = self.num_timesteps
        if self.recent:
            self.bar.set_postfix(ret=f"{np.mean([e['return'] for e in self.recent]):.0f}",
                                 crash=f"{np.mean([e['crashed'] for e in self.recent]):.0%}", refresh=False)
        return True

    def _on_rollout_start(self) -> None:
        if self.num_timesteps >= self.next_save:
            self.save(self.model)
            self.next_save = (self.num_timesteps // self.every + 1) * self.every

    def _on_training_end(self) -> None:
        self.bar.close()


def _config_dict(cfg: TrainRLConfig) -> dict:
    return {**json.loads(json.dumps(asdict(cfg))), "algorithm": cfg.resolved_algorithm}


def read_checkpoint(out_dir: str | Path) -> dict | None:
    path = Path(out_dir) / CHECKPOINT
    return json.loads(path.read_text()) if path.is_file() else None


def _save(model: BaseAlgorithm, out: Path, meta: dict, curve: list, log) -> None:
    """The model (and replay buffer), then checkpoint.json naming them, each written atomically; older
    checkpoints' files are removed after."""
    n = int(model.num_timesteps)
    files = {"model": f"model-{n}.zip"}
    model.save(out / f".model-{n}.tmp.zip")
    (out / f".model-{n}.tmp.zip").replace(out / files["model"])
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        files["replay_buffer"] = f"replay-{n}.pkl"
        model.save_replay_buffer(out / f".replay-{n}.tmp.pkl")
        (out / f".replay-{n}.tmp.pkl").replace(out / files["replay_buffer"])
    meta = {**meta, "timesteps": n, **files, "learning_curve": curve, "code": code_state()}
    atomic_write_bytes(out / CHECKPOINT, json.dumps(meta, indent=1).encode())
    for old in [*out.glob("model-*.zip"), *out.glob("replay-*.pkl")]:
        if old.name not in files.values():
            old.unlink()
    log(f"checkpoint at {n} steps -> {out / files['model']}")


def train(out_dir: str | Path, cfg: TrainRLConfig, log=print, progress: bool = True) -> dict:
    """Train (or resume) the configured agent in ``out_dir``; returns a summary with the learning curve's
    tenths (mean return and crash share of the episodes in each tenth of the run)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)  # small networks: a second thread costs more than it gains, and runs an env
    config = _config_dict(cfg)
    meta = read_checkpoint(out)
    if meta is not None:
        if resumable(meta["config"], RESUME_KEYS) != resumable(config, RESUME_KEYS):
            raise ValueError(f"{out / CHECKPOINT} was made with another configuration; use another --out")
        meta["config"] = config
    else:
        mean, std = feature_statistics(env_config(cfg.agent, cfg.episode_steps), cfg.normalization_episodes,
                                       NORMALIZATION_SEED + cfg.seed)
        fcs = None
        if cfg.agent == "fcs_rl":
            from plant.fcs import nominal_gains, nominal_trim_schedule

            fcs = fcs_provenance(nominal_gains(), nominal_trim_schedule())
        meta = {"format": 1, "config": config, "obs_mean": mean.tolist(), "obs_std": std.tolist(), "fcs": fcs,
                "timesteps": 0, "learning_curve": []}
    curve = list(meta.get("learning_curve", []))
    env = _vec_env(cfg, meta)
    try:
        if meta["timesteps"] > 0:
            cls = algorithm_class(cfg.resolved_algorithm)
            model = cls.load(out / meta["model"], env=env, device=cfg.device)
            if "replay_buffer" in meta:
                model.load_replay_buffer(out / meta["replay_buffer"])
            _restart_episodes(model, cfg.seed + meta["timesteps"])
            log(f"resumed from {out / CHECKPOINT} at {meta['timesteps']} steps")
        else:
            model = build_model(cfg, env)
        start = int(model.num_timesteps)
        log(f"{cfg.agent}: {cfg.resolved_algorithm}, {sum(p.numel() for p in model.policy.parameters())} parameters, "
            f"{start} -> {cfg.timesteps} steps")
        save = functools.partial(_save, out=out, meta=_without_run(meta), curve=curve, log=log)
        if start < cfg.timesteps:
            cb = _Progress(cfg.timesteps, start, cfg.checkpoint_every, curve, save, progress)
            model.learn(total_timesteps=cfg.timesteps - start, reset_num_timesteps=False, callback=cb)
            save(model)
    finally:
        env.close()
    final = read_checkpoint(out)
    return {"checkpoint": str(out / CHECKPOINT), "agent": cfg.agent, "algorithm": cfg.resolved_algorithm,
            "timesteps": final["timesteps"], "episodes": len(final["learning_curve"]),
            "learning_curve_tenths": curve_tenths(final["learning_curve"], final["timesteps"])}


def _without_run(meta: dict) -> dict:
    return {k: v for k, v in meta.items() if k not in ("timesteps", "model", "replay_buffer", "learning_curve", "code")}


def _restart_episodes(model: BaseAlgorithm, seed: int) -> None:
    """After a load: fresh episodes (the saved ones' simulators are gone), seeded from the checkpoint's step."""
    model.set_random_seed(seed)
    model._last_obs = None
    if hasattr(model, "_last_episode_starts"):
        model._last_episode_starts = np.ones((model.n_envs,), dtype=bool)


def curve_tenths(curve: list[dict], timesteps: int) -> list[dict]:
    """The learning curve in tenths of the run: per tenth, the episodes that ended in it, their mean return
    (as the campaigns score it) and their crash share."""
    out = []
    for i in range(10):
        lo, hi = timesteps * i / 10, timesteps * (i + 1) / 10
        part = [e for e in curve if lo < e["timesteps"] <= hi]
        out.append({"to_timesteps": int(hi), "episodes": len(part),
                    "return_mean": round(float(np.mean([e["return"] for e in part])), 2) if part else None,
                    "crash_rate": round(float(np.mean([e["crashed"] for e in part])), 3) if part else None})
    return out


def load_policy(out_dir: str | Path) -> tuple[BaseAlgorithm, dict]:
    """The checkpoint's model (CPU, no environment) and checkpoint.json."""
    meta = read_checkpoint(out_dir)
    if meta is None or not meta.get("model"):
        raise ValueError(f"{Path(out_dir) / CHECKPOINT}: no trained checkpoint there")
    cls = algorithm_class(meta["config"]["algorithm"])
    return cls.load(Path(out_dir) / meta["model"], device="cpu"), meta


def policy_weights(model: BaseAlgorithm, algorithm: str) -> dict[str, np.ndarray]:
    """The arrays the graph builders take: SAC's actor, RecurrentPPO's whole policy."""
    module = model.policy.actor if algorithm == "sac" else model.policy
    return {k: v.detach().cpu().numpy() for k, v in module.state_dict().items()}


class TorchPolicy:
    """The torch policy as it flies: SB3's deterministic predict on the agent's observation, its LSTM state and
    the previous command carried, and for fcs_rl the numpy FCS it schedules. One step per 0.1 s."""

    def __init__(self, model: BaseAlgorithm, meta: dict):
        cfg = meta["config"]
        self.model, self.recurrent = model, cfg["algorithm"] == "recurrent_ppo"
        self.mean, self.std = np.asarray(meta["obs_mean"], np.float32), np.asarray(meta["obs_std"], np.float32)
        gains, schedule = _fcs(meta) or (None, None)
        self.commander = make_commander(cfg["agent"], gains, schedule, cfg["gain_scale_max"])
        self.reset()

    def reset(self) -> None:
        self.commander.reset()
        self.prev, self.lstm, self.first = np.zeros(4), None, True

    def step(self, inputs: np.ndarray) -> np.ndarray:
        obs = student_observation(inputs, self.prev, self.mean, self.std)
        if self.recurrent:
            action, self.lstm = self.model.predict(obs, state=self.lstm, episode_start=np.array([self.first]),
                                                   deterministic=True)
        else:
            action, _ = self.model.predict(obs, deterministic=True)
        self.first = False
        self.prev = self.commander.command(action, inputs)
        return self.prev


def flight_error(model: BaseAlgorithm, meta: dict, onnx_path: str | Path, steps: int = 1000, seed: int = VERIFY_SEED
                 ) -> tuple[float, int]:
    """(largest |ONNX command - torch command|, flights) over ``steps`` control steps of the agent's training
    environment flown by the ONNX step model, each flight from a new seed after a crash; both see the same
    (float32) controller inputs and the same previous command (the ONNX model's, which it keeps in its state),
    and each carries its own recurrent and FCS state. Were the torch policy fed its own previous command, a
    float rounding of 1e-7 would come back through that input every step: a trained SAC policy's commands
    drift 1e-3 apart within 1,000 steps that way, each step's export being exact to 1e-6."""
    import onnxruntime as ort

    from plant.env import FtUavEnv

    cfg = meta["config"]
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
    n_state = int(session.get_inputs()[1].shape[-1])
    torch_policy = TorchPolicy(model, meta)
    err, done, flights = 0.0, 0, 0
    with FtUavEnv(env_config(cfg["agent"], cfg["episode_steps"])) as env:
        while done < steps:
            _, info = env.reset(seed=seed + flights)
            flights += 1
            torch_policy.reset()
            state = np.zeros((1, n_state), np.float32)
            while done < steps:
                inputs = info["controller_inputs"].astype(np.float32)
                action, state = session.run(None, {"obs": inputs[None], "state": state})
                err = max(err, float(np.max(np.abs(action[0] - torch_policy.step(inputs)))))
                torch_policy.prev = action[0].astype(np.float64)
                done += 1
                _, _, terminated, truncated, info = env.step(action[0].astype(float))
                if terminated or truncated:
                    break
    return err, flights


def export(out_dir: str | Path, onnx_path: str | Path, controller_id: str | None = None,
           verify_steps: int = 1000) -> dict:
    """Export the checkpoint's deterministic policy as the ONNX step model at ``onnx_path``, checked against the
    torch policy over ``verify_steps`` steps of flight (commands within VERIFY_ATOL); returns the provenance."""
    import onnx

    from training.rl_graph import rl_step_onnx

    model, meta = load_policy(out_dir)
    cfg = meta["config"]
    cid = controller_id or cfg["agent"]
    prov = {"controller_id": cid, "agent": cfg["agent"], "algorithm": cfg["algorithm"],
            "training_timesteps": meta["timesteps"], "config": cfg, "code_commit": meta["code"]["commit"],
            "parameters": int(sum(p.numel() for p in model.policy.parameters())),
            "training_episodes": len(meta["learning_curve"])}
    graph = rl_step_onnx(policy_weights(model, cfg["algorithm"]), algorithm=cfg["algorithm"], agent=cfg["agent"],
                         obs_mean=np.asarray(meta["obs_mean"]), obs_std=np.asarray(meta["obs_std"]), provenance=prov,
                         controller_id=cid, fcs=_fcs(meta), gain_scale_max=cfg["gain_scale_max"])
    path = Path(onnx_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    onnx.save(graph, tmp)
    if verify_steps:
        err, flights = flight_error(model, meta, tmp, verify_steps)
        if not err <= VERIFY_ATOL:
            tmp.unlink()
            raise RuntimeError(f"exported ONNX differs from the torch policy by {err:.3g} over {verify_steps} steps "
                               f"({flights} flights); exporter bug")
        prov["verified"] = {"steps": verify_steps, "flights": flights, "max_command_error": err}
    tmp.replace(path)
    return prov


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="train an RL baseline (rl, rl_dr, fcs_rl) with stable-baselines3")
    ap.add_argument("--agent", required=True, choices=("rl", "rl_dr", "fcs_rl"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--timesteps", type=int, default=TrainRLConfig.timesteps)
    ap.add_argument("--seed", type=int, default=TrainRLConfig.seed)
    ap.add_argument("--n-envs", type=int, default=TrainRLConfig.n_envs)
    ap.add_argument("--export", help="write the ONNX step model here after training")
    a = ap.parse_args(argv)
    cfg = TrainRLConfig(agent=a.agent, timesteps=a.timesteps, seed=a.seed, n_envs=a.n_envs)
    res = train(a.out, cfg)
    if a.export:
        res["export"] = export(a.out, a.export)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["TorchPolicy", "build_model", "curve_tenths", "export", "flight_error", "load_policy", "policy_weights",
           "read_checkpoint", "train"]
