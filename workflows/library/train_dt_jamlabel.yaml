# The round-13 arm of the shipped recipe: train_dt_fe.yaml (the same folders, so a run of either
# resumes the other's rounds) plus a round 13 that jams the rudder in a fifth of its randomized
# flights again, as the expert data, with the centred jam label and the engine faults of round 12
# (30 % of the randomized flights without a jam; with fewer jams, more engine faults). Rounds 11-13
# may ship, validated on the matrix's 80 cases; exports under runs/jamlabel/.
# Measured: round 13 validated at 0 % / -205.0 (rounds 11 and 12: -193.5 and -155.2), so round 12
# ships here too and train_dt_fe.yaml stops at 12 rounds. About 15 min after train_dt_fe.yaml.
workflow: train_dt_jamlabel
kind: pipeline
description: The recipe of train_dt_fe.yaml (shipped until 2026-12-24) plus a round 13 that flies the rudder jam at the dataset's share again (with the centred jam label and the engine faults), validation of rounds 11-13 on 80 cases, ONNX step model, FMU for linux64 and win64 (exports under runs/jamlabel/; not shipped).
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
  out: runs/train/dt_jamlabel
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
  out: runs/data/dagger_jamlabel
  rounds: 13
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  airframe_jam_to_round: 12
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  jammed_label: center
  jammed_label_from_round: 11
  validation_episodes: 10
  validation_from_round: 11
  command_margin: 0.1
export:
  controller_id: dt
  onnx: runs/jamlabel/dt_controller.onnx
  fmu: runs/jamlabel/dt_controller.fmu
  lyapunov_onnx: runs/jamlabel/lyapunov.onnx
  attention_onnx: runs/jamlabel/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/jamlabel/MANIFEST.json
