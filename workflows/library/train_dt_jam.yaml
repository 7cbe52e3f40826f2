# The no-jam recipe (train_dt_nojam.yaml, shipped until 2026-12-16) plus rudder jams in the training
# data: the first seven DAgger rounds of the shipped train_dt_fe.yaml (same folders). In 20 % of the
# randomized episodes (expert data and every DAgger round) the rudder jams at a random time (5-60 s) at a random
# deflection (0.1-0.7 of its travel, either sign) and stays jammed for the rest of the flight, across
# the airframe redraws. The paper's randomization table cannot express a jam (a lost surface and a
# standing moment at once), and the no-jam DT, which never saw one, loses its heading after the
# matrix's jammed rudder. Deviation from the paper: the matrix's jammed_rudder (0.6 of travel, design
# airframe, onset 10 s) lies inside this fault family, so it is no longer an unseen fault for this
# student; aileron jams stay unseen (the held-out jammed_aileron), since the anchored teacher itself
# loses most aileron-jam flights. Exports under runs/jam/, never artifacts/. Alone it validated at -186.1 (round 7) and flew the
# matrix worse than the no-jam DT; train_dt_fe.yaml adds three rounds flown half jammed.
workflow: train_dt_jam
kind: pipeline
description: The no-jam recipe (train_dt_nojam.yaml) with rudder jams in 20 % of the randomized training episodes (expert data and DAgger rounds); exports under runs/jam/ (not shipped).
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
  out: runs/train/dt_jam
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
  out: runs/data/dagger_jam
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  validation_episodes: 10
export:
  controller_id: dt
  onnx: runs/jam/dt_controller.onnx
  fmu: runs/jam/dt_controller.fmu
  lyapunov_onnx: runs/jam/lyapunov.onnx
  attention_onnx: runs/jam/dt_attention.onnx
manifest: runs/jam/MANIFEST.json
