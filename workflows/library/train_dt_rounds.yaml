# The rounds arm: train_dt_fe.yaml's recipe without the fine error features: rounds 13-15 like round
# 12 (the centred jam label, half of the randomized flights jammed, engine faults), in folders of
# its own (rounds 1-12 are train_dt_jamlabel.yaml's, copied in: same data, same weights). Measures
# what the three rounds buy without the features, beside train_dt_fe.yaml, which adds them to the
# same three rounds (round 13's data is shared: the same round-12 student flew it). Its rounds
# 13-15 validated below round 12 on the 80 cases, so its gate ships round 12 (see docs/training_history.md).
workflow: train_dt_rounds
kind: pipeline
description: The recipe of train_dt_fe.yaml (shipped until 2026-12-24) run on to round 15 (rounds 13-15 as round 12 with the centred jam label, half of the randomized flights jammed, engine faults in 30 % of the rest), validation of rounds 11-15 on 80 cases (no 800-case stage; the arm is a comparison, not a candidate), ONNX step model, FMU for linux64 and win64 (exports under runs/r15/; not shipped).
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
  out: runs/train/dt_r15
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
  out: runs/data/dagger_r15
  rounds: 15
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  jammed_label: center
  jammed_label_from_round: 11
  validation_episodes: 10
  validation_from_round: 11
  validation_final_episodes: 0
  validation_final_top: 1
  command_margin: 0.1
export:
  controller_id: dt
  onnx: runs/r15/dt_controller.onnx
  fmu: runs/r15/dt_controller.fmu
  lyapunov_onnx: runs/r15/lyapunov.onnx
  attention_onnx: runs/r15/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/r15/MANIFEST.json
