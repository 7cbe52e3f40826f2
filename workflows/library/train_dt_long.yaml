# The no-jam recipe (train_dt_nojam.yaml, shipped until 2026-12-16) at about twice its training budget, an experiment kept so
# that its result can be reproduced: 1,500 first-training steps instead of 500, 600 fine-tuning
# steps per DAgger round instead of 300 (5,700 steps in all against 2,600), and validation on 10
# cases per scenario (80) instead of 3.
# It shares train_dt_nojam.yaml's expert dataset folder (the collection resumes) and has folders of its
# own otherwise; it exports under runs/long/, not artifacts/. From scratch on the 2-core machine:
# 112 min (collection 8 min, first training 16 min at 0.62 s per step, 8-15 min a DAgger round as
# fine-tuning slows from 0.6 to 1.3 s per step while the aggregate grows, 30 s a validation).
# Validation ships round 5 (1 crash in 80, return -255.2); training_budget.yaml flies it next to
# the shipped DT. It scores a better return than the shipped DT in 7 of 8 scenarios but loses
# control after the jammed rudder in 2 of 10 cases, which is why it is not the default.
workflow: train_dt_long
kind: pipeline
description: The shipped DT recipe at 2.2 times the training steps and a larger validation, exported under runs/long.
manifest: runs/long/MANIFEST.json
dataset:
  out: runs/data/expert_anchored
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/long/train/dt
  steps: 1500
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
  out: runs/long/data/dagger
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 600
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 10
export:
  controller_id: dt_long
  onnx: runs/long/dt_long_controller.onnx
  fmu: runs/long/dt_long_controller.fmu
  lyapunov_onnx: runs/long/lyapunov.onnx
  attention_onnx: runs/long/dt_attention.onnx
