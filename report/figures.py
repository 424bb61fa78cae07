#!/usr/bin/env python3
"""Figures of a study from the runout results database (db/SCHEMA.md), as PNG files.

  fig3a_runout_evolution.png  normalised run-out (L - L_i)/L_i against t/tau_c, every run (the paper's Fig. 3a)
  fig4a_ke_evolution.png      KE/E_0 against t/tau_c, every run (Fig. 4a)
  fig3b_runout_final.png      final normalised run-out against volume, seed mean +/- sd (Fig. 3b)
  fig4b_ke_total.png          total normalised KE (area under KE/E_0) against volume (Fig. 4b)
  fig_table1_aoa.png          angle of attack at 3 tau_c against volume, with the paper's Table 1 beside ours
  fig5_pore_pressure.png      excess pore pressure on the failure plane at tau_c / (gamma_w H_i) against volume,
                              submerged runs, seed mean +/- sd (Fig. 5)
  fig6_froude.png             densimetric Froude number at the flow front against t/tau_c, every submerged run,
                              with the hydroplaning threshold 0.4 (Fig. 6)
  fig7_profiles.png           deposit outline h(x) at several times, dry and submerged, for one volume and seed:
                              the smallest volume with both finished (Fig. 7)
  fig2_snapshots.png          flow snapshots of one submerged run (the smallest volume with a finished submerged run
                              that has grain snapshots; the run with the most snapshot times, seed 1 among equals,
                              else the lowest seed), one panel per snapshot time:
                              grains at their true radius coloured by speed over the block-averaged fluid speed |u|,
                              cropped to the grains' extent over all times plus 0.5 H_i (Fig. 2)
  fig8_front_vorticity.png    out-of-plane vorticity omega_z = d(uy)/dx - d(ux)/dy at 3 tau_c around the front, one
                              panel per volume (one submerged run each, seed 1 else the lowest), grains in grey (Fig. 8)
  fig9_front_streamlines.png  streamlines of the fluid velocity at 3 tau_c around the front, same runs and windows as
                              fig8, over the fluid speed, grains in grey (Fig. 9)

Figures 2, 8 and 9 come from the snapshot tables (grain_snapshot_sets, fluid_snapshot_grids: schema version 3); runs or
databases without them get the figure with a "no ... to draw" note. The front window of figures 8 and 9 is
x in [x_f - 1.5 H_i, x_f + 1.0 H_i], y in [0, 1.5 H_i], where the front x_f is the largest x + r of the run's grains
at 3 tau_c (from the grain snapshot itself, not the series front_m, so that window and grains always agree).
The vorticity is numpy.gradient's central differences on the coarse fluid grid, masked where the fluid fraction is
below 0.5; for each fig8 panel one line "figures.py: fig8 volume V run ID: max |omega_z| = W 1/s" goes to stdout,
the maximum over the window's cells whose whole stencil (the cell and its four neighbours) is fluid and inside the
grid, i.e. free of one-sided edge differences and of the zero velocity of grain-covered blocks.

Dry runs (fluid "none") are dashed / open markers, submerged ones (fluid "water") solid / filled; one colour
per volume. Reads the database only (read-only connection), writes each PNG atomically (temp + rename).
Needs Debian's python3-matplotlib. Exit codes: 0 ok, 1 failed, 2 bad input (missing database, unknown study).

Usage: figures.py --db DB --study NAME --out DIR [--model NAME]
"""
import argparse
import math
import os
import pathlib
import sqlite3
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import matplotlib.colors  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

DRY, SUBMERGED = "none", "water"
GROUP_LABEL = {DRY: "dry", SUBMERGED: "submerged"}
LINESTYLE = {DRY: "--", SUBMERGED: "-"}

# The paper's Table 1 (angle of attack at 3 tau_c, degrees): volume -> (sub min, sub max, dry min, dry max).
PAPER_TABLE1 = {
    10000: (39.5, 51.2, 30.7, 40.8),
    20000: (46.0, 56.8, 29.5, 39.2),
    30000: (44.0, 57.5, 29.9, 40.3),
    40000: (48.7, 57.4, 30.9, 40.5),
    50000: (52.9, 61.4, 30.1, 41.5),
    60000: (53.0, 61.2, 30.0, 40.1),
}


class BadInput(Exception):
    pass


def connect_readonly(path):
    p = pathlib.Path(path)
    if not p.is_file():
        raise BadInput(f"--db {path}: no such database file")
    con = sqlite3.connect(p.resolve().as_uri() + "?mode=ro", uri=True)
    con.execute("PRAGMA busy_timeout = 10000")
    return con


def load(con, study, model=None):
    if con.execute("SELECT 1 FROM studies WHERE name = ?", (study,)).fetchone() is None:
        names = [r[0] for r in con.execute("SELECT name FROM studies ORDER BY name")]
        raise BadInput(f"--study {study}: no such study (the database holds: {', '.join(names) or 'none'})")
    runs = {}
    for run_id, status, volume, fluid, seed, grain_scale in con.execute(
        "SELECT run_id, status, volume_cm3, fluid, seed, grain_scale FROM study_run_labels WHERE study = ? "
        "ORDER BY position",
        (study,),
    ):
        runs[run_id] = {"status": status, "volume": volume, "fluid": fluid, "seed": seed,
                        "grain_scale": grain_scale, "series": {}, "metrics": {}}
    done = [r for r, v in runs.items() if v["status"] == "done"]
    for run_id, name, t, value in con.execute(
        "SELECT s.run_id, s.name, s.t_tau_c, s.value FROM series s JOIN study_runs sr ON sr.run_id = s.run_id "
        "JOIN runs r ON r.id = s.run_id WHERE sr.study = ? AND r.status = 'done' "
        "AND s.name IN ('runout_norm', 'ke_norm', 'froude') ORDER BY s.run_id, s.name, s.t_tau_c",
        (study,),
    ):
        runs[run_id]["series"].setdefault(name, ([], []))
        runs[run_id]["series"][name][0].append(t)
        runs[run_id]["series"][name][1].append(value)
    for run_id, name, value in con.execute(
        "SELECT m.run_id, m.name, m.value FROM metrics m JOIN study_runs sr ON sr.run_id = m.run_id "
        "JOIN runs r ON r.id = m.run_id WHERE sr.study = ? AND r.status = 'done' AND m.value IS NOT NULL "
        "AND m.name IN ('runout_norm', 'ke_total_norm', 'aoa_min_deg', 'aoa_max_deg', 'pore_pressure_norm_tau_c', "
        "'L_i', 'H_i')",
        (study,),
    ):
        runs[run_id]["metrics"][name] = value
    withhold_unsettled(con, study, runs)
    if model is not None:
        # As report/study_data.cpp: a resolved case leaves the default model, "physical", out.
        models = dict(con.execute(
            "SELECT r.id, COALESCE(json_extract(r.case_json, '$.model'), 'physical') FROM runs r "
            "JOIN study_runs sr ON sr.run_id = r.id WHERE sr.study = ?", (study,)))
        if model not in set(models.values()):
            held = ", ".join(sorted(set(models.values()))) or "no runs"
            raise BadInput(f"--model {model}: no run of study {study} has this model (it holds: {held})")
        runs = {r: v for r, v in runs.items() if models.get(r) == model}
        done = [r for r in done if r in runs]
    return runs, len(done)


# As report/study_data.hpp: a run that stopped at t_end before settling has no final deposit, and one that also
# stopped before the angle-of-attack time (aoa_from_final_state = 1 without settling) no angle at 3 tau_c.
FINAL_STATE_METRICS = ("runout_norm", "ke_total_norm")
AOA_TIME_METRICS = ("aoa_min_deg", "aoa_max_deg")


def withhold_unsettled(con, study, runs):
    """Leaves those values out of the final-value figures; the runs' count goes into the status note."""
    flags = {}
    for run_id, name, value, text in con.execute(
        "SELECT m.run_id, m.name, m.value, m.text_value FROM metrics m JOIN study_runs sr ON sr.run_id = m.run_id "
        "JOIN runs r ON r.id = m.run_id WHERE sr.study = ? AND r.status = 'done' "
        "AND m.name IN ('stop_reason', 'aoa_from_final_state')",
        (study,),
    ):
        flags.setdefault(run_id, {})[name] = text if name == "stop_reason" else value
    for run_id, f in flags.items():
        if f.get("stop_reason") in (None, "", "settled"):
            continue
        run = runs[run_id]
        withheld = [m for m in FINAL_STATE_METRICS if run["metrics"].pop(m, None) is not None]
        if f.get("aoa_from_final_state"):
            withheld += [m for m in AOA_TIME_METRICS if run["metrics"].pop(m, None) is not None]
        if withheld:
            run["withheld"] = withheld


def volume_colours(runs):
    volumes = sorted({v["volume"] for v in runs.values() if v["volume"] is not None})
    cmap = matplotlib.colormaps["viridis"]
    n = max(len(volumes) - 1, 1)
    return {vol: cmap(0.9 * i / n) for i, vol in enumerate(volumes)}


def fmt_volume(v):
    return f"{v:,.0f}"


def process_umask():
    """The umask, which Python reads only by setting it: set and restored at once (one thread)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def save(fig, out_dir, name, written):
    """Writes the figure atomically: a reader never sees half a PNG."""
    fd, tmp = tempfile.mkstemp(prefix="." + name, suffix=".tmp", dir=out_dir)
    os.close(fd)
    try:
        # mkstemp creates the file 0600 and savefig keeps that mode: give it the mode every other output
        # gets (0666 less the process umask, as report.md), or the PNGs are unreadable to the group.
        os.chmod(tmp, 0o666 & ~process_umask())
        fig.savefig(tmp, format="png", dpi=130)
        os.replace(tmp, os.path.join(out_dir, name))
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    plt.close(fig)
    written.append(os.path.join(out_dir, name))


def status_note(runs):
    """One line: what is missing, so that an empty curve is explained in the figure itself."""
    counts = {}
    for v in runs.values():
        key = (GROUP_LABEL.get(v["fluid"], str(v["fluid"])), v["status"])
        counts[key] = counts.get(key, 0) + 1
    parts = [f"{g}: {n} {s}" for (g, s), n in sorted(counts.items()) if s != "done"]
    unsettled = sum(1 for v in runs.values() if v.get("withheld"))
    if unsettled:
        parts.append(f"{unsettled} run(s) stopped at t_end before settling (final values left out)")
    return ("not in the figure: " + "; ".join(parts)) if parts else ""


def add_note(fig, text):
    if text:
        fig.text(0.01, 0.01, text, fontsize=7, color="0.35", ha="left", va="bottom")


def finish(fig, notes, right=1.0):
    """Writes the non-empty notes, one line each, under the axes and lays the figure out around them; `right` < 1
    keeps a strip of the figure free (for colour bars placed by hand). Returns the bottom of the laid-out area."""
    lines = [n for n in notes if n]
    add_note(fig, "\n".join(lines))
    bottom = 0.01 + 0.022 * max(len(lines), 1)
    fig.tight_layout(rect=(0, bottom, right, 1))
    return bottom


def evolution_figure(runs, colours, series, ylabel, title, study, fname, out_dir, written,
                     groups=(DRY, SUBMERGED), reference=None, extra_notes=(), legend_outside=False):
    """Every finished run of `groups` against t/tau_c; `reference` = (y, label) draws a horizontal line;
    `legend_outside` puts the legend right of the axes, where it hides no curve."""
    fig, ax = plt.subplots(figsize=(9.5 if legend_outside else 7.5, 4.8))
    drawn = {g: 0 for g in groups}
    for v in runs.values():
        if series not in v["series"] or v["fluid"] not in drawn:
            continue
        t, y = v["series"][series]
        ax.plot(t, y, LINESTYLE[v["fluid"]], color=colours.get(v["volume"], "k"), lw=1.1, alpha=0.85)
        drawn[v["fluid"]] += 1
    for stage_end in (3.0, 6.0):  # the paper's stages: initiation < 3, spreading 3-6, settlement > 6 tau_c
        ax.axvline(stage_end, color="0.8", lw=0.8, zorder=0)
    if reference is not None:
        ax.axhline(reference[0], color="tab:red", lw=1.0, ls=":", zorder=1)
    ax.set_xlabel(r"normalised time $t/\tau_c$ ($\tau_c = \sqrt{H_i/g}$)")
    ax.set_ylabel(ylabel)
    ax.set_title(f"study {study}: {title}")
    ax.grid(alpha=0.3)
    handles = [Line2D([], [], color=c, lw=2, label=f"V = {fmt_volume(vol)} cm$^3$") for vol, c in colours.items()]
    handles += [Line2D([], [], color="k", ls=LINESTYLE[g], label=f"{GROUP_LABEL[g]} ({drawn[g]} runs)")
                for g in groups]
    handles.append(Line2D([], [], color="0.8", lw=0.8, label=r"stage ends ($3, 6\,\tau_c$)"))
    if reference is not None:
        handles.append(Line2D([], [], color="tab:red", lw=1.0, ls=":", label=reference[1]))
    if legend_outside:
        ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        ax.legend(handles=handles, fontsize=8, loc="best", ncol=2)
    if not any(drawn.values()):
        ax.set_xlim(0, 10)  # else the stage lines alone set the axis
        which = " or ".join(GROUP_LABEL[g] for g in groups)
        ax.text(0.5, 0.5, f"no finished {which} run has the series '{series}'", transform=ax.transAxes,
                ha="center")
    finish(fig, [status_note(runs), *extra_notes])
    save(fig, out_dir, fname, written)


def mean_sd(values):
    n = len(values)
    m = sum(values) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in values) / (n - 1)) if n > 1 else float("nan")
    return m, sd


def final_values(runs, metric, fluid):
    by_volume = {}
    for v in runs.values():
        if v["fluid"] == fluid and metric in v["metrics"] and v["volume"] is not None:
            by_volume.setdefault(v["volume"], []).append(v["metrics"][metric])
    return dict(sorted(by_volume.items()))


def plot_group(ax, runs, metric, fluid, colour, marker, label, offset):
    data = final_values(runs, metric, fluid)
    if not data:
        ax.plot([], [], marker, color=colour, mfc="none" if fluid == DRY else colour,
                label=f"{label}: no finished run has a value")
        return
    xs, ms, sds, ns = [], [], [], []
    for vol, vals in data.items():
        m, sd = mean_sd(vals)
        xs.append(vol + offset)
        ms.append(m)
        sds.append(0.0 if math.isnan(sd) else sd)
        ns.append(len(vals))
        ax.plot([vol + offset] * len(vals), vals, ".", color=colour, alpha=0.35, ms=4)
    nmin, nmax = min(ns), max(ns)
    nlabel = f"n={nmin}" if nmin == nmax else f"n={nmin}-{nmax}"
    ax.errorbar(xs, ms, yerr=sds, fmt=marker + "-" if fluid == SUBMERGED else marker + "--", color=colour,
                mfc="white" if fluid == DRY else colour, capsize=3, lw=1,
                label=f"{label}: seed mean $\\pm$ sd ({nlabel})")


def marker_offset(runs):
    """Dry and submerged markers are shifted apart by a small fraction of the volume range."""
    volumes = sorted({v["volume"] for v in runs.values() if v["volume"] is not None})
    span = (volumes[-1] - volumes[0]) if len(volumes) > 1 else (volumes[0] if volumes else 1.0)
    return 0.006 * span


def volume_axis(ax):
    ax.set_xlabel(r"initial volume $V$ (cm$^3$ per m of depth)")
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda x, _: f"{x:,.0f}"))


def final_figure(runs, metric, ylabel, title, study, fname, out_dir, written):
    fig, ax = plt.subplots(figsize=(6.8, 4.6))
    dx = marker_offset(runs)
    plot_group(ax, runs, metric, DRY, "tab:orange", "o", "dry", -dx)
    plot_group(ax, runs, metric, SUBMERGED, "tab:blue", "s", "submerged", dx)
    volume_axis(ax)
    ax.set_ylabel(ylabel)
    ax.set_title(f"study {study}: {title}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    add_note(fig, status_note(runs))
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save(fig, out_dir, fname, written)


def aoa_figure(runs, study, out_dir, written):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), sharey=True)
    for ax, metric, col, name in ((axes[0], "aoa_min_deg", 0, "minimum"), (axes[1], "aoa_max_deg", 1, "maximum")):
        dx = marker_offset(runs)
        plot_group(ax, runs, metric, DRY, "tab:orange", "o", "dry (ours)", -dx)
        plot_group(ax, runs, metric, SUBMERGED, "tab:blue", "s", "submerged (ours)", dx)
        vols = sorted(PAPER_TABLE1)
        ax.plot(vols, [PAPER_TABLE1[v][col + 2] for v in vols], "x:", color="tab:orange", label="dry (paper Table 1)")
        ax.plot(vols, [PAPER_TABLE1[v][col] for v in vols], "x:", color="tab:blue", label="submerged (paper Table 1)")
        ax.set_title(f"angle of attack at $3\\tau_c$, {name}")
        volume_axis(ax)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[0].set_ylabel("angle of attack (degrees)")
    fig.suptitle(f"study {study}: angle of attack (cf. the paper's Table 1)")
    add_note(fig, status_note(runs))
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save(fig, out_dir, "fig_table1_aoa.png", written)


def missing_metric_note(runs, metric, fluid):
    """Finished runs of `fluid` that lack `metric` (written by older code, or not evaluable): say how many."""
    lacking = sum(1 for v in runs.values()
                  if v["fluid"] == fluid and v["status"] == "done" and metric not in v["metrics"])
    if not lacking:
        return ""
    return f"{lacking} finished {GROUP_LABEL[fluid]} run(s) without {metric}, not in the figure"


def pore_pressure_figure(runs, study, out_dir, written):
    metric = "pore_pressure_norm_tau_c"
    fig, ax = plt.subplots(figsize=(6.8, 4.6))
    plot_group(ax, runs, metric, SUBMERGED, "tab:blue", "s", "submerged", 0.0)
    ax.axhline(0.0, color="0.5", lw=0.8, zorder=0)  # the paper's point is the sign: negative = suction
    if not final_values(runs, metric, SUBMERGED):
        ax.text(0.5, 0.6, f"no finished submerged run has {metric}", transform=ax.transAxes, ha="center")
    volume_axis(ax)
    volumes = sorted({v["volume"] for v in runs.values() if v["volume"] is not None})
    if volumes:  # the study's volumes, also those without a submerged value (and an axis when none has one)
        pad = 0.05 * ((volumes[-1] - volumes[0]) or volumes[0] or 1.0)
        ax.set_xlim(volumes[0] - pad, volumes[-1] + pad)
    ax.set_ylabel(r"excess pore pressure at $\tau_c$, $\overline{\Delta p}/(\gamma_w H_i)$")
    ax.set_title(f"study {study}: pore pressure on the failure plane (cf. the paper's Fig. 5)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    finish(fig, ["mean over the assumed 45 deg failure plane from the gate foot (docs/METRICS.md); "
                 "dry runs have no pore pressure",
                 missing_metric_note(runs, metric, SUBMERGED), status_note(runs)])
    save(fig, out_dir, "fig5_pore_pressure.png", written)


def froude_figure(runs, colours, study, out_dir, written):
    # Grains coarser than the paper's (grains.scale > 1) widen the 15-diameter front window: the values are
    # then not comparable with the paper's (docs/METRICS.md), which the reader must see in the figure.
    scales = sorted({v["grain_scale"] for v in runs.values()
                     if v["fluid"] == SUBMERGED and "froude" in v["series"] and v["grain_scale"] not in (None, 1)})
    scale_note = (f"grain scale {', '.join(f'{x:g}' for x in scales)}: front window 15 d wider than the paper's, "
                  "Fr_d not comparable with its values (docs/METRICS.md)") if scales else ""
    evolution_figure(runs, colours, "froude", r"densimetric Froude number $U/\sqrt{(\rho_d/\rho_w)\,gH}$",
                     "Froude number at the flow front (cf. the paper's Fig. 6)", study, "fig6_froude.png",
                     out_dir, written, groups=(SUBMERGED,),
                     reference=(0.4, "$Fr_d = 0.4$\n(hydroplaning, Harbitz 2003)"), extra_notes=(scale_note,),
                     legend_outside=True)


PROFILE_TIMES = (0.0, 1.0, 2.0, 3.0, 6.0, 9.0)  # the paper's Fig. 2 and 7 times, in tau_c


def seed_key(seed):
    """Sort key of the seed a figure shows: seed 1 first, then the lowest."""
    return (seed != 1, seed is None, seed if seed is not None else 0)


def load_profiles(con, run_id):
    """{t_tau_c: [from_final_state, [x_m], [h_m]]} of one run, x ascending."""
    profiles = {}
    for t, final, x, h in con.execute(
        "SELECT t_tau_c, from_final_state, x_m, h_m FROM profiles WHERE run_id = ? ORDER BY t_tau_c, x_m",
        (run_id,),
    ):
        entry = profiles.setdefault(t, [bool(final), [], []])
        entry[1].append(x)
        entry[2].append(h)
    return profiles


def profile_runs(con, runs):
    """The (volume, {fluid: run_id}) of Fig. 7: the smallest volume with a finished dry and a finished submerged
    run (runs with profiles preferred), seed 1 where present, else the lowest seed; the same seed for both
    when they share one. Without such a volume, the smallest volume with any finished run, alone."""
    done = [(r, v) for r, v in runs.items() if v["status"] == "done" and v["volume"] is not None
            and v["fluid"] in LINESTYLE]
    with_profiles = {r for r, _ in done
                     if con.execute("SELECT 1 FROM profiles WHERE run_id = ? LIMIT 1", (r,)).fetchone()}
    for pool in ([rv for rv in done if rv[0] in with_profiles], done):
        by_volume = {}
        for r, v in pool:
            by_volume.setdefault(v["volume"], {}).setdefault(v["fluid"], {}).setdefault(v["seed"], r)
        both = sorted(vol for vol, g in by_volume.items() if len(g) == 2)
        if both:
            groups = by_volume[both[0]]
            common = set(groups[DRY]) & set(groups[SUBMERGED])
            if common:
                seed = min(common, key=seed_key)
                return both[0], {f: groups[f][seed] for f in (DRY, SUBMERGED)}
            return both[0], {f: groups[f][min(groups[f], key=seed_key)] for f in (DRY, SUBMERGED)}
    if done:
        volume = min(v["volume"] for _, v in done)
        groups = {}
        for r, v in done:
            if v["volume"] == volume:
                groups.setdefault(v["fluid"], {}).setdefault(v["seed"], r)
        return volume, {f: g[min(g, key=seed_key)] for f, g in groups.items()}
    return None, {}


def profiles_figure(con, runs, study, out_dir, written):
    fig, ax = plt.subplots(figsize=(8.0, 4.6))
    notes = []
    volume, chosen = profile_runs(con, runs)
    profiles = {f: load_profiles(con, r) for f, r in chosen.items()}
    # Normalise by the column's initial size when both runs give it (same volume: same L_i, H_i).
    sizes = [(runs[r]["metrics"].get("L_i"), runs[r]["metrics"].get("H_i")) for r in chosen.values()]
    normalised = bool(sizes) and all(L and H for L, H in sizes)
    L_i, H_i = sizes[0] if normalised else (1.0, 1.0)
    # The paper's times that the runs have, and each run's last one.
    times = set()
    for p in profiles.values():
        times.update(t for t in p if any(abs(t - w) < 1e-6 for w in PROFILE_TIMES))
        if p:
            times.add(max(p))
    times = sorted(times)
    cmap = matplotlib.colormaps["plasma"]
    time_colour = {t: cmap(0.85 * i / max(len(times) - 1, 1)) for i, t in enumerate(times)}
    handles = []
    for t in times:
        settled = [GROUP_LABEL[f] for f, p in profiles.items() if t in p and p[t][0]]
        for f, p in profiles.items():
            if t in p:
                _, x, h = p[t]
                ax.plot([xi / L_i for xi in x], [hi / H_i for hi in h], LINESTYLE[f], color=time_colour[t], lw=1.2)
        label = rf"$t = {t:g}\,\tau_c$" + (f" ({', '.join(settled)}: settled, final state)" if settled else "")
        handles.append(Line2D([], [], color=time_colour[t], lw=2, label=label))
    if normalised:
        ax.axvline(1.0, color="0.6", lw=0.8, ls="-.", zorder=0)
        handles.append(Line2D([], [], color="0.6", lw=0.8, ls="-.", label=r"gate, $x = L_i$"))
    for f in (DRY, SUBMERGED):
        if f in chosen:
            r = chosen[f]
            handles.append(Line2D([], [], color="k", ls=LINESTYLE[f],
                                  label=f"{GROUP_LABEL[f]}, seed {runs[r]['seed']} (run {r[:8]})"))
        else:
            notes.append(f"no finished {GROUP_LABEL[f]} run at any volume")
        if f in chosen and not profiles[f]:
            notes.append(f"the {GROUP_LABEL[f]} run {chosen[f][:8]} has no profiles")
    if not times:
        ax.text(0.5, 0.5, "no profiles to draw", transform=ax.transAxes, ha="center")
    if normalised:
        ax.set_xlabel(r"$x/L_i$ (wall at 0)")
        ax.set_ylabel(r"free-surface height $h/H_i$")
    else:
        ax.set_xlabel(r"$x$ (m, wall at 0)")
        ax.set_ylabel(r"free-surface height $h$ (m)")
        if chosen:
            notes.append("L_i or H_i missing from the runs' metrics: x and h in metres")
    where = f"V = {fmt_volume(volume)} cm$^3$" if volume is not None else "no finished run"
    ax.set_title(f"study {study}: deposit outline, {where} (cf. the paper's Fig. 7)", fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    if handles:
        ax.legend(handles=handles, fontsize=8, loc="best")
    seeds = {runs[r]["seed"] for r in chosen.values()}
    if len(chosen) == 2 and len(seeds) == 2:
        notes.append("no seed has both a finished dry and a finished submerged run here: two different columns")
    notes.append(status_note(runs))
    finish(fig, notes)
    save(fig, out_dir, "fig7_profiles.png", written)


# --- Snapshots (schema version 2): Figures 2, 8 and 9 -------------------------------------------------------------

FRONT_TIME = 3.0  # tau_c: the paper's Figs. 8 and 9
TIME_TOL = 1e-6  # snapshot times are compared with this tolerance (tau_c)
VORTICITY_MIN_FLUID = 0.5  # blocks with a smaller fluid fraction have no vorticity drawn
FLUID_CMAP = matplotlib.colors.ListedColormap(matplotlib.colormaps["Blues"](np.linspace(0.0, 0.55, 256)))
GRAIN_GREY = "0.45"
# Schema version 3: one row per run and time (version 2's grain_snapshots and fluid_snapshots rows are migrated)
GRAIN_TABLE = "grain_snapshot_sets"
FLUID_TABLE = "fluid_snapshot_grids"


def has_table(con, name):
    """Databases older than schema version 2 have no snapshot tables: their runs simply have no snapshots."""
    return con.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", (name,)).fetchone() is not None


def has_snapshot(con, table, run_id, t=None):
    """Whether `run_id` has rows in `table` (at t/tau_c = t when given); one primary-key seek."""
    if not has_table(con, table):
        return False
    if t is None:
        row = con.execute(f"SELECT 1 FROM {table} WHERE run_id = ? LIMIT 1", (run_id,)).fetchone()
    else:
        row = con.execute(f"SELECT 1 FROM {table} WHERE run_id = ? AND t_tau_c BETWEEN ? AND ? LIMIT 1",
                          (run_id, t - TIME_TOL, t + TIME_TOL)).fetchone()
    return row is not None


def snapshot_times(con, table, run_id):
    """The distinct snapshot times of one run, ascending: one primary-key seek per time, not a scan of its rows."""
    if not has_table(con, table):
        return []
    times = []
    t = con.execute(f"SELECT MIN(t_tau_c) FROM {table} WHERE run_id = ?", (run_id,)).fetchone()[0]
    while t is not None:
        times.append(t)
        t = con.execute(f"SELECT MIN(t_tau_c) FROM {table} WHERE run_id = ? AND t_tau_c > ?",
                        (run_id, t + TIME_TOL)).fetchone()[0]
    return times


def load_grains(con, run_id, t):
    """{x, y, r, speed}: numpy arrays of every grain of one run at t/tau_c = t, by atom id (empty without a
    snapshot). Schema version 3 stores each time as one row of float32 BLOBs (db/SCHEMA.md, grain_snapshot_sets)."""
    row = None
    if has_table(con, GRAIN_TABLE):
        row = con.execute(f"SELECT x_m, y_m, r_m, speed_m_s FROM {GRAIN_TABLE} WHERE run_id = ? "
                          "AND t_tau_c BETWEEN ? AND ?", (run_id, t - TIME_TOL, t + TIME_TOL)).fetchone()
    x, y, r, speed = ((np.frombuffer(b, dtype="<f4").astype(float) for b in row) if row
                      else (np.zeros(0) for _ in range(4)))
    return {"x": x, "y": y, "r": r, "speed": speed}


class FluidGrid:
    """One fluid snapshot on its regular coarse grid: centres x (nx), y (ny), spacing dx, dy; ux, uy, fraction
    (ny, nx), from its stored row: nx * ny float32 values per field (widened to float64 exactly). Blocks that had
    no value when the run was ingested are stored covered by grains (fraction 0, velocity 0)."""

    def __init__(self, nx, ny, x0, y0, dx, dy, ux, uy, fraction):
        self.dx, self.dy = dx, dy
        self.x = x0 + dx * np.arange(nx)
        self.y = y0 + dy * np.arange(ny)
        self.ux, self.uy, self.fraction = (np.frombuffer(b, dtype="<f4").astype(float).reshape(ny, nx)
                                           for b in (ux, uy, fraction))

    def usable(self):
        """Differences and streamlines need at least 2 x 2 cells."""
        return len(self.x) >= 2 and len(self.y) >= 2

    def edges(self, lo_i=0, hi_i=None, lo_j=0, hi_j=None):
        """Cell edges (for pcolormesh) of the columns lo_i..hi_i-1 and rows lo_j..hi_j-1."""
        hi_i = len(self.x) if hi_i is None else hi_i
        hi_j = len(self.y) if hi_j is None else hi_j
        dx, dy = self.dx or 1.0, self.dy or 1.0
        return (self.x[0] - 0.5 * dx + dx * np.arange(lo_i, hi_i + 1),
                self.y[0] - 0.5 * dy + dy * np.arange(lo_j, hi_j + 1))

    def speed(self):
        """|u|, masked where grains cover the whole block (fraction 0)."""
        return np.ma.masked_where(self.fraction <= 0.0, np.hypot(self.ux, self.uy))

    def window(self, x0, x1, y0, y1, pad=0):
        """(lo_i, hi_i, lo_j, hi_j): the columns and rows whose centres lie in [x0, x1] x [y0, y1], `pad` cells
        more on each side, within the grid."""
        i = np.nonzero((self.x >= x0 - pad * self.dx - 1e-12) & (self.x <= x1 + pad * self.dx + 1e-12))[0]
        j = np.nonzero((self.y >= y0 - pad * self.dy - 1e-12) & (self.y <= y1 + pad * self.dy + 1e-12))[0]
        if not i.size or not j.size:
            return 0, 0, 0, 0
        return i[0], i[-1] + 1, j[0], j[-1] + 1


def load_fluid(con, run_id, t):
    """The fluid snapshot of one run at t/tau_c = t as a FluidGrid, or None (dry run, or no snapshot). Schema
    version 3 stores each as one row: the grid's geometry and its fields as little-endian float32 BLOBs, row-major
    with y outer (db/SCHEMA.md, fluid_snapshot_grids)."""
    if not has_table(con, FLUID_TABLE):
        return None
    row = con.execute(f"SELECT nx, ny, x0_m, y0_m, dx_m, dy_m, ux_m_s, uy_m_s, fluid_fraction FROM {FLUID_TABLE} "
                      "WHERE run_id = ? AND t_tau_c BETWEEN ? AND ?", (run_id, t - TIME_TOL, t + TIME_TOL)).fetchone()
    return FluidGrid(*row) if row else None


def vorticity(grid):
    """(omega_z, clean): omega_z = d(uy)/dx - d(ux)/dy by numpy.gradient (central differences inside the grid,
    one-sided at its edges), NaN where the fluid fraction is below VORTICITY_MIN_FLUID; `clean` marks the cells
    whose whole central-difference stencil (the cell and its four neighbours) is fluid and inside the grid, where
    neither an edge's one-sided difference nor the zero velocity of a grain-covered block enters the value."""
    omega = np.gradient(grid.uy, grid.dx, axis=1) - np.gradient(grid.ux, grid.dy, axis=0)
    fluid = grid.fraction >= VORTICITY_MIN_FLUID
    clean = np.zeros_like(fluid)
    clean[1:-1, 1:-1] = (fluid[1:-1, 1:-1] & fluid[:-2, 1:-1] & fluid[2:, 1:-1]
                         & fluid[1:-1, :-2] & fluid[1:-1, 2:])
    return np.where(fluid, omega, np.nan), clean


def draw_grains(ax, grains, **style):
    """The grains as circles of their true radius (in data units), drawn above the fluid."""
    n = len(grains["x"])
    kwargs = dict(units="xy", offsets=np.column_stack([grains["x"], grains["y"]]), zorder=3, **style)
    d = 2.0 * grains["r"]
    try:
        coll = EllipseCollection(d, d, np.zeros(n), offset_transform=ax.transData, **kwargs)
    except (TypeError, AttributeError):  # matplotlib < 3.5 names it transOffset
        coll = EllipseCollection(d, d, np.zeros(n), transOffset=ax.transData, **kwargs)
    ax.add_collection(coll, autolim=False)
    return coll


def finished_submerged(runs):
    return [(r, v) for r, v in runs.items()
            if v["status"] == "done" and v["fluid"] == SUBMERGED and v["volume"] is not None]


def snapshot_run(con, runs):
    """(volume, run_id) of Fig. 2: the smallest volume with a finished submerged run that has grain snapshots; there
    the run with the most snapshot times (a run resumed before 5cbe9bd lost those before its checkpoint), seed 1
    among equals, else the lowest seed; without any, the smallest volume's submerged run (which then draws the
    placeholder). (None, None) without a finished submerged run."""
    done = finished_submerged(runs)
    with_snapshots = [(r, v) for r, v in done if has_snapshot(con, GRAIN_TABLE, r)]
    for pool in (with_snapshots, done):
        if pool:
            volume = min(v["volume"] for _, v in pool)
            here = [(r, v) for r, v in pool if v["volume"] == volume]
            return volume, min(here, key=lambda rv: (-len(snapshot_times(con, GRAIN_TABLE, rv[0])),
                                                     seed_key(rv[1]["seed"])))[0]
    return None, None


def run_label(runs, run_id):
    v = runs[run_id]
    return f"V = {fmt_volume(v['volume'])} cm$^3$, seed {v['seed']}, run {run_id[:8]}"


def snapshots_figure(con, runs, study, out_dir, written):
    volume, run_id = snapshot_run(con, runs)
    times = snapshot_times(con, GRAIN_TABLE, run_id) if run_id else []
    title = f"study {study}: flow snapshots (cf. the paper's Fig. 2)"
    if not times:
        fig, ax = plt.subplots(figsize=(8.0, 4.0))
        text = "no grain snapshots to draw" if run_id else "no finished submerged run: no snapshots to draw"
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center")
        ax.set_xlabel(r"$x$ (m, wall at 0)")
        ax.set_ylabel(r"$y$ (m)")
        ax.set_title(title, fontsize=10)
        notes = [f"study {study}, submerged {run_label(runs, run_id)}: no grain snapshots (a run ingested before "
                 "schema version 2?)" if run_id else f"study {study}", status_note(runs)]
        finish(fig, notes)
        save(fig, out_dir, "fig2_snapshots.png", written)
        return
    grains = {t: load_grains(con, run_id, t) for t in times}
    fluid = {t: load_fluid(con, run_id, t) for t in times}
    H_i = runs[run_id]["metrics"].get("H_i")
    x_lo = min(float(np.min(g["x"] - g["r"])) for g in grains.values())
    x_hi = max(float(np.max(g["x"] + g["r"])) for g in grains.values())
    y_lo = min(float(np.min(g["y"] - g["r"])) for g in grains.values())
    y_hi = max(float(np.max(g["y"] + g["r"])) for g in grains.values())
    notes = []
    if H_i:
        margin = 0.5 * H_i
    else:
        margin = 0.1 * max(x_hi - x_lo, y_hi - y_lo, 1e-3)
        notes.append("H_i missing from the run's metrics: margin 10 % of the grains' extent instead of 0.5 H_i")
    view = (max(x_lo - margin, min(0.0, x_lo)), x_hi + margin, min(0.0, y_lo), y_hi + margin)
    aspect = (view[3] - view[2]) / max(view[1] - view[0], 1e-12)
    panel_h = min(max(7.4 * aspect, 0.7), 3.5)
    fig, axes = plt.subplots(len(times), 1, figsize=(9.0, len(times) * (panel_h + 0.45) + 1.1), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    vmax_grain = max(float(np.max(g["speed"])) for g in grains.values()) or 1.0
    grain_norm = matplotlib.colors.Normalize(0.0, vmax_grain)
    fluid_speeds = [float(f.speed().max()) for f in fluid.values() if f is not None and f.speed().count()]
    fluid_norm = matplotlib.colors.Normalize(0.0, max(fluid_speeds, default=0.0) or 1.0)
    grain_coll = fluid_mesh = None
    for ax, t in zip(axes, times):
        f = fluid[t]
        if f is not None:
            xe, ye = f.edges()
            fluid_mesh = ax.pcolormesh(xe, ye, f.speed(), cmap=FLUID_CMAP, norm=fluid_norm, shading="flat",
                                       zorder=1)
        grain_coll = draw_grains(ax, grains[t], cmap="plasma", norm=grain_norm, linewidths=0)
        grain_coll.set_array(grains[t]["speed"])
        ax.set_xlim(view[0], view[1])
        ax.set_ylim(view[2], view[3])
        ax.set_aspect("equal")
        ax.set_title(rf"$t = {t:g}\,\tau_c$" + ("" if f is not None else " (no fluid snapshot)"), fontsize=9)
        ax.set_ylabel(r"$y$ (m)")
        if H_i and runs[run_id]["metrics"].get("L_i"):
            ax.axvline(runs[run_id]["metrics"]["L_i"], color="0.6", lw=0.7, ls="-.", zorder=2)
    axes[-1].set_xlabel(r"$x$ (m, wall at 0; dash-dot: the gate, $x = L_i$)" if runs[run_id]["metrics"].get("L_i")
                        else r"$x$ (m, wall at 0)")
    fig.suptitle(f"{title}, {run_label(runs, run_id)}", fontsize=10)
    if all(f is None for f in fluid.values()):
        notes.append(f"run {run_id[:8]} has no fluid snapshots: grains only")
    notes.insert(0, f"study {study}, submerged run {run_id[:8]}: {len(grains[times[0]]['x'])} grains at their true "
                    "radius, coloured by speed; fluid speed |u| block-averaged, blank where grains fill the block")
    notes.append(status_note(runs))
    bottom = finish(fig, notes, right=0.86)
    top = 0.93
    mid = 0.5 * (bottom + top)
    cax = fig.add_axes((0.89, mid + 0.03, 0.02, top - mid - 0.03))
    fig.colorbar(grain_coll, cax=cax, label="grain speed (m/s)")
    if fluid_mesh is not None:
        cax = fig.add_axes((0.89, bottom + 0.02, 0.02, mid - bottom - 0.05))
        fig.colorbar(fluid_mesh, cax=cax, label=r"fluid speed $|u|$ (m/s)")
    save(fig, out_dir, "fig2_snapshots.png", written)


def front_panels(con, runs):
    """([panel], notes) of Figs. 8 and 9: per volume, the finished submerged run with a grain snapshot at 3 tau_c
    (one with a fluid snapshot too preferred), seed 1 when present, else the lowest; its grains and fluid at
    3 tau_c, the front x_f (largest x + r of those grains) and the window around it."""
    by_volume = {}
    for r, v in finished_submerged(runs):
        by_volume.setdefault(v["volume"], []).append(r)
    panels, lacking = [], []
    for volume in sorted(by_volume):
        ranked = []
        for r in by_volume[volume]:
            if has_snapshot(con, GRAIN_TABLE, r, FRONT_TIME):
                ranked.append((not has_snapshot(con, FLUID_TABLE, r, FRONT_TIME), seed_key(runs[r]["seed"]), r))
        if not ranked:
            lacking.append(volume)
            continue
        run_id = min(ranked)[2]
        grains = load_grains(con, run_id, FRONT_TIME)
        H_i = runs[run_id]["metrics"].get("H_i")
        size_from_grains = not H_i
        if size_from_grains:
            H_i = float(np.max(grains["y"] + grains["r"]))
        front = float(np.max(grains["x"] + grains["r"]))
        panels.append({"volume": volume, "run_id": run_id, "grains": grains,
                       "fluid": load_fluid(con, run_id, FRONT_TIME), "front": front, "H": H_i,
                       "H_from_grains": size_from_grains,
                       "window": (front - 1.5 * H_i, front + 1.0 * H_i, 0.0, 1.5 * H_i)})
    notes = []
    if lacking:
        notes.append("no grain snapshot at 3 tau_c, not in the figure: V = "
                     + ", ".join(fmt_volume(v) for v in lacking) + " cm3")
    if any(p["H_from_grains"] for p in panels):
        notes.append("H_i missing from some runs' metrics: their window uses the grains' height at 3 tau_c instead")
    return panels, notes


def panel_colorbar(ax, mappable, label):
    """A colour bar beside one panel, as tall as the panel after its equal aspect is applied."""
    cax = ax.inset_axes((1.04, 0.0, 0.04, 1.0))
    ax.get_figure().colorbar(mappable, cax=cax, label=label)


def front_figure(panels, runs, study, panel_notes, title, fname, draw, explanation, out_dir, written):
    """One panel per entry of `panels` (window around the front), `draw(ax, panel)` drawing its fluid; grains in
    grey on top. Without panels: the placeholder."""
    if not panels:
        fig, ax = plt.subplots(figsize=(7.0, 4.0))
        ax.text(0.5, 0.5, "no grain snapshots at 3 $\\tau_c$ to draw" if finished_submerged(runs)
                else "no finished submerged run: no snapshots to draw", transform=ax.transAxes, ha="center")
        ax.set_xlabel(r"$x$ (m, wall at 0)")
        ax.set_ylabel(r"$y$ (m)")
        ax.set_title(f"study {study}: {title}", fontsize=10)
        finish(fig, [f"study {study}", *panel_notes, status_note(runs)])
        save(fig, out_dir, fname, written)
        return
    ncols = min(len(panels), 2)
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.6 * ncols, 3.4 * nrows + 1.0), squeeze=False)
    axes = axes.ravel()
    for ax in axes[len(panels):]:
        ax.remove()
    notes = [f"study {study}, runs " + ", ".join(f"{p['run_id'][:8]} (V = {fmt_volume(p['volume'])})"
                                                  for p in panels), *explanation]
    for ax, p in zip(axes, panels):
        x0, x1, y0, y1 = p["window"]
        if p["fluid"] is None:
            ax.text(0.5, 0.85, "no fluid snapshot: grains only", transform=ax.transAxes, ha="center", fontsize=8)
            notes.append(f"run {p['run_id'][:8]} has no fluid snapshot at 3 tau_c")
        elif not p["fluid"].usable():
            ax.text(0.5, 0.85, "fluid grid under 2 x 2 cells", transform=ax.transAxes, ha="center", fontsize=8)
        else:
            draw(ax, p)
        draw_grains(ax, p["grains"], facecolors=GRAIN_GREY, edgecolors="none")
        ax.axvline(p["front"], color="k", lw=0.7, ls=":", zorder=4)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_title(f"{run_label(runs, p['run_id'])}", fontsize=8)
        ax.set_xlabel(r"$x$ (m, wall at 0; dotted: the front)")
        ax.set_ylabel(r"$y$ (m)")
    fig.suptitle(f"study {study}: {title}", fontsize=10)
    notes += [*panel_notes, status_note(runs)]
    finish(fig, notes)
    save(fig, out_dir, fname, written)


def front_vorticity_figure(panels, runs, study, panel_notes, out_dir, written):
    def draw(ax, p):
        g = p["fluid"]
        omega, clean = vorticity(g)
        lo_i, hi_i, lo_j, hi_j = g.window(*p["window"])
        inside = clean[lo_j:hi_j, lo_i:hi_i]
        window_omega = np.abs(omega[lo_j:hi_j, lo_i:hi_i])
        peak = float(window_omega[inside].max()) if inside.any() else None
        where = f"fig8 volume {p['volume']:.0f} run {p['run_id'][:8]}"
        print(f"figures.py: {where}: max |omega_z| = {peak:.6g} 1/s" if peak is not None else
              f"figures.py: {where}: max |omega_z| = n/a (no interior fluid cell in the window)")
        limit = peak or 1.0
        xe, ye = g.edges()
        mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(omega), cmap="RdBu_r", vmin=-limit, vmax=limit,
                             shading="flat", zorder=1)
        panel_colorbar(ax, mesh, r"$\omega_z$ (1/s)")

    front_figure(panels, runs, study, panel_notes, "vorticity at the front, $t = 3\\,\\tau_c$ (cf. the paper's Fig. 8)",
                 "fig8_front_vorticity.png", draw,
                 ("omega_z = d(uy)/dx - d(ux)/dy (numpy.gradient on the coarse fluid grid), blank where the fluid "
                  "fraction < 0.5; grains in grey",
                  "colour scale: +/- the largest |omega_z| in the window over cells whose stencil (cell and four "
                  "neighbours) is all fluid and inside the grid"),
                 out_dir, written)


def front_streamlines_figure(panels, runs, study, panel_notes, out_dir, written):
    def draw(ax, p):
        g = p["fluid"]
        xe, ye = g.edges()
        mesh = ax.pcolormesh(xe, ye, g.speed(), cmap=FLUID_CMAP, shading="flat", zorder=1)
        panel_colorbar(ax, mesh, r"fluid speed $|u|$ (m/s)")
        lo_i, hi_i, lo_j, hi_j = g.window(*p["window"], pad=1)
        if hi_i - lo_i < 2 or hi_j - lo_j < 2:
            return
        solid = g.fraction[lo_j:hi_j, lo_i:hi_i] <= 0.0
        ux = np.where(solid, np.nan, g.ux[lo_j:hi_j, lo_i:hi_i])
        uy = np.where(solid, np.nan, g.uy[lo_j:hi_j, lo_i:hi_i])
        moving = ~solid & (np.hypot(np.nan_to_num(ux), np.nan_to_num(uy)) > 0.0)
        if not moving.any():
            ax.text(0.5, 0.85, "fluid at rest in the window", transform=ax.transAxes, ha="center", fontsize=8)
            return
        ax.streamplot(g.x[lo_i:hi_i], g.y[lo_j:hi_j], ux, uy, density=1.3, color="0.15", linewidth=0.6,
                      arrowsize=0.7, zorder=2)

    front_figure(panels, runs, study, panel_notes,
                 "streamlines at the front, $t = 3\\,\\tau_c$ (cf. the paper's Fig. 9)",
                 "fig9_front_streamlines.png", draw,
                 ("streamlines of the block-averaged fluid velocity over its speed |u| (blank where grains fill "
                  "the block); grains in grey",), out_dir, written)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--db", required=True, help="results database (SQLite)")
    parser.add_argument("--study", required=True, help="study name")
    parser.add_argument("--out", required=True, help="directory for the PNG files (created if absent)")
    parser.add_argument("--model", help="only the runs of this model (physical, paper_code; default: every run)")
    args = parser.parse_args(argv)
    try:
        con = connect_readonly(args.db)
        runs, _ = load(con, args.study, args.model)
        out_dir = pathlib.Path(args.out)
        if out_dir.exists() and not out_dir.is_dir():
            raise BadInput(f"--out {args.out}: exists and is not a directory")
        out_dir.mkdir(parents=True, exist_ok=True)
    except BadInput as e:
        print(f"figures.py: error: {e}", file=sys.stderr)
        return 2
    except sqlite3.Error as e:
        print(f"figures.py: error: --db {args.db}: {e}", file=sys.stderr)
        return 2
    # The titles name the model when the figures are of one model's runs.
    title_study = args.study if args.model is None else f"{args.study}, model {args.model}"
    colours = volume_colours(runs)
    written = []
    evolution_figure(runs, colours, "runout_norm", r"normalised run-out $(L - L_i)/L_i$",
                     "run-out evolution (cf. the paper's Fig. 3a)", title_study, "fig3a_runout_evolution.png",
                     str(out_dir), written)
    evolution_figure(runs, colours, "ke_norm", r"kinetic energy $E_k/E_0$",
                     "kinetic energy (cf. the paper's Fig. 4a)", title_study, "fig4a_ke_evolution.png",
                     str(out_dir), written)
    final_figure(runs, "runout_norm", r"final normalised run-out $(L_f - L_i)/L_i$",
                 "final run-out (cf. the paper's Fig. 3b)", title_study, "fig3b_runout_final.png", str(out_dir), written)
    final_figure(runs, "ke_total_norm", r"total normalised KE $\int E_k/E_0 \, d(t/\tau_c)$",
                 "total kinetic energy (cf. the paper's Fig. 4b)", title_study, "fig4b_ke_total.png", str(out_dir),
                 written)
    aoa_figure(runs, title_study, str(out_dir), written)
    pore_pressure_figure(runs, title_study, str(out_dir), written)
    froude_figure(runs, colours, title_study, str(out_dir), written)
    profiles_figure(con, runs, title_study, str(out_dir), written)
    snapshots_figure(con, runs, title_study, str(out_dir), written)
    panels, panel_notes = front_panels(con, runs)
    front_vorticity_figure(panels, runs, title_study, panel_notes, str(out_dir), written)
    front_streamlines_figure(panels, runs, title_study, panel_notes, str(out_dir), written)
    for path in written:
        print(f"figures.py: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
