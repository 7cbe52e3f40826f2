# The default training pipeline to the shipped DT artifact: expert dataset with the privileged
# teacher under domain randomization (the paper's 2 million steps), the paper-size Decision
# Transformer with the neural Lyapunov loss, ONNX step-model export and the native FMU.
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
  steps: 3000
  batch_size: 256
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
