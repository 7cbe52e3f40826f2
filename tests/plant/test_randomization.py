"""Domain randomization against the paper's table, and the parameter and control validation that
keeps bad numbers out of JSBSim."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant import parameters
from plant import properties as P
from plant.errors import InvalidValueError, SimulationError, UnknownParameterError
from plant.randomization import FAULT_FAMILIES, PAPER_MIX, PAPER_TABLE, AirframeMix, DomainRandomizer, sample
from plant.sim import Controls, InitialState, Simulator

# The paper's Table "Domain Randomization Ranges", transcribed independently of plant/randomization.py.
# Its C_Lq-dot, C_Yp-dot, C_np-dot, C_Yr-dot are the rate derivatives CLq, CYp, Cnp, CYr.
PAPER = {
    **{f"scale.{n}": (0.6, 1.0) for n in ("CLalpha", "CLq", "CLadot")},
    **{f"scale.{n}": (1.0, 3.0) for n in ("CD0", "CDi")},
    "scale.CDmach": (1.0, 2.0),
    "scale.CDbeta": (1.0, 3.0),
    "scale.CYb": (0.5, 3.0),
    **{f"scale.{n}": (0.5, 3.0) for n in ("CYp", "Clb", "Clp", "Clr", "Cna", "Cnb", "Cnp")},
    "scale.CYr": (0.5, 2.0),
    "bias.Cm0": (-0.02, 0.001),
    "scale.Cmalpha": (0.5, 1.5),
    "scale.Cmq": (1.0, 3.0),
    "scale.Cmadot": (1.0, 1.5),
    "bias.Cl0": (-0.02, 0.009),
    "bias.Cn0": (-0.02, 0.009),
    "scale.Cnr": (0.5, 1.0),
    **{f"scale.{n}": (0.5, 1.0) for n in ("CLde", "CDde", "Cmde", "Clda", "Cnda")},
    **{f"scale.{n}": (0.0, 1.0) for n in ("Cldr", "Cndr", "CYdr")},
    **{f"cg.{a}": (0.70, 1.30) for a in "xyz"},
    "weight": (0.70, 1.05),
}


def test_table_is_the_papers():
    table = {n: (row.low, row.high) for row in PAPER_TABLE for n in row.names}
    assert table == PAPER
    for row in PAPER_TABLE:
        assert row.kind == ("additive" if row.names[0].startswith("bias.") else "scale")


def test_samples_stay_in_range_and_cover_it():
    rng = np.random.default_rng(7)
    draws = [sample(rng) for _ in range(2000)]
    assert all(set(d) == set(PAPER) for d in draws)
    for name, (lo, hi) in PAPER.items():
        v = np.array([d[name] for d in draws])
        assert v.min() >= lo and v.max() <= hi, name
        span = hi - lo
        # uniform: 2000 draws reach within 1 % of both ends and average the midpoint
        assert v.min() < lo + 0.01 * span and v.max() > hi - 0.01 * span, name
        assert v.mean() == pytest.approx((lo + hi) / 2, abs=0.03 * span), name


def test_parameters_are_drawn_independently():
    rng = np.random.default_rng(3)
    draws = np.array([[d["scale.CLalpha"], d["scale.CLq"], d["weight"]] for d in (sample(rng) for _ in range(2000))])
    corr = np.corrcoef(draws.T)
    assert np.max(np.abs(corr - np.eye(3))) < 0.1  # one row of the table is not one shared draw


def test_sampling_is_reproducible_for_a_seed():
    a = sample(np.random.default_rng(42))
    b = sample(np.random.default_rng(42))
    c = sample(np.random.default_rng(43))
    assert a == b and a != c


def test_every_sample_is_a_valid_parameter_set():
    rng = np.random.default_rng(0)
    for _ in range(200):
        parameters.validate(sample(rng))


def test_randomizer_redraws_at_the_period():
    dr = DomainRandomizer(resample_period_s=2.0)
    first = dr.reset(np.random.default_rng(1))
    assert first == dr.current and first
    redraw_times = []
    for k in range(1, 71):  # 7 s at 10 Hz
        t = k * 0.1
        out = dr.update(t)
        if out is not None:
            redraw_times.append(round(t, 6))
            assert out == dr.current and out != first
    assert redraw_times == [2.0, 4.0, 6.0]


def test_randomizer_is_reproducible_and_can_be_disabled():
    seqs = []
    for _ in range(2):
        dr = DomainRandomizer(resample_period_s=1.0)
        seq = [dr.reset(np.random.default_rng(5))]
        seq += [dr.update(t) for t in (1.0, 2.0)]
        seqs.append(seq)
    assert seqs[0] == seqs[1]
    off = DomainRandomizer(resample_period_s=1.0, enabled=False)
    assert off.reset(np.random.default_rng(5)) == {}
    assert all(off.update(t) is None for t in (1.0, 2.0, 100.0))


# ------------------------------------------------------------------------- joint distribution (AirframeMix)

ROW_OF = {n: i for i, row in enumerate(PAPER_TABLE) for n in row.names}


def test_the_default_mix_is_the_papers_draw_number_for_number():
    # datasets collected before the mix existed must come out the same: no extra random number drawn
    assert sample(np.random.default_rng(11), mix=PAPER_MIX) == sample(np.random.default_rng(11))
    assert PAPER_MIX.all_rows == 1.0


def test_mixture_shares_and_sparse_rows():
    mix = AirframeMix(design=0.2, sparse=0.5, sparse_rows=3)
    rng = np.random.default_rng(4)
    draws = [sample(rng, mix=mix) for _ in range(4000)]
    n_rows = np.array([len({ROW_OF[n] for n in d}) for d in draws])
    assert np.mean(n_rows == 0) == pytest.approx(0.2, abs=0.025)
    assert np.mean(n_rows == len(PAPER_TABLE)) == pytest.approx(0.3, abs=0.025)
    sparse = n_rows[(n_rows > 0) & (n_rows < len(PAPER_TABLE))]
    assert len(sparse) / len(draws) == pytest.approx(0.5, abs=0.025)
    assert set(sparse.tolist()) == {1, 2, 3}  # 1..sparse_rows, each about a third
    assert np.bincount(sparse)[1:].min() > 0.28 * len(sparse)
    for d in draws:
        rows = {ROW_OF[n] for n in d}
        assert set(d) == {n for i in rows for n in PAPER_TABLE[i].names}  # a drawn row draws all its names
        for n, v in d.items():
            lo, hi = PAPER[n]
            assert lo <= v <= hi, n
        parameters.validate(d)
    # every row is chosen about equally often by the sparse draws
    counts = np.zeros(len(PAPER_TABLE))
    for d, k in zip(draws, n_rows, strict=True):
        if 0 < k < len(PAPER_TABLE):
            counts[list({ROW_OF[n] for n in d})] += 1
    assert counts.min() > 0.6 * counts.mean()


def test_env_draws_from_its_mix():
    from plant.env import EnvConfig, FtUavEnv

    env = FtUavEnv(EnvConfig(airframes=AirframeMix(design=1.0), episode_steps=5))
    try:
        env.reset(seed=3)
        assert env.dr.current == {}  # design airframe: randomized, but every draw is the design
        assert env.params == parameters.DEFAULTS
    finally:
        env.close()


def test_jam_episodes_jam_the_rudder_from_their_onset_and_across_redraws():
    from plant.randomization import JAM_MIN_NORM, JAM_ONSET_S

    mix = AirframeMix(design=0.15, sparse=0.65, jam=0.5, jam_max_norm=0.7)
    jams, norms = 0, []
    for seed in range(200):
        dr = DomainRandomizer(resample_period_s=20.0, mix=mix)
        first = dr.reset(np.random.default_rng(seed))
        assert "rudder.jam" not in first  # nothing is jammed at the start
        jam = dr.jam
        if not jam:
            assert all("rudder.jam" not in (dr.update(t) or {}) for t in np.arange(0.1, 100.0, 0.1))
            continue
        jams += 1
        assert JAM_ONSET_S[0] <= jam["onset_s"] <= JAM_ONSET_S[1]
        assert JAM_MIN_NORM <= abs(jam["rudder.jam_norm"]) <= 0.7
        norms.append(jam["rudder.jam_norm"])
        seen = []
        for t in np.arange(0.1, 100.0, 0.1):
            d = dr.update(float(t))
            if d is not None:
                seen.append((float(t), d))
        onset = [t for t, d in seen if d.get("rudder.jam") == 1.0]
        assert onset and abs(onset[0] - jam["onset_s"]) < 0.1 + 1e-9  # applied at its control step
        after = [d for t, d in seen if t >= onset[0]]
        assert len(after) >= 2 and all(d["rudder.jam_norm"] == jam["rudder.jam_norm"] for d in after)  # stays
        assert all("rudder.jam" not in d for t, d in seen if t < onset[0])
    assert jams / 200 == pytest.approx(0.5, abs=0.1)
    assert min(norms) < 0 < max(norms)  # either sign


def test_a_mix_without_jams_draws_as_before():
    # DomainRandomizer.reset draws no number for jams when the mix has none: old datasets stay the same
    a = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5))
    b = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.0, jam_max_norm=0.3))
    ra, rb = np.random.default_rng(9), np.random.default_rng(9)
    assert a.reset(ra) == b.reset(rb) and ra.random() == rb.random() and b.jam == {}


def test_engine_fault_episodes_lose_thrust_from_their_onset_and_never_also_jam():
    from plant.randomization import ENGINE_ONSET_S

    mix = AirframeMix(design=0.15, sparse=0.65, jam=0.3, engine=0.5, engine_max_scale=0.6)
    counts, scales = {"jam": 0, "engine": 0, "none": 0}, []
    for seed in range(300):
        dr = DomainRandomizer(resample_period_s=20.0, mix=mix)
        assert "engine.thrust_scale" not in dr.reset(np.random.default_rng(seed))
        fault = dr.engine_fault
        assert not (fault and dr.jam)  # one fault an episode
        counts["engine" if fault else "jam" if dr.jam else "none"] += 1
        seen = [(float(t), d) for t in np.arange(0.1, 100.0, 0.1) if (d := dr.update(float(t))) is not None]
        hit = [t for t, d in seen if "engine.thrust_scale" in d]
        if not fault:
            assert not hit
            continue
        assert ENGINE_ONSET_S[0] <= fault["onset_s"] <= ENGINE_ONSET_S[1]
        assert 0.0 <= fault["engine.thrust_scale"] <= 0.6
        scales.append(fault["engine.thrust_scale"])
        assert hit and abs(hit[0] - fault["onset_s"]) < 0.1 + 1e-9
        after = [d for t, d in seen if t >= hit[0]]
        assert len(after) >= 2 and all(d["engine.thrust_scale"] == fault["engine.thrust_scale"] for d in after)
    # the engine share applies to the episodes without a jam: 0.7 x 0.5 of them
    assert counts["jam"] / 300 == pytest.approx(0.3, abs=0.08)
    assert counts["engine"] / 300 == pytest.approx(0.35, abs=0.08)
    assert min(scales) < 0.1 and max(scales) > 0.5


def test_a_mix_without_engine_faults_draws_as_before():
    # with engine = 0 no number is drawn for it: the jam recipes' datasets stay the same
    a = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.2))
    b = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.2, engine=0.0, engine_max_scale=0.3))
    for seed in range(20):
        ra, rb = np.random.default_rng(seed), np.random.default_rng(seed)
        assert a.reset(ra) == b.reset(rb) and a.jam == b.jam and ra.random() == rb.random()
        assert b.engine_fault == {}


def test_aileron_jams_take_their_share_of_the_jams_within_their_own_range():
    from plant.randomization import JAM_MIN_NORM

    mix = AirframeMix(design=0.15, sparse=0.65, jam=0.6, jam_aileron=0.5, jam_aileron_max_norm=0.25)
    kinds, aileron = {"aileron": 0, "rudder": 0}, []
    for seed in range(300):
        dr = DomainRandomizer(resample_period_s=20.0, mix=mix)
        first = dr.reset(np.random.default_rng(seed))
        assert "aileron.jam" not in first and "rudder.jam" not in first
        jam = dr.jam
        if not jam:
            continue
        surface = "aileron" if "aileron.jam" in jam else "rudder"
        assert f"{'rudder' if surface == 'aileron' else 'aileron'}.jam" not in jam  # one surface a flight
        kinds[surface] += 1
        norm = abs(jam[f"{surface}.jam_norm"])
        assert JAM_MIN_NORM <= norm <= (0.25 if surface == "aileron" else 0.7)
        if surface == "aileron":
            aileron.append(jam["aileron.jam_norm"])
            later = [d for t in np.arange(0.1, 100.0, 0.1) if (d := dr.update(float(t))) is not None]
            assert later[-1]["aileron.jam"] == 1.0 and later[-1]["aileron.jam_norm"] == jam["aileron.jam_norm"]
    total = kinds["aileron"] + kinds["rudder"]
    assert total / 300 == pytest.approx(0.6, abs=0.08)
    assert kinds["aileron"] / total == pytest.approx(0.5, abs=0.1)
    assert min(aileron) < 0 < max(aileron) and max(abs(v) for v in aileron) > 0.2


def test_a_mix_without_aileron_jams_draws_as_before():
    # with jam_aileron = 0 no number is drawn for it: the rudder-jam recipes' datasets stay the same
    a = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3))
    b = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3, jam_aileron=0.0,
                                         jam_aileron_max_norm=0.2))
    for seed in range(30):
        ra, rb = np.random.default_rng(seed), np.random.default_rng(seed)
        assert a.reset(ra) == b.reset(rb) and a.jam == b.jam and a.engine_fault == b.engine_fault
        assert ra.random() == rb.random() and "aileron.jam" not in b.jam


def test_dihedral_faults_weaken_or_reverse_the_dihedral_only_in_flights_without_another_fault():
    from plant.randomization import DIHEDRAL_MAX_SCALE, DIHEDRAL_NAMES

    mix = AirframeMix(design=0.15, sparse=0.65, jam=0.3, engine=0.3, dihedral=0.6, dihedral_min_scale=-1.2)
    n_dihedral, scales = 0, []
    for seed in range(300):
        dr = DomainRandomizer(resample_period_s=20.0, mix=mix)
        first = dr.reset(np.random.default_rng(seed))
        fault = dr.dihedral_fault
        if not fault:
            continue
        n_dihedral += 1
        assert not dr.jam and not dr.engine_fault  # one fault a flight
        assert set(fault) == {*DIHEDRAL_NAMES, "onset_s"} and 5.0 <= fault["onset_s"] <= 60.0
        for n in DIHEDRAL_NAMES:
            assert -1.2 <= fault[n] <= DIHEDRAL_MAX_SCALE
            scales.append(fault[n])
            assert first.get(n, 1.0) != fault[n]  # not from the start
        later = [(t, d) for t in np.arange(0.1, 100.0, 0.1) if (d := dr.update(float(t))) is not None]
        onset = next(t for t, d in later if d.get(DIHEDRAL_NAMES[0]) == fault[DIHEDRAL_NAMES[0]])
        assert onset == pytest.approx(fault["onset_s"], abs=0.11)
        # it stays across the airframe's redraws, which draw these rows in the table's own range
        after = [d for t, d in later if t > onset + 1.0]
        assert all(d[n] == fault[n] for d in after for n in DIHEDRAL_NAMES)
        assert all(n not in d or d[n] != fault[n] for t, d in later if t < onset - 1.0 for n in DIHEDRAL_NAMES)
    # about 0.6 of the 0.7 * 0.7 of flights without a jam or an engine fault
    assert n_dihedral / 300 == pytest.approx(0.6 * 0.7 * 0.7, abs=0.08)
    assert min(scales) < 0.0 < max(scales)  # reversed and weakened both drawn


def test_a_mix_without_dihedral_faults_draws_as_before():
    a = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3, jam_aileron=0.3))
    b = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3, jam_aileron=0.3,
                                         dihedral=0.0, dihedral_min_scale=-0.5))
    for seed in range(30):
        ra, rb = np.random.default_rng(seed), np.random.default_rng(seed)
        assert a.reset(ra) == b.reset(rb) and a.jam == b.jam and a.engine_fault == b.engine_fault
        assert ra.random() == rb.random() and b.dihedral_fault == {}


def test_wing_faults_are_the_papers_semi_wing_model_at_a_random_loss_and_side():
    """A wing fault moves every parameter of the matrix's damaged_wing by loss / 0.3 of its change (the
    matrix's fault at 0.3 on the right), flips the added moments on the left wing, sets in at a random time and
    stays across redraws; a mix without it draws what it drew before."""
    from plant.faults import SCENARIOS
    from plant.randomization import WING_DAMAGE_LOSS

    mix = AirframeMix(design=0.15, sparse=0.65, jam=0.3, wing=0.5, wing_min_loss=0.1, wing_max_loss=0.3)
    model = SCENARIOS["damaged_wing"].parameters
    losses, sides, n = [], set(), 0
    for seed in range(200):
        dr = DomainRandomizer(resample_period_s=20.0, mix=mix)
        dr.reset(np.random.default_rng(seed))
        fault = dr.wing_fault
        if not fault:
            continue
        n += 1
        assert not dr.jam  # one fault a flight
        assert set(fault) == {*model, "onset_s"} and 5.0 <= fault["onset_s"] <= 60.0
        s = (1.0 - fault["scale.CLalpha"]) / (1.0 - model["scale.CLalpha"])  # the loss over the model's 0.3
        losses.append(s * WING_DAMAGE_LOSS)
        side = fault["bias.Cl0"] / (s * model["bias.Cl0"])
        assert side in (pytest.approx(1.0), pytest.approx(-1.0))
        sides.add(round(side))
        assert fault["bias.Cn0"] == pytest.approx(side * s * model["bias.Cn0"])
        for name, v in model.items():
            if name.startswith("scale."):
                assert fault[name] == pytest.approx(1.0 + s * (v - 1.0))
        later = [(t, d) for t in np.arange(0.1, 100.0, 0.1) if (d := dr.update(float(t))) is not None]
        after = [d for t, d in later if t > fault["onset_s"] + 0.2]
        assert after and all(d["scale.Clb"] == fault["scale.Clb"] for d in after)
        before = [d for t, d in later if t < fault["onset_s"] - 0.2]
        assert all(d.get(k) != fault[k] for d in before for k in ("bias.Cl0", "scale.Clb"))
    assert n / 200 == pytest.approx(0.5, abs=0.1)
    assert 0.1 - 1e-9 <= min(losses) and max(losses) <= 0.3 + 1e-9 and max(losses) - min(losses) > 0.1
    assert sides == {1, -1}
    a = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3))
    b = DomainRandomizer(mix=AirframeMix(design=0.1, sparse=0.5, jam=0.5, engine=0.3, wing=0.0, wing_max_loss=0.5))
    for seed in range(30):
        ra, rb = np.random.default_rng(seed), np.random.default_rng(seed)
        assert a.reset(ra) == b.reset(rb) and a.jam == b.jam and a.engine_fault == b.engine_fault
        assert ra.random() == rb.random() and b.wing_fault == {}


@pytest.mark.parametrize("kw", [{"design": -0.1}, {"sparse": 1.5}, {"design": 0.6, "sparse": 0.6},
                                {"sparse_rows": 0}, {"sparse_rows": 18}, {"design": float("nan")},
                                {"jam": 1.5}, {"jam_max_norm": 0.05}, {"jam_max_norm": float("nan")},
                                {"jam_aileron": 1.2}, {"jam_aileron": float("nan")}, {"jam_aileron_max_norm": 0.0},
                                {"jam_aileron_max_norm": 1.5},
                                {"engine": -0.5}, {"engine": float("inf")}, {"engine_max_scale": 1.0},
                                {"dihedral": 1.1}, {"dihedral": float("nan")}, {"dihedral_min_scale": 0.5},
                                {"dihedral_min_scale": -4.0}, {"wing": 1.5}, {"wing": float("nan")},
                                {"wing_min_loss": 0.0}, {"wing_max_loss": 0.7}, {"wing_max_loss": 0.05}])
def test_bad_mix_is_refused_with_its_key(kw):
    with pytest.raises(InvalidValueError, match=next(iter(kw)) if "design" not in kw or len(kw) == 1 else "design"):
        AirframeMix(**kw)


# ------------------------------------------------------------------------- parameter validation


def test_validate_fills_defaults():
    full = parameters.validate({"weight": 0.8})
    assert set(full) == set(parameters.PARAMETER_NAMES) and full["weight"] == 0.8
    assert full["scale.CLalpha"] == 1.0 and full["bias.Cm0"] == 0.0
    assert parameters.as_vector({})[parameters.PARAMETER_NAMES.index("weight")] == 1.0
    assert len(parameters.as_vector({})) == parameters.N_PARAMETERS


def test_validate_rejects_unknown_names():
    with pytest.raises(UnknownParameterError) as info:
        parameters.validate({"scale.CLbogus": 1.0})
    assert "scale.CLbogus" in str(info.value)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_validate_rejects_non_finite(bad):
    with pytest.raises(InvalidValueError, match="scale.Cmq"):
        parameters.validate({"scale.Cmq": bad})


@pytest.mark.parametrize(
    "params", [{"weight": 2.0}, {"gear": -0.1}, {"elevator.max_norm": 1.5}, {"scale.CD0": 11.0},
               {"elevator.min_norm": 0.5, "elevator.max_norm": 0.2}],
)
def test_validate_rejects_out_of_range(params):
    with pytest.raises(InvalidValueError):
        parameters.validate(params)


def test_mass_properties_keep_ballast_positive_over_the_weight_range():
    lo = parameters.validate({"weight": 0.70, "cg.x": 1.3})
    assert parameters.mass_properties(lo)[P.BALLAST_WEIGHT_LBS] > 0.0


@pytest.fixture
def flying():
    with Simulator() as s:
        s.initialize(InitialState(h_ft=10000.0, u_fps=300.0), Controls(elevator=0.02, throttle=0.5),
                     {"scale.CLalpha": 0.8})
        yield s


def test_non_finite_parameter_is_never_written_into_jsbsim(flying):
    with pytest.raises(InvalidValueError):
        flying.set_parameters({"scale.CLalpha": math.nan})
    assert flying.get(P.aero_scale("CLalpha")) == 0.8
    # nothing of a bad set is written, not even its good entries
    with pytest.raises(InvalidValueError):
        flying.set_parameters({"scale.CLalpha": 0.9, "scale.Cmq": math.inf})
    assert flying.get(P.aero_scale("CLalpha")) == 0.8
    assert flying.get(P.aero_scale("Cmq")) == 1.0
    assert flying.params["scale.CLalpha"] == 0.8
    with pytest.raises(UnknownParameterError):
        flying.set_parameters({"scale.CLalpha": 0.9, "aero/scale/CLalpha": 0.5})
    assert flying.get(P.aero_scale("CLalpha")) == 0.8


def test_set_parameters_resets_what_is_not_given(flying):
    flying.set_parameters({"weight": 0.9})
    assert flying.get(P.aero_scale("CLalpha")) == 1.0
    assert flying.params["weight"] == 0.9


def test_non_finite_controls_are_refused(flying):
    cmd = P.surface_cmd_norm("elevator")
    before = flying.get(cmd)
    for bad in (math.nan, math.inf):
        with pytest.raises(InvalidValueError):
            flying.set_controls(np.array([0.0, bad, 0.0, 0.5]))
        assert flying.get(cmd) == before
    with pytest.raises(InvalidValueError):
        flying.set_controls(np.array([0.0, 0.1, 0.0]))


def test_controls_are_clipped_to_their_ranges(flying):
    flying.set_controls(np.array([2.0, -3.0, 1.5, 1.7]))
    assert flying.get(P.surface_cmd_norm("aileron")) == 1.0
    assert flying.get(P.surface_cmd_norm("elevator")) == -1.0
    assert flying.get(P.THROTTLE_CMD_NORM) == 1.0
    flying.set_controls(np.array([0.0, 0.0, 0.0, -0.5]))
    assert flying.get(P.THROTTLE_CMD_NORM) == 0.0


def test_non_finite_wind_and_initial_state_are_refused(flying):
    with pytest.raises(InvalidValueError):
        flying.set_wind(np.array([0.0, math.nan, 0.0]))
    assert flying.get(P.WIND_EAST_FPS) == 0.0
    with Simulator() as s, pytest.raises(InvalidValueError, match="w_fps"):
        s.initialize(InitialState(h_ft=10000.0, u_fps=300.0, w_fps=math.nan), Controls())


def test_simulator_refuses_use_before_initialize():
    with Simulator() as s, pytest.raises(SimulationError, match="initialize"):
        s.advance()


def test_fault_families_take_their_shares_in_order_one_per_episode():
    """FAULT_FAMILIES: wing, jam, engine, then dihedral, each taking its share of the episodes the ones before
    left (wing 0.2; jam 0.5 of the rest; engine 0.3 of the other half; dihedral 0.5 of the rest), at most one
    fault an episode."""
    assert [f.kind for f in FAULT_FAMILIES] == ["wing", "jam", "engine", "dihedral"]
    r = DomainRandomizer(mix=AirframeMix(design=1.0, wing=0.2, jam=0.5, engine=0.3, dihedral=0.5))
    kinds = []
    for i in range(4000):
        r.reset(np.random.default_rng([i, 3]))
        found = [k for k, f in (("wing", r.wing_fault), ("jam", r.jam), ("engine", r.engine_fault),
                                ("dihedral", r.dihedral_fault)) if f]
        assert len(found) <= 1
        kinds.append(found[0] if found else "")
    share = {k: kinds.count(k) / len(kinds) for k in ("wing", "jam", "engine", "dihedral", "")}
    rest = 0.8
    expected = {"wing": 0.2, "jam": rest * 0.5, "engine": rest * 0.5 * 0.3, "dihedral": rest * 0.5 * 0.7 * 0.5,
                "": rest * 0.5 * 0.7 * 0.5}
    for k, v in expected.items():
        assert abs(share[k] - v) < 0.025, (k, share[k], v)
