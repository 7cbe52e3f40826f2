# The command-margin arm of the recipe of train_dt_fe.yaml (shipped until 2026-12-24), a candidate to replace it; it writes
# under runs/margin/. The same expert data and first training (a copy of train_dt_fe.yaml's first
# checkpoint, runs/train/dt_jam/checkpoint.pt, resumes here; a run from scratch trains it again, the
# same to the last digit), then the shipped recipe's ten DAgger rounds (100 flights and 300
# fine-tuning steps each; rounds 8-10 jam the rudder in half of their randomized flights), which here
# fine-tune under the command margin (dagger key command_margin: the output tanh stretched to 1.1
# times each command's half range, the flown command clipped at the stops), closed-loop validation
# of the first training and every round on 80 cases (10 per scenario, seeds from 100,000), then of
# the best three on 800 cases. It differs from train_dt_fe.yaml only in the margin and its folders.
# Why the margin: with a plain tanh a label at a stop is an infinite pre-activation whose gradient
# vanishes on the way. The anchored teacher holds full throttle in 40 % of the steps of nominal and
# landing-gear flight, and the shipped DT (round 8 of train_dt_fe.yaml) stopped at 0.94 there on average
# along its own flights; its airspeed error is above the FCS's in every scenario, and after the
# landing gear deploys the throttle it withholds costs more return than the FCS loses.
# About 120 min from scratch on the 2-core machine (collection 12 min, first training 10 min at
# about 1.1 s a step, about 9 min a DAgger round, 1.5 min per student in the first validation
# stage, 7 min in the second). docs/training_history.md gives what it measured.
workflow: train_dt_margin
kind: pipeline
description: The command-margin arm (not shipped yet). Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens and the Lyapunov loss, ten DAgger rounds fine-tuned under the command margin (the last three jam the rudder in half of their randomized flights), validation on 80 cases and of the best three on 800, ONNX step model, FMU for linux64 and win64 (exports under runs/margin/).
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
  rounds: 10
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
  validation_final_top: 3
  command_margin: 0.1
export:
  controller_id: dt
  onnx: runs/margin/dt_controller.onnx
  fmu: runs/margin/dt_controller.fmu
  lyapunov_onnx: runs/margin/lyapunov.onnx
  attention_onnx: runs/margin/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/margin/MANIFEST.json
