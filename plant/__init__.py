"""The FT-UAV plant: JSBSim aircraft, faults, randomization, trim, Gymnasium env, baseline FCS.

Must not import torch, fmpy or workflows.
"""

from gymnasium.envs.registration import register, registry

ENV_ID = "ftdt/FtUav-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="plant.env:FtUavEnv", max_episode_steps=None)
