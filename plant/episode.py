"""One evaluation episode: a seeded test case, flown by a controller over the plant (the layer both
training's validation and the workflows campaigns fly).

A test case (the paper's "Testing Cases"): trimmed start at a random condition inside the
envelope, the scenario's fault switched on at ``fault_time_s``, one set-point change at
``setpoint_time_s``, gusts and sensor noise on, no domain randomization (the fault is the only
change of dynamics). The same seed gives the same case, noise and gusts for every controller.

An explicit test case (``CaseSpec``) states all of it instead: the initial condition, any schedule of
set-point and fault events (plant/schedule.py), gusts and noise on or off, and the seed of the
disturbances.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Protocol

import numpy as np

from plant.disturbances import GustConfig, SensorNoiseConfig
from plant.env import EnvConfig, FtUavEnv, SetpointChangeConfig
from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.errors import ControllerError
from plant.faults import get_scenario
from plant.observation import wrap_pi
from plant.schedule import Event
from plant.signals import CONTROLLER_INPUT_NAMES
from plant.sim import S
from plant.trim import TrimResult


class Controller(Protocol):
    name: str

    def reset(self, trim: TrimResult) -> None: ...

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray: ...

    def close(self) -> None: ...


ENVELOPE_METRICS = {
    "max_bank_deg": ("max", "largest |bank angle| (deg)"),
    "max_alpha_deg": ("max", "largest angle of attack (deg)"),
    "max_nz_g": ("max", "largest load factor nz (g)"),
    "min_nz_g": ("min", "smallest load factor nz (g)"),
    "min_h_ft": ("min", "lowest altitude (ft)"),
}
"""Per-episode extremes of the true state over the flown steps: name -> (worst-case direction over a
campaign cell's episodes, meaning). A cell's value is the worst episode's (the max of maxima, the min
of minima), as an envelope requirement bounds every case."""


@dataclass(frozen=True)
class EpisodeSpec:
    scenario: str
    seed: int
    h_ft: float
    vt_fps: float
    psi_rad: float
    setpoint_h_ft: float
    setpoint_psi_rad: float
    setpoint_vt_fps: float
    fault_time_s: float = 10.0
    setpoint_time_s: float = 20.0
    steps: int = 1000
    gusts: bool = True
    sensor_noise: bool = True


@dataclass(frozen=True)
class CaseSpec:
    """An explicit test case: trimmed start at (h_ft, vt_fps, psi_rad) in the nominal airframe (with the
    fault of an event at t = 0, if any), then its events (set-point changes, fault onsets, clears and
    ramps) in time order."""

    scenario: str
    """the case's id: its results are filed under it as a scenario's are"""
    seed: int
    """seeds the gusts and the sensor noise"""
    h_ft: float
    vt_fps: float
    psi_rad: float
    events: tuple[Event, ...] = ()
    steps: int = 1000
    gusts: bool = True
    sensor_noise: bool = True


def spec_from_seed(scenario: str, seed: int, steps: int = 1000, fault_time_s: float = 10.0,
                   setpoint_time_s: float = 20.0, gusts: bool = True, sensor_noise: bool = True) -> EpisodeSpec:
    """The seeded test case: condition and set-point change drawn from ``seed`` alone."""
    get_scenario(scenario)
    rng = np.random.default_rng([seed, 7919])
    h0 = float(rng.uniform(H_MIN_FT + 2000.0, H_MAX_FT - 2000.0))
    vt0 = float(rng.uniform(VT_MIN_FPS + 20.0, VT_MAX_FPS - 20.0))
    psi0 = float(rng.uniform(-math.pi, math.pi))
    sign = rng.choice([-1.0, 1.0], size=3)
    dh, dpsi, dvt = (sign[0] * rng.uniform(500.0, 1000.0), sign[1] * math.radians(rng.uniform(30.0, 90.0)),
                     sign[2] * rng.uniform(10.0, 30.0))
    return EpisodeSpec(
        scenario, int(seed), h0, vt0, psi0,
        float(np.clip(h0 + dh, H_MIN_FT, H_MAX_FT)), float(wrap_pi(psi0 + dpsi)),
        float(np.clip(vt0 + dvt, VT_MIN_FPS, VT_MAX_FPS)),
        fault_time_s, setpoint_time_s, steps, gusts, sensor_noise,
    )


@dataclass
class EpisodeResult:
    scenario: str
    controller: str
    seed: int
    ret: float
    crashed: bool
    crash_reason: str | None
    steps: int
    rms_h_ft: float
    rms_psi_deg: float
    rms_vt_fps: float
    trajectory: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    spec: EpisodeSpec | CaseSpec | None = None
    envelope: dict[str, float | None] = field(default_factory=dict)
    """ENVELOPE_METRICS of the flown steps (true state): the extremes a certification requirement bounds"""

    def summary(self) -> dict:
        return {
            "scenario": self.scenario,
            "controller": self.controller,
            "seed": self.seed,
            "return": self.ret,
            "crashed": self.crashed,
            "crash_reason": self.crash_reason,
            "steps": self.steps,
            "rms_h_ft": self.rms_h_ft,
            "rms_psi_deg": self.rms_psi_deg,
            "rms_vt_fps": self.rms_vt_fps,
            **{k: self.envelope.get(k) for k in ENVELOPE_METRICS},
            "spec": asdict(self.spec) if self.spec else None,
        }


def tracking_rms(traj: dict[str, np.ndarray]) -> dict[str, float]:
    """RMS tracking errors over a trajectory's rows (NaN rows skipped): rms_h_ft, rms_psi_deg, rms_vt_fps."""
    err = {"rms_h_ft": tracking_error(traj, "h"), "rms_psi_deg": tracking_error(traj, "psi"),
           "rms_vt_fps": tracking_error(traj, "vt")}
    return {k: float(np.sqrt(np.nanmean(e * e))) for k, e in err.items()}


STEP_METRICS = {
    "settling_time_h_s": ("h", "time until the altitude error stays within the band (s)"),
    "settling_time_psi_s": ("psi", "time until the heading error stays within the band (s)"),
    "settling_time_vt_s": ("vt", "time until the airspeed error stays within the band (s)"),
    "overshoot_h_ft": ("h", "largest altitude excursion past the set-point (ft)"),
    "overshoot_psi_deg": ("psi", "largest heading excursion past the set-point (deg)"),
    "overshoot_vt_fps": ("vt", "largest airspeed excursion past the set-point (ft/s)"),
}
"""Step-response metrics of a window of a flight (after a set-point change, or a fault: the time to
recover into a band): name -> (tracked axis, meaning). A campaign cell's value is the worst flight's."""


def tracking_error(traj: dict[str, np.ndarray], axis: str) -> np.ndarray:
    """Set-point minus state along a trajectory: h (ft), psi (deg, wrapped), vt (ft/s)."""
    if axis == "h":
        return traj["h_ref_ft"] - traj["h_ft"]
    if axis == "psi":
        return np.degrees(wrap_pi(traj["psi_ref_rad"] - traj["psi_rad"]))
    return traj["vt_ref_fps"] - traj["vt_fps"]


def settling_time_s(time_s: np.ndarray, error: np.ndarray, band: float) -> float | None:
    """Seconds from the first row until |error| stays within ``band`` to the last row (0 if it always
    does); None if the last row is outside (it has not settled). A NaN row counts as outside."""
    outside = ~(np.abs(error) <= band)
    if outside.size == 0 or outside[-1]:
        return None
    last = np.nonzero(outside)[0]
    return 0.0 if last.size == 0 else float(time_s[last[-1] + 1] - time_s[0])


def overshoot(error: np.ndarray) -> float | None:
    """The largest excursion past the set-point, in the units of ``error`` (set-point minus state): how
    far the state went beyond the set-point it was approaching at the first row; 0 if it never did."""
    e = error[np.isfinite(error)]
    nonzero = e[e != 0.0]
    if nonzero.size == 0:
        return None if e.size == 0 else 0.0
    return float(max(0.0, np.max(-np.sign(nonzero[0]) * e)))


def step_metric(traj: dict[str, np.ndarray], metric: str, band: float | None = None) -> float | None:
    """One STEP_METRICS value over the rows of ``traj`` (a window of a flight)."""
    err = tracking_error(traj, STEP_METRICS[metric][0])
    if metric.startswith("settling_time"):
        return settling_time_s(traj["time_s"], err, float(band))
    return overshoot(err)


def envelope(traj: dict[str, np.ndarray]) -> dict[str, float | None]:
    """ENVELOPE_METRICS of a recorded trajectory (rows of the flown steps; NaN rows are skipped)."""
    def ext(fn, x):
        x = x[np.isfinite(x)]
        return float(fn(x)) if x.size else None

    return {"max_bank_deg": ext(np.max, np.degrees(np.abs(traj["phi_rad"]))),
            "max_alpha_deg": ext(np.max, np.degrees(traj["alpha_rad"])),
            "max_nz_g": ext(np.max, traj["nz_g"]), "min_nz_g": ext(np.min, traj["nz_g"]),
            "min_h_ft": ext(np.min, traj["h_ft"])}


TRAJECTORY_COLUMNS = (
    ("time_s", None), ("h_ft", "h_ft"), ("psi_rad", "psi_rad"), ("vt_fps", "vt_fps"),
    ("alpha_rad", "alpha_rad"), ("beta_rad", "beta_rad"), ("phi_rad", "phi_rad"), ("theta_rad", "theta_rad"),
    ("p_rad_s", "p_rad_s"), ("q_rad_s", "q_rad_s"), ("r_rad_s", "r_rad_s"), ("nz_g", "nz_g"),
)
INPUT_COLUMNS = tuple(f"in.{n}" for n in CONTROLLER_INPUT_NAMES)
"""The 19 controller inputs (set-points, noisy measurements) as the controller read them: row i holds
the inputs of the step whose command is in row i, so a probe can replay the flight (report.py).
NaN in the row of a crash, which no controller step reads."""


def make_env(spec: EpisodeSpec | CaseSpec) -> FtUavEnv:
    common = {"episode_steps": spec.steps, "randomize": False, "random_setpoints": SetpointChangeConfig(enabled=False),
              "gusts": GustConfig(enabled=spec.gusts), "sensor_noise": SensorNoiseConfig(enabled=spec.sensor_noise)}
    if isinstance(spec, CaseSpec):  # one airframe: a failed trim is not worth retrying
        return FtUavEnv(EnvConfig(scenario="nominal", events=spec.events, max_trim_attempts=1,
                                  trim_in_initial_fault=True, **common))
    events = (Event(spec.setpoint_time_s, "setpoint", h_ft=spec.setpoint_h_ft, psi_rad=spec.setpoint_psi_rad,
                    vt_fps=spec.setpoint_vt_fps),)
    return FtUavEnv(EnvConfig(scenario=spec.scenario, fault_time_s=spec.fault_time_s, events=events, **common))


def run_episode(spec: EpisodeSpec | CaseSpec, controller: Controller) -> EpisodeResult:
    env = make_env(spec)
    try:
        obs, info = env.reset(seed=spec.seed, options={"h_ft": spec.h_ft, "vt_fps": spec.vt_fps,
                                                        "psi_rad": spec.psi_rad})
        n = spec.steps
        try:
            controller.reset(env.trim_point)
            lost = None
        except ControllerError as e:  # an FMU that cannot start flies no step: every step scores -1
            lost = f"controller_error: {e}"
        cols = {k: np.full(n + 1, np.nan) for k, _ in TRAJECTORY_COLUMNS}
        for k in ("h_ref_ft", "psi_ref_rad", "vt_ref_fps", "reward", "fault_active",
                  "aileron_cmd_norm", "elevator_cmd_norm", "rudder_cmd_norm", "throttle_cmd_norm",
                  *INPUT_COLUMNS):
            cols[k] = np.full(n + 1, np.nan)

        def record(i: int, info: dict, action: np.ndarray | None, r: float) -> None:
            st, sp = info["state"], info["setpoints"]
            cols["time_s"][i] = info["time_s"]
            for k, sname in TRAJECTORY_COLUMNS[1:]:
                cols[k][i] = st[S[sname]]
            cols["h_ref_ft"][i], cols["psi_ref_rad"][i], cols["vt_ref_fps"][i] = sp.h_ft, sp.psi_rad, sp.vt_fps
            cols["reward"][i] = r
            cols["fault_active"][i] = float(info["fault"] != "nominal")
            if not info["crashed"]:  # a crash's inputs are the last ones read, already in row i - 1
                for k, v in zip(INPUT_COLUMNS, info["controller_inputs"], strict=True):
                    cols[k][i] = v
            if action is not None:
                for j, name in enumerate(("aileron_cmd_norm", "elevator_cmd_norm", "rudder_cmd_norm",
                                          "throttle_cmd_norm")):
                    cols[name][i - 1] = action[j]

        record(0, info, None, 0.0)
        ret, reason, steps = 0.0, None, 0
        if lost is not None:
            ret, reason = -1.0 * n, lost
        for i in range(1, (n if lost is None else 0) + 1):
            try:
                action = controller.step(info["controller_inputs"], info)
            except ControllerError as e:
                reason = f"controller_error: {e}"
                ret += -1.0 * (n - steps)  # a lost controller scores as a crash for the rest
                break
            obs, r, terminated, truncated, info = env.step(action)
            steps = i
            ret += r
            record(i, info, action, r)
            if terminated:
                reason = info["crash_reason"]
                ret += -1.0 * (n - steps)  # crash: every remaining step scores the worst reward
                break
            if truncated:
                break
        traj = {k: v[: steps + 1] for k, v in cols.items()}
        rms = tracking_rms(traj)
        return EpisodeResult(spec.scenario, controller.name, spec.seed, float(ret), reason is not None, reason,
                             steps, rms["rms_h_ft"], rms["rms_psi_deg"], rms["rms_vt_fps"], traj, spec,
                             envelope(traj))
    finally:
        env.close()
