# The paper's "FCS+RL" baseline: the cascaded-PID FCS of plant/fcs.py with an RL gain scheduler, a
# RecurrentPPO (sb3-contrib) LSTM policy that reads the students' observation and sets one gain scale per
# loop (roll, heading, pitch, altitude, airspeed, yaw damper) in [0.5, 2] at every step; trained, as the
# paper's, in the POMDP setting under its domain randomization (every row drawn at reset, redrawn every
# 20 s), random starts and set-point changes, gusts and sensor noise, the paper's reward. The FCS engages
# on its trim schedule, as inside its FMU. Exported as one step-model graph, the policy and the FCS
# together (training/fcs_graph.py), checked against torch and the numpy FCS over 1,000 steps of flight,
# built into a native FMU for linux64 and win64, recorded in artifacts/MANIFEST.json.
# CPU budget: about 1 h on this 2-core machine, an estimate: two environments in worker processes (both
# cores while collecting), rollouts of 2 x 1,024 steps, 4 epochs of minibatches of 512. A short run with
# 10 epochs of minibatches of 256 and one environment spent 25 ms of CPU per step (measured under load),
# most of it in RecurrentPPO's step-by-step LSTM passes over the rollout's sequences, which scale with
# the epochs; at 4 epochs a step should cost under half that, so 300,000 steps take about an hour.
# The FCS adds little to a step (one CascadedPidFcs.update, tens of microseconds).
# Learning curve: to be measured (the first full run writes it to the manifest entry).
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
