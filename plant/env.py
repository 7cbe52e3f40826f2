"""Gymnasium environment over the FT-UAV plant (registered as ``ftdt/FtUav-v0``).

One step is 0.1 s of flight (12 JSBSim frames at 120 Hz). An episode starts from a casadi trim of
a random (or given) flight condition in the episode's randomized airframe, then runs a fault
schedule (faults and set-point changes), domain-randomization redraws, gusts and sensor noise.
``terminated`` means a crash (reason in ``info["crash_reason"]``); ``truncated`` means the
episode reached its length. A NaN or infinite action ends the episode with reason
``non_finite_action`` and is never written into JSBSim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np

from plant import parameters
from plant.disturbances import GustConfig, GustModel, SensorNoiseConfig, apply_sensor_noise
from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS, check_flight_condition
from plant.errors import InvalidValueError, TrimError
from plant.faults import get_scenario
from plant.observation import CrashLimits, controller_inputs, crash_reason, features, measured, wrap_pi
from plant.randomization import PAPER_MIX, AirframeMix, DomainRandomizer
from plant.reward import RewardConfig, reward_terms
from plant.schedule import Event, FaultSchedule, Setpoints
from plant.sensor_faults import SensorFaultBlock
from plant.signals import CONTROL_PERIOD_S, N_ACTION, N_CONTROLLER_INPUTS, N_OBS
from plant.sim import ACTION_HIGH, ACTION_LOW, S, Simulator
from plant.trim import TrimResult, trim


@dataclass(frozen=True)
class SetpointChangeConfig:
    """Random set-point changes during training episodes (evaluation uses explicit events)."""

    enabled: bool = True
    interval_s: tuple[float, float] = (15.0, 35.0)
    """time between changes, uniform"""
    dh_ft: float = 1000.0
    dpsi_rad: float = math.radians(90.0)
    dvt_fps: float = 30.0
    """each change draws uniformly within +- these, clipped to the envelope"""


@dataclass(frozen=True)
class EnvConfig:
    episode_steps: int = 1000
    """episode length in 0.1 s steps (paper: 1,000)"""
    randomize: bool = True
    """draw the paper's domain randomization at reset and redraw it within the episode"""
    resample_period_s: float = 20.0
    airframes: AirframeMix = PAPER_MIX
    """joint distribution of the randomized airframes (default: the paper's, every row at once)"""
    scenario: str = "nominal"
    """fault scenario switched on at ``fault_time_s`` (with ``fault_severity``)"""
    fault_time_s: float = 10.0
    fault_severity: float = 1.0
    events: tuple[Event, ...] = ()
    """further scheduled events (set-point changes, faults)"""
    random_setpoints: SetpointChangeConfig = field(default_factory=SetpointChangeConfig)
    h_range_ft: tuple[float, float] = (H_MIN_FT + 1000.0, H_MAX_FT - 1000.0)
    vt_range_fps: tuple[float, float] = (VT_MIN_FPS + 10.0, VT_MAX_FPS - 10.0)
    """initial-condition sampling ranges (inside the envelope, with room for set-point changes)"""
    gusts: GustConfig = field(default_factory=GustConfig)
    sensor_noise: SensorNoiseConfig = field(default_factory=SensorNoiseConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    crash: CrashLimits = field(default_factory=CrashLimits)
    max_trim_attempts: int = 20
    """redraws of the randomized airframe when it has no trim at the drawn condition"""
    trim_in_initial_fault: bool = False
    """trim in the airframe with the fault an event switches on at t = 0 (an explicit case that starts
    faulted: no trim there is reported, not flown); otherwise the trim is always of the airframe alone"""

    def __post_init__(self) -> None:
        get_scenario(self.scenario)
        if self.episode_steps < 1:
            raise InvalidValueError(f"episode_steps = {self.episode_steps} must be >= 1")


class FtUavEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, config: EnvConfig | None = None, **overrides: Any):
        self.config = replace(config or EnvConfig(), **overrides)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(N_OBS,), dtype=np.float64)
        self.action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, shape=(N_ACTION,), dtype=np.float64)
        self.sim = Simulator()
        self.dr = DomainRandomizer(self.config.resample_period_s, enabled=self.config.randomize,
                                   mix=self.config.airframes)
        self.gusts = GustModel(self.config.gusts)
        self.schedule = FaultSchedule((), CONTROL_PERIOD_S)
        self.step_count = 0
        self.trim_point: TrimResult | None = None
        self._params: dict[str, float] = dict(parameters.DEFAULTS)
        self._airframe: dict[str, float] = {}
        self._fault: dict[str, float] = {}
        self._fault_name = "nominal"
        self._sensor_faults = SensorFaultBlock()
        self._sensor_key: tuple[str, float] = ("nominal", 0.0)
        self._seed = 0
        self._setpoints = Setpoints(0.0, 0.0, 0.0)
        self._prev_action = np.zeros(N_ACTION)
        self._state = np.zeros(len(S))
        self._inputs = np.zeros(N_CONTROLLER_INPUTS)

    # ------------------------------------------------------------------------------ reset
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """options: ``h_ft``, ``vt_fps``, ``psi_rad`` (initial condition), ``scenario``,
        ``fault_time_s``, ``events`` (replace the configured ones)."""
        super().reset(seed=seed)
        opts = dict(options or {})
        cfg = self.config
        rng = self.np_random
        h0 = float(opts.pop("h_ft", rng.uniform(*cfg.h_range_ft)))
        vt0 = float(opts.pop("vt_fps", rng.uniform(*cfg.vt_range_fps)))
        psi0 = float(opts.pop("psi_rad", rng.uniform(-math.pi, math.pi)))
        scenario = opts.pop("scenario", cfg.scenario)
        fault_time = float(opts.pop("fault_time_s", cfg.fault_time_s))
        events = tuple(opts.pop("events", cfg.events))
        if opts:
            raise InvalidValueError(f"unknown reset option(s): {', '.join(sorted(opts))}")
        check_flight_condition(h0, vt0)
        get_scenario(scenario)

        # a randomized airframe that trims at the drawn condition
        at_start = FaultSchedule(events, CONTROL_PERIOD_S).reset(Setpoints(h0, psi0, vt0)) \
            if cfg.trim_in_initial_fault else None
        initial_fault = at_start.fault_overrides if at_start is not None else {}
        last_err: TrimError | None = None
        for _ in range(cfg.max_trim_attempts):
            self._airframe = self.dr.reset(rng)
            try:
                trimmed_as = parameters.compose(self._airframe, initial_fault) if initial_fault else self._airframe
                self.trim_point = trim(h0, vt0, "nominal", trimmed_as, psi_rad=psi0)
                break
            except TrimError as e:
                last_err = e
        else:
            if not cfg.randomize:  # one airframe, drawn again the same: its own trim error says it all
                if initial_fault:
                    raise TrimError(f"with fault {at_start.fault_name!r} in force from t = 0: {last_err}")
                raise last_err
            raise TrimError(f"no trimmable randomized airframe in {cfg.max_trim_attempts} draws: {last_err}")

        all_events = list(events)
        if scenario != "nominal":
            all_events.append(Event(fault_time, "fault_on", scenario=scenario, severity=cfg.fault_severity))
        if cfg.random_setpoints.enabled and not events:
            all_events += random_setpoint_events(rng, cfg.random_setpoints, Setpoints(h0, psi0, vt0),
                                                 cfg.episode_steps * CONTROL_PERIOD_S)
        self.schedule = FaultSchedule(all_events, CONTROL_PERIOD_S)
        self._seed = 0 if seed is None else int(seed)
        self._sensor_key = ("nominal", 0.0)
        self._sensor_faults.switch((), 0.0, self._seed)
        self.step_count = 0
        self._apply_schedule(self.schedule.reset(Setpoints(h0, psi0, vt0)))

        tp = self.trim_point
        wind = self.gusts.reset(rng)
        self.sim.initialize(tp.state, tp.controls, self._params, wind)
        self.step_count = 0
        self._prev_action = tp.controls.as_array()
        self._state = self.sim.read_state()
        obs = self._observe()
        return obs, self._info(None, None)

    # ------------------------------------------------------------------------------- step
    def step(self, action):
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != (N_ACTION,):
            raise InvalidValueError(f"action must have {N_ACTION} elements, got shape {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            info = self._info(None, "non_finite_action")
            return self._observe_last(), -1.0, True, False, info
        a = np.clip(a, ACTION_LOW, ACTION_HIGH)
        delta = a - self._prev_action
        self.sim.set_controls(a)
        self.sim.advance()
        self.step_count += 1
        t = self.step_count * CONTROL_PERIOD_S

        self.sim.set_wind(self.gusts.step(CONTROL_PERIOD_S))
        out = self.schedule.update(self.step_count)
        redraw = self.dr.update(t)
        if redraw is not None:
            self._airframe = redraw
        if out.changed or redraw is not None:
            self._apply_schedule(out)
            self.sim.set_parameters(self._params)

        self._state = self.sim.read_state()
        reason = crash_reason(self._state, self.config.crash)
        s = self._state
        sp = self._setpoints
        terms = reward_terms(
            sp.h_ft - s[S["h_ft"]], float(wrap_pi(sp.psi_rad - s[S["psi_rad"]])), sp.vt_fps - s[S["vt_fps"]],
            s[S["p_rad_s"]], s[S["q_rad_s"]], s[S["r_rad_s"]], s[S["phi_rad"]], delta, self.config.reward,
        ) if reason is None else None
        r = terms.total if terms is not None else -1.0
        self._prev_action = a
        obs = self._observe() if reason is None else self._observe_last()
        terminated = reason is not None
        truncated = (not terminated) and self.step_count >= self.config.episode_steps
        return obs, float(r), terminated, truncated, self._info(terms, reason)

    # ----------------------------------------------------------------------------- helpers
    def _apply_schedule(self, out) -> None:
        self._setpoints = out.setpoints
        self._fault = out.fault_overrides
        self._fault_name = out.fault_name
        key = (out.fault_name, out.fault_severity)
        if key != self._sensor_key:
            sensors = get_scenario(out.fault_name).sensors_at_severity(out.fault_severity)
            if out.fault_name != self._sensor_key[0] or not self._sensor_key[1] or not out.fault_severity:
                # the fault scenario changed (or engaged from severity 0): its sensor faults start now
                self._sensor_faults.switch(sensors, self.step_count * CONTROL_PERIOD_S, self._seed)
            else:  # the same fault at another severity (a ramp): onset, held values and noise go on
                self._sensor_faults.rescale(sensors)
            self._sensor_key = key
        self._params = parameters.validate(parameters.compose(self._airframe, self._fault))

    def _observe(self) -> np.ndarray:
        m = measured(self._state)
        sp = self._setpoints
        if self.config.sensor_noise.enabled:
            tracked = ((0, sp.h_ft), (1, sp.psi_rad), (2, sp.vt_fps))  # h, psi, vt lead MEASURED_NAMES
            m = apply_sensor_noise(m, self.config.sensor_noise.rel_std, self.np_random, tracked)
        m = self._sensor_faults.apply(m, self.step_count * CONTROL_PERIOD_S)  # after the noise; truth untouched
        self._inputs = controller_inputs((sp.h_ft, sp.psi_rad, sp.vt_fps), m)
        return features(self._inputs)

    def _observe_last(self) -> np.ndarray:
        obs = features(self._inputs)
        return np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)

    def _info(self, terms, reason: str | None) -> dict[str, Any]:
        sp = self._setpoints
        return {
            "time_s": self.step_count * CONTROL_PERIOD_S,
            "crash_reason": reason,
            "crashed": reason is not None,
            "reward_terms": terms,
            "setpoints": sp,
            "fault": self._fault_name,
            "controller_inputs": self._inputs.copy(),
            "state": self._state.copy(),
            "privileged": np.array([self._params[n] for n in parameters.PARAMETER_NAMES]),
            "action_prev": self._prev_action.copy(),
        }

    @property
    def params(self) -> dict[str, float]:
        """The current physical parameters (what the privileged teacher sees)."""
        return dict(self._params)

    @property
    def setpoints(self) -> Setpoints:
        return self._setpoints

    def close(self) -> None:
        self.sim.close()


def random_setpoint_events(rng: np.random.Generator, cfg: SetpointChangeConfig, start: Setpoints,
                           duration_s: float) -> list[Event]:
    """Absolute set-point events at random intervals, each a uniform change within the
    configured amplitudes, clipped to the envelope."""
    events: list[Event] = []
    sp = start
    t = rng.uniform(*cfg.interval_s)
    while t < duration_s:
        sp = Setpoints(
            float(np.clip(sp.h_ft + rng.uniform(-cfg.dh_ft, cfg.dh_ft), H_MIN_FT, H_MAX_FT)),
            float(wrap_pi(sp.psi_rad + rng.uniform(-cfg.dpsi_rad, cfg.dpsi_rad))),
            float(np.clip(sp.vt_fps + rng.uniform(-cfg.dvt_fps, cfg.dvt_fps), VT_MIN_FPS, VT_MAX_FPS)),
        )
        events.append(Event(round(float(t), 1), "setpoint", h_ft=sp.h_ft, psi_rad=sp.psi_rad, vt_fps=sp.vt_fps))
        t += rng.uniform(*cfg.interval_s)
    return events
