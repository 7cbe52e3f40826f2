"""Report (report.md, self-contained report.html) and evidence bundle of a campaign."""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path

import numpy as np

from plant.observation import lyapunov_state, wrap_pi
from training.provenance import atomic_write_bytes
from workflows.schema import Workflow, episode_stem


def _comparison_rows(wf: Workflow, summary: dict) -> tuple[list[str], list[list[str]]]:
    head = ["scenario"] + [f"{c.id} return (crash %)" for c in wf.controllers]
    rows = []
    for s in wf.scenarios:
        row = [s]
        for c in wf.controllers:
            cell = summary["scenarios"].get(s, {}).get(c.id)
            row.append("-" if cell is None else
                       f"{cell['return_mean']:.1f} ± {cell['return_std']:.1f} ({100 * cell['crash_rate']:.0f} %)")
        rows.append(row)
    return head, rows


def _tracking_rows(wf: Workflow, summary: dict) -> tuple[list[str], list[list[str]]]:
    head = ["scenario", "controller", "RMS e_h (ft)", "RMS e_psi (deg)", "RMS e_VT (ft/s)"]
    rows = []
    for s in wf.scenarios:
        for c in wf.controllers:
            cell = summary["scenarios"].get(s, {}).get(c.id)
            if cell:
                rows.append([s, c.id, _num(cell["rms_h_ft"], ".1f"), _num(cell["rms_psi_deg"], ".2f"),
                             _num(cell["rms_vt_fps"], ".2f")])
    return head, rows


def _envelope_rows(wf: Workflow, summary: dict) -> tuple[list[str], list[list[str]]]:
    head = ["scenario", "controller", "max |bank| (deg)", "max alpha (deg)", "nz min .. max (g)", "min h (ft)"]
    rows = []
    for s in wf.scenarios:
        for c in wf.controllers:
            cell = summary["scenarios"].get(s, {}).get(c.id)
            if cell:
                rows.append([s, c.id, _num(cell.get("max_bank_deg"), ".1f"), _num(cell.get("max_alpha_deg"), ".1f"),
                             f"{_num(cell.get('min_nz_g'), '.2f')} .. {_num(cell.get('max_nz_g'), '.2f')}",
                             _num(cell.get("min_h_ft"), ".0f")])
    return head, rows


def _case_cell(cell: dict | None) -> str:
    if cell is None:
        return "-"
    if not cell["episodes"]:
        return "no trim"
    return f"{cell['return_mean']:.1f}" + (f" CRASH ({', '.join(cell['crash_reasons'])})" if cell["crash_rate"] else "")


def _case_rows(wf: Workflow, summary: dict) -> tuple[list[str], list[list[str]]]:
    """One row per explicit case (a sweep's points too): what it is, and each controller's return."""
    from workflows.cases import describe, expand

    head = ["case", "start", "set-points", "faults"] + [f"{c.id} return" for c in wf.controllers]
    rows = []
    for k in expand(wf):
        cells = summary.get("cases", {}).get(k.case.id, {})
        rows.append([k.case.id, *describe(k.case), *(_case_cell(cells.get(c.id)) for c in wf.controllers)])
    return head, rows


def _sweep_rows(wf: Workflow, summary: dict) -> tuple[list[str], list[list[str]]]:
    head = ["sweep", "controller", "points", "no trim", "return mean", "crash %", "min h (ft)", "max bank (deg)"]
    rows = []
    for sw in wf.sweep:
        for c in wf.controllers:
            cell = summary.get("sweeps", {}).get(sw.id, {}).get(c.id)
            if cell:
                flown = cell["episodes"] > 0
                rows.append([sw.id, c.id, str(cell["points"]), ", ".join(cell["no_trim"]) or "-",
                             _num(cell.get("return_mean"), ".1f"),
                             f"{100 * cell['crash_rate']:.0f}" if flown else "-",
                             _num(cell.get("min_h_ft"), ".0f"), _num(cell.get("max_bank_deg"), ".1f")])
    return head, rows


def _window_text(w: dict | None) -> str:
    if not w:
        return ""
    end = "the end" if w["end_s"] is None else f"{w['end_s']:g} s"
    return f" from {w['start_s']:g} s to {end} after {w['event']}"


def _num(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _html_table(head: list[str], rows: list[list[str]]) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    trs = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{th}</tr></thead><tbody>{trs}</tbody></table>"


def _heading_near_reference(psi, psi_ref) -> np.ndarray:
    """Heading drawn on the unwrapped set-point's branch, so a 50 deg turn never shows as 310 deg."""
    ref = np.unwrap(np.asarray(psi_ref, dtype=float))
    return ref + wrap_pi(np.asarray(psi, dtype=float) - ref)


def _pyplot():
    """matplotlib.pyplot on the Agg backend (no display), imported only when a figure is drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig, **savefig) -> bytes:
    """The figure as PNG bytes at 80 dpi; closes it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, **savefig)
    _pyplot().close(fig)
    return buf.getvalue()


def _trajectory_figure(out: Path, wf: Workflow, scenario: str) -> bytes | None:
    import pyarrow.parquet as pq

    plt = _pyplot()
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    drawn = False
    for c in wf.controllers:
        f = out / "trajectories" / f"{episode_stem(scenario, c.id, wf.seed)}.parquet"
        if not f.exists():
            continue
        t = pq.read_table(f).to_pydict()
        if not t.get("time_s"):  # an episode lost with its worker has no trajectory
            continue
        time = np.array(t["time_s"])
        axes[0].plot(time, t["h_ft"], label=c.id)
        axes[1].plot(time, np.degrees(_heading_near_reference(t["psi_rad"], t["psi_ref_rad"])), label=c.id)
        axes[2].plot(time, t["vt_fps"], label=c.id)
        for k, style in (("p_rad_s", "-"), ("q_rad_s", "--"), ("r_rad_s", ":")):
            axes[3].plot(time, np.degrees(t[k]), style, label=f"{c.id} {k[0]}")
        if not drawn:
            axes[0].plot(time, t["h_ref_ft"], "k--", lw=1, label="set-point")
            axes[1].plot(time, np.degrees(np.unwrap(t["psi_ref_rad"])), "k--", lw=1)
            axes[2].plot(time, t["vt_ref_fps"], "k--", lw=1)
            drawn = True
    if not drawn:
        plt.close(fig)
        return None
    for ax, lab in zip(axes, ("h (ft)", "psi (deg)", "V_T (ft/s)", "p, q, r (deg/s)"), strict=True):
        ax.axvline(wf.fault_time_s, color="r", ls="--", lw=1)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[3].legend(fontsize=6, ncol=3)
    axes[-1].set_xlabel("time (s); red: fault onset")
    fig.suptitle(f"{scenario}: seed {wf.seed}")
    fig.tight_layout()
    return _png(fig)


def lyapunov_energy(traj: dict, V) -> np.ndarray:
    """V(s_t) along a trajectory, s = plant.observation.lyapunov_state; V an onnxruntime session."""
    cols = ("h_ref_ft", "psi_ref_rad", "vt_ref_fps", "h_ft", "psi_rad", "vt_fps", "phi_rad", "p_rad_s", "q_rad_s",
            "r_rad_s")
    s = lyapunov_state(*(np.asarray(traj[c], dtype=np.float64) for c in cols)).astype(np.float32)
    name = V.get_inputs()[0].name
    return np.array([float(V.run(None, {name: row[None]})[0].ravel()[0]) for row in s])


def _energies(out: Path, wf: Workflow, scenario: str, V) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """(time_s, V(s_t)) along every stored trajectory of ``scenario``, per controller id, in seed order."""
    import pyarrow.parquet as pq

    runs: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for c in wf.controllers:
        for i in range(wf.episodes):
            f = out / "trajectories" / f"{episode_stem(scenario, c.id, wf.seed + i)}.parquet"
            if f.exists():
                traj = pq.read_table(f).to_pydict()
                runs.setdefault(c.id, []).append((np.asarray(traj["time_s"]), lyapunov_energy(traj, V)))
    return runs


def energy_after_fault(time_s: np.ndarray, energy: np.ndarray, fault_time_s: float) -> tuple[float, float] | None:
    """(mean V(s_t), share of steps with V(s_{t+1}) <= V(s_t)) from the fault onset to the flight's end;
    None when fewer than two samples follow the onset (a flight lost before the fault)."""
    after = np.asarray(energy, dtype=float)[np.asarray(time_s, dtype=float) >= fault_time_s - 1e-9]
    if len(after) < 2:
        return None
    return float(after.mean()), float(np.mean(np.diff(after) <= 0.0))


def _energy_rows(wf: Workflow, energies: dict) -> tuple[list[str], list[list[str]]]:
    head = ["scenario", "controller", "flights", "mean V after the fault", "steps with V not increasing"]
    rows = []
    for s in wf.scenarios:
        for c in wf.controllers:
            stats = [x for t, e in energies.get(s, {}).get(c.id, [])
                     if (x := energy_after_fault(t, e, wf.fault_time_s)) is not None]
            if stats:
                m = np.array(stats)
                rows.append([s, c.id, str(len(stats)), format(m[:, 0].mean(), ".4g"), f"{100 * m[:, 1].mean():.1f} %"])
    return head, rows


def _lyapunov_figure(wf: Workflow, scenario: str, energies: dict[str, list[tuple[np.ndarray, np.ndarray]]]
                     ) -> bytes | None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3))
    drawn = False
    for c in wf.controllers:
        runs = [e for _, e in energies.get(c.id, [])]
        if not runs:
            continue
        n = max(len(r) for r in runs)
        m = np.full((len(runs), n), np.nan)
        for i, r in enumerate(runs):
            m[i, : len(r)] = r
        t = np.arange(n) * 0.1
        mu, sd = np.nanmean(m, axis=0), np.nanstd(m, axis=0)
        ax.plot(t, mu, label=c.id)
        ax.fill_between(t, mu - sd, mu + sd, alpha=0.2)
        drawn = True
    if not drawn:
        plt.close(fig)
        return None
    ax.axvline(wf.fault_time_s, color="r", ls="--", lw=1)
    ax.set_yscale("log")
    ax.set_xlabel("time (s); red: fault onset")
    ax.set_ylabel("V(s), mean ± std")
    ax.legend(fontsize=7)
    ax.set_title(f"{scenario}: Lyapunov energy")
    fig.tight_layout()
    return _png(fig)


def _find(rel: str, wf_dir: Path | None) -> Path | None:
    """A workflow's file path, relative to the workflow file's folder, the working folder or the project."""
    for base in ([wf_dir] if wf_dir else []) + [Path.cwd(), Path(__file__).resolve().parents[1]]:
        p = base / rel
        if p.is_file():
            return p
    return None


def _lyapunov_session(wf: Workflow, wf_dir: Path | None):
    if not wf.lyapunov_onnx:
        return None
    import onnxruntime as ort

    p = _find(wf.lyapunov_onnx, wf_dir)
    return None if p is None else ort.InferenceSession(str(p), providers=["CPUExecutionProvider"])


# ----------------------------------------------------------------- DT attention before and after the fault

ATTENTION_AFTER_S = 5.0
"""The "after" window ends this long after the fault onset: well into the transient the controller
is reacting to, and inside the first 10 s that decide most losses of control."""
REPLAY_ATOL = 1e-3
"""Largest |probe command - flown command| for which the probe is taken to replay the controller (a DT
FMU and its own probe agree to about 1e-6; float32 arithmetic in another order)."""


def attention_window_ends(time_s: np.ndarray, n_flown: int, fault_time_s: float,
                          after_s: float = ATTENTION_AFTER_S) -> dict[str, int | str]:
    """Rows where the "before" and "after" windows end, or why there is none.

    before: the last step read before the fault onset; after: the first step at least ``after_s``
    later. n_flown: the steps the controller flew (rows 0 .. n_flown - 1 have a command).
    """
    t = np.asarray(time_s, dtype=float)
    out: dict[str, int | str] = {}
    for name, hits in (("before", np.flatnonzero(t < fault_time_s - 1e-9)[-1:]),
                       ("after", np.flatnonzero(t >= fault_time_s + after_s - 1e-9)[:1])):
        if len(hits) == 0 and name == "before":
            out[name] = f"no step before the fault onset at {fault_time_s:g} s"
        elif len(hits) == 0 or hits[0] >= n_flown:
            end = t[n_flown - 1] if n_flown else 0.0
            want = fault_time_s + after_s if name == "after" else t[hits[0]]
            out[name] = f"the flight ended at {end:.1f} s, before the window's end at {want:.1f} s"
        else:
            out[name] = int(hits[0])
    return out


def attention_maps(probe, traj: dict, end: int) -> tuple[np.ndarray, float]:
    """The probe (an onnxruntime session of training/attention.py) on the window ending at row ``end``
    of a trajectory: (attention (L, H, 3K), |probe command - flown command| at that step)."""
    from plant.episode import INPUT_COLUMNS
    from plant.signals import ACTION_NAMES
    from training.attention import window_inputs

    inputs = np.stack([np.asarray(traj[k], dtype=np.float64) for k in INPUT_COLUMNS], axis=1)
    actions = np.stack([np.asarray(traj[k], dtype=np.float64) for k in ACTION_NAMES], axis=1)
    n_steps = probe.get_inputs()[0].shape[0]
    obs, act, valid = window_inputs(inputs, actions, end, n_steps)
    att, action = probe.run(["attention", "action"], {"obs": obs, "actions": act, "valid_steps": valid})
    return att, float(np.max(np.abs(action[0] - actions[end])))


def _attention_figure(maps: dict[str, np.ndarray], titles: dict[str, str], suptitle: str) -> bytes:
    """Heatmaps side by side: rows layer x token type (R, s, a), columns steps back, mean over heads."""
    import matplotlib
    from matplotlib.colors import LogNorm

    from training.attention import TOKEN_NAMES, key_layout

    n_layer, _, n_keys = next(iter(maps.values())).shape
    k = n_keys // 3
    types, back = key_layout(k)
    grids = {}
    for name, att in maps.items():
        g = np.full((3 * n_layer, k + 1), np.nan)  # R, s from 0 to K-1 back, a from 1 to K
        mean = att.mean(axis=1)  # (L, 3K)
        for layer in range(n_layer):
            g[3 * layer + types, k - back] = mean[layer]
        grids[name] = np.where(g > 0, g, np.nan)  # keys before the flight (probability 0) drawn blank
    values = np.concatenate([g[np.isfinite(g)] for g in grids.values()])
    vmax = float(values.max()) if values.size else 1.0
    norm = LogNorm(vmin=max(vmax * 1e-4, float(values.min()) if values.size else 1e-4), vmax=vmax)
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="#e8e8e8")
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(grids), figsize=(5.2 * len(grids) + 1, 1.2 + 0.32 * 3 * n_layer), squeeze=False)
    ticks = np.unique(np.linspace(0, k, min(k, 6) + 1).round().astype(int))
    for ax, (name, g) in zip(axes[0], grids.items(), strict=True):
        im = ax.imshow(g, aspect="auto", interpolation="nearest", cmap=cmap, norm=norm)
        ax.set_yticks(range(3 * n_layer), [f"L{i // 3 + 1} {TOKEN_NAMES[i % 3]}" for i in range(3 * n_layer)],
                      fontsize=7)
        for layer in range(1, n_layer):
            ax.axhline(3 * layer - 0.5, color="w", lw=1.5)
        ax.set_xticks(k - ticks, [str(t) for t in ticks])
        ax.set_xlabel("steps back (0.1 s each)")
        ax.set_title(titles[name], fontsize=9)
    fig.colorbar(im, ax=axes[0].tolist(), label="attention of s_t (mean over heads)", fraction=0.04)
    fig.suptitle(suptitle, fontsize=10, y=1.04)
    return _png(fig, bbox_inches="tight")


def _attention_probe(wf: Workflow, wf_dir: Path | None):
    """(onnxruntime session of the probe, None) or (None, why there is none)."""
    if not wf.attention_onnx:
        return None, "the workflow sets no `attention_onnx` (training/attention.py probe), so no maps"
    p = _find(wf.attention_onnx, wf_dir)
    if p is None:
        return None, f"attention probe `{wf.attention_onnx}` not found, so no maps"
    import onnxruntime as ort

    from training.attention import PROBE_KIND

    session = ort.InferenceSession(str(p), providers=["CPUExecutionProvider"])
    if session.get_modelmeta().custom_metadata_map.get("kind") != PROBE_KIND:
        return None, f"`{wf.attention_onnx}` is not a DT attention probe (training/attention.py), so no maps"
    return session, None


def _attention_section(out: Path, wf: Workflow, wf_dir: Path | None) -> tuple[list[str], list[str]]:
    """report.md lines and report.html fragments of the attention maps (PNG files under attention/)."""
    import pyarrow.parquet as pq

    from plant.episode import INPUT_COLUMNS
    from plant.signals import ACTION_NAMES

    md, page = ["## DT attention before and after the fault", ""], []
    probe, why = _attention_probe(wf, wf_dir)
    if probe is None:
        return md + [f"No attention maps: {why}.", ""], [f"<p>No attention maps: {html.escape(why)}.</p>"]
    cid = wf.attention_controller
    n_steps = probe.get_inputs()[0].shape[0]
    intro = (f"Probe `{wf.attention_onnx}` on controller `{cid}`, first seed ({wf.seed}) of each fault scenario: "
             f"the attention of s_t, the token that predicts the command, over its keys (a {n_steps}-step window "
             "replayed from the recorded controller inputs and commands), mean over heads, one row per layer and "
             "token type (R return-to-go, s observation, a command), grey: no key. Windows end at the last step "
             f"before the fault onset and {ATTENTION_AFTER_S:g} s after it; the replay check is the largest "
             "|probe command - flown command| at the window's last step.")
    md += [intro, ""]
    page.append(f"<p>{html.escape(intro)}</p>")
    for s in wf.scenarios:
        if s == "nominal":
            continue
        f = out / "trajectories" / f"{episode_stem(s, cid, wf.seed)}.parquet"
        traj = pq.read_table(f).to_pydict() if f.exists() else {}
        if not traj.get("time_s"):
            notes = [f"no trajectory of `{cid}` (seed {wf.seed})"]
        elif any(k not in traj for k in INPUT_COLUMNS):
            notes = ["the trajectory has no controller inputs (`in.*` columns: a run made before they were "
                     "recorded)"]
        else:
            flown = int(np.sum(np.isfinite(np.asarray(traj[ACTION_NAMES[0]], dtype=float))))
            ends = attention_window_ends(traj["time_s"], flown, wf.fault_time_s)
            maps, titles, notes = {}, {}, []
            for name, end in ends.items():
                if isinstance(end, str):
                    notes.append(f"{name}: skipped, {end}")
                    continue
                maps[name], err = attention_maps(probe, traj, end)
                titles[name] = f"{name}: window ends at {traj['time_s'][end]:.1f} s"
                notes.append(f"{name}: window ends at {traj['time_s'][end]:.1f} s, replay |Δa| = {err:.1e}"
                             + ("" if err <= REPLAY_ATOL else
                                f" (> {REPLAY_ATOL:g}: the probe does not replay `{cid}`; the map is what the "
                                "DT would attend to on this flight)"))
            if maps:
                png = _attention_figure(maps, titles, f"{s}: {cid} attention of s_t, seed {wf.seed} "
                                                      f"(fault at {wf.fault_time_s:g} s)")
                rel = f"attention/{s}__{cid}.png"
                atomic_write_bytes(out / rel, png)
                md += [f"### {s}", "", f"![{s}: {cid} attention before and after the fault]({rel})", ""]
                page.append(f'<h3>{html.escape(s)}: attention</h3><img alt="{html.escape(s)} attention" '
                            f'src="data:image/png;base64,{base64.b64encode(png).decode()}">')
                md += [f"- {n}" for n in notes] + [""]
                page.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
                continue
        md += [f"### {s}", ""] + [f"- {n}" for n in notes] + [""]
        page.append(f"<h3>{html.escape(s)}: attention</h3><ul>"
                    + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    return md, page


def write_report(out: Path, wf: Workflow, summary: dict, reqs: list[dict], wf_dir: Path | None = None) -> None:
    ch, cr = _comparison_rows(wf, summary)
    th, tr = _tracking_rows(wf, summary)
    eh_, er_ = _envelope_rows(wf, summary)
    rh = ["id", "requirement", "metric", "value", "threshold", "verdict"]
    rr = [[r["id"], r["text"], f"{r['metric']}{_window_text(r.get('window'))} ({r['scenario']}, {r['controller']})",
           "-" if r["value"] is None else f"{r['value']:.4g}",
           (f"<= {r['max']:.4g}" if r["max"] is not None else "")
           + (f" >= {r['min']:.4g}" if r["min"] is not None else "")
           + "".join(f" ({k[:3]} = {v['factor']:g} x {v['controller']})"
                     for k, v in (r.get("relative_to") or {}).items()),
           r["verdict"].upper()] for r in reqs]
    md = [f"# {wf.workflow}", "", wf.description, "",
          f"{wf.episodes} episode(s) per scenario and controller, {wf.steps} steps of 0.1 s, fault at "
          f"{wf.fault_time_s:g} s, set-point change at {wf.setpoint_time_s:g} s; returns add -1 per step lost "
          "to a crash.", "",
          "## Comparison (return mean ± std, crash rate)", "", _md_table(ch, cr), "",
          "## Tracking error", "", _md_table(th, tr), "",
          "## Flight envelope (worst episode of each cell, true state)", "", _md_table(eh_, er_), "",
          "## Requirements", "", _md_table(rh, rr), ""]
    case_html = ""
    if wf.cases or wf.sweep:
        kh, kr = _case_rows(wf, summary)
        md += ["## Test cases", "", "Each case flown once by every controller (return over the flight; a point "
               "without a trim is reported, not flown).", "", _md_table(kh, kr), ""]
        case_html = f"<h2>Test cases</h2>{_html_table(kh, kr)}"
        if wf.sweep:
            sh, sr = _sweep_rows(wf, summary)
            md += ["## Sweeps (over the points that trim)", "", _md_table(sh, sr), ""]
            case_html += f"<h2>Sweeps (over the points that trim)</h2>{_html_table(sh, sr)}"
    V = _lyapunov_session(wf, wf_dir)
    energies = {sc: _energies(out, wf, sc, V) for sc in wf.scenarios} if V is not None else {}
    eh, er = _energy_rows(wf, energies)
    energy_html = ""
    if er:
        md += ["## Lyapunov energy after the fault", "",
               f"V(s) of `{wf.lyapunov_onnx}` along every flight from the fault onset to its end; means over "
               "the flights.", "", _md_table(eh, er), ""]
        energy_html = f"<h2>Lyapunov energy after the fault</h2>{_html_table(eh, er)}"
    attention_md, attention_html = _attention_section(out, wf, wf_dir)
    md += attention_md + ["Trajectories: `trajectories/*.parquet`; evidence: `evidence/`.", ""]
    atomic_write_bytes(out / "report.md", "\n".join(md).encode())

    figs = []
    for s in wf.scenarios:
        for png, what in ((_trajectory_figure(out, wf, s), "trajectories"),
                          (_lyapunov_figure(wf, s, energies[s]) if V is not None else None, "Lyapunov energy")):
            if png:
                figs.append(f'<h3>{html.escape(s)}: {what}</h3><img alt="{html.escape(s)} {what}" '
                            f'src="data:image/png;base64,{base64.b64encode(png).decode()}">')
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>{html.escape(wf.workflow)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #999;padding:3px 8px;font-size:13px}}</style></head><body>
<h1>{html.escape(wf.workflow)}</h1><p>{html.escape(wf.description)}</p>
<h2>Comparison (return mean ± std, crash rate)</h2>{_html_table(ch, cr)}
<h2>Tracking error</h2>{_html_table(th, tr)}
<h2>Flight envelope (worst episode of each cell, true state)</h2>{_html_table(eh_, er_)}
<h2>Requirements</h2>{_html_table(rh, rr)}
{case_html}
{energy_html}
<h2>Trajectories (h, psi, V_T with set-points; body rates after the fault) and Lyapunov energy V(s)</h2>{''.join(figs)}
<h2>DT attention before and after the fault</h2>{''.join(attention_html)}
</body></html>"""
    atomic_write_bytes(out / "report.html", page.encode())


def fmu_validation_log(wf: Workflow, fmus: dict[str, str]) -> str:
    """fmpy.validation.validate_fmu on every FMU controller of the workflow, as a plain-text log."""
    import importlib.metadata

    from fmpy import platform as fmpy_platform
    from fmpy import supported_platforms
    from fmpy.validation import validate_fmu

    lines = [f"# fmpy {importlib.metadata.version('fmpy')} fmpy.validation.validate_fmu: FMU controllers of "
             f"workflow {wf.workflow!r}", ""]
    if not fmus:
        lines.append(f"no FMU controllers in workflow {wf.workflow!r}")
    for cid, path in sorted(fmus.items()):
        problems = validate_fmu(path)
        lines += [f"## {cid}: {path}", f"platforms: {', '.join(supported_platforms(path)) or 'none'} "
                  f"(this host: {fmpy_platform})",
                  f"result: {'PASS, no problems found' if not problems else f'FAIL, {len(problems)} problem(s)'}"]
        lines += [f"  - {p}" for p in problems]
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def write_evidence(out: Path, wf: Workflow, reqs: list[dict], config_index: dict, env_record: dict,
                   fmu_validation: str) -> None:
    ev = out / "evidence"
    ev.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(ev / "requirements_trace.json", json.dumps(reqs, indent=1).encode())
    lines = ["# Requirements-to-test trace", ""]
    for r in reqs:
        lines += [f"## {r['id']}: {r['verdict'].upper()}", "", r["text"], "",
                  f"- metric: {r['metric']} on {r['scenario']} / {r['controller']} = {r['value']}",
                  f"- threshold: max {r['max']}, min {r['min']}"
                  + "".join(f" ({k}: {v['factor']:g} x {r['metric']} of {v['controller']} = {v['value']})"
                            for k, v in (r.get("relative_to") or {}).items()),
                  f"- test cases: {', '.join(r['test_cases'])}", ""]
    atomic_write_bytes(ev / "requirements_trace.md", "\n".join(lines).encode())
    atomic_write_bytes(ev / "configuration_index.json", json.dumps(config_index, indent=1, sort_keys=True).encode())
    atomic_write_bytes(ev / "environment.json", json.dumps(env_record, indent=1, sort_keys=True).encode())
    atomic_write_bytes(ev / "fmu_validation.log", fmu_validation.encode())
