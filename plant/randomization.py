"""Domain randomization of the paper (Table "Domain Randomization Ranges") as data, and a seeded
sampler that draws at reset and again periodically within an episode.

The paper draws every row of its table at once. For 9 of its 17 rows the design value sits at an
end of the range, so such draws almost never come near the design airframe, nor near a real fault,
which moves a few parameters. ``AirframeMix`` chooses the joint distribution on purpose: a share of
draws is the design airframe itself, a share perturbs only a few rows (each within the paper's
range, the rest at design values), and the rest are the paper's all-rows draws. Beyond the paper's
table, a share ``jam`` of the episodes jams the rudder at a random time and deflection: a fault no
row of the table can express (a lost surface and a standing moment at once), which a student must
learn to identify in context from its commands and the response. A share ``engine`` of the
episodes loses engine thrust the same way (a random time, a random remaining thrust from none, the
engine out, to ``engine_max_scale``): the throttle stops working, and holding altitude at the
set-point speed becomes impossible, so the student must trade height for airspeed. A share ``wing``
damages one semi-wing at a random time: the paper's semi-wing damage model at a random lift loss and
side (WING_DAMAGE_LOSS).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from plant import parameters
from plant.errors import InvalidValueError
from plant.faults import SCENARIOS


@dataclass(frozen=True)
class RandomizationRange:
    names: tuple[str, ...]
    kind: str  # "scale" multiplies the default; "additive" adds to it
    low: float
    high: float


def _s(*coefs: str) -> tuple[str, ...]:
    return tuple(f"scale.{c}" for c in coefs)


# The paper's table, row by row. Its C_Lq-dot, C_Yp-dot, C_np-dot, C_Yr-dot are the rate derivatives
# CLq, CYp, Cnp, CYr of its own force build-up.
PAPER_TABLE: tuple[RandomizationRange, ...] = (
    RandomizationRange(_s("CLalpha", "CLq", "CLadot"), "scale", 0.6, 1.0),
    RandomizationRange(_s("CD0", "CDi"), "scale", 1.0, 3.0),
    RandomizationRange(_s("CDmach"), "scale", 1.0, 2.0),
    RandomizationRange(_s("CDbeta"), "scale", 1.0, 3.0),
    RandomizationRange(_s("CYb"), "scale", 0.5, 3.0),
    RandomizationRange(_s("CYp", "Clb", "Clp", "Clr", "Cna", "Cnb", "Cnp"), "scale", 0.5, 3.0),
    RandomizationRange(_s("CYr"), "scale", 0.5, 2.0),
    RandomizationRange(("bias.Cm0",), "additive", -0.02, 0.001),
    RandomizationRange(_s("Cmalpha"), "scale", 0.5, 1.5),
    RandomizationRange(_s("Cmq"), "scale", 1.0, 3.0),
    RandomizationRange(_s("Cmadot"), "scale", 1.0, 1.5),
    RandomizationRange(("bias.Cl0", "bias.Cn0"), "additive", -0.02, 0.009),
    RandomizationRange(_s("Cnr"), "scale", 0.5, 1.0),
    RandomizationRange(_s("CLde", "CDde", "Cmde", "Clda", "Cnda"), "scale", 0.5, 1.0),
    RandomizationRange(_s("Cldr", "Cndr", "CYdr"), "scale", 0.0, 1.0),
    RandomizationRange(("cg.x", "cg.y", "cg.z"), "scale", 0.70, 1.30),
    RandomizationRange(("weight",), "scale", 0.70, 1.05),
)


def _check_table(table: tuple[RandomizationRange, ...]) -> None:
    for row in table:
        for n in row.names:
            parameters.check_name(n)


_check_table(PAPER_TABLE)


JAM_SURFACES = ("rudder",)
"""surfaces a jam episode may jam by default. The rudder: with jams of the aileron over its whole
range the anchored teacher itself loses most flights from 0.4 of travel on (measured: 11 of 18
aileron-jam flights of 0.1-0.7 crashed, 2 of 22 rudder-jam flights), and data of a failing teacher
teaches failure. Aileron jams of a smaller range are AirframeMix.jam_aileron's, off by default, so
that by default they stay a fault kind training never sees (the held-out jammed_aileron). Even at
0.1-0.3 of travel the anchored teacher loses 13 of 30 such flights on the shipped mixture of
airframes (2 of 20 at 0.1-0.2 on the design airframe): no expert data draws them; the DAgger
rounds of train_dt_aux_ail.yaml do (the student flies, the teacher only labels)."""
JAM_MIN_NORM = 0.1
"""smallest jam deflection, normalized"""
JAM_ONSET_S = (5.0, 60.0)
"""range of the jam's onset time within the episode (uniform)"""
ENGINE_ONSET_S = JAM_ONSET_S
"""range of the engine fault's onset time within the episode (uniform)"""
DIHEDRAL_NAMES = ("scale.Clb", "scale.Clr")
"""the rolling moments of sideslip and of yaw rate, which a damaged semi-wing weakens or reverses"""
DIHEDRAL_MAX_SCALE = 0.5
"""largest scale of a dihedral fault: the low end of the table's range of these rows"""
DIHEDRAL_ONSET_S = JAM_ONSET_S
"""range of the dihedral fault's onset time within the episode (uniform)"""
WING_DAMAGE_LOSS = 0.3
"""the lift loss of the damaged semi-wing of the paper's model (plant/faults.py, damaged_wing: 0.7
CLalpha). A wing fault of lift loss f moves each of that scenario's parameters linearly by f / 0.3 of
its change (so 0.3 is the matrix's fault itself), on the right or the left semi-wing: a left one
flips the sign of the rolling and yawing moments it adds (bias.Cl0, bias.Cn0)"""
WING_DAMAGE = SCENARIOS["damaged_wing"].parameters
WING_MAX_LOSS = 0.6
"""largest lift loss a wing fault may be given (at 0.6 CLalpha falls to 0.4 and Clb to -3 times its value)"""
WING_ONSET_S = JAM_ONSET_S
"""range of the wing fault's onset time within the episode (uniform)"""


@dataclass(frozen=True)
class AirframeMix:
    """Joint distribution of a draw over the table's rows. The default is the paper's: every row at once."""

    design: float = 0.0
    """share of draws that are the design airframe (no row perturbed)"""
    sparse: float = 0.0
    """share of draws that perturb 1..``sparse_rows`` rows, chosen uniformly, each uniform in its range"""
    sparse_rows: int = 3
    """most rows a sparse draw perturbs"""
    jam: float = 0.0
    """share of episodes in which one surface of JAM_SURFACES jams at a random time (uniform in
    JAM_ONSET_S) and stays jammed to the episode's end, across redraws of the airframe, at a normalized
    deflection of random sign and magnitude uniform in [JAM_MIN_NORM, jam_max_norm]"""
    jam_max_norm: float = 0.7
    jam_aileron: float = 0.0
    """share of the jam episodes that jam the aileron instead, at a deflection of random sign and
    magnitude uniform in [JAM_MIN_NORM, jam_aileron_max_norm]; 0 (the default) draws nothing more, so
    a mix without aileron jams draws what it drew before"""
    jam_aileron_max_norm: float = 0.3
    engine: float = 0.0
    """share of the episodes without a jam whose engine loses thrust at a random time (uniform in
    ENGINE_ONSET_S) to the episode's end, across redraws of the airframe: engine.thrust_scale uniform
    in [0, engine_max_scale] (0 is the engine out)"""
    engine_max_scale: float = 0.7
    dihedral: float = 0.0
    """share of the episodes with neither a jam nor an engine fault whose dihedral effect weakens or
    reverses at a random time (uniform in DIHEDRAL_ONSET_S) to the episode's end, across redraws of the
    airframe: each of DIHEDRAL_NAMES uniform in [dihedral_min_scale, DIHEDRAL_MAX_SCALE], below the
    table's range (a fault family beyond the paper's table; 0, the default, draws nothing more)"""
    dihedral_min_scale: float = -1.5
    wing: float = 0.0
    """share of the episodes, drawn before every other fault, in which one semi-wing is damaged at a
    random time (uniform in WING_ONSET_S) to the episode's end, across redraws of the airframe: a lift
    loss uniform in [wing_min_loss, wing_max_loss] on either side (WING_DAMAGE_LOSS); 0, the default,
    draws nothing more. It contains the matrix's damaged_wing (0.3, right), which then stops being a
    fault the student never trained on"""
    wing_min_loss: float = 0.06
    wing_max_loss: float = 0.36

    def __post_init__(self) -> None:
        for name in ("design", "sparse"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0.0 <= v <= 1.0):
                raise InvalidValueError(f"airframe mix: {name} = {v!r} must be in [0, 1]")
        if self.design + self.sparse > 1.0 + 1e-12:
            raise InvalidValueError(f"airframe mix: design + sparse = {self.design + self.sparse:g} must be <= 1")
        if not (np.isfinite(self.jam) and 0.0 <= self.jam <= 1.0):
            raise InvalidValueError(f"airframe mix: jam = {self.jam!r} must be in [0, 1]")
        if not (np.isfinite(self.jam_max_norm) and JAM_MIN_NORM <= self.jam_max_norm <= 1.0):
            raise InvalidValueError(
                f"airframe mix: jam_max_norm = {self.jam_max_norm!r} must be in [{JAM_MIN_NORM:g}, 1]")
        if not (np.isfinite(self.jam_aileron) and 0.0 <= self.jam_aileron <= 1.0):
            raise InvalidValueError(f"airframe mix: jam_aileron = {self.jam_aileron!r} must be in [0, 1]")
        if not (np.isfinite(self.jam_aileron_max_norm) and JAM_MIN_NORM <= self.jam_aileron_max_norm <= 1.0):
            raise InvalidValueError(f"airframe mix: jam_aileron_max_norm = {self.jam_aileron_max_norm!r} "
                                    f"must be in [{JAM_MIN_NORM:g}, 1]")
        if not (np.isfinite(self.engine) and 0.0 <= self.engine <= 1.0):
            raise InvalidValueError(f"airframe mix: engine = {self.engine!r} must be in [0, 1]")
        if not (np.isfinite(self.engine_max_scale) and 0.0 <= self.engine_max_scale < 1.0):
            raise InvalidValueError(
                f"airframe mix: engine_max_scale = {self.engine_max_scale!r} must be in [0, 1)")
        if not (np.isfinite(self.dihedral) and 0.0 <= self.dihedral <= 1.0):
            raise InvalidValueError(f"airframe mix: dihedral = {self.dihedral!r} must be in [0, 1]")
        if not (np.isfinite(self.dihedral_min_scale) and -3.0 <= self.dihedral_min_scale < DIHEDRAL_MAX_SCALE):
            raise InvalidValueError(f"airframe mix: dihedral_min_scale = {self.dihedral_min_scale!r} "
                                    f"must be in [-3, {DIHEDRAL_MAX_SCALE:g})")
        if not (np.isfinite(self.wing) and 0.0 <= self.wing <= 1.0):
            raise InvalidValueError(f"airframe mix: wing = {self.wing!r} must be in [0, 1]")
        if not (np.isfinite(self.wing_min_loss) and 0.0 < self.wing_min_loss <= WING_MAX_LOSS):
            raise InvalidValueError(f"airframe mix: wing_min_loss = {self.wing_min_loss!r} "
                                    f"must be in (0, {WING_MAX_LOSS:g}]")
        if not (np.isfinite(self.wing_max_loss) and self.wing_min_loss <= self.wing_max_loss <= WING_MAX_LOSS):
            raise InvalidValueError(f"airframe mix: wing_max_loss = {self.wing_max_loss!r} "
                                    f"must be in [wing_min_loss, {WING_MAX_LOSS:g}]")
        if not 1 <= self.sparse_rows <= len(PAPER_TABLE):
            raise InvalidValueError(
                f"airframe mix: sparse_rows = {self.sparse_rows!r} must be in 1..{len(PAPER_TABLE)}")

    @property
    def all_rows(self) -> float:
        """share of the paper's all-rows draws"""
        return max(0.0, 1.0 - self.design - self.sparse)


PAPER_MIX = AirframeMix()


def _draw_rows(rng: np.random.Generator, rows) -> dict[str, float]:
    out: dict[str, float] = {}
    for row in rows:
        for n in row.names:
            out[n] = float(rng.uniform(row.low, row.high))
    return out


def sample(rng: np.random.Generator, table: tuple[RandomizationRange, ...] = PAPER_TABLE,
           mix: AirframeMix = PAPER_MIX) -> dict[str, float]:
    """One draw of parameter overrides (absent names keep their design value). With the paper's mix,
    every parameter in the table independently uniform in its range (and no other random number
    drawn, so draws of the paper's distribution stay what they were)."""
    if mix.design == 0.0 and mix.sparse == 0.0:
        return _draw_rows(rng, table)
    u = float(rng.random())
    if u < mix.design:
        return {}
    if u < mix.design + mix.sparse:
        k = int(rng.integers(1, min(mix.sparse_rows, len(table)) + 1))
        chosen = np.sort(rng.choice(len(table), size=k, replace=False))
        return _draw_rows(rng, [table[i] for i in chosen])
    return _draw_rows(rng, table)


def _draw_jam(mix: AirframeMix, rng: np.random.Generator) -> dict[str, float]:
    if mix.jam_aileron > 0.0 and float(rng.random()) < mix.jam_aileron:
        surface, most = "aileron", mix.jam_aileron_max_norm
    else:
        surface, most = JAM_SURFACES[int(rng.integers(len(JAM_SURFACES)))], mix.jam_max_norm
    sign = 1.0 if rng.random() < 0.5 else -1.0
    return {f"{surface}.jam": 1.0, f"{surface}.jam_norm": sign * float(rng.uniform(JAM_MIN_NORM, most))}


def _draw_wing(mix: AirframeMix, rng: np.random.Generator) -> dict[str, float]:
    s = float(rng.uniform(mix.wing_min_loss, mix.wing_max_loss)) / WING_DAMAGE_LOSS
    side = 1.0 if rng.random() < 0.5 else -1.0
    out: dict[str, float] = {}
    for name, value in WING_DAMAGE.items():
        if name in parameters.ADDITIVE:
            out[name] = side * s * value
        else:  # every other parameter of the model is a scale
            out[name] = 1.0 + s * (value - 1.0)
    return out


@dataclass(frozen=True)
class FaultFamily:
    """A fault kind of the training flights: from a random onset time to the episode's end, across
    redraws of the airframe. An episode draws at most one; each family takes its share of the episodes
    that the families before it in FAULT_FAMILIES left (a share of 0 draws no random number, so a mix
    without it draws what it drew before)."""

    kind: str
    share: Callable[[AirframeMix], float]
    draw: Callable[[AirframeMix, np.random.Generator], dict[str, float]]
    """the parameter overrides of one episode's fault"""
    onset_s: tuple[float, float]
    """range of the onset time within the episode (uniform)"""


FAULT_FAMILIES = (
    FaultFamily("wing", lambda m: m.wing, _draw_wing, WING_ONSET_S),
    FaultFamily("jam", lambda m: m.jam, _draw_jam, JAM_ONSET_S),
    FaultFamily("engine", lambda m: m.engine,
                lambda m, rng: {"engine.thrust_scale": float(rng.uniform(0.0, m.engine_max_scale))}, ENGINE_ONSET_S),
    FaultFamily("dihedral", lambda m: m.dihedral,
                lambda m, rng: {n: float(rng.uniform(m.dihedral_min_scale, DIHEDRAL_MAX_SCALE))
                                for n in DIHEDRAL_NAMES},
                DIHEDRAL_ONSET_S),
)
"""the training fault families, in the order an episode draws them (AirframeMix: wing, jam, engine, dihedral)"""


class DomainRandomizer:
    """Draws a randomized airframe at reset and redraws it every ``resample_period_s``.

    Redraws are what the paper does ("values are periodically changed throughout episodes"); the
    period is ours: 20 s, a few times the slowest closed-loop mode, so the policy sees both
    adaptation transients and settled flight within a 100 s episode.
    """

    def __init__(self, resample_period_s: float = 20.0, table: tuple[RandomizationRange, ...] = PAPER_TABLE,
                 enabled: bool = True, mix: AirframeMix = PAPER_MIX):
        self.resample_period_s = float(resample_period_s)
        self.table = table
        self.mix = mix
        self.enabled = enabled
        self._rng = np.random.default_rng(0)
        self._next_t = float("inf")
        self.current: dict[str, float] = {}

    def reset(self, rng: np.random.Generator) -> dict[str, float]:
        self._rng = rng
        self.current = sample(rng, self.table, self.mix) if self.enabled else {}
        self._next_t = self.resample_period_s if self.enabled and self.resample_period_s > 0 else float("inf")
        self._fault, self._fault_kind, self._fault_t, self._fault_on = {}, "", float("inf"), False
        for family in FAULT_FAMILIES if self.enabled else ():
            share = family.share(self.mix)
            if share > 0.0 and float(rng.random()) < share:
                self._fault = family.draw(self.mix, rng)
                self._fault_kind, self._fault_t = family.kind, float(rng.uniform(*family.onset_s))
                break
        return dict(self.current)

    @property
    def jam(self) -> dict[str, float]:
        """This episode's jam (empty if none) and its onset time in s."""
        return dict(self._fault, onset_s=self._fault_t) if self._fault_kind == "jam" else {}

    @property
    def engine_fault(self) -> dict[str, float]:
        """This episode's engine fault (empty if none) and its onset time in s."""
        return dict(self._fault, onset_s=self._fault_t) if self._fault_kind == "engine" else {}

    @property
    def dihedral_fault(self) -> dict[str, float]:
        """This episode's dihedral fault (empty if none) and its onset time in s."""
        return dict(self._fault, onset_s=self._fault_t) if self._fault_kind == "dihedral" else {}

    @property
    def wing_fault(self) -> dict[str, float]:
        """This episode's wing fault (empty if none) and its onset time in s."""
        return dict(self._fault, onset_s=self._fault_t) if self._fault_kind == "wing" else {}

    def update(self, t_s: float) -> dict[str, float] | None:
        """New draw if the period elapsed at time ``t_s`` or the episode's fault sets in, else None."""
        onset = bool(self._fault) and not self._fault_on and t_s + 1e-9 >= self._fault_t
        if t_s + 1e-9 < self._next_t and not onset:
            return None
        if t_s + 1e-9 >= self._next_t:
            self.current = sample(self._rng, self.table, self.mix)
            self._next_t += self.resample_period_s
        if onset:
            self._fault_on = True
        return dict(self.current, **(self._fault if self._fault_on else {}))
