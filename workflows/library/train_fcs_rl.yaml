# The paper's "FCS+RL" baseline: the cascaded-PID FCS of plant/fcs.py with an RL gain scheduler, a
# RecurrentPPO (sb3-contrib) LSTM policy that reads the students' observation and sets one gain scale per
# loop (roll, heading, pitch, altitude, airspeed, yaw damper) in [0.5, 2] at every step; trained, as the
# paper's, in the POMDP setting under its domain randomization (every row drawn at reset, redrawn every
# 20 s), random starts and set-point changes, gusts and sensor noise, the paper's reward. The FCS engages
# on its trim schedule, as inside its FMU. Exported as one step-model graph, the policy and the FCS
# together (training/fcs_graph.py), checked against torch and the numpy FCS over 1,000 steps of flight,
# built into a native FMU for linux64 and win64, recorded in artifacts/MANIFEST.json.
# CPU budget: about 1 h on this 2-core machine: two environments in worker processes (both cores while
# collecting), rollouts of 2 x 1,024 steps, 4 epochs of minibatches of 512. Measured (2026-12-17): 52 min
# wall clock for 301,056 steps, from scratch, while a DT training shared the two cores. The FCS adds
# little to a step (one CascadedPidFcs.update, tens of microseconds).
# Learning curve (mean training return, crash share, by tenths of the run; also in the manifest entry):
# -554 (42 %), -626 (54 %), -594 (46 %), -583 (39 %), -575 (47 %), -610 (57 %), -570 (38 %), -609 (44 %),
# -581 (41 %), -617 (58 %): flat. The training flights start anywhere in the envelope on airframes
# redrawn every 20 s, where the FCS's own gains lose control too. On the matrix (rl_comparison.yaml,
# 10 seeds) it flies like the FCS, no crash; its gain scales stay within 0.7-1.4.
workflow: train_fcs_rl
kind: pipeline
description: The paper's FCS+RL baseline (an RL gain scheduler over the FCS, RecurrentPPO), exported as one FMU.
rl:
  out: runs/train/fcs_rl
  agent: fcs_rl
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
  gain_scale_max: 2.0
  checkpoint_every: 20480
export:
  controller_id: fcs_rl
  onnx: runs/train/fcs_rl/fcs_rl_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/fcs_rl_controller.fmu
  platforms: [linux64, win64]
