# The fine-error arm: train_dt.yaml's recipe, then rounds 13-15 as train_dt_rounds.yaml's, with the
# fine error features (dagger.fine_errors, training.dt.DTConfig.fine_errors) from round 13: the
# s-token also embeds tanh(e / c) of the three tracking errors, c = 20 ft, 0.035 rad (2 deg) and
# 4 ft/s. Round 13 widens round 12's embedding by three zero columns, so it starts from the shipped
# DT's function; its data is the rounds arm's round 13 (flown by the same round-12 student; copy
# runs/data/dagger_r15/round-13 in, or it is flown again). Why: the normalized errors resolve a
# standing error of a few feet or a degree as a few hundredths of a unit, and the shipped DT settles
# with such offsets where the teacher's label still pushes (README, Fine error features).
# Only its own rounds (13-15) may ship. fine_errors_ablation.yaml flies it.
workflow: train_dt_fine
kind: pipeline
description: The shipped recipe (train_dt.yaml) run on to round 15 with the fine error features from round 13 (tanh(e / c) of the altitude, heading and airspeed errors in the s-token; c = 20 ft, 2 deg, 4 ft/s), validation of rounds 13-15 on 80 cases and of the best on 800, ONNX step model, FMU for linux64 and win64 (exports under runs/fe/; not shipped).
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
  out: runs/train/dt_fe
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
  out: runs/data/dagger_fe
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
  validation_from_round: 13
  validation_final_episodes: 100
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
export:
  controller_id: dt
  onnx: runs/fe/dt_controller.onnx
  fmu: runs/fe/dt_controller.fmu
  lyapunov_onnx: runs/fe/lyapunov.onnx
  attention_onnx: runs/fe/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/fe/MANIFEST.json
