# The RL baselines' pipeline at toy size (CI, smoke tests): seconds, not an hour. The FCS+RL agent, the
# one with the most parts (RecurrentPPO's LSTM policy and the FCS in one step-model graph), trained for
# two rollouts of 128 steps in 200-step episodes, exported, checked against the torch policy over 1,000
# steps of flight, built into a native FMU. Writes under runs/; the artifacts it makes are not meant to fly.
workflow: train_rl_tiny
kind: pipeline
description: Tiny end-to-end RL baseline pipeline (FCS with an RL gain scheduler).
manifest: runs/rl_tiny/MANIFEST.json
rl:
  out: runs/rl_tiny/train
  agent: fcs_rl
  timesteps: 256
  episode_steps: 200
  normalization_episodes: 2
  n_steps: 128
  batch_size: 64
  n_epochs: 2
  lstm_hidden: 16
  checkpoint_every: 128
export:
  controller_id: fcs_rl_tiny
  onnx: runs/rl_tiny/fcs_rl_tiny.onnx
  fmu: runs/rl_tiny/fcs_rl_tiny.fmu
