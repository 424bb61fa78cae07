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

Dry runs (fluid "none") are dashed / open markers, submerged ones (fluid "water") solid / filled; one colour
per volume. Reads the database only (read-only connection), writes each PNG atomically (temp + rename).
Needs Debian's python3-matplotlib. Exit codes: 0 ok, 1 failed, 2 bad input (missing database, unknown study).

Usage: figures.py --db DB --study NAME --out DIR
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
import matplotlib.ticker  # noqa: E402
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


def load(con, study):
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
    return runs, len(done)


def volume_colours(runs):
    volumes = sorted({v["volume"] for v in runs.values() if v["volume"] is not None})
    cmap = matplotlib.colormaps["viridis"]
    n = max(len(volumes) - 1, 1)
    return {vol: cmap(0.9 * i / n) for i, vol in enumerate(volumes)}


def fmt_volume(v):
    return f"{v:,.0f}"


def save(fig, out_dir, name, written):
    """Writes the figure atomically: a reader never sees half a PNG."""
    fd, tmp = tempfile.mkstemp(prefix="." + name, suffix=".tmp", dir=out_dir)
    os.close(fd)
    try:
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
    return ("not in the figure: " + "; ".join(parts)) if parts else ""


def add_note(fig, text):
    if text:
        fig.text(0.01, 0.01, text, fontsize=7, color="0.35", ha="left", va="bottom")


def finish(fig, notes):
    """Writes the non-empty notes, one line each, under the axes and lays the figure out around them."""
    lines = [n for n in notes if n]
    add_note(fig, "\n".join(lines))
    fig.tight_layout(rect=(0, 0.01 + 0.022 * max(len(lines), 1), 1, 1))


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

    def seed_key(seed):
        return (seed != 1, seed is None, seed if seed is not None else 0)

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


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--db", required=True, help="results database (SQLite)")
    parser.add_argument("--study", required=True, help="study name")
    parser.add_argument("--out", required=True, help="directory for the PNG files (created if absent)")
    args = parser.parse_args(argv)
    try:
        con = connect_readonly(args.db)
        runs, _ = load(con, args.study)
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
    colours = volume_colours(runs)
    written = []
    evolution_figure(runs, colours, "runout_norm", r"normalised run-out $(L - L_i)/L_i$",
                     "run-out evolution (cf. the paper's Fig. 3a)", args.study, "fig3a_runout_evolution.png",
                     str(out_dir), written)
    evolution_figure(runs, colours, "ke_norm", r"kinetic energy $E_k/E_0$",
                     "kinetic energy (cf. the paper's Fig. 4a)", args.study, "fig4a_ke_evolution.png",
                     str(out_dir), written)
    final_figure(runs, "runout_norm", r"final normalised run-out $(L_f - L_i)/L_i$",
                 "final run-out (cf. the paper's Fig. 3b)", args.study, "fig3b_runout_final.png", str(out_dir), written)
    final_figure(runs, "ke_total_norm", r"total normalised KE $\int E_k/E_0 \, d(t/\tau_c)$",
                 "total kinetic energy (cf. the paper's Fig. 4b)", args.study, "fig4b_ke_total.png", str(out_dir),
                 written)
    aoa_figure(runs, args.study, str(out_dir), written)
    pore_pressure_figure(runs, args.study, str(out_dir), written)
    froude_figure(runs, colours, args.study, str(out_dir), written)
    profiles_figure(con, runs, args.study, str(out_dir), written)
    for path in written:
        print(f"figures.py: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
