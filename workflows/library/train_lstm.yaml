# The lstm baseline as shipped in artifacts/ (lstm_controller.fmu): the same expert dataset as the
# shipped DT (train_dt.yaml, 600 episodes of the anchored teacher; the shared folder resumes instead
# of collecting again) at a CPU budget of about a minute on the 2-core machine (300 steps at batch
# 64, 0.18 s a step). Plain behaviour cloning, no DAgger rounds (those exist for the DT only), so
# the comparison with the DT also measures what DAgger adds.
workflow: train_lstm
kind: pipeline
description: The paper's lstm baseline at the shipped CPU budget, exported as an FMU.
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
  out: runs/train/lstm
  model: lstm
  steps: 300
  batch_size: 64
  lr: 0.0003
export:
  controller_id: lstm
  onnx: runs/train/lstm/lstm_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/lstm_controller.fmu
