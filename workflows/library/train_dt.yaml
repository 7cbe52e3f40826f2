# The default training pipeline, which made the shipped artifacts/dt_controller.fmu on the 2-core
# CPU machine: 600 episodes of the anchored teacher (571k steps, not the paper's 2M) on a mixture of
# airframes within the paper's randomization ranges (15 % the design airframe, 65 % sparse draws of
# 1-3 rows of the paper's table, 20 % the paper's all-rows draws; redrawn every 20 s) in which a
# fifth of the randomized flights jam the rudder (0.1-0.7 of its travel, either sign, from a random
# time 5-60 s on, for the rest of the flight), the paper-size Decision Transformer whose a-tokens
# carry the flown command, with the neural Lyapunov loss (500 steps), eight DAgger rounds (the student
# flies, the anchored teacher labels; 100 flights and 300 fine-tuning steps each; round 8 jams the
# rudder in half of its randomized flights) that fine-tune under the command margin (dagger key
# command_margin: the output tanh stretched to 1.1 times each command's half range and the flown
# command clipped at the stops), closed-loop validation of the first training and every round on 80
# cases (10 per scenario, seeds from 100,000), then of the best two again on 800 cases (100 per
# scenario, the paper's scale), which ships the best there (fewest crashes, then the best return; the
# README gives the numbers). Then the ONNX step model and the native FMU, for linux64 and win64.
# Why the margin: with a plain tanh a label at a stop is an infinite pre-activation whose gradient
# vanishes on the way. The anchored teacher holds full throttle in 40 % of the steps of nominal and
# landing-gear flight, and the DT shipped before (train_dt_no_margin.yaml, round 8 of its ten) stopped
# at 0.94 there (mean over those steps along its own flights): its airspeed error was the largest of
# its tracking errors, above the FCS's in every scenario, and after the landing gear deploys the
# throttle it withheld cost more return than the FCS lost.
# Why 800 validation cases: round 10 of train_dt_no_margin.yaml departs in 5 of 100 semi-wing-damage
# cases, none among the first 40; the second stage is sized to see such a mode.
# The first training is train_dt_no_margin.yaml's (same data, same configuration; a copy of its
# checkpoint resumes here). A run from scratch takes about 100 min on the 2-core machine (collection
# 12 min; first training 10 min at about 1.1 s a step; 8 min a DAgger round; about 1 min per student
# in the first validation stage, 7 min in the second). Each stage resumes after an interruption.
# Why the jams: the DT of train_dt_nojam.yaml (same mixture without jams) never saw a jammed surface
# and lost its heading on the matrix's jammed rudder (heading RMS 96.7 deg, the FCS 44.3).
# train_dt_no_margin.yaml, train_dt_jam_windows.yaml, train_dt_nojam.yaml, train_dt_jam.yaml and
# train_dt_paper_airframes.yaml are the ablation's other arms. The baselines train_{lstm,tcn,mlp}.yaml
# learn from train_dt_no_margin.yaml's expert data and rounds 1-10.
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model); batch 256
# would take about 15 s per step on this CPU. On a GPU raise batch_size and steps (device: auto).
# The airframe mixture, the jams, the DAgger rounds and the command margin are ours: the paper draws
# every row at once, distils teacher data only and squashes with a plain tanh.
workflow: train_dt
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens and the Lyapunov loss, eight DAgger rounds fine-tuned under the command margin (the last jams the rudder in half of its randomized flights), validation on 80 cases and of the best two on 800, ONNX step model, FMU for linux64 and win64 (the shipped DT).
dataset:
  out: runs/data/expert_jam
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
  airframe_design: 0.15
  airframe_sparse: 0.65
  airframe_sparse_rows: 3
  airframe_jam: 0.2
  airframe_jam_max_norm: 0.7
train:
  out: runs/train/dt_margin
  steps: 500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  lyapunov_steps: 1000
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: true
  start_windows: long
dagger:
  out: runs/data/dagger_margin
  rounds: 8
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  validation_episodes: 10
  validation_final_episodes: 100
  validation_final_top: 2
  command_margin: 0.1
export:
  controller_id: dt
  onnx: artifacts/dt_controller.onnx
  fmu: artifacts/dt_controller.fmu
  lyapunov_onnx: artifacts/lyapunov.onnx
  attention_onnx: artifacts/dt_attention.onnx
  platforms: [linux64, win64]
