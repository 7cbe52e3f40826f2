# train_dt.yaml (the shipped DT's recipe) plus two DAgger rounds of semi-wing damage. Why: along the
# shipped DT's own flights the label gap stays above 0.03 after the semi-wing damage (aileron 0.10,
# rudder 0.07) and the broken aileron (0.038), in the turn that follows the fault: the DT banks 5-10
# deg where the teacher banks 25 and the label's aileron sits at its stop. Scratch fine-tunes from the
# gate's average (README, "What the remaining label gap is") showed that data of the fault's kind
# closes it in proportion to its share of the windows: one round of this family at its balanced
# share (a twenty-second of the windows) moved the semi-wing aileron gap 0.078 -> 0.076; weighed ten
# times, a fine-tune at the rounds' rate and a polish moved it to 0.047 and the broken aileron's to
# 0.020, but the jammed rudder's aileron gap rose from 0.054 to 0.142 (4 cases a scenario, seed 500).
# Rounds 1-20 are train_dt.yaml's (runs/train/dt_dih's round folders, copied into
# runs/train/dt_wing, resume). In this arm the matrix's damaged_wing (a lift loss of 0.3 on the
# right) lies inside the training family: it is no longer a fault the student never trained on.
# Round 21 is flown by, and fine-tunes from, the gate's 0.3 / 0.7 average of rounds 15 and 18
# (dagger.restart_from), so that its data lie on that network's states: the scratch data were flown
# by it. Without the restart (commit 1db6a42; its outputs kept in runs/wing_offpolicy/) rounds 21 and
# 22 were flown by rounds 20 and 21, which lose 10 and 9 of the gate's 10 semi-wing cases; 18 of
# each round's 100 flights crashed, and the gate's polish of the average on that data flew the
# semi-wing cases at -389.0 (the shipped polish -148.8; the same polish on data the average flew
# -147.9), its aileron gap there 0.171, 550 cases -189.2 with one lost (the shipped -135.7, none).
# With the restart (commit 3521b0d; runs/wing_restart/) rounds 21 and 22 lose all 10 semi-wing
# cases (-244.7, -239.5 over the 110), the polish -192.9 (semi-wing -352.4, one lost). With the
# hinge at the label in rounds 21-22 too (this file; runs/wing/, run once 2026-12-24 on the 2-core
# machine, 28 min on top of the shipped recipe's rounds): rounds 21 and 22 -245.4 and -238.9 (all 10
# semi-wing lost), the polish -196.6 (semi-wing -387.5, 2 lost), and the 550 cases fly the average
# (-203.1, 16 jammed-aileron lost), which the run exports. None of them flies the semi-wing damage
# as the shipped DT does: the rounds draw the family at 45 % beside every other fault; the scratch
# data that helped had one round of the family alone (60 %) and one at 30 % with the others.
workflow: train_dt_wing
kind: pipeline
description: train_dt.yaml's recipe with two more DAgger rounds (21-22) in which 45 % of the randomized flights damage a semi-wing from a random time (a random lift loss 0.06-0.36, either side, drawn before the other faults), their data weighed ten times any earlier part's in their fine-tuning and in the polish, round 21 flown by and fine-tuned from the gate's average of rounds 15 and 18; the same gate, polish and envelope, exports under runs/wing/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_wing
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
  out: runs/data/dagger_dih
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
  airframe_wing: 0.45
  airframe_wing_from_round: 21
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
  onnx: runs/wing/dt_controller.onnx
  fmu: runs/wing/dt_controller.fmu
  lyapunov_onnx: runs/wing/lyapunov.onnx
  attention_onnx: runs/wing/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/wing/MANIFEST.json
