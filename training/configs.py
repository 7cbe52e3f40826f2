"""The training configurations, torch-free: the sizes every model's config starts with
(``ControllerDims``), the Decision Transformer's sizes (``DTConfig``), its trainer's keys
(``TrainDTConfig``), the Lyapunov function's (``LyapunovConfig``) and the RL baselines'
(``TrainRLConfig``). The trainers (training/dt.py, training/train_dt.py, training/lyapunov.py,
training/train_rl.py) use them from here, and the pipeline stages of a workflow file
(workflows/pipeline.py ``TrainStage``, ``RLStage``) take their keys, defaults and types from them, so a
key is declared once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from plant.parameters import PARAMETER_NAMES, SURFACES
from plant.signals import ACTION_NAMES, N_ACTION, N_OBS
from training.dt_layout import FINE_ERROR_FEATURES, DTDims
from training.integral import IntegralAction

COMMANDS: tuple[str, ...] = tuple(name.split("_")[0] for name in ACTION_NAMES)
"""the commands by their short names (aileron, elevator, rudder, throttle), in ACTION_NAMES' order"""

JAMMED_LABELS = ("teacher", "center")
"""what a jammed surface's own command is trained to (TrainDTConfig.jammed_label)"""
LYAPUNOV_REFERENCES = ("none", "label")
"""what the Lyapunov decrease hinge compares the predicted command's next V with
(TrainDTConfig.lyapunov_reference)"""


@dataclass(frozen=True)
class LyapunovConfig:
    steps: int = 2000
    batch_size: int = 1024
    lr: float = 1e-3
    decay: float = 0.05
    """lambda of the Laplace average, per 0.1 s step"""
    horizon: int = 60
    alpha: float = 1.0
    """weight of the decrease hinge"""
    margin: float = 1e-3
    """epsilon of the decrease hinge"""
    seed: int = 0


@dataclass(frozen=True)
class ControllerDims:
    """The sizes every controller model's config starts with (DTConfig; the students' LSTMConfig,
    TCNConfig, MLPConfig): what goes in and what comes out at each control step."""

    obs_dim: int = N_OBS
    """Normalized OBSERVATION features per step."""
    act_dim: int = N_ACTION
    """Normalized commands (aileron, elevator, rudder, throttle)."""

    @property
    def input_dim(self) -> int:
        """Width of x_t = (s_t, a_{t-1}), the per-step input of the sequence students (LSTM, TCN)."""
        return self.obs_dim + self.act_dim


@dataclass(frozen=True)
class DTConfig(ControllerDims):
    """Sizes of the Decision Transformer; the defaults are the paper's student (about 0.6M parameters
    here: the paper's 0.8M include a 128k-entry absolute timestep embedding that this model drops)."""

    d_model: int = 128
    """Embedding width."""
    n_layer: int = 3
    n_head: int = 4
    ffn_mult: int = 4
    """MLP hidden width as a multiple of d_model."""
    context_steps: int = 60
    """K: control steps in the attention window (3K tokens)."""
    dropout: float = 0.0
    """Dropout in training; the step form and export run without."""
    action_tokens: bool = True
    """Feed the flown commands as the a-tokens' content. False keeps the three-token layout but the
    a-tokens carry only a learned constant (embed_action.weight fixed at zero): the student then
    cannot copy its own last command, the shortcut that makes behaviour cloning with action history
    drift in closed loop (teacher-forced error 0.02, closed loop diverged within 35 s)."""
    command_margin: float = 0.0
    """> 0: the output squash reaches 1 + margin times each command's half range, and the flown
    command is clipped to the actuator's range. With a plain tanh a label at a stop (the anchored
    teacher's throttle is at full power in 40 % of the steps of nominal and landing-gear flight) is an
    infinite pre-activation whose gradient vanishes on the way: the student stops short of it
    (0.94 where the label is 1). 0: the plain squash (the recipes before the margin)."""

    fine_errors: tuple[float, ...] = ()
    """() or three scales (c_h ft, c_psi rad, c_vt ft/s): the s-token also embeds tanh(e / c) of the
    altitude, heading and airspeed errors e, beside the normalized features. Normalized by the spread
    of a whole training set (300 ft, 32 deg, 17 ft/s), a standing error of a few feet or a degree is a
    few hundredths of a unit, and the students settled with such offsets where the teacher's label still
    pushed: along the shipped DT's nominal flight the aileron stood 0.06 from its label at 1 deg of
    heading error. tanh(e / c) resolves the errors near zero and saturates beyond c"""

    integral_action: dict | None = None
    """None, or the integral term of the step model (training.integral.IntegralAction as a dict:
    gains, limits, tau_s): leaky integrals of the tracking errors and the sideslip in the FMU state,
    added to the network's command through the teacher's integral gains. The network is trained on
    the anchored label as before; the flown command, and so the a-tokens of the data it flies, carry
    the term."""

    aux_outputs: int = 0
    """> 0: an auxiliary head on the s-tokens' last layer predicts that many privileged quantities
    (the plant's parameter vector, training.train_dt.TrainDTConfig.aux_weight) from the history, a
    training-only output: the step model, its state and its ONNX export leave it out"""

    def __post_init__(self) -> None:
        if self.aux_outputs < 0:
            raise ValueError(f"aux_outputs {self.aux_outputs!r} must be >= 0")
        scales = tuple(float(c) for c in self.fine_errors)
        if scales and (len(scales) != FINE_ERROR_FEATURES or not all(0.0 < c < float("inf") for c in scales)):
            raise ValueError(f"fine_errors {list(self.fine_errors)!r} must be empty or {FINE_ERROR_FEATURES} "
                             "positive finite scales (c_h ft, c_psi rad, c_vt ft/s)")
        object.__setattr__(self, "fine_errors", scales)
        if self.integral_action is not None:
            object.__setattr__(self, "integral_action", IntegralAction.from_dict(self.integral_action).as_dict())

    @property
    def integral(self) -> IntegralAction | None:
        return None if self.integral_action is None else IntegralAction.from_dict(self.integral_action)

    @property
    def dims(self) -> DTDims:
        return DTDims(d_model=self.d_model, n_layer=self.n_layer, n_head=self.n_head, context_steps=self.context_steps)

    @property
    def window_tokens(self) -> int:
        return self.dims.window_tokens

    @property
    def state_size(self) -> int:
        return self.dims.state_size


PRECISIONS = ("fp32", "bf16")
"""TrainDTConfig.precision: the training forward pass's arithmetic"""


@dataclass(frozen=True)
class TrainDTConfig:
    steps: int = 3000
    batch_size: int = 256
    """paper: 256"""
    lr: float = 1e-4
    """paper: 1e-4"""
    weight_decay: float = 1e-4
    """paper: 1e-4"""
    warmup_steps: int = 200
    rtg_horizon: int = 50
    target_rtg_quantile: float = 0.9
    lyapunov_gamma: float = 0.1
    """gamma of L_total = L_DT + gamma L_Lyapunov; 0 trains the dt_no_lyapunov ablation"""
    lyapunov_margin: float = 1e-3
    lyapunov_reference: str = "none"
    """the decrease hinge's reference (LYAPUNOV_REFERENCES; training.train_dt.decrease_hinge). none: the
    paper's, relu(V(g(s, a)) - V(s) + margin) for the predicted command a. Near the equilibrium no
    command decreases V by the margin, so the hinge stays active there and its gradient, a direction
    of the learned V and g, pulls the command off the label: on round 20's data of train_dt.yaml its
    mean gradient at the labels is -0.17 on the elevator and -0.06 on the aileron where the errors are
    small (a push of the elevator command up). label: the requirement is relaxed to what the teacher's
    label achieves, relu(V(g(s, a)) - max(V(s) - margin, V(g(s, label)))): where the label decreases V
    by the margin the hinge is the paper's; elsewhere it only asks the command to do no worse than the
    label, so it is zero, and pulls nothing, at the label"""
    model: DTConfig = field(default_factory=DTConfig)
    lyapunov: LyapunovConfig = field(default_factory=LyapunovConfig)
    burn_in_steps: int | None = None
    """unscored steps before each window; None: the exact minimum n_layer * (3K - 1) / 3"""
    action_weighting: str = "inverse_variance"
    """per-command loss weights: inverse_variance (1 / var of the teacher's labels, normalized to mean 1)
    or uniform. The elevator's labels vary 7x less than the aileron's: uniform MSE leaves it unlearned."""
    start_fraction: float = 0.25
    """fraction of each batch drawn as windows that open at an episode's first step, scored over
    their whole length: the short-context start of every flight (exact too, nothing precedes it)"""
    start_windows: str = "all"
    """episodes that start windows: all (a crashed flight shorter than a window too, scored to its
    end: DAgger's student crashes are what it must learn from) or long (only flights of at least
    burn-in + K steps, as the first runs did)"""
    balance_parts: bool = True
    """with several datasets (expert data + DAgger rounds) draw mid-flight windows from each part
    equally often, so a fine-tuning round of a few hundred steps sees the newest data"""
    late_parts: int = 0
    late_part_weight: float = 1.0
    """the last ``late_parts`` parts of the data (the newest DAgger rounds) give ``late_part_weight``
    times as many mid-flight windows each as any other part (with balance_parts; without it, each of
    their windows weighs that much more). A fault family that only the newest rounds fly is a few
    percent of the data otherwise: measured on the semi-wing damage, a fine-tune with one round of
    the wing-damage family at its balanced share moved the student's aileron gap there from 0.078 to
    0.076; two such rounds at ten times their share, with a fine-tune at the rounds' rate before the
    polish, to 0.047 (README, "What the remaining label gap is")"""
    burn_in_weight: float = 0.0
    """loss weight of the burn-in steps of a mid-flight window, whose context is cut short. 0 scores
    only the exact steps; > 0 also teaches flying on a shorter history (as at a flight's start) and
    gives each window up to 4x the scored steps at the same compute"""
    jam_window_fraction: float = 0.0
    """share of each batch's mid-flight windows drawn among those that end with a jammed surface
    (training.dataset.Dataset.jammed); 0: windows drawn as the parts' balance gives them. A jam
    holds the airframe far from its design trim, where the anchored teacher's labels saturate; drawn
    at their share of the data (a tenth), the paper-size DT fitted them to 0.32 (aileron, mean
    absolute error on its own training round) where an MLP of the current observation reaches 0.08.
    A quarter in three rounds (train_dt_jam_windows.yaml) fitted them no better and validated worse"""
    jammed_label_weight: float = 1.0
    """loss weight of a jammed surface's own command label (training.dataset.Dataset.jammed_channels;
    the other commands' labels keep weight 1). The anchored teacher designs without a jammed surface,
    so its label for it is the trim it holds: the jam's position. Meeting that label asks the student
    to estimate the jam from how the airframe answers its own commands, a loop that can run away when
    it reads another fault as a jam. 0 drops the label: the command does nothing while jammed"""
    jammed_label_weights: dict[str, float] = field(default_factory=dict)
    """surface (aileron, elevator, rudder) -> loss weight of that surface's own command label while it
    is jammed, in place of jammed_label_weight for that surface alone. A stuck aileron and a semi-wing's
    lift loss both leave a rolling moment the aileron does not hold: centred (jammed_label: center),
    the stuck aileron's label teaches the student to centre an aileron that seems not to answer, which
    after the semi-wing damage is the one surface that still rolls it. 0 for the aileron leaves its
    command untaught while it is stuck, and the rudder's label as it is. {}: every surface alike"""
    kept_commands: tuple[str, ...] = ()
    """commands (aileron, elevator, rudder, throttle) whose labels, in a fine-tuning from an initial checkpoint,
    are the initial network's own commands on the same window (with no gradient through it): the run
    fits the other commands to the teacher and keeps these as the network it starts from commanded
    them. The commands share the network, so a fine-tune of one command alone moves the others (a
    300-step polish of the elevator's loss alone took the rudder's label gap from 0.02 to 0.10); kept,
    they stay where the initial network flew them. (): every command learns the teacher's label"""
    kept_command_weight: float = 1.0
    """multiplies the kept commands' loss weights (action_weighting's): the anchor's strength. At 1 a
    300-step polish of the ail0 average that fits the elevator still let the kept aileron and rudder
    drift after the semi-wing damage (gaps 0.063 / 0.085 to 0.116 / 0.142); at 4 they stayed (0.072 /
    0.101) while the elevator's gap fell as much (README, "What the remaining label gap is")"""
    jammed_label: str = "teacher"
    """the label of a jammed surface's own command: teacher (the stored label, the jam's position: the
    anchored teacher designs without the jammed surface and holds it where it sits) or center (0, the
    surface centred). A student that has learned to command a jam's position reads a fault that
    looks like a jam, such as a yaw-moment bias, as one and commands the surface to where it seems
    stuck; the surface works, the moment doubles, and the loop runs away. With center, a jam read
    where there is none centres the surface instead"""
    lr_schedule: str = "constant"
    """constant (after warm-up), or cosine: decay to lr_min_ratio * lr at the run's last step (each
    DAgger round is a run of its own, so each round decays)"""
    lr_min_ratio: float = 0.1
    ema_decay: float = 0.0
    """> 0: keep an exponential moving average of the weights (training.loop.WeightAverage) and export,
    fly and fine-tune from it; 0: the raw weights (the recipes before the average)"""
    aux_weight: float = 0.0
    """> 0: the DT also predicts the privileged parameter vector of the airframe it flies (every
    ``priv.<parameter>`` column, standardized by the first training's data) from the history, with this
    weight on the mean squared error beside the command loss. The teacher's label depends on the
    airframe, which the student must identify in context; the auxiliary target asks the s-token's
    representation to carry that identification. 0: no auxiliary head (the recipes before it)"""
    aux_parameter_weights: dict[str, float] = field(default_factory=dict)
    """parameter name (plant.parameters.PARAMETER_NAMES) -> weight of its term in the auxiliary loss, the
    others 1 (the loss stays the mean over the parameters, so a weight w makes that parameter count w
    times as much as one left out). With 70 parameters alike, the flag of an aileron jam is 1/70 of the
    head's loss, though it is what tells a jam from a semi-wing's lift loss, which the student
    otherwise confuses (README, "What the remaining label gap is"). {}: every parameter alike"""
    self_history: float = 0.0
    """share of each batch's windows whose command history (the a-tokens) is the recorded one plus the
    network's own one-step errors: a no-gradient pass over the window first predicts every step's command
    from the recorded history, and each recorded command a_t becomes clip(a_t + pred_t - label_t), the
    command this network would have flown there, before the pass that learns. The network leans on its
    last commands (workflows label-gap --label-history: with the teacher's commands as its history its
    gap at its own states is about half its own), so an error it makes is carried on by the commands it
    conditions on next; trained on histories that carry its own errors, it learns the step from them to
    the label. 0: the recorded history only (the RNG draws nothing, so a run is what it was)"""
    history_dropout: float = 0.0
    """probability that each command token of a training window (an a-token, a_t, which every later
    step's prediction sees) is dropped: its embedding carries no command, only the a-token's type
    embedding (DecisionTransformer.forward's ``action_keep``). The network leans on its last commands,
    and noise on them reads as a fault (README, "What the remaining label gap is"); a dropped token is
    no wrong command, only a missing one, so the step must come from the states and the commands kept.
    Training only: the step model and the FMU always see every command. The kept commands' anchor sees
    the whole history. 0: every token kept (the RNG draws nothing, so a run is what it was)"""
    precision: str = "fp32"
    """the forward pass's arithmetic (PRECISIONS): fp32, or bf16 (torch.autocast to bfloat16 on the CPU's
    matrix units: the DT's and the kept commands' anchor's matrix products in bfloat16 with float32
    accumulation; the weights, their gradients, the optimizer, the losses and the Lyapunov hinge stay
    float32). benchmarks/train_step.py measures both in one run. The exported step model is float32
    either way"""
    checkpoint_every: int = 200
    seed: int = 0
    device: str = "auto"

    def __post_init__(self) -> None:
        if not (isinstance(self.self_history, (int, float)) and 0.0 <= self.self_history <= 1.0):
            raise ValueError(f"self_history: {self.self_history!r} is not in [0, 1]")
        if not (isinstance(self.history_dropout, (int, float)) and 0.0 <= self.history_dropout < 1.0):
            raise ValueError(f"history_dropout: {self.history_dropout!r} is not in [0, 1)")
        if self.precision not in PRECISIONS:
            raise ValueError(f"precision: {self.precision!r} is not one of {', '.join(PRECISIONS)}")
        if not 0.0 <= self.aux_weight < float("inf"):
            raise ValueError(f"aux_weight {self.aux_weight!r} must be >= 0 and finite")
        if self.aux_parameter_weights and self.aux_weight == 0:
            raise ValueError("aux_parameter_weights weigh the auxiliary head's loss; they need aux_weight > 0")
        for name, w in self.aux_parameter_weights.items():
            if name not in PARAMETER_NAMES:
                raise ValueError(f"aux_parameter_weights: {name!r} is not a parameter of the plant "
                                 "(plant.parameters.PARAMETER_NAMES)")
            if not (isinstance(w, (int, float)) and 0.0 <= w < float("inf")):
                raise ValueError(f"aux_parameter_weights: {name}: {w!r} must be >= 0 and finite")
        for surface, w in self.jammed_label_weights.items():
            if surface not in SURFACES:
                raise ValueError(f"jammed_label_weights: {surface!r} is not one of {', '.join(SURFACES)} "
                                 "(a surface that can jam)")
            if not (isinstance(w, (int, float)) and 0.0 <= w <= 1.0):
                raise ValueError(f"jammed_label_weights: {surface}: {w!r} is not in [0, 1]")
        for name in self.kept_commands:
            if name not in COMMANDS:
                raise ValueError(f"kept_commands: {name!r} is not one of {', '.join(COMMANDS)}")
        if len(set(self.kept_commands)) != len(self.kept_commands):
            raise ValueError(f"kept_commands: {list(self.kept_commands)!r} names a command twice")
        if len(self.kept_commands) == len(COMMANDS):
            raise ValueError("kept_commands: every command kept leaves nothing to learn")
        w = self.kept_command_weight
        if not (isinstance(w, (int, float)) and 0.0 < w < float("inf")):
            raise ValueError(f"kept_command_weight: {w!r} must be > 0 and finite")


RL_AGENTS = ("rl", "rl_dr", "fcs_rl")
"""the paper's RL baselines (training/rl_env.py): rl on the nominal airframe, rl_dr under the paper's
randomization, fcs_rl the FCS with an RL gain scheduler, also under the randomization"""
RL_ALGORITHMS = ("sac", "recurrent_ppo")
DEFAULT_ALGORITHM = {"rl": "sac", "rl_dr": "recurrent_ppo", "fcs_rl": "recurrent_ppo"}
"""why each (training/train_rl.py): the nominal airframe is close to an MDP, where an off-policy
memoryless agent is the sample-efficient choice; under randomization the airframe is hidden, so the
policy needs memory (the paper's DreamerV3 has its recurrent state)"""


@dataclass(frozen=True)
class TrainRLConfig:
    """One RL baseline's training (stable-baselines3 / sb3-contrib); keys of a pipeline's ``rl:`` stage."""

    agent: str = "rl"
    """rl | rl_dr | fcs_rl (RL_AGENTS)"""
    algorithm: str = ""
    """sac | recurrent_ppo; empty: the agent's default (DEFAULT_ALGORITHM)"""
    timesteps: int = 300_000
    """environment steps (0.1 s each) to train for, over all parallel environments"""
    seed: int = 0
    n_envs: int = 1
    """parallel environments (more than 1: one process each, spawned)"""
    episode_steps: int = 1000
    """training episode length in 0.1 s steps (paper: 1,000)"""
    normalization_episodes: int = 10
    """FCS-flown episodes of the agent's environment whose feature mean and std normalize the observation
    (fixed before training, kept in the checkpoint and the exported graph)"""
    gamma: float = 0.99
    learning_rate: float = 3e-4
    batch_size: int = 256
    """SAC: transitions per gradient step; RecurrentPPO: transitions per minibatch"""
    hidden: int = 256
    """width of the two hidden layers of SAC's actor and critics; RecurrentPPO: its 2 x 64 heads stay"""
    lstm_hidden: int = 128
    """RecurrentPPO: width of the actor's (and the critic's) LSTM"""
    buffer_size: int = 300_000
    """SAC: replay buffer transitions (kept with each checkpoint)"""
    learning_starts: int = 10_000
    """SAC: uniformly random steps before the first gradient step"""
    tau: float = 0.005
    """SAC: target network update rate"""
    train_freq: int = 1
    gradient_steps: int = 1
    """SAC: gradient steps after every train_freq environment steps"""
    n_steps: int = 2048
    """RecurrentPPO: steps per environment per rollout"""
    n_epochs: int = 10
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    log_std_init: float = -1.0
    """RecurrentPPO: initial log std of the Gaussian policy (-1: 0.37 of a command's half range)"""
    gain_scale_max: float = 2.0
    """fcs_rl: each loop's gain scale lies in [1 / gain_scale_max, gain_scale_max] (2: [0.5, 2])"""
    checkpoint_every: int = 50_000
    """environment steps between checkpoints (and at the end)"""
    device: str = "cpu"

    def __post_init__(self) -> None:
        if self.agent not in RL_AGENTS:
            raise ValueError(f"agent {self.agent!r} is not one of {', '.join(RL_AGENTS)}")
        if self.algorithm and self.algorithm not in RL_ALGORITHMS:
            raise ValueError(f"algorithm {self.algorithm!r} is not one of {', '.join(RL_ALGORITHMS)}")
        for name in ("timesteps", "n_envs", "episode_steps", "batch_size", "hidden", "lstm_hidden", "buffer_size",
                     "train_freq", "gradient_steps", "n_steps", "n_epochs", "checkpoint_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be >= 1")
        if self.normalization_episodes < 1:
            raise ValueError(f"normalization_episodes = {self.normalization_episodes!r} must be >= 1")
        if not 0.0 < self.gamma < 1.0:
            raise ValueError(f"gamma = {self.gamma!r} must be in (0, 1)")
        if not 1.0 < self.gain_scale_max <= 10.0:
            raise ValueError(f"gain_scale_max = {self.gain_scale_max!r} must be in (1, 10]")

    @property
    def resolved_algorithm(self) -> str:
        return self.algorithm or DEFAULT_ALGORITHM[self.agent]
