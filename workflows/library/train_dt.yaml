# The default training pipeline to the DT artifact, sized for 3 hours on the 2-core CPU machine:
# expert dataset with the privileged teacher under domain randomization (the paper's 2 million
# steps, about 30 min), the paper-size Decision Transformer with the neural Lyapunov loss (about
# 1 h 45 min), ONNX step-model export and the native FMU.
# Deviation from the paper: batch 16 at lr 3e-4 instead of 256 at 1e-4. Each window is 239 steps
# (179 burn-in + 60 scored, so training is exactly the FMU's step model) and costs ~1.8 s per 16 on
# this CPU; batch 256 would take ~29 s per step. On a GPU raise batch_size (device: auto).
workflow: train_dt
kind: pipeline
description: Teacher dataset, DT student with Lyapunov loss, ONNX step model, FMU.
dataset:
  out: runs/data/expert
  episodes: 2000
  steps: 1000
  seed: 0
train:
  out: runs/train/dt
  steps: 3500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
export:
  controller_id: dt
  onnx: artifacts/dt_controller.onnx
  fmu: artifacts/dt_controller.fmu
  lyapunov_onnx: artifacts/lyapunov.onnx
  attention_onnx: artifacts/dt_attention.onnx
