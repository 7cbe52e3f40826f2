# A short arm for comparing training changes inside one session: the shipped recipe
# (train_dt_fe.yaml) with its expert data, first training and DAgger rounds 1-4 exactly as there, then
# every student (the first training's, rounds 1-4) validated on 80 cases and round 4 on 240
# (30 per scenario). Its partner train_dt_aux_pilot.yaml changes one thing, the auxiliary head; the
# two share the expert data folder and the validation seeds, so their students are compared case by
# case. About 70 min on the 2-core machine (collection 12, first training 10, about 10 a round,
# validation). Not a candidate for shipping: it stops at round 4.
workflow: train_dt_pilot
kind: pipeline
description: "The recipe of train_dt_fe.yaml (shipped until 2026-12-24) cut to its first training and four DAgger rounds, every student validated on 80 cases and round 4 on 240: the reference arm of train_dt_aux_pilot.yaml (exports under runs/pilot/; not shipped)."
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
  out: runs/train/pilot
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
  out: runs/data/pilot_dagger
  rounds: 4
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  jammed_label: center
  jammed_label_from_round: 11
  validation_episodes: 10
  validation_from_round: 0
  validation_final_episodes: 30
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  validation_final_rounds: [4]
export:
  controller_id: dt_pilot
  onnx: runs/pilot/dt_pilot.onnx
  fmu: runs/pilot/dt_pilot.fmu
  platforms: [linux64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/pilot/MANIFEST.json
