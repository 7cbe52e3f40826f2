# The centred-jam-label arm (not shipped): train_dt_margin.yaml (its expert data, first training and
# ten DAgger rounds under the command margin; copies of its folders resume here) plus two rounds that
# fine-tune with a jammed surface's own label centred (dagger key jammed_label: center, on every part
# of the data, the expert data's included). Round 11 flies the jam in half of its randomized flights,
# as rounds 8-10; round 12 also loses engine thrust in 30 % of those without a jam (as
# train_dt_engine.yaml, at half its share). Only rounds 11 and 12 may ship (validation_from_round),
# validated on the matrix's 80 cases; exports under runs/jamlabel/.
# Why: under a jam the anchored teacher designs without the jammed surface and its label for it is
# the jam's position. The margin arm's round 10, trained on half-jammed rounds, loses every
# yaw-moment-bias flight of engine_ablation.yaml: after the fault it holds the rudder at -0.53 with
# 26 deg of sideslip. It reads the bias as a rudder stuck where the moment points and commands the
# rudder there; the rudder works, so the moment grows. The DT trained without jams
# (train_dt_nojam.yaml) flies the same cases at -182.9, better than the FCS (-297.0).
# About 25 min after train_dt_margin.yaml on the 2-core machine. The README gives what it measured.
workflow: train_dt_jamlabel
kind: pipeline
description: The centred-jam-label arm (not shipped). The command-margin arm's data, first training and ten DAgger rounds, then two rounds that fine-tune with a jammed surface's label centred (the second with engine-thrust faults in 30 % of its unjammed randomized flights), validation of those two on 80 cases, ONNX step model, FMU for linux64 and win64 (exports under runs/jamlabel/).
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
  rounds: 12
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
  command_margin: 0.1
export:
  controller_id: dt
  onnx: runs/jamlabel/dt_controller.onnx
  fmu: runs/jamlabel/dt_controller.fmu
  lyapunov_onnx: runs/jamlabel/lyapunov.onnx
  attention_onnx: runs/jamlabel/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/jamlabel/MANIFEST.json
