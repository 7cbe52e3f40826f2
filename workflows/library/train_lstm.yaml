# Student baseline pipeline (lstm) on the same expert dataset as train_dt.yaml (shared folder, so the
# dataset stage resumes instead of collecting again), exported through the same ONNX contract.
workflow: train_lstm
kind: pipeline
description: The paper's lstm baseline on the teacher dataset, exported as an FMU.
dataset:
  out: runs/data/expert_anchored
  episodes: 1000
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/lstm
  model: lstm
  steps: 3000
  batch_size: 256
export:
  controller_id: lstm
  onnx: artifacts/lstm_controller.onnx
  fmu: artifacts/lstm_controller.fmu
