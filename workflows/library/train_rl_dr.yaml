# The paper's "RL+DR" baseline: RecurrentPPO (sb3-contrib, an LSTM policy: memory for the POMDP, the role
# of DreamerV3's recurrent state) trained under the paper's domain randomization, every row of its table
# drawn at reset and redrawn every 20 s, as the DT's expert data; random starts and set-point changes,
# gusts and sensor noise; the students' observation, the paper's reward (training/rl_env.py). Exported as
# its deterministic policy (checked against torch over 1,000 steps of flight), built into a native FMU for
# linux64 and win64, recorded in artifacts/MANIFEST.json (with its learning curve in tenths).
# CPU budget: about 1 h on this 2-core machine, an estimate: two environments in worker processes (both
# cores while collecting), rollouts of 2 x 1,024 steps, 4 epochs of minibatches of 512. A short run with
# 10 epochs of minibatches of 256 and one environment spent 25 ms of CPU per step (measured under load),
# most of it in RecurrentPPO's step-by-step LSTM passes over the rollout's sequences, which scale with
# the epochs; at 4 epochs a step should cost under half that, so 300,000 steps take about an hour.
# Measured (2026-12-17, the shipped artifacts/rl_dr_controller.fmu): 301,056 steps in 89 min of training,
# about 91 min with export and FMU, while two other trainings shared the two cores (SAC and train_dt_fe.yaml's
# rounds); alone it has not been timed. Learning curve in tenths of the run (training
# episodes; mean return as the campaigns score it; crash share): -945.6 (100 %), -940.2 (100 %),
# -935.5 (100 %), -941.8 (100 %), -936.4 (100 %), -933.4 (98.8 %), -918.7 (100 %), -912.7 (97.2 %),
# -885.5 (87.7 %), -877.8 (86.8 %). Within this budget it has not learned to keep the airframe flying
# under the randomization: 840 episodes, still rising at the end (the paper's DreamerV3 agents train
# for far longer on a GPU).
workflow: train_rl_dr
kind: pipeline
description: The paper's RL+DR baseline (RecurrentPPO under domain randomization), exported as an FMU.
rl:
  out: runs/train/rl_dr
  agent: rl_dr
  algorithm: recurrent_ppo
  timesteps: 300000
  seed: 0
  n_envs: 2
  n_steps: 1024
  batch_size: 512
  n_epochs: 4
  lstm_hidden: 128
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  log_std_init: -1.0
  checkpoint_every: 20480
export:
  controller_id: rl_dr
  onnx: runs/train/rl_dr/rl_dr_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/rl_dr_controller.fmu
  platforms: [linux64, win64]
