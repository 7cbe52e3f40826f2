# An arm of train_dt.yaml (not shipped): train_dt_wing_alone.yaml with the semi-wing family kept in the
# round after the family's own round, and a gate whose second stage is not decided by one candidate.
# train_dt_wing_alone.yaml's round 21 (the family alone) flew the 110 cases at -176.5 with none lost, but
# its round 22 (round 20's mix, no semi-wing) gave the family back (3 of 10 lost), and its gate's first
# stage (10 cases a scenario) sent only round 21 to the 550 cases, where it lost 5 of 50 semi-wing
# flights. Here round 22 flies round 20's mix with 30 % of the randomized flights semi-wing damage
# (dagger.round_airframes, airframe_wing drawn before every other fault), and the first stage's three
# best fly the 550 cases (validation_final_top: 3).
# Rounds 1-21 are train_dt_wing_alone.yaml's: start from a copy of its training folder's rounds 1-21
# (runs/train/dt_wing_alone into runs/train/dt_wing_keep, without round-22 and the polishes) and of
# its rounds' data (runs/data/dagger_wing_alone/round-1..21 into runs/data/dagger_wing_keep), which the
# pipeline then finds done.
# Measured 2026-12-24 on the wing-alone arm's rounds (the day's from-scratch train_dt.yaml rounds 1-20),
# the gate grown in three runs (every finished stage resumed): (1) round 22 with the family kept and
# three finalists: round 22 -208.3 on the 110 cases (1 semi-wing lost; without the family 3); on the
# 550 round 21 -181.3 (5 of 50 semi-wing lost), round 18 -190.0 (1), the 0.3 / 0.7 average -190.9
# (none of 550), which ships. (2) the two averages with round 21: -174.0 and -175.6 on the 110 cases,
# none lost, the best first-stage candidates of the day, but 4 of 50 semi-wing lost each on the 550
# (-180.3, -177.3), and they push the robust average out of the three finalists: the 18 / 21 average
# ships. (3) 50 semi-wing cases in every stage: semi-wing losses of 50 for rounds 15-22 0, 3, 11, 1,
# 2, 29, 5, 12, the averages 0, 4, 4; round 15 ranks first (its losses are jammed-aileron ones, off
# the matrix), its polish flies the 150 cases with none lost (-192.8) and ships: -186.4 on the 550,
# 3 of 50 jammed-aileron lost (the 0.3 / 0.7 average -190.9, none lost; the shipped DT -179.5, 1
# jammed-aileron lost). Not shipped (README, "What the remaining label gap is").
workflow: train_dt_wing_keep
kind: pipeline
description: train_dt.yaml's recipe with two more DAgger rounds, flown by and fine-tuned from the gate's average of rounds 15 and 18 - round 21 with the semi-wing damage family alone (60 % of the randomized flights, a random lift loss 0.06-0.36, either side; no jam, engine or dihedral fault), round 22 with round 20's mix again beside the family (30 % of the randomized flights semi-wing damage, drawn first) - their data weighed ten times any earlier part's in their fine-tuning and in the polish; the same gate but with its three best of the first stage flying the 550 cases (not one), the same polish and envelope, exports under runs/wing_keep/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_wing_keep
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
  out: runs/data/dagger_wing_keep
  rounds: 22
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
  round_airframes:
    - {round: 21, airframe_jam: 0.0, airframe_engine: 0.0, airframe_dihedral: 0.0, airframe_wing: 0.6}
    - {round: 22, airframe_wing: 0.3}
  part_weight: 10.0
  part_weight_from_round: 21
  restart_from: {rounds: [15, 18], weights: [0.3, 0.7]}
  restart_round: 21
  lyapunov_reference: label
  lyapunov_reference_from_round: 21
  validation_episodes: 10
  validation_from_round: 15
  validation_final_episodes: 50
  validation_scenario_episodes: {damaged_wing: 50}
  validation_final_top: 3
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
    - {rounds: [15, 18, 21], weights: [0.15, 0.35, 0.5]}
    - {rounds: [18, 21], weights: [0.5, 0.5]}
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/wing_keep/dt_controller.onnx
  fmu: runs/wing_keep/dt_controller.fmu
  lyapunov_onnx: runs/wing_keep/lyapunov.onnx
  attention_onnx: runs/wing_keep/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/wing_keep/MANIFEST.json
