# train_dt_fe.yaml continued by three more DAgger rounds (11-13) whose fine-tuning draws a quarter of
# the mid-flight windows among those that end with the rudder jammed (dagger.jam_window_fraction).
# Measured on the 80 validation cases: rounds 11-13 -200.1 (6 % crashes), -219.8 (11 %), -209.2
# (0 %), all worse than round 10 (-158.1, 0 %), so the validation ships round 10 again, the same
# student as train_dt_fe.yaml. The jam aileron labels along the student's own flights were fitted to
# 0.20 (round 11) instead of 0.21 (round 10): drawing the jammed windows more often did not fit
# them better in 300 steps a round. It shares train_dt_fe.yaml's folders (rounds 1-10 resume).
workflow: train_dt_jam_windows
kind: pipeline
description: train_dt_fe.yaml continued by three DAgger rounds whose fine-tuning draws a quarter of the mid-flight windows among those that end jammed; exports under runs/jam_windows/ (not shipped).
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
  out: runs/train/dt_jam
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
  out: runs/data/dagger_jam
  rounds: 13
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  jam_window_fraction: 0.25
  jam_window_from_round: 11
  validation_episodes: 10
export:
  controller_id: dt
  onnx: runs/jam_windows/dt_controller.onnx
  fmu: runs/jam_windows/dt_controller.fmu
  lyapunov_onnx: runs/jam_windows/lyapunov.onnx
  attention_onnx: runs/jam_windows/dt_attention.onnx
manifest: runs/jam_windows/MANIFEST.json
