# An arm of train_dt.yaml (not shipped): the aileron-jam rounds left out, the other half of
# train_dt_nodih.yaml's test. Here rounds 16-20 fly train_dt.yaml's rudder jams, engine faults and
# dihedral faults but no aileron jam (a jam is a rudder jam, as in rounds 8-15), and the gate is
# train_dt_nodih.yaml's: 50 semi-wing cases in every stage, its three best to the 550 cases.
# Rounds 1-15 are train_dt.yaml's: start from a copy of its training folder's rounds 1-15, first
# training and validation.json (runs/train/dt_dih into runs/train/dt_noail) and of its rounds' data
# (runs/data/dagger_dih/round-1..15 into runs/data/dagger_noail), which the pipeline then finds done.
# Measured 2026-12-24 (rounds 16-20 and the gate's first stage on top of the copied rounds): rounds
# 16-20 lose 2, 0, 0, 0 and 0 of 50 semi-wing flights (with the aileron-jam rounds 3, 11, 1, 2 and 29,
# and without the dihedral ones 4, 0, 2, 0 and 31), and 4, 10, 10, 10 and 10 of 10 jammed-aileron
# flights; the 0.3 / 0.7 average none of 50 semi-wing, 10 of 10 jammed-aileron. So the aileron-jam
# rounds are what costs the semi-wing flights, and without them the stuck aileron is lost. Its first
# stage's best is round 15 (-187.2 over its 150 cases), which on the 550 cases loses 38 of 50
# jammed-aileron flights (-212.8); the second stage was stopped there. Not shipped (README, "What the
# remaining label gap is").
workflow: train_dt_noail
kind: pipeline
description: train_dt.yaml's recipe with rounds 16-20 flying dihedral faults but no aileron jam (an ablation of the aileron-jam rounds), and train_dt_nodih.yaml's gate (50 semi-wing cases in every stage, its three best to the 550 cases); exports under runs/noail/ (a candidate, not the shipped DT).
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
  airframe_jam_aileron_max_norm: 0.25
train:
  out: runs/train/dt_noail
  aux_weight: 0.1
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
  out: runs/data/dagger_noail
  rounds: 20
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  command_margin: 0.1
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  jammed_label: center
  jammed_label_from_round: 11
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  airframe_dihedral: 0.5
  airframe_dihedral_from_round: 16
  validation_episodes: 10
  validation_from_round: 15
  validation_final_episodes: 50
  validation_scenario_episodes: {damaged_wing: 50}
  validation_final_top: 3
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/noail/dt_controller.onnx
  fmu: runs/noail/dt_controller.fmu
  lyapunov_onnx: runs/noail/lyapunov.onnx
  attention_onnx: runs/noail/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/noail/MANIFEST.json
