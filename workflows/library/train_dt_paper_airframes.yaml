# The recipe that made the DT shipped before the airframe mixture (artifacts of 2026-12 stop 10):
# train_dt_fe.yaml as it was, on the paper's all-rows randomization and with a-tokens that carry no
# command. Kept as the baseline arm of the ablation (workflows run training_ablation.yaml); it
# exports under runs/paper_airframes/ and never writes artifacts/. 59 min from scratch on the 2-core
# machine (collection 10 min, first training 5.5 min, DAgger rounds 5.3-9 min each).
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model).
# DAgger rounds are ours: the paper distils teacher data only.
workflow: train_dt_paper_airframes
kind: pipeline
description: Teacher dataset, DT student with Lyapunov loss, seven DAgger rounds, ONNX step model, FMU (the DT shipped before the airframe mixture).
dataset:
  out: runs/data/expert_anchored
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/dt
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
  out: runs/data/dagger_anchored
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 3
export:
  controller_id: dt
  onnx: runs/paper_airframes/dt_controller.onnx
  fmu: runs/paper_airframes/dt_controller.fmu
manifest: runs/paper_airframes/MANIFEST.json
