"""The RL baselines' policies as ONNX step models (the contract of DESIGN.md), built from their weights.

Torch-free, like training/export_students.py: the graphs are written node by node from numpy arrays
named as in the stable-baselines3 state_dicts, so the weights' names are the only coupling to the
library. Each graph computes what SB3's ``predict(obs, deterministic=True)`` returns:

    x_t = (normalized features of obs clipped to +-10 (17), a_{t-1} (4))   the agent's observation
    sac            a = low + (tanh(mu(ReLU MLP(x_t))) + 1) / 2 (high - low)    the squashed Gaussian's mean
    recurrent_ppo  a = clip(action_net(tanh MLP(LSTM(x_t))), low, high)        the Gaussian's mean, clipped
    rl, rl_dr      command = a
    fcs_rl         scales = k ** clip(a, -1, 1) per loop (k = gain_scale_max, NaN read as 0): every
                   scale lies in [1 / k, k] whatever the network outputs; command = the FCS of
                   training/fcs_graph.py with its gains scaled, in the same graph (one FMU, see there)

state layout (float32): [a_{t-1} = the last command (4), FCS state (fcs_rl only, 18),
                         (h, c) of each LSTM layer (recurrent_ppo only, 2 x lstm_hidden each)]
The state starts at zeros, as SB3 starts an episode's LSTM state and as the agent's first observation
holds a zero previous command.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np
import onnx

from plant.fcs import FcsGains, TrimSchedule
from plant.signals import ACTION_HIGH, ACTION_LOW, N_ACTION
from training.fcs_graph import N_FCS_STATE, fcs_nodes, fcs_provenance
from training.onnx_graph import GraphBuilder, controller_model, float32_weights, lstm_sizes, require_weights
from training.rl_env import N_GAIN_LOOPS, OBS_CLIP


def _layers(weights: Mapping[str, np.ndarray], prefix: str) -> list[int]:
    """Indices i of the Linear layers ``{prefix}.{i}.weight`` of an nn.Sequential, in order."""
    rx = re.compile(rf"{re.escape(prefix)}\.(\d+)\.weight")
    return sorted(int(m.group(1)) for k in weights if (m := rx.fullmatch(k)))


def sac_actor_nodes(g: GraphBuilder, w: Mapping[str, np.ndarray], x: str, low, high) -> str:
    """SB3 SAC actor (``policy.actor`` state_dict: latent_pi.*, mu) -> its deterministic action [1, n]."""
    idx = _layers(w, "latent_pi")
    require_weights(w, "SAC actor", ["mu.weight", "mu.bias"])
    for i in idx:
        x = g.op("Relu", [g.linear(x, w[f"latent_pi.{i}.weight"], w[f"latent_pi.{i}.bias"], f"pi{i}")])
    a = g.op("Tanh", [g.linear(x, w["mu.weight"], w["mu.bias"], "mu")])
    lo, hi = np.asarray(low, np.float32), np.asarray(high, np.float32)
    # SB3's unscale_action: low + 0.5 (a + 1) (high - low)
    half = g.op("Mul", [g.const(np.float32(0.5)), g.op("Add", [a, g.const(np.float32(1.0))])])
    return g.op("Add", [g.const(lo[None], "low"), g.op("Mul", [half, g.const((hi - lo)[None], "range")])], "sac_action")


def recurrent_ppo_nodes(g: GraphBuilder, w: Mapping[str, np.ndarray], x: str, state: str, offset: int
                        ) -> tuple[str, list[str]]:
    """sb3-contrib RecurrentPPO actor (policy state_dict: lstm_actor.*, mlp_extractor.policy_net.*, action_net)
    -> (the Gaussian's mean [1, n], unclipped; the new [h, c] per LSTM layer) from the (h, c) in ``state`` at
    ``offset``."""
    require_weights(w, "RecurrentPPO", ["lstm_actor.weight_hh_l0", "action_net.weight", "action_net.bias"])
    x, new_hc = g.lstm(x, state, offset, w, "lstm_actor")
    for i in _layers(w, "mlp_extractor.policy_net"):
        p = f"mlp_extractor.policy_net.{i}"
        x = g.op("Tanh", [g.linear(x, w[f"{p}.weight"], w[f"{p}.bias"], f"pi{i}")])
    return g.linear(x, w["action_net.weight"], w["action_net.bias"], "action_net"), new_hc


def _clip(g: GraphBuilder, x: str, low, high, hint: str) -> str:
    lo, hi = g.const(np.asarray(low, np.float32)[None], "low"), g.const(np.asarray(high, np.float32)[None], "high")
    return g.op("Min", [g.op("Max", [x, lo]), hi], hint)


def lstm_state_size(weights: Mapping[str, Any]) -> int:
    """Floats of (h, c) over the actor's LSTM layers (0 without one)."""
    n_layer, hd = lstm_sizes(weights, "lstm_actor")
    return 2 * n_layer * hd


def rl_step_onnx(
    weights: Mapping[str, Any],
    *,
    algorithm: str,
    agent: str,
    obs_mean: np.ndarray,
    obs_std: np.ndarray,
    provenance: Mapping[str, Any],
    controller_id: str,
    fcs: tuple[FcsGains, TrimSchedule] | None = None,
    gain_scale_max: float = 2.0,
) -> onnx.ModelProto:
    """An RL baseline as an ONNX step model (obs [1, 19], state) -> (command [1, 4], state_out).

    ``weights``: SAC ``policy.actor.state_dict()`` or RecurrentPPO ``policy.state_dict()`` arrays; ``fcs``:
    the FCS (gains, trim schedule) an fcs_rl policy schedules."""
    w = float32_weights(weights)
    if agent == "fcs_rl":
        if fcs is None:
            raise ValueError("an fcs_rl policy needs the FCS it schedules (fcs=(gains, trim schedule))")
        low, high = [-1.0] * N_GAIN_LOOPS, [1.0] * N_GAIN_LOOPS
    else:
        low, high = ACTION_LOW, ACTION_HIGH
    n_fcs = N_FCS_STATE if agent == "fcs_rl" else 0
    n_lstm = lstm_state_size(w) if algorithm == "recurrent_ppo" else 0
    state_size = N_ACTION + n_fcs + n_lstm
    g = GraphBuilder()
    feats = g.op("Min", [g.op("Max", [g.features("obs", obs_mean, obs_std), g.const(np.float32(-OBS_CLIP))]),
                         g.const(np.float32(OBS_CLIP))], "features_clipped")
    x = g.op("Concat", [feats, g.slice("state", 0, N_ACTION, 1)], "x", axis=1)  # (1, 21)
    if algorithm == "sac":
        a, new_hc = sac_actor_nodes(g, w, x, low, high), []  # in [low, high]; NaN only from a NaN network
    elif algorithm == "recurrent_ppo":
        a, new_hc = recurrent_ppo_nodes(g, w, x, "state", N_ACTION + n_fcs)  # the mean, clipped below (predict's clip)
    else:
        raise ValueError(f"algorithm {algorithm!r} is not one of sac, recurrent_ppo")
    extra: dict[str, Any] = {}
    if agent == "fcs_rl":
        gains, schedule = fcs
        # NaN reads as scale 1, before any clip (a NaN's Min / Max is the generator's choice, not ONNX's)
        a = g.op("Where", [g.op("IsNaN", [a]), g.const(np.float32(0.0)), a], "not_nan")
        clipped = _clip(g, a, low, high, "scheduler_action")
        scales = g.op("Exp", [g.op("Mul", [clipped, g.const(np.float32(math.log(gain_scale_max)))])], "gain_scales")
        command, fcs_state = fcs_nodes(g, "obs", g.slice("state", N_ACTION, N_ACTION + n_fcs, 1), gains, schedule,
                                       scales)
        parts = [command, fcs_state]
        extra = {**fcs_provenance(gains, schedule), "gain_scale_max": gain_scale_max}
    else:
        command = _clip(g, a, low, high, "ppo_action") if algorithm == "recurrent_ppo" else a
        parts = [command]
    g.op("Identity", [command], output="action")
    g.op("Concat", [*parts, *new_hc], output="state_out", axis=1)
    return controller_model(g, state_size=state_size, controller_id=controller_id,
                            provenance={**dict(provenance), "kind": agent, "algorithm": algorithm, **extra},
                            graph_name=f"{agent}_step")


__all__ = ["lstm_state_size", "recurrent_ppo_nodes", "rl_step_onnx", "sac_actor_nodes"]
