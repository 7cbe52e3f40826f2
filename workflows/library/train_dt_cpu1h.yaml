# The three-round DT recipe, kept as the Lyapunov arm of the ablation (its twin is
# train_dt_cpu1h_nolyap.yaml, lyapunov_gamma 0; lyapunov_ablation.yaml flies both): 600 episodes of
# the anchored teacher (557k steps, not the paper's 2M; 31 min: it re-trims more often than the ramp
# teacher), 500 steps at batch 16 (not 3,000 at 256) of the paper-size DT with the Lyapunov loss and
# without action-token content (16 min), then three DAgger rounds of 100 student flights labelled by
# the anchored teacher and 300 fine-tuning steps each (about 16 min a round), and a closed-loop
# validation of the first training and every round (3 cases per scenario) that keeps the best.
# About 100 minutes in all, measured on the 2-core machine with the code of the time (collection
# and training are 2-4x faster now, see train_dt_fe.yaml). train_dt_paper_airframes.yaml (the DT
# shipped before the airframe mixture) is this recipe with four more DAgger rounds, run from scratch
# in folders of its own:
# its expert dataset has this one's configuration and seed, and differs from it only at float32
# rounding (the trim was rebuilt in between). Exports under runs/ablation/, not artifacts/.
workflow: train_dt_cpu1h
kind: pipeline
description: Three-round DT recipe (about 100 CPU minutes), the Lyapunov arm of the ablation, exported under runs/ablation.
manifest: runs/ablation/MANIFEST.json
dataset:
  out: runs/data/expert_600_anchored
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/dt_cpu1h_anchored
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
  out: runs/data/dagger_cpu1h_anchored
  rounds: 3
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 3
export:
  controller_id: dt
  onnx: runs/ablation/dt_controller.onnx
  fmu: runs/ablation/dt_controller.fmu
  lyapunov_onnx: runs/ablation/lyapunov.onnx
