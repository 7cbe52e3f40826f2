# The Lyapunov ablation of train_dt_cpu1h.yaml: the same expert dataset (the shared folder resumes
# instead of collecting again), the same DT, schedule and DAgger rounds, with lyapunov_gamma 0 (the
# DT loss is the action loss alone; no Lyapunov nets are trained). The rounds fly this student, so
# their datasets are its own. Exports under runs/ablation/ (not artifacts/); fly both FMUs in one
# campaign (for example fault_matrix.yaml with a second fmu controller) to compare.
workflow: train_dt_cpu1h_nolyap
kind: pipeline
description: Lyapunov ablation of train_dt_cpu1h.yaml (lyapunov_gamma 0), exported under runs/ablation.
manifest: runs/ablation/MANIFEST.json
dataset:
  out: runs/data/expert_600_anchored
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/dt_cpu1h_nolyap
  steps: 500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.0
  lyapunov_steps: 1000
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: false
  start_windows: long
dagger:
  out: runs/data/dagger_cpu1h_nolyap
  rounds: 3
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 3
export:
  controller_id: dt_no_lyapunov
  onnx: runs/ablation/dt_no_lyapunov_controller.onnx
  fmu: runs/ablation/dt_no_lyapunov_controller.fmu
