# An arm of train_dt.yaml (not shipped): does more training on the same data close the label gap?
# The rounds fine-tune 300 steps of batch 16 each (on round 20's data the 0.3 / 0.7 average's
# teacher-forced aileron error is 0.14), so a longer polish is the cheapest test. The rounds are
# train_dt.yaml's; the gate is train_dt_nodih.yaml's (50 semi-wing cases in every stage, its three best
# to the 550) with two polishes of the first stage's best: 300 and 1500 steps at 3e-5 on all the data.
# Start from a copy of train_dt.yaml's training folder's rounds 1-20, first training and validation
# cache (runs/train/dt_dih, or train_dt_wing_keep.yaml's folder for its 50-case cache, into
# runs/train/dt_lp) and of its rounds' data (runs/data/dagger_dih/round-1..20 into
# runs/data/dagger_lp), which the pipeline then finds done.
# Measured 2026-12-24: the first stage's best is round 15; its polish of 300 steps flies the 150 cases
# at -193.9 (1 of 10 jammed-aileron lost, no semi-wing), of 1500 steps at -269.6 (3 of 50 semi-wing
# lost). Along their own flights (4 cases a scenario from seed 500) the semi-wing gap grows with the
# polish: 0.138 / 0.056 / 0.124 (aileron / elevator / rudder) after 300 steps, 0.226 / 0.200 / 0.249
# after 1500 (the shipped DT 0.076 / 0.038 / 0.041); the other scenarios barely move. More training
# on this data opens the semi-wing gap. The gate ships the 300-step polish: -185.3 on the 550 cases, 6
# of 50 jammed-aileron flights lost (the 0.3 / 0.7 average -190.9, none lost). Not shipped (README,
# "What the remaining label gap is").
workflow: train_dt_longpolish
kind: pipeline
description: train_dt.yaml's rounds with train_dt_nodih.yaml's gate (50 semi-wing cases in every stage, its three best to the 550 cases) and two polishes of the first stage's best, 300 and 1500 steps at 3e-5 (does more training on the same data close the label gap?); exports under runs/lp/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_lp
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
  out: runs/data/dagger_lp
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
  airframe_jam_aileron: 0.3
  airframe_jam_aileron_from_round: 16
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
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}, {steps: 1500, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/lp/dt_controller.onnx
  fmu: runs/lp/dt_controller.fmu
  lyapunov_onnx: runs/lp/lyapunov.onnx
  attention_onnx: runs/lp/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/lp/MANIFEST.json
