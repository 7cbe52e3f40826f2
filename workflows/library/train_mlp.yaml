# The mlp baseline as shipped in artifacts/ (mlp_controller.fmu): the same expert dataset as the
# shipped DT (train_dt.yaml, 600 episodes of the anchored teacher; the shared folder resumes instead
# of collecting again) at a CPU budget of about 20 s on the 2-core machine (1500 steps at batch
# 256). Plain behaviour cloning, no DAgger rounds (those exist for the DT only), so the comparison
# with the DT also measures what DAgger adds.
workflow: train_mlp
kind: pipeline
description: The paper's mlp baseline at the shipped CPU budget, exported as an FMU.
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
  out: runs/train/mlp
  model: mlp
  steps: 1500
  batch_size: 256
  lr: 0.0003
export:
  controller_id: mlp
  onnx: runs/train/mlp/mlp_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/mlp_controller.fmu
