# The paper's "RL" baseline: SAC (stable-baselines3) trained on the nominal airframe without domain
# randomization (the paper's MDP setting), random starts inside the envelope, random set-point changes,
# gusts and sensor noise on; the students' observation, the paper's reward (training/rl_env.py).
# Exported as its deterministic policy (checked against torch over 1,000 steps of flight), built into a
# native FMU for linux64 and win64, recorded in artifacts/MANIFEST.json (with its learning curve in tenths).
# CPU budget: about 1 h on this 2-core machine. SAC takes one gradient step per environment step; a short
# run of this configuration (2 x 128 networks, batch 256, one torch thread) spent 25 ms of CPU per step
# (measured under load), so 120,000 steps are about 50 min plus the normalization flights and resets.
# Measured (2026-12-17, the shipped artifacts/rl_controller.fmu): 120,000 steps in 80 min, while two other
# trainings shared the two cores (RecurrentPPO and train_dt_fe.yaml's rounds). Learning curve in tenths of
# the run (mean return as the campaigns score it; crash share): -971.5 (100 %), -787.8 (31 %),
# -834.6 (61 %), -763.6 (47 %), -730.1 (23 %), -712.1 (50 %), -674.4 (38 %), -677.2 (40 %),
# -707.4 (65 %), -702.9 (50 %): it learns to fly in the first fifth and then hardly improves; half of
# its training episodes (random starts, set-point changes, gusts) still end in a crash.
workflow: train_rl
kind: pipeline
description: The paper's RL baseline (SAC, nominal airframe, no randomization), exported as an FMU.
rl:
  out: runs/train/rl
  agent: rl
  algorithm: sac
  timesteps: 120000
  seed: 0
  hidden: 128
  batch_size: 256
  buffer_size: 120000
  learning_starts: 5000
  learning_rate: 0.0003
  gamma: 0.99
  checkpoint_every: 10000
export:
  controller_id: rl
  onnx: runs/train/rl/rl_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/rl_controller.fmu
  platforms: [linux64, win64]
