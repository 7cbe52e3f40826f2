# The default training pipeline, which makes the shipped artifacts/dt_controller.fmu on the 2-core
# CPU machine: train_dt_dih.yaml's recipe (the DT shipped until 2026-12-25; its header gives the
# expert data, the student, rounds 1-20, the weight average and the first polish, with the reasons
# for each) with three changes, each first measured as an arm (README, "What the remaining label gap
# is"):
# - Rounds 16-20 leave a stuck aileron's own command untaught (dagger.jammed_label_weights {aileron:
#   0}: that label's loss weight 0 on the steps its aileron is jammed; a stuck rudder's label stays
#   centred). Why: in the first seconds after the semi-wing damage and after a stuck aileron the two
#   faults look alike, and the centred label pulled the aileron toward 0 in both; untaught, the stuck
#   aileron costs nothing and the semi-wing's label stands alone on that command
#   (train_dt_ail0.yaml).
# - The gate flies 50 semi-wing cases for every candidate (dagger.validation_scenario_episodes) and
#   sends its three best to the 550 (validation_final_top 3). Why: the rounds after 15 lose 1 to 32
#   of 50 semi-wing flights that the matrix's 10 do not show (train_dt_nodih.yaml's gate).
# - Beside the full polish, two polishes of the gate's best that fit the elevator and keep the
#   aileron, rudder and throttle as the candidate commanded them (dagger.polish[].kept_commands, their
#   labels a frozen copy of the candidate's own commands, at kept_weight 4 times their loss weights),
#   300 and 900 steps at 3e-5 with the hinge at the label. Why: the full polish fits the elevator but
#   loses 6 of the 50 semi-wing flights (train_dt_ail0_keep.yaml).
# On the gate's 150 cases: the 0.3 / 0.7 average of rounds 15 and 18 -160.0, the full polish -244.8
# (6 lost), the kept polishes -159.7 (300 steps) and -158.0 (900); on the 550: the 900-step polish
# -166.5 with none lost (the 300-step one -168.1, the average -170.2, round 18 -172.3), so it ships.
# The folders are train_dt_ail0.yaml's (runs/train/dt_ail0, runs/data/dagger_ail0), whose rounds
# 1-15 are train_dt_dih.yaml's (the same recipe, shard for shard); train_dt_ail0.yaml and
# train_dt_ail0_keep.yaml share them. Each stage resumes. Time: train_dt_dih.yaml ran from scratch
# in 96 min (2026-12-24); the stages after round 15 of this recipe took 100 min as they ran, beside
# other jobs (rounds 16-20 33.0, the three polishes 36.6, the validations 29.9; README, "Shipped DT").
# Arms: train_dt_dih.yaml (the recipe shipped before), train_dt_ail0.yaml (without the kept
# polishes), train_dt_ail0_keep.yaml (this recipe, exported under runs/ail0_keep/) and the arms
# before them. The baselines train_{lstm,tcn,mlp}.yaml learn from this recipe's expert data and 20
# rounds. Deviations from the paper: train_dt_dih.yaml's, the untaught stuck aileron and the kept
# polish; the model card names each with its ablation.
workflow: train_dt
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens, the Lyapunov loss and an auxiliary head that predicts the airframe's parameters, 20 DAgger rounds (train_dt_fe.yaml's 15, then 5 with aileron jams and dihedral faults, a stuck aileron's own command untaught), validation of rounds 15-20 and a weight average of rounds 15 and 18 on 150 cases (the matrix, 50 semi-wing cases and three trained fault families beyond it), a full polish and two polishes that fit the elevator and keep the other commands, the three best on 550, ONNX step model, FMU for linux64 and win64 (the shipped DT).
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
  out: runs/train/dt_ail0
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
  out: runs/data/dagger_ail0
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
  jammed_label_weights: {aileron: 0.0}
  jammed_label_weights_from_round: 16
  validation_episodes: 10
  validation_from_round: 15
  validation_final_episodes: 50
  validation_scenario_episodes: {damaged_wing: 50}
  validation_final_top: 3
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
  polish:
    - {steps: 300, lr: 0.00003, lyapunov_reference: label}
    - {steps: 300, lr: 0.00003, lyapunov_reference: label, kept_commands: [aileron, rudder, throttle],
       kept_weight: 4.0}
    - {steps: 900, lr: 0.00003, lyapunov_reference: label, kept_commands: [aileron, rudder, throttle],
       kept_weight: 4.0}
export:
  controller_id: dt
  onnx: artifacts/dt_controller.onnx
  fmu: artifacts/dt_controller.fmu
  lyapunov_onnx: artifacts/lyapunov.onnx
  attention_onnx: artifacts/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
