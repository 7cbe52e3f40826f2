# The tcn baseline as shipped in artifacts/ (tcn_controller.fmu): the shipped DT's data, its
# expert dataset (train_dt.yaml, 600 episodes of the anchored teacher on the airframe mixture with
# rudder jams in a fifth of the randomized flights; the shared folder resumes instead of collecting
# again) and the 15 DAgger rounds of train_dt.yaml (flown by its students, labelled by the same
# teacher) (train.include; run train_dt.yaml first). Plain
# behaviour cloning on that aggregate (DAgger rounds of its own exist for the DT only), at a CPU
# budget of a minute or two on the 2-core machine.
workflow: train_tcn
kind: pipeline
description: The paper's tcn baseline at the shipped CPU budget, exported as an FMU.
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
  out: runs/train/tcn
  model: tcn
  steps: 300
  batch_size: 64
  lr: 0.0003
  include: [runs/data/dagger_fe/round-1, runs/data/dagger_fe/round-2, runs/data/dagger_fe/round-3, runs/data/dagger_fe/round-4, runs/data/dagger_fe/round-5, runs/data/dagger_fe/round-6, runs/data/dagger_fe/round-7, runs/data/dagger_fe/round-8, runs/data/dagger_fe/round-9, runs/data/dagger_fe/round-10, runs/data/dagger_fe/round-11, runs/data/dagger_fe/round-12, runs/data/dagger_fe/round-13, runs/data/dagger_fe/round-14, runs/data/dagger_fe/round-15]
export:
  controller_id: tcn
  onnx: runs/train/tcn/tcn_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/tcn_controller.fmu
  platforms: [linux64, win64]
