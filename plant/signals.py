"""Names, units and order of every signal that crosses a package boundary.

The plant's Gymnasium observation, the controller FMU's inputs and outputs and the dataset
columns are all defined here, once. Other packages import these tuples; none re-types a name.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Signal:
    """One named scalar signal."""

    name: str
    unit: str
    description: str


# Observation of the paper ("Privileged Agent Training"): tracking errors, altitude, aerodynamic
# and attitude angles, body rates, body velocities and load factors. Errors are reference minus
# measured; the heading error is wrapped to [-pi, pi).
OBSERVATION: tuple[Signal, ...] = (
    Signal("e_h_ft", "ft", "altitude error h_ref - h"),
    Signal("e_psi_rad", "rad", "heading error psi_ref - psi, wrapped to [-pi, pi)"),
    Signal("e_vt_fps", "ft/s", "true airspeed error vt_ref - vt"),
    Signal("h_ft", "ft", "altitude above mean sea level"),
    Signal("alpha_rad", "rad", "angle of attack"),
    Signal("beta_rad", "rad", "sideslip angle"),
    Signal("phi_rad", "rad", "roll angle"),
    Signal("theta_rad", "rad", "pitch angle"),
    Signal("p_rad_s", "rad/s", "body roll rate"),
    Signal("q_rad_s", "rad/s", "body pitch rate"),
    Signal("r_rad_s", "rad/s", "body yaw rate"),
    Signal("u_fps", "ft/s", "body x velocity"),
    Signal("v_fps", "ft/s", "body y velocity"),
    Signal("w_fps", "ft/s", "body z velocity"),
    Signal("nx_g", "g", "body x load factor"),
    Signal("ny_g", "g", "body y load factor"),
    Signal("nz_g", "g", "load factor normal to the body x axis, +1 in level flight (JSBSim accelerations/Nz)"),
)

# What a controller FMU receives: the three set-points and the measured signals, raw (no
# errors computed, no normalization). The controller graph derives OBSERVATION from these, so an
# importer only wires set-points and sensors.
CONTROLLER_INPUTS: tuple[Signal, ...] = (
    Signal("h_ref_ft", "ft", "altitude set-point"),
    Signal("psi_ref_rad", "rad", "heading set-point"),
    Signal("vt_ref_fps", "ft/s", "true airspeed set-point"),
    Signal("h_ft", "ft", "measured altitude above mean sea level"),
    Signal("psi_rad", "rad", "measured heading"),
    Signal("vt_fps", "ft/s", "measured true airspeed"),
    Signal("alpha_rad", "rad", "measured angle of attack"),
    Signal("beta_rad", "rad", "measured sideslip angle"),
    Signal("phi_rad", "rad", "measured roll angle"),
    Signal("theta_rad", "rad", "measured pitch angle"),
    Signal("p_rad_s", "rad/s", "measured body roll rate"),
    Signal("q_rad_s", "rad/s", "measured body pitch rate"),
    Signal("r_rad_s", "rad/s", "measured body yaw rate"),
    Signal("u_fps", "ft/s", "measured body x velocity"),
    Signal("v_fps", "ft/s", "measured body y velocity"),
    Signal("w_fps", "ft/s", "measured body z velocity"),
    Signal("nx_g", "g", "measured body x load factor"),
    Signal("ny_g", "g", "measured body y load factor"),
    Signal("nz_g", "g", "measured body z load factor"),
)

# Normalized commands, the action of the env and the outputs of every controller FMU.
ACTION: tuple[Signal, ...] = (
    Signal("aileron_cmd_norm", "1", "aileron command in [-1, 1], positive rolls right"),
    Signal("elevator_cmd_norm", "1", "elevator command in [-1, 1], positive trailing edge down"),
    Signal("rudder_cmd_norm", "1", "rudder command in [-1, 1], positive trailing edge left (nose left)"),
    Signal("throttle_cmd_norm", "1", "throttle command in [0, 1]"),
)

OBSERVATION_NAMES: tuple[str, ...] = tuple(s.name for s in OBSERVATION)
CONTROLLER_INPUT_NAMES: tuple[str, ...] = tuple(s.name for s in CONTROLLER_INPUTS)
ACTION_NAMES: tuple[str, ...] = tuple(s.name for s in ACTION)

N_OBS = len(OBSERVATION)
N_CONTROLLER_INPUTS = len(CONTROLLER_INPUTS)
N_ACTION = len(ACTION)

ACTION_LOW: tuple[float, ...] = (-1.0, -1.0, -1.0, 0.0)
ACTION_HIGH: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
"""Range of each command of ACTION: what flies is the command clipped to it."""

LYAPUNOV_STATE_NAMES: tuple[str, ...] = ("e_h_ft", "e_psi_rad", "e_vt_fps", "phi_rad", "p_rad_s", "q_rad_s", "r_rad_s")
"""The true (noise-free) state of the neural Lyapunov function V(s): tracking errors (set-point
minus state, heading wrapped) and the roll attitude and body rates (plant.observation.lyapunov_state)."""

CONTROL_PERIOD_S = 0.1
"""Controller sample period: 10 Hz, as in the paper."""
