"""Write artifacts/MODEL_CARD.md from the artifact manifest and a validation campaign's summary.

    python -m training.model_card --manifest artifacts/MANIFEST.json --summary runs/X/summary.json \
        [--ablation runs/Y/summary.json] [--training-ablation runs/Z/summary.json] \
        [--label-gap runs/gap.json] [--held-out runs/U/summary.json] --out artifacts/MODEL_CARD.md

Every number in the card comes from those files, so the card cannot drift from the artifacts.
``--ablation``: a lyapunov_ablation.yaml campaign's summary (controllers ``dt`` and
``dt_no_lyapunov``), tabulated as the card's Lyapunov ablation. ``--training-ablation``: a
training_ablation.yaml campaign's summary (the shipped DT and its recipe's arms, on the matrix and
the held-out faults). ``--label-gap``: ``workflows label-gap --json`` of the shipped DT.
``--held-out``: an unseen_faults.yaml campaign's summary.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.faults import get_scenario
from plant.randomization import DIHEDRAL_MAX_SCALE, WING_DAMAGE_LOSS, AirframeMix
from plant.signals import ACTION, CONTROLLER_INPUTS


def _cell(c: dict) -> str:
    return f"{c['return_mean']:.1f} ± {c['return_std']:.1f} ({100 * c['crash_rate']:.0f} %)"


def ablation_lines(ablation: dict, path: str) -> list[str]:
    """The Lyapunov ablation section: return and crash rate with and without the term per scenario."""
    arms = ("dt", "dt_no_lyapunov")
    rows = [(s, cells) for s, cells in ablation["scenarios"].items() if all(a in cells for a in arms)]
    if not rows:
        raise ValueError(f"{path}: no scenario has both controllers {arms[0]!r} and {arms[1]!r} "
                         "(a lyapunov_ablation.yaml campaign's summary.json)")
    better = sum(c["dt"]["return_mean"] > c["dt_no_lyapunov"]["return_mean"] for _, c in rows)
    lines = [f"## Lyapunov ablation (`{path}`, {ablation.get('episodes_per_cell', '?')} episodes per cell)", "",
             "The three-round form of the recipe trained with and without the Lyapunov term",
             "(train_dt_cpu1h.yaml and train_dt_cpu1h_nolyap.yaml, one training seed each; the shipped DT",
             "is the seven-round form), flown from the same test cases:", "",
             "| scenario | with the term | without |", "|---|---|---|"]
    lines += [f"| {s} | {_cell(c['dt'])} | {_cell(c['dt_no_lyapunov'])} |" for s, c in rows]
    lines += ["", f"With the term the return is higher in {better} of {len(rows)} scenarios."]
    return lines


TRAINING_ARMS = (
    ("dt", "shipped: airframe mixture, command tokens, rudder jams in 20 % of the training flights, an auxiliary "
           "head that predicts the airframe's parameters, twenty DAgger rounds (those of dt_fe, then rounds 16-20 "
           "with 30 % of the jams on the aileron and dihedral faults), the 0.3 / 0.7 weight average of rounds 15 "
           "and 18, chosen by a gate that also flies the trained fault families beyond the matrix, then polished "
           "(300 steps at a tenth of the rounds' learning rate on all the data, the Lyapunov hinge referenced to "
           "the label)"),
    ("dt_avg37", "the same average unpolished (shipped until the polish, 2026-12-24; `workflows export-round "
                 "train_dt.yaml --average 15:0.3,18:0.7`)"),
    ("dt_avg73", "the same rounds' 0.7 / 0.3 weight average, the pick of the gate that flew the matrix alone "
                 "(shipped until that gate flew the trained families too, 2026-12-24)"),
    ("dt_fe", "the same data without the head, fifteen DAgger rounds under the command margin (rudder jams in half "
              "the randomized flights from round 8, the centred jam label from 11, engine faults from 12, the fine "
              "error features from 13, the integral action from 15; train_dt_fe.yaml, shipped until 2026-12-24)"),
    ("dt_aux_round15", "dt_fe's recipe with the auxiliary head, its round 15 (train_dt_aux.yaml)"),
    ("dt_ail_round18", "the head's recipe with rounds 16-18 jamming the aileron in 30 % of the jams, round 18 "
                       "(train_dt_aux_ail.yaml)"),
    ("dt_dih_round18", "the same with dihedral faults in rounds 16-18 too, round 18, the one the shipped average "
                       "takes (train_dt_aux_dih.yaml)"),
    ("dt_nointegral", "dt_fe's round 14 without the integral action (train_dt_nointegral.yaml, shipped "
                      "before dt_fe)"),
    ("dt_round12", "the same recipe's round 12, without the fine error features (train_dt_jamlabel.yaml, "
                   "shipped until 2026-12-16)"),
    ("dt_plain", "the same data, ten DAgger rounds with a plain tanh (train_dt_plain.yaml)"),
    ("dt_margin", "the same data, ten DAgger rounds under the command margin (round 10 of train_dt_margin.yaml)"),
    ("dt_engine", "the margin arm plus a round with engine faults in 60 % of the unjammed flights "
                  "(train_dt_engine.yaml)"),
    ("dt_jam", "airframe mixture, command tokens, rudder jams in 20 % of the training flights, seven DAgger rounds"),
    ("dt_nojam", "airframe mixture, command tokens, no jams (shipped until 2026-12-16)"),
    ("dt_allrows40", "airframe mixture with 40 % all-rows draws, command tokens"),
    ("dt_no_command_tokens", "airframe mixture, a-tokens without command"),
    ("dt_paper_airframes", "paper's all-rows airframes, a-tokens without command (shipped earlier)"),
    ("fcs", "baseline FCS"),
    ("teacher_anchored", "privileged teacher"),
)


TRAINED_KIND = {"thrust_loss": "engine", "engine_out": "engine", "jammed_aileron": "aileron jam"}
"""scenarios outside the matrix that a recipe can bring into training, and the fault family that does"""


def trained_scenarios(dt: dict) -> frozenset[str]:
    """The held-out, engine and actuator scenarios inside the shipped DT's training family: the engine
    faults with engine-fault rounds or data, the jammed aileron with aileron jams in its data or rounds."""
    out = {"thrust_loss", "engine_out"} if engine_deviation(dt) else set()
    if aileron_jam_share(dt):
        out.add("jammed_aileron")
    return frozenset(out)


def aileron_jam_share(dt: dict) -> float:
    """The largest share of jams on the aileron in the expert data or any DAgger round (0: none)."""
    mix = dt.get("airframes") or {}
    shares = [float(mix.get("jam_aileron", 0.0)) if mix.get("jam") else 0.0]
    shares += [float(r.get("airframe_jam_aileron", 0.0)) for r in dt.get("dagger_rounds") or []
               if float(r.get("airframe_jam", 0.0)) > 0]
    return max(shares)


def training_ablation_lines(ablation: dict, path: str, trained: frozenset[str] = frozenset()) -> list[str]:
    """What each change of the recipe buys: every arm present in the campaign, per scenario, with the
    held-out faults marked; ``trained``: held-out, engine and actuator scenarios inside the shipped DT's
    training family (trained_scenarios: its engine-fault or aileron-jam data), marked as such instead."""
    from plant.faults import ENGINE_ACTUATOR_SCENARIOS, HELD_OUT_SCENARIOS

    arms = [(a, t) for a, t in TRAINING_ARMS if any(a in c for c in ablation["scenarios"].values())]
    if not any(a == "dt" for a, _ in arms) or len([a for a, _ in arms if a.startswith("dt")]) < 2:
        raise ValueError(f"{path}: a training ablation needs the shipped dt and at least one other DT arm "
                         "(a training_ablation.yaml campaign's summary.json)")
    lines = [f"## Training ablation (`{path}`, {ablation.get('episodes_per_cell', '?')} episodes per cell)", "",
             "Return mean ± std (crash rate) of each arm from the same test cases; held-out faults (never in",
             "training, its validation or the matrix) are marked *held out*, and the engine and actuator faults,",
             "*held out, engine/actuator* (those inside the shipped DT's engine-fault rounds: *engine, in "
             "training*). Arms: "
             + "; ".join(f"`{a}` {t}" for a, t in arms) + ".", "",
             "| scenario | " + " | ".join(f"`{a}`" for a, _ in arms) + " |", "|---|" + "---|" * len(arms)]
    for s, c in ablation["scenarios"].items():
        name = (f"{s} (*{TRAINED_KIND.get(s, 'fault')}, in training*)" if s in trained
                else f"{s} (*held out*)" if s in HELD_OUT_SCENARIOS
                else f"{s} (*held out, engine/actuator*)" if s in ENGINE_ACTUATOR_SCENARIOS else s)
        lines.append(f"| {name} | " + " | ".join(_cell(c[a]) if a in c else "-" for a, _ in arms) + " |")
    if "fcs" in dict(arms):
        cells = ablation["scenarios"].values()
        beats = sum(c["dt"]["return_mean"] >= c["fcs"]["return_mean"] for c in cells if "dt" in c and "fcs" in c)
        worse = [f"{s} ({100 * c['dt']['crash_rate']:.0f} % against {100 * c['fcs']['crash_rate']:.0f} %)"
                 for s, c in ablation["scenarios"].items()
                 if "dt" in c and "fcs" in c and c["dt"]["crash_rate"] > c["fcs"]["crash_rate"]]
        lines += ["", f"The shipped DT's return is at least the FCS's in {beats} of {len(ablation['scenarios'])} "
                  "scenarios of this table; "
                  + (f"it loses control more often than the FCS in {', '.join(worse)}: do not rely on it there."
                     if worse else "it loses control no more often than the FCS in any.")]
    for a, _ in arms:
        if a.startswith("dt_"):
            cells = [c for c in ablation["scenarios"].values() if "dt" in c and a in c]
            better = sum(c[a]["return_mean"] > c["dt"]["return_mean"] for c in cells)
            crashes = sum(c[a]["crash_rate"] > c["dt"]["crash_rate"] for c in cells)
            lines.append(f"`{a}` has a higher return than the shipped DT in {better} of {len(cells)} scenarios and "
                         f"more crashes in {crashes}.")
    return lines


def held_out_lines(campaign: dict, path: str, trained: frozenset[str] = frozenset()) -> list[str]:
    """The held-out faults of an unseen_faults.yaml campaign: every controller, and whether the DT
    crashes only where the FCS does. ``trained``: held-out scenarios inside the shipped DT's training
    family (trained_scenarios), shown marked and left out of the sentence about unseen faults."""
    from plant.faults import HELD_OUT_SCENARIOS

    rows = [(s, c) for s, c in campaign["scenarios"].items() if s in HELD_OUT_SCENARIOS and "dt" in c]
    if not rows:
        raise ValueError(f"{path}: no held-out fault flown by controller 'dt' (an unseen_faults.yaml summary.json)")
    ctrls = [c for c in ("dt", "fcs", "teacher_anchored") if all(c in cells for _, cells in rows)]
    lines = [f"## Held-out faults (`{path}`, {campaign.get('episodes_per_cell', '?')} episodes per cell)", "",
             "Faults never seen in training, its validation or the fault matrix (plant/faults.py",
             "HELD_OUT_SCENARIOS), from the same test cases:", "",
             "| fault | " + " | ".join(f"{c} return (crash %)" for c in ctrls) + " |", "|---|" + "---|" * len(ctrls)]
    marked = {s: f"{s} (*{TRAINED_KIND.get(s, 'fault')}, in training for this DT*)" for s in trained}
    lines += [f"| {marked.get(s, s)} | " + " | ".join(_cell(c[k]) for k in ctrls) + " |" for s, c in rows]
    unseen = [(s, c) for s, c in rows if s not in trained]
    if "fcs" in ctrls and unseen:
        worse_crash = [s for s, c in unseen if c["fcs"]["crash_rate"] == 0 and c["dt"]["crash_rate"] > 0]
        beats = sum(c["dt"]["return_mean"] >= c["fcs"]["return_mean"] for _, c in unseen)
        lines += ["", f"The DT's return is at least the FCS's in {beats} of {len(unseen)} held-out faults"
                  + (f" outside its training ({', '.join(s for s, _ in rows if s in trained)} is inside it)"
                     if len(unseen) < len(rows) else "") + "; "
                  + (f"it crashes where the FCS does not in {', '.join(worse_crash)}." if worse_crash
                     else "it crashes in none where the FCS crashes in none.")]
    return lines


def label_gap_lines(gap: dict, path: str) -> list[str]:
    """Mean |DT command - label| along the DT's own flights, by scenario: against the anchored teacher's
    label, and, where the DT was trained against another labeller (workflows.label_gap.TrainedLabeller:
    its integral term added, a jammed surface's label at its centre), against that one too. A surface the
    scenario jams is marked: its command moves nothing, so its gap says nothing. Where the probe recorded
    it, a last table gives the gap between what the two commands fly (each limited to the surface's
    travel under the fault), beside the share of the steps whose label lies beyond that travel."""
    rows = gap.get("scenarios") or {}
    if not rows:
        raise ValueError(f"{path}: no scenarios (the output of `workflows label-gap --json`)")
    first = next(iter(rows.values()))
    lab = first.get("trained_labeller")
    lines = [f"## Label gap along its own flights (`{path}`)", "",
             f"Mean |command - label| over every step the DT flew, {first['episodes']} test cases per scenario",
             "(`workflows label-gap`; normalized command units, surfaces in [-1, 1], throttle in [0, 1]; a jammed",
             "surface's command moves nothing and is left out of the largest gap)."]
    tables = [("mean_abs", "the anchored teacher's label")]
    goal = tables[0]  # the goal's measure
    if lab is not None:
        what = " and ".join(x for x in ("its integral term added along the flight" if lab["integral_action"] else "",
                                        "a jammed surface's own label at its centre"
                                        if lab["jammed_label"] == "center" else "") if x)
        tables.insert(0, ("mean_abs_trained", f"the label it was trained against (the anchored teacher's, {what})"))
    if all("mean_abs_flown" in r for r in rows.values()):
        tables.append(("mean_abs_flown", "the anchored teacher's label, on what the surfaces fly: the command and the "
                       "label each limited to the surface's travel under the fault (the saturated elevator's "
                       "+-0.05), a jammed surface's left out as it follows neither; the last column: the share of "
                       "the steps whose label asks for more than the travel, and the command's gap there"))
    for key, title in tables:
        flown = key == "mean_abs_flown"
        lines += ["", f"Against {title}:", "",
                  "| scenario | aileron | elevator | rudder | throttle | crashes |" + (" label beyond the travel |"
                                                                                      if flown else ""),
                  "|---|---|---|---|---|---|" + ("---|" if flown else "")]
        worst = (0.0, "")
        for s, r in rows.items():
            m = r[key]
            jammed = get_scenario(s).jammed_surfaces  # their gap says nothing
            cells = [f"{m[k]:.3f}" + (" (jammed)" if k in jammed else "") for k in ("aileron", "elevator", "rudder")]
            beyond = ""
            if flown:
                share, there = r.get("label_beyond_travel_share") or {}, r.get("gap_beyond_travel") or {}
                beyond = " " + (", ".join(f"{k} {share[k]:.1%}, {there[k]:.3f}" for k in SURFACE_CELLS
                                          if share.get(k) and there.get(k) is not None) or "-") + " |"
            lines.append(f"| {s} | " + " | ".join(cells) + f" | {m['throttle']:.3f} | {r['crashes']}/{r['episodes']} |"
                         + beyond)
            for k in ("aileron", "elevator", "rudder"):
                if k not in jammed and m[k] > worst[0]:
                    worst = (m[k], f"{k}, {s}")
        meets = sum(all(r[key][k] <= 0.03 for k in ("aileron", "elevator", "rudder")) for r in rows.values())
        goal_note = ("the goal, set on the commands (the table above): at most 0.03" if flown
                     else "the goal: at most 0.03")
        lines += ["", f"Largest surface gap in the table: {worst[0]:.3f} ({worst[1]}; {goal_note}); "
                  f"{meets} of {len(rows)} scenarios meet 0.03 on all three surfaces."]
    if all("by_phase" in r for r in rows.values()):
        lines += _label_gap_phase_lines(rows, goal)
        if all("reference_rms_error" in c for r in rows.values() for c in r["by_phase"].values()):
            lines += _label_gap_tracking_lines(rows, gap.get("reference") or first.get("reference") or "the reference")
    return lines


def _label_gap_tracking_lines(rows: dict, reference: str) -> list[str]:
    """The tracking beside the gap: RMS errors of the DT and of the reference controller on the same test
    cases, in the manoeuvre and in settled flight (workflows.label_gap: a steep label turns a small offset
    of the flown state into a large gap)."""
    fmt = lambda e: " / ".join("-" if e.get(k) is None else f"{e[k]:.1f}" for k in ("h_ft", "psi_deg", "vt_fps"))  # noqa: E731
    lines = ["", "Tracking along the same flights beside the gap: RMS altitude (ft) / heading (deg) / airspeed",
             f"(ft/s) against the set-points, the DT and, in brackets, {reference} flown on the same test cases.",
             "", f"| scenario | {PHASE_TITLES['manoeuvre']} | {PHASE_TITLES['settled']} |", "|---|---|---|"]
    tighter = {k: 0 for k in ("h_ft", "psi_deg", "vt_fps")}
    for s, r in rows.items():
        cells = []
        for p in ("manoeuvre", "settled"):
            c = r["by_phase"].get(p) or {}
            own, ref = c.get("rms_error") or {}, c.get("reference_rms_error") or {}
            cells.append(f"{fmt(own)} ({fmt(ref)})" if own and ref else "-")
        settled = r["by_phase"].get("settled") or {}
        own, ref = settled.get("rms_error") or {}, settled.get("reference_rms_error") or {}
        for k in tighter:
            tighter[k] += own.get(k) is not None and ref.get(k) is not None and own[k] <= ref[k]
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    lines += ["", f"In settled flight the DT's RMS error is at most {reference}'s in {tighter['h_ft']} of {len(rows)} "
              f"scenarios in altitude, {tighter['psi_deg']} in heading and {tighter['vt_fps']} in airspeed."]
    return lines


SURFACE_CELLS = ("aileron", "elevator", "rudder")
"""the surface channels of the card's label-gap tables"""

PHASE_TITLES = {"before_fault": "before the fault", "fault_to_change": "fault to set-point change",
                "manoeuvre": "40 s after the change", "settled": "settled (to the end)"}
"""workflows.label_gap.phase_bounds's phases, as the card's columns"""


def _label_gap_phase_lines(rows: dict, table: tuple[str, str]) -> list[str]:
    """Where along the flight the gap lies: the largest working-surface gap per phase of the test case."""
    key, title = table
    phases = list(next(iter(rows.values()))["by_phase"])
    lines = ["", f"By phase of the flight, against {title}: the largest gap of the working surfaces (the",
             "channel in brackets). A privileged teacher knows a fault's new trim at once; the student infers it",
             "from the flight, so its gap concentrates after the fault and in the manoeuvre.", "",
             "| scenario | " + " | ".join(PHASE_TITLES.get(p, p) for p in phases) + " |",
             "|---|" + "---|" * len(phases)]
    settled_meets = 0
    for s, r in rows.items():
        jammed = get_scenario(s).jammed_surfaces  # their gap says nothing
        cells = []
        for p in phases:
            m = r["by_phase"][p].get(key) or {}
            vals = [(m[k], k) for k in ("aileron", "elevator", "rudder") if k not in jammed and m.get(k) is not None]
            cells.append(f"{max(vals)[0]:.3f} ({max(vals)[1]})" if vals else "-")
            if p == "settled" and vals and max(vals)[0] <= 0.03:
                settled_meets += 1
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    if "settled" in phases:
        lines += ["", f"In settled flight {settled_meets} of {len(rows)} scenarios meet 0.03 on every working surface."]
    return lines


def _airframes(a: dict) -> str:
    mix = a.get("airframes")
    if not mix or (mix["design"] == 0 and mix["sparse"] == 0):
        return "the paper's domain randomization (every row of its table drawn at once)"
    from plant.randomization import AirframeMix

    rest = AirframeMix(**mix).all_rows
    jam = ""
    if mix.get("jam"):
        jam = (f", and in {100 * mix['jam']:.0f} % of the randomized episodes a rudder jam from a random time "
               f"(5-60 s) at a random deflection (0.1-{mix.get('jam_max_norm', 0.7):g} of its travel, either sign) "
               "to the episode's end")
        if mix.get("jam_aileron"):
            jam += (f", {100 * mix['jam_aileron']:.0f} % of those jams on the aileron instead "
                    f"(0.1-{mix.get('jam_aileron_max_norm', 0.3):g} of its travel)")
    if mix.get("wing"):
        jam += (f", and in {100 * mix['wing']:.0f} % of the randomized episodes a damaged semi-wing (lift loss "
                f"{mix.get('wing_min_loss', 0.06):g}-{mix.get('wing_max_loss', 0.36):g}, either side) "
                "from a random time")
    if mix.get("dihedral"):
        jam += (f", and in {100 * mix['dihedral']:.0f} % of the episodes without another fault a dihedral fault "
                f"(scale.Clb, scale.Clr in [{mix.get('dihedral_min_scale', -1.5):g}, 0.5]) from a random time")
    return (f"a mixture of airframes within the paper's randomization ranges ({100 * mix['design']:.0f} % design "
            f"airframe, {100 * mix['sparse']:.0f} % sparse draws of 1 to {mix['sparse_rows']} rows of the table, "
            f"{100 * rest:.0f} % the paper's all-rows draws; plant/randomization.py AirframeMix), redrawn every 20 s"
            + jam)


def jam_deviation(dt: dict) -> str:
    """The deviation bullet of a DT trained with rudder jams: the expert data's share of jammed
    episodes and the DAgger rounds' (their manifest entries carry it since the rounds may differ)."""
    share = float(dt["airframes"]["jam"])
    by_share: dict[float, list[int]] = {}
    for r in dt.get("dagger_rounds") or []:
        by_share.setdefault(float(r.get("airframe_jam", share)), []).append(int(r["round"]))

    def rounds(ids: list[int]) -> str:
        return f"round {ids[0]}" if len(ids) == 1 else f"rounds {ids[0]}-{ids[-1]}"

    where = [f"{100 * share:.0f} % of the randomized episodes of the expert data"]
    where += [f"{100 * v:.0f} % in DAgger {rounds(ids)}" for v, ids in by_share.items()]
    text = (f"Rudder jams in the training data ({', '.join(where)}): the paper's table cannot express a jam. "
            "The matrix's jammed_rudder lies inside this family, so for this student it is not an unseen fault; ")
    aileron = aileron_jam_share(dt)
    if not aileron:
        return text + "aileron jams stay unseen (the held-out jammed_aileron)."
    ids = [int(r["round"]) for r in dt.get("dagger_rounds") or [] if float(r.get("airframe_jam_aileron", 0.0)) > 0]
    mix = dt.get("airframes") or {}
    where = (["the expert data"] if mix.get("jam_aileron") else []) + (
        [f"DAgger round {ids[0]}" if len(ids) == 1 else f"DAgger rounds {ids[0]}-{ids[-1]}"] if ids else [])
    return text + (f"up to {100 * aileron:.0f} % of the jams are on the aileron ({' and '.join(where)}), so the "
                   "held-out jammed_aileron lies inside its training family too and is marked so in the tables.")


def engine_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose training flights lose engine thrust (DAgger rounds with
    ``airframe_engine``, or expert data whose mixture draws engine faults), or "" if none do."""
    share = float((dt.get("airframes") or {}).get("engine", 0.0))
    ids = [int(r["round"]) for r in dt.get("dagger_rounds") or [] if float(r.get("airframe_engine", share)) > 0]
    where = [f"{100 * share:.0f} % of the randomized episodes without a jam in the expert data"] if share else []
    if ids:
        shares = sorted({float(r.get("airframe_engine", share)) for r in dt["dagger_rounds"] if int(r["round"]) in ids})
        span = f"round {ids[0]}" if len(ids) == 1 else f"rounds {ids[0]}-{ids[-1]}"
        where.append(f"{' / '.join(f'{100 * v:.0f} %' for v in shares)} of those in DAgger {span}")
    if not where:
        return ""
    top = float((dt.get("airframes") or {}).get("engine_max_scale", AirframeMix.engine_max_scale))
    tops = sorted({float(r.get("airframe_engine_max_scale", top)) for r in dt.get("dagger_rounds") or []
                   if int(r["round"]) in ids} | ({top} if share else set()))
    return (f"Engine faults in the training data ({', '.join(where)}): from a random time the thrust scale "
            f"falls to a random value in [0, {' / '.join(f'{v:g}' for v in tops)}], 0 being the engine out; "
            "the paper's table has no engine row. "
            "The engine faults thrust_loss and engine_out lie inside this family, so for this student they are "
            "not unseen faults.")


def _fault_family_data(dt: dict, kind: str, of_data: str, of_rounds: str) -> tuple[float, list[dict], list[str]]:
    """A fault family's share in the expert data (its mixture's ``kind``), the DAgger rounds that draw it
    (``airframe_<kind>`` > 0) and the phrases that say where, or [] where none does."""
    mix = dt.get("airframes") or {}
    share = float(mix.get(kind, 0.0))
    rounds = [r for r in dt.get("dagger_rounds") or [] if float(r.get(f"airframe_{kind}", share)) > 0]
    where = [f"{100 * share:.0f} % {of_data} in the expert data"] if share else []
    if rounds:
        shares = sorted({float(r.get(f"airframe_{kind}", share)) for r in rounds})
        where.append(f"{' / '.join(f'{100 * v:.0f} %' for v in shares)} {of_rounds} in DAgger "
                     f"{_round_span([int(r['round']) for r in rounds])}")
    return share, rounds, where


def dihedral_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose training flights weaken or reverse the dihedral effect
    (DAgger rounds with ``airframe_dihedral``, or expert data whose mixture draws them), or "" if none do."""
    mix = dt.get("airframes") or {}
    share, rounds, where = _fault_family_data(dt, "dihedral", "of the randomized episodes without another fault",
                                              "of those")
    if not where:
        return ""
    low = float(mix.get("dihedral_min_scale", AirframeMix.dihedral_min_scale))
    lows = sorted({float(r.get("airframe_dihedral_min_scale", low)) for r in rounds} | ({low} if share else set()))
    return (f"Dihedral faults in the training data ({', '.join(where)}): from a random time the rolling moments "
            f"of sideslip and of yaw rate (scale.Clb, scale.Clr) are each scaled by a random value in "
            f"[{' / '.join(f'{v:g}' for v in lows)}, {DIHEDRAL_MAX_SCALE:g}], below the paper's range (0.5-3), "
            "negative values reversing the effect. The matrix's damaged_wing (both -1.0) has this signature "
            "among its changes, so for this student it is not a fault unlike its training.")


def wing_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose training flights damage a semi-wing (DAgger rounds with
    ``airframe_wing``, or expert data whose mixture draws them), or "" if none do."""
    mix = dt.get("airframes") or {}
    share, rounds, where = _fault_family_data(dt, "wing", "of the randomized episodes", "of them")
    if not where:
        return ""
    spans = {(float(r.get("airframe_wing_min_loss", AirframeMix.wing_min_loss)),
              float(r.get("airframe_wing_max_loss", AirframeMix.wing_max_loss))) for r in rounds}
    if share:
        spans.add((float(mix.get("wing_min_loss", AirframeMix.wing_min_loss)),
                   float(mix.get("wing_max_loss", AirframeMix.wing_max_loss))))
    return (f"Semi-wing damage in the training data ({', '.join(where)}, drawn before the other faults): from a "
            "random time one semi-wing loses a random share of its lift ("
            + " / ".join(f"{lo:g}-{hi:g}" for lo, hi in sorted(spans))
            + f"), either side, every parameter of the paper's semi-wing damage model moved in proportion "
            f"(plant/randomization.py WING_DAMAGE_LOSS: the matrix's damaged_wing is a loss of "
            f"{WING_DAMAGE_LOSS:g} on the right). The matrix's damaged_wing lies inside this family, so for this "
            "student it is a trained fault kind, not an unseen one."
            + "".join(f" Round {r['round']} fine-tunes with its {r['late_parts']} newest rounds' data weighed "
                      f"{r['late_part_weight']:g} times any earlier part's." for r in rounds if r.get("late_parts")))


def restart_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose DAgger rounds restart from a weight average of earlier rounds
    (dagger.restart_from), or "" if none do."""
    r = next((r for r in dt.get("dagger_rounds") or [] if r.get("restarted_from")), None)
    if r is None:
        return ""
    return (f"Round {r['round']} is flown by, and fine-tunes from, the {_average_name(r['restarted_from'])} "
            f"instead of round {int(r['round']) - 1}, and the rounds after it continue from it: its data lie on "
            "the states that average flies.")


def _average_name(a: dict) -> str:
    return "average of rounds " + ", ".join(f"{r} ({w:g})" for r, w in zip(a["rounds"], a["weights"], strict=True))


def _shipped_average_entry(r: dict) -> dict:
    sa = r["shipped_average"]
    return next((a for a in r.get("averages") or [] if a["rounds"] == sa["rounds"] and a["weights"] == sa["weights"]),
                {})


def average_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose shipped network is a weight average of rounds, or ""."""
    shipped = [r for r in dt.get("dagger_rounds") or [] if r.get("shipped_average")]
    if not shipped:
        return ""
    return (f"Weight average of rounds: the shipped network is the {_average_name(shipped[0]['shipped_average'])}, "
            "their weights averaged tensor by tensor (training/average.py), a candidate of the validation gate "
            "beside the rounds themselves; the paper ships one trained network.")


def _shipped_polish_entry(record: dict) -> dict:
    """The ``polishes`` entry of the polish a round record (or the first training's) shipped, or {}."""
    sp = record.get("shipped_polish") or {}
    return next((e for e in record.get("polishes") or []
                 if sp and all(e.get(k) == v for k, v in sp.items()) and set(sp) <= set(e)), {})


def _polish_name(e: dict) -> str:
    return (f"{e['steps']} steps at {e['lr']:g}"
            + (f", Lyapunov reference {e['lyapunov_reference']}" if e.get("lyapunov_reference") else "")
            + (f", keeping the {', '.join(e['kept_commands'])} commands" if e.get("kept_commands") else "")
            + (f" at {e['kept_weight']:g}x weight" if e.get("kept_weight", 1.0) != 1.0 else ""))


def polish_deviation(dt: dict) -> str:
    """The deviation bullet of a DT whose shipped network is the gate's polish of its first stage's best
    (dagger.polish), with every polish the gate flew and the return of what it polished, or ""."""
    records = [dt.get("first_training_validation") or {}] + list(dt.get("dagger_rounds") or [])
    shipped = next((r for r in records if r.get("shipped_polish")), None)
    if shipped is None:
        return ""
    e = _shipped_polish_entry(shipped)
    if shipped.get("shipped_average"):
        parent = _shipped_average_entry(shipped).get("validation") or {}
    else:
        parent = shipped.get("validation_as_flown" if shipped.get("shipped_as_flown") else "validation") or {}
    flown = "; ".join(f"{_polish_name(p)}: return {p['validation']['return_mean']:.1f}"
                      for p in shipped.get("polishes") or [] if p.get("validation"))
    ref = ("" if e.get("lyapunov_reference") != "label" else
           " With the Lyapunov reference at the label the decrease hinge asks a command to do no worse than "
           "the teacher's label where the label cannot decrease V by the margin (near the equilibrium), where "
           "the paper's hinge stays active and pulls the command off the label (training.train_dt.decrease_hinge).")
    how = (f"{e.get('steps')} more steps at a learning rate of {e.get('lr', float('nan')):g}"
           + (f", the Lyapunov hinge's reference {e['lyapunov_reference']}" if e.get("lyapunov_reference") else ""))
    kept = e.get("kept_commands") or []
    if kept:
        how += (f", with the {', '.join(kept)} commands kept as the candidate commanded them (their labels its "
                "own commands on the same windows, a frozen copy of it"
                + (f", at {e['kept_weight']:g} times their loss weights" if e.get("kept_weight", 1.0) != 1.0 else "")
                + "), so that only the others fit the teacher")
    return (f"Polish: the shipped network is the {e.get('of', 'gate candidate')}, fine-tuned {how}, "
            "on all the run's data, without new flights, after the validation gate's first stage picked it "
            f"(its return there {parent.get('return_mean', float('nan')):.1f} over {parent.get('episodes', 0)} "
            f"cases; polishes flown: {flown}).{ref} The paper trains once, with the paper's hinge.")


def gate_deviation(dt: dict) -> str:
    """The deviation bullet of a gate that flies beyond the matrix or with the envelope (the manifest's
    ``validation_gate``), or ""."""
    gate = dt.get("validation_gate") or {}
    extra, envelope = gate.get("extra_scenarios") or [], gate.get("envelope", False)
    if not extra and not envelope:
        return ""
    parts = []
    if extra:
        parts.append(f"flies {', '.join(extra)} beside the fault matrix's eight scenarios (fault families the "
                     "training flies beyond the matrix) and ranks the matrix's losses first, then the mean return "
                     "over all its cases")
    if envelope:
        parts.append("flies each candidate exported with the envelope protection, as it ships")
    return "Validation gate: it " + "; it ".join(parts) + "; the paper selects no checkpoint in closed loop."


def _round_span(ids: list[int]) -> str:
    return f"round {ids[0]}" if len(ids) == 1 else f"rounds {ids[0]}-{ids[-1]}"


def round_deviations(dt: dict) -> tuple[str, ...]:
    """The deviation bullets of DAgger rounds that fine-tune under the command margin, with a jammed
    surface's label centred or with the fine error features (recorded per round in the manifest), none
    for rounds without."""
    rounds = dt.get("dagger_rounds") or []
    out = []
    margin = [int(r["round"]) for r in rounds if r.get("command_margin")]
    if margin:
        m = max(float(r["command_margin"]) for r in rounds if r.get("command_margin"))
        out.append(f"Command margin (DAgger {_round_span(margin)}): the output tanh is stretched to {1 + m:g} times "
                   "each command's half range and the flown command clipped at the stops, so a label at a stop "
                   "(full throttle) is a finite pre-activation; the paper's output is a plain tanh.")
    centred = [int(r["round"]) for r in rounds if r.get("jammed_label") == "center"]
    if centred:
        out.append(f"Centred jam label (DAgger {_round_span(centred)}, on every part of the data): a jammed "
                   "surface's own command is trained to its centre instead of the anchored teacher's label there, "
                   "the jam's position. A student that commands a jam's position reads a fault that looks like a "
                   "jam, such as a yaw-moment bias, as one and drives the working surface further the wrong way.")
    untaught = [r for r in rounds if r.get("jammed_label_weights")]
    if untaught:
        w = untaught[-1]["jammed_label_weights"]
        what = ", ".join(f"a stuck {c}'s at {v:g}" for c, v in w.items())
        out.append(f"Jammed-label weights (DAgger {_round_span([int(r['round']) for r in untaught])}): on the steps a "
                   f"surface is jammed its own command's label weighs less ({what}; 0 leaves it untaught), the "
                   "other commands' labels as before. A stuck surface's command moves nothing, and in the first "
                   "seconds a stuck aileron and a damaged semi-wing look alike, so a label that pulls the stuck "
                   "aileron's command to its centre pulls the damaged wing's too; the paper has no jam.")
    fine = [r for r in rounds if r.get("fine_errors")]
    if fine:
        c_h, c_psi, c_vt = (float(c) for c in fine[-1]["fine_errors"])
        out.append(f"Fine error features (DAgger {_round_span([int(r['round']) for r in fine])}): the s-token also "
                   f"embeds tanh(e / c) of the altitude, heading and airspeed errors (c = {c_h:g} ft, "
                   f"{math.degrees(c_psi):.3g} deg, {c_vt:g} ft/s), so that an error of a few feet or a degree is "
                   "resolved; the paper's state token is the normalized observation alone.")
    integ = [r for r in rounds if r.get("integral_action")]
    if integ:
        ia = integ[-1]["integral_action"]
        lim = ia["limits"]
        out.append(f"Integral action (DAgger {_round_span([int(r['round']) for r in integ])}): the step model keeps "
                   "leaky integrals of the altitude, heading and airspeed errors and of the sideslip in its state "
                   f"(leak {ia['tau_s']:g} s; "
                   + ("all four integrate only while every error is below its limit, "
                      if ia.get("gate") == "all" else "each integrates only while below its limit, ")
                   + f"{lim[0]:g} ft, {math.degrees(lim[1]):.3g} deg, {lim[2]:g} ft/s, {math.degrees(lim[3]):.3g} deg"
                   + (f", and bleeds off with {ia['release_tau_s']:g} s while its gate is closed"
                      if ia.get("release_tau_s") else "") + ") and adds them "
                   "to the network's command through fixed gains, a share of the teacher's own integral gains on the "
                   "design airframe (training/integral.py). The network learns the anchored label as before; the "
                   "integrators remove the standing offset a wrongly inferred trim leaves. The paper's student "
                   "has no integrator.")
    return tuple(out)


def aux_deviation(dt: dict) -> str:
    """The deviation bullet of a DT trained with the auxiliary head (the manifest entry's
    ``aux_weight``), "" without one."""
    w = float(dt.get("aux_weight") or 0.0)
    if not w:
        return ""
    return (f"Auxiliary head (the first training and every DAgger round, weight {w:g} on its loss): a linear head "
            "on the s-tokens predicts the standardized privileged parameter vector of the airframe being flown "
            "(the dataset's `priv.` columns) from the history, beside the command loss, so that the network "
            "learns to identify its airframe in context (training/train_dt.py). The step model and the FMU leave "
            "the head out. The paper's DT has no auxiliary loss.")


def envelope_deviation(dt: dict) -> str:
    """The deviation bullet of the envelope protection the shipped step model carries (the manifest
    entry's ``envelope``), "" without one."""
    env = dt.get("envelope")
    if not env:
        return ""
    laws = []
    if env.get("alpha_max_deg") is not None:
        laws.append(f"{float(env['alpha_gain']):g} x max(0, alpha - {float(env['alpha_max_deg']):g} deg) of nose-down "
                    "elevator (per rad)")
    if env.get("bank_max_deg") is not None:
        laws.append(f"{float(env['bank_gain']):g} x max(0, |phi| - {float(env['bank_max_deg']):g} deg) of aileron "
                    f"toward wings level (per rad), plus {float(env.get('roll_rate_gain', 0.0)):g} per rad/s of roll "
                    "rate away from level while beyond the limit")
    if env.get("speed_min_fps") is not None:
        laws.append(f"{float(env['speed_gain']):g} x max(0, {float(env['speed_min_fps']):g} ft/s - V) of nose-down "
                    "elevator (per ft/s)")
    return ("Envelope protection (at export, training/envelope.py): the step model adds " + "; and ".join(laws)
            + " to the command it flies and keeps as the next a-token, from the measured angle of attack, bank, "
            "roll rate and airspeed; inside the limits it adds exactly 0. Alpha, bank-angle and low-speed "
            "protection as a fly-by-wire law gives them; the validation candidates fly without it. The paper's "
            "student has none.")


def timing_line(dt: dict) -> str:
    """The training configuration's line on the pipeline's recorded stage times, "" without them."""
    t = dt.get("stage_timings")
    if not t:
        return ""
    extra = "".join((f", {t['stages_interrupted']} of them interrupted and resumed"
                     if t.get("stages_interrupted") else "",
                     f"; {t['stages_killed_untimed']} killed outright and not counted" if t.get("stages_killed_untimed")
                     else ""))
    return (f"Stage times as recorded by the pipeline (`{t.get('file', 'timings.json')}`): "
            f"{float(t['total_seconds']) / 60:.1f} min over {t['stages_timed']} stages{extra}.")


def validation_lines(dt: dict) -> list[str]:
    """Known-limit lines from the shipped round's validation on the pipeline's cases (the larger stage
    when it flew one): the cases where it lost control, by scenario; [] without a recorded loss."""
    shipped = [r for r in dt.get("dagger_rounds") or [] if r.get("shipped")]
    if not shipped:
        return []
    tail = "_as_flown" if shipped[0].get("shipped_as_flown") else ""
    v = shipped[0].get("validation_final" + tail) or shipped[0].get("validation" + tail) or {}
    if shipped[0].get("shipped_average"):
        a = _shipped_average_entry(shipped[0])
        v = a.get("validation_final") or a.get("validation") or {}
    if shipped[0].get("shipped_polish"):
        e = _shipped_polish_entry(shipped[0])
        v = e.get("validation_final") or e.get("validation") or {}
    lost = {s: int(c["crashes"]) for s, c in (v.get("by_scenario") or {}).items() if c.get("crashes")}
    if not lost:
        return []
    n = int(v.get("episodes", 0))
    where = ", ".join(f"{s} {k} of {int(v['by_scenario'][s]['episodes'])}" for s, k in lost.items())
    return [f"- In the pipeline's validation ({n} cases, seeds apart from every campaign's) it lost control in "
            f"{sum(lost.values())}: {where}. Do not rely on it there without your own cases."]


DEVIATIONS = (
    "Airframe distribution: a mixture of design, sparse and all-rows draws within the paper's ranges instead "
    "of all rows at once (the paper's draws almost never come near the design airframe or a real fault).",
    "DAgger rounds after the behaviour cloning (the paper distils teacher data only): the student flies, "
    "the privileged teacher labels.",
    "Teacher: a privileged gain-scheduled LQR with anchored set-point shaping (training/teacher.py), not an "
    "RL policy.",
    "Batch 16 at lr 3e-4 for a few thousand steps on a 2-core CPU instead of batch 256 at 1e-4; about "
    "0.6 M expert steps instead of 2 M.",
    "No absolute timestep embedding: ALiBi over a banded causal mask, so the FMU flies for hours.",
    "Return-to-go is the mean reward over the next 5 s, a constant target at run time.",
    "Closed-loop validation of the candidate rounds (the workflow's validation_from_round on) picks the shipped one "
    "(fewest crashes, then return; the manifest records every validation).",
)


def render(manifest: dict, summary: dict, summary_path: str, ablation: dict | None = None,
           ablation_path: str = "", training_ablation: dict | None = None, training_ablation_path: str = "",
           label_gap: dict | None = None, label_gap_path: str = "", held_out: dict | None = None,
           held_out_path: str = "") -> str:
    arts = manifest["artifacts"]
    dt = arts.get("dt_controller.fmu") or next(iter(arts.values()))
    lines = [
        "# Model card: Decision Transformer fault-tolerant flight controller (`dt_controller.fmu`)",
        "",
        "## Intended use",
        "",
        "Model-in-the-loop research and evidence generation: an FMI 2.0 Co-Simulation controller for the",
        "FT-UAV JSBSim plant of this project, tracking altitude, heading and airspeed set-points and",
        "adapting in context to actuator faults and airframe damage. Not for flight: it has been",
        "validated only in simulation, on this project's airframe.",
        "",
        "## Operating envelope",
        "",
        f"- altitude {H_MIN_FT:,.0f} to {H_MAX_FT:,.0f} ft, true airspeed {VT_MIN_FPS:.0f} to {VT_MAX_FPS:.0f} ft/s;",
        "- set-point changes up to about 1,000 ft, 90 deg, 30 ft/s at a time (the training distribution);",
        "- 10 Hz: the FMU steps in multiples of 0.1 s; inputs are the set-points and measured signals:",
        "  " + ", ".join(f"`{s.name}` ({s.unit})" for s in CONTROLLER_INPUTS) + ";",
        "- outputs " + ", ".join(f"`{s.name}`" for s in ACTION) + ".",
        "",
        "## Data provenance and hashes",
        "",
        "| artifact | sha256 | workflow | dataset sha256 | dataset steps | training steps | commit |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, a in sorted(arts.items()):
        # an RL agent trains in the env: no dataset, its steps are environment steps (training_timesteps)
        data = f"`{a['dataset_sha256'][:16]}…`" if a.get("dataset_sha256") else "- (trained in the env)"
        n_data = f"{a['dataset_steps']:,}" if a.get("dataset_steps") is not None else "-"
        n_train = a.get("training_steps", a.get("training_timesteps"))
        lines.append(f"| `{name}` | `{a['sha256'][:16]}…` | `{a['workflow']}` | {data} | {n_data} | "
                     f"{'-' if n_train is None else f'{n_train:,}'} | `{(a.get('code_commit') or '-')[:10]}` |")
    rebuilt = {name: a["fmu_rebuilds"][-1] for name, a in sorted(arts.items()) if a.get("fmu_rebuilds")}
    if rebuilt:
        lines += ["", "FMUs rebuilt around the same network after a change of the FMI wrapper or builder "
                      "(`workflows rebuild-fmus`; the network's sha256 is checked against its `.onnx` entry): "
                  + "; ".join(f"`{n}` at commit `{(r.get('code_commit') or '-')[:10]}` (was "
                              f"`{r['previous_sha256'][:16]}…`)" for n, r in rebuilt.items()) + "."]
    teacher = dt.get("teacher", "ramp")
    how = ("no integrators, set-points shaped from the true state: no memory of its own flight"
           if teacher == "anchored" else "ramped set-points and integral action")
    lines += [
        "",
        f"The dataset: privileged-teacher (gain-scheduled LQR, preset `{teacher}`: {how}) episodes",
        f"on {_airframes(dt)},",
        "gusts N(0, 2 ft/s) and 2 % sensor noise, with action-noise injection in half of",
        "the episodes (training/collect.py). Full provenance: `artifacts/MANIFEST.json` and the dataset's",
        "own manifest.",
        "",
    ]
    rounds = dt.get("dagger_rounds") or []
    if rounds:
        lines += [
            "DAgger rounds after the first training (the student flies, the teacher labels; the student's",
            "crashes are the states it had to learn to recover from):",
            "",
            "| round | teacher flies | episodes | of which the student crashed | steps | dataset sha256 |"
            " validation after the round | shipped |",
            "|---|---|---|---|---|---|---|---|",
        ]
        val = lambda v: "-" if not v else f"crash {100 * v['crash_rate']:.0f} %, return {v['return_mean']:.1f}"  # noqa: E731
        first = dt.get("first_training_validation")
        if first:
            shipped = not any(r.get("shipped") for r in rounds)
            lines.append(f"| 0 (first training) | - | - | - | - | - | {val(first)} | {'yes' if shipped else ''} |")
        flown = lambda r: (f"; as round {r['round'] + 1} flew it (with its change): {val(r['validation_as_flown'])}"  # noqa: E731
                           if r.get("validation_as_flown") else "")
        ship = lambda r: ((f"yes, with round {r['round'] + 1}'s change" if r.get("shipped_as_flown")  # noqa: E731
                           else f"its {_average_name(r['shipped_average'])}" if r.get("shipped_average")
                           else "yes" if r.get("shipped") else "")
                          + (f", polished ({_polish_name(r['shipped_polish'])})" if r.get("shipped_polish") else ""))
        avgs = lambda r: ("".join(f"; {_average_name(a)}: {val(a.get('validation'))}"  # noqa: E731
                                  for a in r.get("averages") or [])
                          + "".join(f"; polish of the {e['of']} ({_polish_name(e)}): {val(e.get('validation'))}"
                                    for e in r.get("polishes") or []))
        lines += [f"| {r['round']} | {100 * r['teacher_fraction']:.1f} % | {r['episodes']} | {r['crashed_episodes']} | "
                  f"{r['steps']:,} | `{r['dataset_sha256'][:16]}…` | {val(r.get('validation'))}{flown(r)}{avgs(r)} | "
                  f"{ship(r)} |" for r in rounds]
        if first:
            n = first["episodes"]
            lines += ["", f"Validation: {n} cases (all scenarios, seeds from 100,000, apart from any campaign's), "
                      "training/validate.py; the candidate with the fewest crashes, then the best return, ships."]
        lines.append("")
    lines += [
        "## Training configuration",
        "",
        f"Workflow `{dt['workflow']}` (sha256 `{dt['workflow_sha256'][:16]}…`), command `{dt['command']}`.",
        "Paper-size DT (3 layers, 4 heads, 128 wide, 60-step context, ALiBi over a banded causal mask),",
        "return-to-go = mean reward over the next 5 s, Lyapunov loss through a learned one-step model",
        "(training/train_dt.py, training/lyapunov.py).",
    ]
    lines += [t for t in (timing_line(dt),) if t] + [
        "",
        f"## Validation results (`{summary_path}`, {summary.get('episodes_per_cell', '?')} episodes per cell)",
        "",
    ]
    ctrls = sorted({c for cells in summary["scenarios"].values() for c in cells})
    lines.append("| scenario | " + " | ".join(f"{c} return (crash %)" for c in ctrls) + " |")
    lines.append("|---|" + "---|" * len(ctrls))
    for s, cells in summary["scenarios"].items():
        row = [s] + [_cell(cells[c]) if c in cells else "-" for c in ctrls]
        lines.append("| " + " | ".join(row) + " |")
    worse = [sc for sc, cells in summary["scenarios"].items()
             if "dt" in cells and "fcs" in cells and cells["dt"]["return_mean"] < cells["fcs"]["return_mean"]]
    if label_gap is not None:
        lines += [""] + label_gap_lines(label_gap, label_gap_path)
    if held_out is not None:
        lines += [""] + held_out_lines(held_out, held_out_path, trained_scenarios(dt))
    if training_ablation is not None:
        lines += [""] + training_ablation_lines(training_ablation, training_ablation_path, trained_scenarios(dt))
    if ablation is not None:
        lines += [""] + ablation_lines(ablation, ablation_path)
    deviations = DEVIATIONS + ((jam_deviation(dt),) if (dt.get("airframes") or {}).get("jam") else ())
    deviations += tuple(d for d in (engine_deviation(dt), dihedral_deviation(dt), wing_deviation(dt),
                                    restart_deviation(dt)) if d) + round_deviations(dt)
    deviations += tuple(d for d in (aux_deviation(dt), envelope_deviation(dt), average_deviation(dt),
                                    polish_deviation(dt), gate_deviation(dt)) if d)
    lines += ["", "## Deviations from the paper", ""] + [f"- {d}" for d in deviations]
    lines += [
        "",
        "## Known limits",
        "",
    ]
    if worse:
        lines += [f"- Its mean return is below the baseline FCS's in {len(worse)} of {len(summary['scenarios'])} "
                  f"scenarios of the table ({', '.join(worse)}): it is not yet a better controller than the FCS."]
    lines += validation_lines(dt)
    failed = sorted(r for r, status in summary.get("requirements", {}).items() if status == "fail")
    if failed:
        lines += [f"- It fails {', '.join(failed)} of the campaign's requirements (their text and measured values "
                  "are in the campaign's report and evidence)."]
    lines += [
        "- Trained on a CPU budget (the workflow's header gives it): the paper trains on 2 M steps at",
        "  batch 256; the card's validation table is the measure of what that budget gives. Any",
        "  scenario with a crash rate above zero in the table is one the DT does not yet fly reliably:",
        "  do not use it there.",
        "- The teacher it imitates sees the true physical parameters; the DT has to infer them in context",
        "  from the flight so far, and it starts every flight from the average airframe of the training",
        "  randomization, not from the trim of the actual one.",
        "- Validated on this project's airframe and fault models only; the paper's fault values that the",
        "  paper leaves open are our choices (plant/faults.py notes).",
        "- Heading noise model, actuator lags and the thrust model are simulation choices (plant/).",
        "- No formal stability guarantee: the Lyapunov term shapes training; V(s) is reported, not proven.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--summary", required=True)
    ap.add_argument("--ablation", help="summary.json of a lyapunov_ablation.yaml campaign")
    ap.add_argument("--training-ablation", help="summary.json of a training_ablation.yaml campaign")
    ap.add_argument("--label-gap", help="output of `workflows label-gap --json` for the shipped DT")
    ap.add_argument("--held-out", help="summary.json of an unseen_faults.yaml campaign")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    load = lambda p: json.loads(Path(p).read_text()) if p else None  # noqa: E731
    text = render(load(a.manifest), load(a.summary), a.summary, load(a.ablation), a.ablation or "",
                  load(a.training_ablation), a.training_ablation or "", load(a.label_gap), a.label_gap or "",
                  load(a.held_out), a.held_out or "")
    Path(a.out).write_text(text)
    print(a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
