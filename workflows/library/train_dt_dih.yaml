# The recipe of the DT shipped until 2026-12-25 (an arm of train_dt.yaml now; its exports under
# runs/dih/, its training folders as before, so the arms that compare with it still do):
# train_dt_fe.yaml's recipe (the DT shipped until 2026-12-24; its header gives rounds
# 1-15 and the reasons for each of their changes) with an auxiliary head, five more DAgger rounds
# that fly two more fault families, a weight average of two rounds as the gate's candidate, and a
# polish of the gate's best.
# - Expert data: train_dt_fe.yaml's folder (600 episodes of the anchored teacher on the airframe
#   mixture, rudder jams in a fifth of the randomized flights; the same shards).
#   dataset.airframe_jam_aileron_max_norm sets the aileron jams' range for the rounds and leaves the
#   expert data as it is (it draws no aileron jam).
# - Student: the paper-size Decision Transformer (3 layers, 4 heads, 128 wide, 60-step context,
#   return-conditioned) whose a-tokens carry the flown command, with the neural Lyapunov loss and an
#   auxiliary head (train.aux_weight 0.1: it also predicts the whole privileged parameter vector of
#   the airframe it flies from its history, in the first training and every round; the step model
#   and the FMU leave the head out).
# - DAgger rounds 1-15 as train_dt_fe.yaml's (command margin; rudder jams in half the randomized
#   flights from round 8; the jammed surface's label centred from round 11; engine faults from round
#   12; the fine error features from round 13; the integral action from round 15).
# - Rounds 16-20 put 30 % of the jams on the aileron (0.1-0.25 of its travel) and give half of the
#   randomized flights with neither a jam nor an engine fault a dihedral fault (scale.Clb and
#   scale.Clr each in [-1.5, 0.5] from a random time 5-60 s on, below the paper's 0.5-3). Why:
#   without aileron jams the DT flew a stuck aileron at its stop with hardly any rudder; with them
#   alone (train_dt_aux_ail.yaml) it answered the semi-wing damage's roll with the rudder as for a
#   stuck aileron, and that damage reverses the dihedral effect, so no training airframe had shown
#   what the rudder then does. For this recipe the jammed aileron and the matrix's damaged_wing lie
#   inside its training families (the model card says so).
# - The gate: rounds 15-20 and the weight average of rounds 15 and 18 at 0.3 / 0.7
#   (dagger.validation_averages: the network and Lyapunov weights averaged tensor by tensor, both
#   rounds fine-tuned from the same first training with the same normalization and integral action),
#   each exported with the envelope as it would ship (dagger.validation_envelope), fly the 80
#   validation cases (10 per scenario, seeds from 100,000) and 10 cases each of the three fault
#   families the rounds train beyond the matrix (dagger.validation_extra_scenarios: jammed_aileron,
#   thrust_loss, engine_out). Rank: the matrix's losses first, then the mean return over all the
#   validated cases (a loss beyond the matrix priced by its return). Rounds 16-20 alone validated
#   below round 15 on the matrix (-174.5, -158.2, -150.3, -153.1, -231.7 against -144.8): the two
#   new families pull the rudder opposite ways, and the average keeps much of both. On the 110 cases
#   the average is first (-209.4; round 18 -210.5; the 0.7 / 0.3 and 0.5 / 0.5 averages, which the
#   gate flew before, -217.3 and -211.5). The 0.3 / 0.7 weighting, this rank and the envelope in the
#   gate were chosen after those candidates had flown (docs/training_history.md, its first section).
# - The polish (dagger.polish): the first stage's best is fine-tuned 300 more steps on all the data
#   (expert and rounds 1-20, no new flights) at 3e-5, a tenth of the rounds' rate, with the Lyapunov
#   hinge's reference at the teacher's label (TrainDTConfig.lyapunov_reference: the paper's hinge stays
#   active near the equilibrium, where no command decreases V, and its gradient pushes the elevator
#   command off the label). The polished student flies the 110 cases beside the others and, first
#   there, 50 per scenario (550 cases, in the manifest): -183.6 on the 110 (no loss), -179.5 on the
#   550 (none of the matrix's 400 lost, 1 of 50 jammed-aileron flights). Chosen after a scratch
#   fine-tune of the average had flown the same 110 cases (docs/training_history.md, its first section).
# - Then the ONNX step model with the envelope protection (train_dt_fe.yaml's) and the native FMU for
#   linux64 and win64.
# From scratch about 177 min on the 2-core machine, the sum of its stages' times as measured in the
# runs that made it (runs/train/*/timings.json: collection 12 min, first training 7.2 min (a
# from-scratch start on the idle machine; 14.9 recorded beside other jobs, which would make it about
# 185), rounds 1-15 93.9 min, rounds 16-20 40.6 min, 8 students at about 1.2 min on the 110 cases,
# the polish, the 550 cases, the envelope exports, export and FMUs: docs/training_history.md, its
# first section); the rounds ran in train_dt_aux.yaml's and train_dt_aux_dih.yaml's folders (the same recipe, shard for shard),
# which this pipeline shares. Each stage resumes.
# Arms: train_dt_fe.yaml (rounds 1-15 without the head), train_dt_aux.yaml (with it, rounds 1-15),
# train_dt_aux_ail.yaml (aileron jams in rounds 16-18), train_dt_aux_dih.yaml (the same rounds 1-20
# without the averages; the same folders). The baselines train_{lstm,tcn,mlp}.yaml learn from this
# recipe's expert data and 20 rounds. Deviations from the paper: train_dt_fe.yaml's, the head, the
# two fault families, the weight average and the polish; the model card names each with its ablation.
workflow: train_dt_dih
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens, the Lyapunov loss and an auxiliary head that predicts the airframe's parameters, 20 DAgger rounds (train_dt_fe.yaml's 15, then 5 with aileron jams and dihedral faults), validation of rounds 15-20 and a weight average of rounds 15 and 18 on 110 cases (the matrix and three trained fault families beyond it), a low-rate polish of the best with the Lyapunov hinge referenced to the label, the best on 550, ONNX step model, FMU for linux64 and win64 (the DT shipped until 2026-12-25, exported under runs/dih/).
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
  out: runs/train/dt_dih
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
  validation_final_top: 1
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/dih/dt_controller.onnx
  fmu: runs/dih/dt_controller.fmu
  lyapunov_onnx: runs/dih/lyapunov.onnx
  attention_onnx: runs/dih/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/dih/MANIFEST.json
