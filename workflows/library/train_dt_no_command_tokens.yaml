# Ablation arm of the no-jam recipe (train_dt_nojam.yaml, shipped until 2026-12-16) without command tokens: the same expert data
# (its dataset folder, so collection resumes instead of repeating), the same airframe mixture in the
# DAgger rounds, but a-tokens that carry no command (action_tokens: false), as the DT shipped before.
# Own training and DAgger folders; exports under runs/no_command_tokens/, never artifacts/.
# workflows run training_ablation.yaml flies it next to the shipped DT and the paper-airframes arm.
workflow: train_dt_no_command_tokens
kind: pipeline
description: Ablation arm of train_dt_nojam.yaml without command tokens (airframe mixture, Lyapunov loss, seven DAgger rounds, validation on 80 cases, ONNX step model, FMU; not shipped).
dataset:
  out: runs/data/expert_mix
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
  airframe_design: 0.15
  airframe_sparse: 0.65
  airframe_sparse_rows: 3
train:
  out: runs/train/dt_mix_notok
  steps: 500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  lyapunov_steps: 1000
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: false
  start_windows: long
dagger:
  out: runs/data/dagger_mix_notok
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  validation_episodes: 10
export:
  controller_id: dt_no_command_tokens
  onnx: runs/no_command_tokens/dt_controller.onnx
  fmu: runs/no_command_tokens/dt_controller.fmu
manifest: runs/no_command_tokens/MANIFEST.json
