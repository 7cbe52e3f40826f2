"""The JSBSim plant: one simulator instance of the FT-UAV with faults, wind and controls.

Every call into JSBSim goes through ``Simulator._set`` / ``Simulator._call``, which refuse
non-finite values and turn JSBSim failures into ``SimulationError`` naming the call. A
simulator is a context manager; ``initialize`` builds a fresh FGFDMExec (about 3 ms), which also
starts the actuators at the commanded position (JSBSim passes the command through on the first
frame), so a trimmed start has no actuator transient.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jsbsim
import numpy as np

from plant import parameters, signals
from plant import properties as P
from plant.aircraft_data import AIRCRAFT_NAME, AIRCRAFT_ROOT
from plant.errors import InvalidValueError, SimulationError

jsbsim.FGJSBBase().debug_lvl = 0  # no banner on stdout: `--json` commands print one object only

JSBSIM_DT_S = 1.0 / 120.0
SUBSTEPS = 12  # 10 Hz control over 120 Hz JSBSim

STATE_PROPS: tuple[tuple[str, str], ...] = (
    ("h_ft", P.H_SL_FT),
    ("vt_fps", P.VT_FPS),
    ("alpha_rad", P.ALPHA_RAD),
    ("beta_rad", P.BETA_RAD),
    ("phi_rad", P.PHI_RAD),
    ("theta_rad", P.THETA_RAD),
    ("psi_rad", P.PSI_RAD),
    ("p_rad_s", P.P_RAD_S),
    ("q_rad_s", P.Q_RAD_S),
    ("r_rad_s", P.R_RAD_S),
    ("u_fps", P.U_FPS),
    ("v_fps", P.V_FPS),
    ("w_fps", P.W_FPS),
    ("nx_g", P.NX_G),
    ("ny_g", P.NY_G),
    ("nz_g", P.NZ_G),
    ("hdot_fps", P.HDOT_FPS),
)
STATE_NAMES: tuple[str, ...] = tuple(n for n, _ in STATE_PROPS)
S = {n: i for i, n in enumerate(STATE_NAMES)}  # state index by name


@dataclass(frozen=True)
class InitialState:
    """Body-axis initial condition (what casadi trim returns)."""

    h_ft: float
    u_fps: float
    v_fps: float = 0.0
    w_fps: float = 0.0
    p_rad_s: float = 0.0
    q_rad_s: float = 0.0
    r_rad_s: float = 0.0
    phi_rad: float = 0.0
    theta_rad: float = 0.0
    psi_rad: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Controls:
    """Normalized surface commands in [-1, 1] and throttle in [0, 1]."""

    aileron: float = 0.0
    elevator: float = 0.0
    rudder: float = 0.0
    throttle: float = 0.5

    def as_array(self) -> np.ndarray:
        return np.array([self.aileron, self.elevator, self.rudder, self.throttle])

    @staticmethod
    def from_array(a: np.ndarray) -> Controls:
        return Controls(float(a[0]), float(a[1]), float(a[2]), float(a[3]))

    def as_dict(self) -> dict[str, float]:
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


_IC_PROPS = {
    "h_ft": P.IC_H_SL_FT,
    "u_fps": P.IC_U_FPS,
    "v_fps": P.IC_V_FPS,
    "w_fps": P.IC_W_FPS,
    "p_rad_s": P.IC_P_RAD_S,
    "q_rad_s": P.IC_Q_RAD_S,
    "r_rad_s": P.IC_R_RAD_S,
    "phi_rad": P.IC_PHI_RAD,
    "theta_rad": P.IC_THETA_RAD,
    "psi_rad": P.IC_PSI_RAD,
}
_CMD_PROPS = (
    P.surface_cmd_norm("aileron"),
    P.surface_cmd_norm("elevator"),
    P.surface_cmd_norm("rudder"),
    P.THROTTLE_CMD_NORM,
)
ACTION_LOW = np.array(signals.ACTION_LOW)
ACTION_HIGH = np.array(signals.ACTION_HIGH)


class Simulator:
    """A JSBSim FT-UAV. ``initialize`` before stepping; ``advance`` runs one control period."""

    def __init__(self, substeps: int = SUBSTEPS, dt_s: float = JSBSIM_DT_S):
        self.substeps = int(substeps)
        self.dt_s = float(dt_s)
        self._fdm: jsbsim.FGFDMExec | None = None
        self._nodes: list = []
        self._cmd_nodes: list = []
        self._wind_nodes: list = []
        self.params: dict[str, float] = dict(parameters.DEFAULTS)

    # -- lifecycle -------------------------------------------------------------------------
    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._fdm = None
        self._nodes = []
        self._cmd_nodes = []
        self._wind_nodes = []

    @property
    def fdm(self) -> jsbsim.FGFDMExec:
        if self._fdm is None:
            raise SimulationError("the simulator is not initialized: call initialize() first")
        return self._fdm

    def _new_fdm(self) -> jsbsim.FGFDMExec:
        try:
            fdm = jsbsim.FGFDMExec(str(AIRCRAFT_ROOT), None)
            fdm.set_debug_level(0)
            if not fdm.load_model(AIRCRAFT_NAME):
                raise SimulationError(f"FGFDMExec.load_model({AIRCRAFT_NAME!r}) returned false")
            fdm.set_dt(self.dt_s)
        except jsbsim.BaseError as e:  # pragma: no cover - aircraft file is generated and tested
            raise SimulationError(f"FGFDMExec.load_model({AIRCRAFT_NAME!r}) failed: {e}") from e
        return fdm

    def initialize(
        self,
        state: InitialState,
        controls: Controls,
        params: Mapping[str, float] | None = None,
        wind_ned_fps: np.ndarray | None = None,
    ) -> None:
        """Fresh JSBSim at ``state`` with the actuators at ``controls``."""
        ic = state.as_dict()
        for k, v in ic.items():
            if not math.isfinite(v):
                raise InvalidValueError(f"initial condition {k} = {v!r} is not finite")
        self._fdm = self._new_fdm()
        pm = self._fdm.get_property_manager()
        self._nodes = [pm.get_node(p, False) for _, p in STATE_PROPS]
        self._cmd_nodes = [pm.get_node(p, False) for p in _CMD_PROPS]
        self._wind_nodes = [pm.get_node(p, False) for p in (P.WIND_NORTH_FPS, P.WIND_EAST_FPS, P.WIND_DOWN_FPS)]
        self.set_parameters(params or {})
        self._set(P.IC_TERRAIN_FT, 0.0)
        for k, v in ic.items():
            self._set(_IC_PROPS[k], v)
        self._set(P.IC_LAT_DEG, 0.0)
        self._set(P.IC_LON_DEG, 0.0)
        self.set_controls(controls.as_array())
        self._call("run_ic")
        if wind_ned_fps is not None:  # run_ic resets the wind, so it goes in afterwards
            self.set_wind(wind_ned_fps)

    # -- the choke point --------------------------------------------------------------------
    def _set(self, prop: str, value: float) -> None:
        v = float(value)
        if not math.isfinite(v):
            raise InvalidValueError(f"refusing to write non-finite {v!r} into JSBSim property {prop!r}")
        self.fdm[prop] = v

    def _call(self, name: str) -> None:
        try:
            ok = getattr(self.fdm, name)()
        except jsbsim.BaseError as e:
            raise SimulationError(f"FGFDMExec.{name}() raised: {e}") from e
        if ok is False:
            raise SimulationError(f"FGFDMExec.{name}() returned false")

    def get(self, prop: str) -> float:
        return float(self.fdm[prop])

    # -- inputs -----------------------------------------------------------------------------
    def set_parameters(self, params: Mapping[str, float]) -> None:
        """Validate and write a physical-parameter set (defaults for anything not given)."""
        full = parameters.validate(params)
        for prop, value in parameters.property_writes(full).items():
            self._set(prop, value)
        self.params = full

    def set_controls(self, action: np.ndarray) -> None:
        """Write the four normalized commands, clipped to their ranges. NaN is refused."""
        a = np.asarray(action, dtype=float)
        if a.shape != (4,):
            raise InvalidValueError(f"action must have shape (4,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise InvalidValueError(f"refusing non-finite action {a.tolist()} (aileron, elevator, rudder, throttle)")
        a = np.clip(a, ACTION_LOW, ACTION_HIGH)
        for node, v in zip(self._cmd_nodes, a, strict=True):
            node.set_double_value(float(v))

    def set_wind(self, wind_ned_fps: np.ndarray) -> None:
        w = np.asarray(wind_ned_fps, dtype=float)
        if w.shape != (3,) or not np.all(np.isfinite(w)):
            raise InvalidValueError(f"wind must be 3 finite NED components in ft/s, got {w.tolist()}")
        for node, v in zip(self._wind_nodes, w, strict=True):
            node.set_double_value(float(v))

    # -- stepping ---------------------------------------------------------------------------
    def advance(self) -> None:
        """One control period: ``substeps`` JSBSim frames."""
        fdm = self.fdm
        try:
            for _ in range(self.substeps):
                if not fdm.run():
                    raise SimulationError("FGFDMExec.run() returned false")
        except jsbsim.BaseError as e:
            raise SimulationError(f"FGFDMExec.run() raised: {e}") from e

    def read_state(self) -> np.ndarray:
        """The state vector, STATE_NAMES order."""
        return np.fromiter((n.get_double_value() for n in self._nodes), dtype=float, count=len(self._nodes))

    @property
    def time_s(self) -> float:
        return float(self.fdm.get_sim_time())
