# An arm of train_dt_ail0.yaml (not shipped): the same rounds and gate, and a second polish of the
# gate's best that fits the elevator and keeps the other commands as the candidate commanded them
# (dagger.polish[].kept_commands [aileron, rudder, throttle]: their labels are the candidate's own
# commands, a frozen copy of it, at kept_weight 4 times their loss weights). Why: unpolished, the
# ail0 average's elevator stands 0.024-0.050 off the label in every scenario, and the full polish that
# closes it loses 6 of 50 semi-wing flights (seed 1 of it 2, at -421.3); a scratch polish of the
# elevator's loss alone moved the rudder to 0.08-0.12 off its label everywhere; kept at their own
# weight the aileron and rudder still drifted after the semi-wing damage (-143.7 over the 50 cases),
# at 4 times it they held (-134.9, none lost; the average -130.2) and 5 of 8 scenarios met 0.03
# (README, "What the remaining label gap is"). The same kept polish at 900 steps is a third: in scratch
# fine-tunes it kept the semi-wing (-130.9 over its 50 cases) and fitted the elevator closer (4 of 8
# scenarios within 0.03 on the model card's 10 seeds against 3 at 300 steps). All three polishes fly
# the gate beside the other candidates; on its 550 cases the 900-step one is first (-166.5, none
# lost; the 300-step one -168.1, the average -170.2), so it is what this arm exports.
# Rounds, training folders and data are train_dt_ail0.yaml's (runs/train/dt_ail0, runs/data/dagger_ail0):
# run it after that arm, which it resumes; exports under runs/ail0_keep/.
workflow: train_dt_ail0_keep
kind: pipeline
description: train_dt_ail0.yaml with a second and a third polish of the gate's best (300 and 900 steps) that fit the elevator and keep the aileron, rudder and throttle as the candidate commanded them (dagger.polish[].kept_commands, kept_weight 4); exports under runs/ail0_keep/ (a candidate, not the shipped DT).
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
  onnx: runs/ail0_keep/dt_controller.onnx
  fmu: runs/ail0_keep/dt_controller.fmu
  lyapunov_onnx: runs/ail0_keep/lyapunov.onnx
  attention_onnx: runs/ail0_keep/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/ail0_keep/MANIFEST.json
