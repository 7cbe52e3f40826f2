# An arm of train_dt.yaml (not shipped): the semi-wing damage family in a DAgger round of its own.
# train_dt_wing.yaml flew the family at 45 % beside every other fault in rounds 21-22 and lost every
# semi-wing case of the gate; a scratch polish on that arm's round 21 plus a scratch round of the family
# alone (60 %, no other fault) flew the semi-wing cases at -147.7 with none lost, but lost 2 of 10
# jammed-aileron cases (README, "Label gap"). So here round 21 flies the family alone
# (dagger.round_airframes), from the gate's average as in train_dt_wing.yaml, and round 22 flies round
# 20's mix again, to bring the jammed aileron back; both rounds' data weigh ten times any earlier
# part's, in their fine-tuning and in the polish; the same gate (rounds 15-22 and the 0.3 / 0.7
# average), polish and envelope.
# Rounds 1-20 are train_dt.yaml's: start from a copy of its training folder (runs/train/dt_dih into
# runs/train/dt_wing_alone) and of its rounds' data (runs/data/dagger_dih/round-1..20 into
# runs/data/dagger_wing_alone), which the pipeline then finds done.
# Measured 2026-12-24 on that day's from-scratch train_dt.yaml rounds: round 21 -176.5 on the 110 cases,
# none lost (semi-wing -137.7), the gate's pick; its polish lost 5 of 10 semi-wing cases (-219.1); on
# the 550 cases round 21 -181.3 with 5 of 50 semi-wing flights lost; round 22 lost 3 of 10 semi-wing
# cases (-208.8). Not shipped (README, "What the remaining label gap is").
workflow: train_dt_wing_alone
kind: pipeline
description: train_dt.yaml's recipe with two more DAgger rounds, flown by and fine-tuned from the gate's average of rounds 15 and 18 - round 21 with the semi-wing damage family alone (60 % of the randomized flights, a random lift loss 0.06-0.36, either side; no jam, engine or dihedral fault), round 22 with round 20's mix again - their data weighed ten times any earlier part's in their fine-tuning and in the polish; the same gate, polish and envelope, exports under runs/wing_alone/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_wing_alone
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
  out: runs/data/dagger_wing_alone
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
  part_weight: 10.0
  part_weight_from_round: 21
  restart_from: {rounds: [15, 18], weights: [0.3, 0.7]}
  restart_round: 21
  lyapunov_reference: label
  lyapunov_reference_from_round: 21
  validation_episodes: 10
  validation_from_round: 15
  validation_final_episodes: 50
  validation_final_top: 1
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/wing_alone/dt_controller.onnx
  fmu: runs/wing_alone/dt_controller.fmu
  lyapunov_onnx: runs/wing_alone/lyapunov.onnx
  attention_onnx: runs/wing_alone/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/wing_alone/MANIFEST.json
