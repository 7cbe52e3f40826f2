# The recipe of train_dt_fe.yaml (shipped until 2026-12-24) with the auxiliary head, end to end: the candidate that the
# pilot pair (train_dt_pilot.yaml, train_dt_aux_pilot.yaml) points to. One change: train.aux_weight
# 0.1, so that in the first training and in all 15 DAgger rounds the DT also predicts the whole
# privileged parameter vector of the airframe it flies from its history (training/train_dt.py; the
# step model and the FMU leave the head out). The expert data folder is train_dt_fe.yaml's (the same
# 600 episodes); the first training, the rounds and the validation run in folders of their own, and
# the exports go under runs/aux/ with their own manifest, so the shipped DT and its manifest stay as
# they are. In the pilot to round 4 (docs/training_history.md gives the table) the head raised round 4's validation
# return from -275.0 to -213.1 over 240 cases and cut its losses from 12.1 % to 3.8 %, but on the
# held-out faults it lost 2 of 10 jammed-aileron and 1 of 10 lateral-damping-loss flights where the
# reference lost none (and was ahead in the other four). About
# 2 h on the 2-core machine after the expert data (as train_dt_fe.yaml: first training 10 min, about 9-11
# min a round, the validation stages). Then the matrix and the held-out campaigns, flying
# runs/aux/dt_aux_controller.fmu beside the shipped DT (as integral_ablation.yaml flies
# runs/nointegral/), decide whether it ships. Run once (2026-12-23, 137.3 min by its stages' times):
# the gate picked round 14 with round 15's integral action (0 lost, -155.4 on the 800 cases, the
# shipped DT -147.2; round 15 -141.3 but 2 jammed-rudder flights lost). In closed loop its FMU flies
# 1-10 worse than the shipped DT in 15 of 20 scenarios and below the FCS after the jammed rudder, so
# it did not ship; it is better after semi-wing damage, the yaw-moment bias and the engine out, and
# keeps all 10 rudder-runaway flights (the shipped DT loses 6), but loses 8 of 10 jammed-aileron
# flights (the shipped DT 2). docs/training_history.md gives the table.
# Its round 15 (the gate's runner-up: 2 jammed-rudder losses of 800, -141.3; `workflows
# export-round train_dt_aux.yaml --round 15`, with the same envelope), flown the same way: the
# best matrix DT measured (jammed rudder -200.2, semi-wing damage -135.9) but 8 of 10 jammed-aileron
# flights lost and the yaw-moment bias below the FCS. A 16th round (rounds: 16, the folders copied) validated at -169.9 on the 80 cases, worse.
workflow: train_dt_aux
kind: pipeline
description: "train_dt_fe.yaml with the auxiliary head (train.aux_weight 0.1: the DT also predicts the airframe's parameter vector from its history) in the first training and all 15 DAgger rounds, in folders of its own; the same validation gate (exports under runs/aux/; a candidate, not shipped)."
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
  out: runs/train/dt_aux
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
  out: runs/data/dagger_aux
  rounds: 15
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
  validation_from_round: 13
  validation_final_episodes: 100
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  validation_final_rounds: [14]
export:
  controller_id: dt_aux
  onnx: runs/aux/dt_aux_controller.onnx
  fmu: runs/aux/dt_aux_controller.fmu
  lyapunov_onnx: runs/aux/lyapunov.onnx
  attention_onnx: runs/aux/dt_aux_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/aux/MANIFEST.json
