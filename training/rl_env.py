"""The RL baselines' environments: ``ftdt/FtUav-v0`` as each agent sees it. Torch-free.

    rl      the nominal airframe, no randomization (the paper's "RL", trained as an MDP)
    rl_dr   the paper's randomization table, drawn at reset and redrawn every 20 s (plant/randomization.py
            with its default, the paper's all-rows draws, as the DT's expert data; "RL+DR", a POMDP)
    fcs_rl  the same randomization; the action is not the commands but one gain scale per loop of the
            FCS of plant/fcs.py, which flies (the paper's "FCS+RL", a gain scheduler)

Every agent sees the students' observation, never the privileged vector: the 17 features of the 19
controller inputs (training.onnx_graph.controller_features, float32 as the exported graphs compute
them), normalized by a fixed mean and std and clipped to +-OBS_CLIP, then the command flown at the
previous step (zeros at the first), the LSTM and TCN students' x_t = (s_t, a_{t-1}). The previous
command makes the paper's command-rate reward term a function of what the agent sees. The clip is
SB3's VecNormalize default: a state far outside the normalization flights (an early policy's dive, a
fault) reaches the network as a large but bounded input.

The reward is the env's (the paper's, in [-1, 0] a step). A crash ends the episode, and the campaigns
score it as -1 for every step left (plant/episode.py); an agent that saw only the crash step's -1 would
learn that crashing early pays. So a crash step's reward here is the discounted sum of -1 over the
steps left, with the agent's gamma: the discounted return is exactly that of flying on at the worst
reward, and the undiscounted return an agent optimizes is the campaign's. ``info["episode_return"]``
at an episode's end is its return as the campaigns score it (the learning curve).
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from plant.env import EnvConfig, FtUavEnv
from plant.errors import TrimError
from plant.fcs import CONTROL_DT_S, GAIN_LOOPS, FcsGains, TrimSchedule, engage_on_schedule, make_fcs, scaled_gains
from plant.signals import ACTION_HIGH, ACTION_LOW, N_ACTION, N_OBS
from training.onnx_graph import controller_features, normalize

N_RL_OBS = N_OBS + N_ACTION
"""normalized features (17), then the previous command (4)"""
N_GAIN_LOOPS = len(GAIN_LOOPS)
OBS_CLIP = 10.0
"""normalized features are clipped to +- this many standard deviations (SB3 VecNormalize's clip_obs)"""
FEATURE_STD_FLOOR = 1e-3
"""smallest std a feature is normalized by (training/train_student.py's floor)"""


def env_config(agent: str, episode_steps: int) -> EnvConfig:
    """The training environment of an agent: the paper's training flights (random start inside the
    envelope, random set-point changes, gusts, sensor noise), randomized for rl_dr and fcs_rl."""
    return EnvConfig(episode_steps=episode_steps, randomize=agent != "rl")


def student_observation(inputs: np.ndarray, prev_command: np.ndarray, obs_mean: np.ndarray,
                        obs_std: np.ndarray) -> np.ndarray:
    """[21] float32: the normalized, clipped features of the 19 controller inputs, then the previous command."""
    f = np.clip(normalize(controller_features(inputs), obs_mean, obs_std), np.float32(-OBS_CLIP), np.float32(OBS_CLIP))
    return np.concatenate([f, np.asarray(prev_command, np.float32)]).astype(np.float32)


def crash_reward(gamma: float, steps_left: int) -> float:
    """The crash step's reward: -1 for it and for each of the ``steps_left`` steps after it, discounted."""
    return -(1.0 - gamma ** (steps_left + 1)) / (1.0 - gamma)


@dataclass
class DirectCommands:
    """rl, rl_dr: the action is the four normalized commands, clipped to their ranges as the plant does."""

    action_space = gym.spaces.Box(np.asarray(ACTION_LOW, np.float32), np.asarray(ACTION_HIGH, np.float32))

    def reset(self) -> None:
        pass

    def command(self, action: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(action, dtype=float), ACTION_LOW, ACTION_HIGH)


def gain_scales(action: np.ndarray, scale_max: float) -> np.ndarray:
    """A gain scheduler's action -> one gain scale per loop: scale_max ** clip(a, -1, 1), so every scale lies
    in [1 / scale_max, scale_max] whatever the policy outputs (NaN included: it reads as 1)."""
    a = np.nan_to_num(np.asarray(action, dtype=float), nan=0.0)
    return scale_max ** np.clip(a, -1.0, 1.0)


class GainScheduledFcs:
    """fcs_rl: the action is one log-scale per loop of GAIN_LOOPS; the FCS of plant/fcs.py, with its gains
    scaled by gain_scales at every step, computes the commands. It engages at the first step on the trim
    schedule, as inside its FMU (training/fcs_graph.py), since the FMU does not know the trim either."""

    def __init__(self, gains: FcsGains, schedule: TrimSchedule, scale_max: float):
        self.gains, self.schedule, self.scale_max = gains, schedule, float(scale_max)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(N_GAIN_LOOPS,), dtype=np.float32)
        self.fcs = None
        self.scales = np.ones(N_GAIN_LOOPS)

    def reset(self) -> None:
        self.fcs = None

    def command(self, action: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        inputs = np.asarray(inputs, np.float32).astype(float)  # the FMU's float32 inputs (training/fcs_graph.py)
        if self.fcs is None:
            self.fcs = engage_on_schedule(inputs, self.gains, self.schedule)
        self.scales = gain_scales(action, self.scale_max)
        self.fcs.gains = scaled_gains(self.gains, self.scales)
        return self.fcs.update(CONTROL_DT_S, inputs)


class StudentObservationEnv(gym.Env):
    """An agent's view of FtUavEnv: the student observation, the commander's action space, the reward with
    crashes scored to the episode's end (module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, config: EnvConfig, commander, obs_mean: np.ndarray, obs_std: np.ndarray, gamma: float):
        self.env = FtUavEnv(config)
        self.commander = commander
        self.obs_mean, self.obs_std = np.asarray(obs_mean, np.float32), np.asarray(obs_std, np.float32)
        self.gamma = float(gamma)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(N_RL_OBS,), dtype=np.float32)
        self.action_space = commander.action_space
        self._inputs = np.zeros(0)
        self._prev = np.zeros(N_ACTION)
        self._return = 0.0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        _, info = self.env.reset(seed=seed, options=options)
        self.commander.reset()
        self._inputs, self._prev, self._return = info["controller_inputs"], np.zeros(N_ACTION), 0.0
        return student_observation(self._inputs, self._prev, self.obs_mean, self.obs_std), _slim(info)

    def step(self, action):
        command = self.commander.command(action, self._inputs)
        _, r, terminated, truncated, info = self.env.step(command)
        steps_left = self.env.config.episode_steps - self.env.step_count
        if terminated:
            self._return += r - 1.0 * steps_left  # as plant/episode.py scores a crash
            r = crash_reward(self.gamma, steps_left)
        else:
            self._return += r
        self._inputs, self._prev = info["controller_inputs"], command
        info = _slim(info)
        if terminated or truncated:
            info["episode_return"], info["episode_steps"] = self._return, self.env.step_count
        obs = student_observation(self._inputs, self._prev, self.obs_mean, self.obs_std)
        return obs, r, terminated, truncated, info

    @property
    def last_command(self) -> np.ndarray:
        return self._prev.copy()

    def close(self) -> None:
        self.env.close()


def _slim(info: dict) -> dict:
    """What an agent's step reports: the crash reason and the time (a worker process pickles it every step)."""
    return {"crash_reason": info["crash_reason"], "time_s": info["time_s"]}


def feature_statistics(config: EnvConfig, episodes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std (floored) of the 17 features over ``episodes`` flights of the baseline FCS in ``config``'s
    environment, seeds seed, seed + 1, ...: the states a controller of this airframe class flies through,
    as the students' normalization comes from the teacher's data. Deterministic for a seed."""
    feats = []
    with FtUavEnv(config) as env:
        for i in range(episodes):
            try:
                _, info = env.reset(seed=seed + i)
            except TrimError:
                continue
            tp = env.trim_point
            fcs = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
            while True:
                feats.append(controller_features(info["controller_inputs"]))
                _, _, terminated, truncated, info = env.step(fcs.update(CONTROL_DT_S, info["controller_inputs"]))
                if terminated or truncated:
                    break
    if not feats:
        raise ValueError(f"normalization: none of {episodes} episodes from seed {seed} could be started (no trim)")
    f = np.asarray(feats, np.float64)
    return f.mean(axis=0).astype(np.float32), np.maximum(f.std(axis=0), FEATURE_STD_FLOOR).astype(np.float32)


def make_commander(agent: str, gains: FcsGains | None, schedule: TrimSchedule | None, scale_max: float):
    """The action -> commands map of an agent: the commands themselves, or the gain-scheduled FCS."""
    if agent == "fcs_rl":
        return GainScheduledFcs(gains, schedule, scale_max)
    return DirectCommands()


def make_env(agent: str, episode_steps: int, obs_mean, obs_std, gamma: float, scale_max: float,
             fcs: tuple[FcsGains, TrimSchedule] | None = None) -> StudentObservationEnv:
    """The training environment of ``agent`` (picklable arguments: a spawned worker builds its own)."""
    gains, schedule = fcs if fcs is not None else (None, None)
    return StudentObservationEnv(env_config(agent, episode_steps), make_commander(agent, gains, schedule, scale_max),
                                 obs_mean, obs_std, gamma)


__all__ = ["N_GAIN_LOOPS", "N_RL_OBS", "OBS_CLIP", "DirectCommands", "GainScheduledFcs", "StudentObservationEnv",
           "crash_reward", "env_config", "feature_statistics", "gain_scales", "make_commander", "make_env",
           "student_observation"]
