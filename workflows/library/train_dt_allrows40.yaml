# The no-jam recipe (train_dt_nojam.yaml, shipped until 2026-12-16) with a larger share of the paper's all-rows airframes: 10 %
# design airframe, 50 % sparse draws of 1-3 rows, 40 % all rows at once (train_dt_nojam.yaml: 15 / 65 /
# 20). The distribution arm of the training ablation (not yet flown in training_ablation.yaml): the
# share of all-rows draws decides how often the data holds a rudder that has lost its power together
# with a yaw-moment bias (a jam's signature), and how often the design airframe. Own folders;
# exports under runs/mix40/, never artifacts/.
workflow: train_dt_allrows40
kind: pipeline
description: Distribution arm of train_dt_nojam.yaml (10 % design, 50 % sparse, 40 % all-rows airframes) with the DT student with command tokens and the Lyapunov loss, seven DAgger rounds, validation on 80 cases, ONNX step model, FMU (not shipped).
dataset:
  out: runs/data/expert_mix40
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
  airframe_design: 0.1
  airframe_sparse: 0.5
  airframe_sparse_rows: 3
train:
  out: runs/train/dt_mix40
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
  out: runs/data/dagger_mix40
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  validation_episodes: 10
export:
  controller_id: dt_allrows40
  onnx: runs/mix40/dt_controller.onnx
  fmu: runs/mix40/dt_controller.fmu
  lyapunov_onnx: runs/mix40/lyapunov.onnx
  attention_onnx: runs/mix40/dt_attention.onnx
manifest: runs/mix40/MANIFEST.json

