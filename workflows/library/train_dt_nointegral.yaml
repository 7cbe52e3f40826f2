# The integral-action ablation arm of train_dt_fe.yaml: its rounds 1-14 (the same folders, so it resumes
# them and flies nothing new) without round 15 and without the integral action (training/integral.py).
# Only rounds 13-14 may ship (closed-loop validation on 80 cases, the best on 800, cached in the
# shared folder's validation.json); it ships round 14's own export, which is the DT shipped before
# the integral action (2026-12-16 to 2026-12-17). Exports under runs/nointegral/ (its own manifest
# there), for integral_ablation.yaml. Run train_dt_fe.yaml first (or this arm resumes nothing and trains
# rounds 1-14 itself, about 170 min).
workflow: train_dt_nointegral
manifest: runs/nointegral/MANIFEST.json
kind: pipeline
description: The arm of train_dt_fe.yaml without the integral action, its rounds 1-14 (the same folders, so it resumes them), validation of rounds 13-14 on 80 cases and of the best on 800; exports under runs/nointegral/, not artifacts/ (the DT shipped before the integral action).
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
  rounds: 14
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
  onnx: runs/nointegral/dt_controller.onnx
  fmu: runs/nointegral/dt_controller.fmu
  lyapunov_onnx: runs/nointegral/lyapunov.onnx
  attention_onnx: runs/nointegral/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}  # as train_dt_fe.yaml's, so the arms differ by the term alone
