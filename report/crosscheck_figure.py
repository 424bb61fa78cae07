#!/usr/bin/env python3
"""The front region of two grain states side by side, grains at their true radius coloured by speed
(docs/FIDELITY.md, "Cross-check against the authors' 3 tau_c state").

  report/crosscheck_figure.py --ours STATE.csv --theirs STATE.dat --initial INI --out FIG.png [--ours-label ..]

Either file may be our grain state (OUT/grain_states/state_t*.csv, a header naming x_m, y_m, r_m, vx_m_s,
vy_m_s) or the authors' 28-column state (i r x1 x2 ... v1 v2 ...). --initial gives L_i (max x + r of the
t = 0 state); the panels show x from L_i - 8 H_i... to the furthest grain, the same colour scale in both.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def read_state(path):
    """x, y, r, speed lists of a grain state in either format."""
    with open(path) as f:
        lines = [l for l in f if l.strip() and not l.startswith("#")]
    if "," in lines[0]:
        head = lines[0].strip().split(",")
        col = {n: k for k, n in enumerate(head)}
        rows = [l.strip().split(",") for l in lines[1:]]
        get = lambda row, n: float(row[col[n]])  # noqa: E731
        xs = [get(r, "x_m") for r in rows]
        ys = [get(r, "y_m") for r in rows]
        rs = [get(r, "r_m") for r in rows]
        vs = [(get(r, "vx_m_s") ** 2 + get(r, "vy_m_s") ** 2) ** 0.5 for r in rows]
    else:
        rows = [l.split() for l in lines]
        xs = [float(r[2]) for r in rows]
        ys = [float(r[3]) for r in rows]
        rs = [float(r[1]) for r in rows]
        vs = [(float(r[5]) ** 2 + float(r[6]) ** 2) ** 0.5 for r in rows]
    return xs, ys, rs, vs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ours", required=True)
    ap.add_argument("--theirs", required=True)
    ap.add_argument("--initial", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--ours-label", default="ours (paper_code)")
    ap.add_argument("--theirs-label", default="the authors' code (dcrR-v1_3tc.dat)")
    ap.add_argument("--fronts", default="", help="comma-separated x/L_i lines to draw, e.g. 0.19,0.25")
    a = ap.parse_args()
    xi, _, ri, _ = read_state(a.initial)
    L_i = max(x + r for x, r in zip(xi, ri))
    states = [(a.theirs_label, read_state(a.theirs)), (a.ours_label, read_state(a.ours))]
    x_hi = max(max(x + r for x, _, r, _ in zip(*s[:3], s[3])) for _, s in states) + 0.005
    x_lo = L_i - 0.1
    y_hi = max(max(y + r for y, r in zip(s[1], s[2])) for _, s in states) * 1.05
    vmax = max(max(s[3]) for _, s in states)
    fig, axes = plt.subplots(len(states), 1, figsize=(9, 4.2), sharex=True, constrained_layout=True)
    for ax, (label, (xs, ys, rs, vs)) in zip(axes, states):
        keep = [k for k, x in enumerate(xs) if x_lo - 0.002 < x < x_hi]
        patches = [Circle((xs[k], ys[k]), rs[k]) for k in keep]
        pc = PatchCollection(patches, cmap="viridis", linewidths=0)
        pc.set_array([vs[k] for k in keep])
        pc.set_clim(0.0, vmax)
        ax.add_collection(pc)
        ax.axvline(L_i, color="grey", lw=0.8, ls="--")
        for f in filter(None, a.fronts.split(",")):
            ax.axvline(L_i * (1 + float(f)), color="red", lw=0.6, ls=":")
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(0, y_hi)
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=9)
        ax.set_ylabel("y [m]")
    axes[-1].set_xlabel("x [m] (dashed: L_i)")
    fig.colorbar(pc, ax=axes, label="grain speed [m/s]", shrink=0.8)
    fig.savefig(a.out, dpi=90)


if __name__ == "__main__":
    main()
