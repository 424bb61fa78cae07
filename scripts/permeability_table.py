#!/usr/bin/env python3
"""Tables of `runout fluid permeability --json` outputs (docs/VALIDATION.md, "Permeability of prepared
columns"): per column, tau and coupling, k / R_mean^2 for each radius ratio as the mean over the windows with
its standard deviation, and the PSM radius ratio whose permeability matches ibb at a given ratio (0.85 R, the
authors' coupling), found per window by linear interpolation of log k_psm in the ratio, then averaged.

    scripts/permeability_table.py [--match 0.85] FILE.json ...
"""
import argparse
import json
import math
import statistics


def per_window(doc):
    """{(coupling, tau): {ratio: [k/R^2 per window]}} and the per-window runs."""
    table = {}
    for w in doc["windows"]:
        for r in w["runs"]:
            table.setdefault((r["coupling"], r["tau"]), {}).setdefault(r["radius_ratio"], []).append(r["k_R2"])
    return table


def psm_ratio_matching(window, tau, target):
    """The PSM ratio at which log k_psm (interpolated linearly between measured ratios) equals log target."""
    pts = sorted((r["radius_ratio"], math.log(r["k_R2"])) for r in window["runs"]
                 if r["coupling"] == "psm" and r["tau"] == tau)
    lt = math.log(target)
    for (r0, l0), (r1, l1) in zip(pts, pts[1:]):
        if (l0 - lt) * (l1 - lt) <= 0 and l0 != l1:
            return r0 + (lt - l0) * (r1 - r0) / (l1 - l0)
    return None


def fmt(values):
    m = statistics.mean(values)
    s = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{m:.3g} +- {s:.2g}"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("files", nargs="+")
    p.add_argument("--match", type=float, default=0.85)
    p.add_argument("--compare", type=float, default=0.8, help="PSM ratio compared with ibb at --match")
    a = p.parse_args()
    docs = [json.load(open(f)) for f in a.files]
    by_column = {}
    for d in docs:
        by_column.setdefault(d["column"], []).append(d)
    for column, ds in by_column.items():
        windows = {}
        for d in ds:  # the same windows may come from several files (a coupling or tau each): merge their runs
            for w in d["windows"]:
                entry = windows.setdefault(w["window"], dict(w, runs=[]))
                entry["runs"] += w["runs"]
        phis = [w["solid_fraction"] for w in windows.values()]
        radii = [w["mean_radius_cells"] for w in windows.values()]
        print(f"\n{column}: {len(windows)} windows, phi {fmt(phis)}, R_mean {fmt(radii)} cells, "
              f"dx {ds[0]['dx_m']} m")
        doc = {"windows": list(windows.values())}
        table = per_window(doc)
        ratios = sorted({r for v in table.values() for r in v})
        print("| coupling | tau | " + " | ".join(f"{r:.2f} R" for r in ratios) + " |")
        print("|---|---|" + "---|" * len(ratios))
        for (coupling, tau), row in sorted(table.items()):
            cells = [fmt(row[r]) if r in row else "" for r in ratios]
            print(f"| {coupling} | {tau:.5g} | " + " | ".join(cells) + " |")
        for tau in sorted({t for (_, t) in table}):
            matches, ratios_k = [], []
            for w in windows.values():
                psm = [r["k_R2"] for r in w["runs"] if r["coupling"] == "psm" and r["tau"] == tau
                       and abs(r["radius_ratio"] - a.compare) < 1e-9]
                ibb = [r["k_R2"] for r in w["runs"] if r["coupling"] == "ibb" and r["tau"] == tau
                       and abs(r["radius_ratio"] - a.match) < 1e-9]
                if ibb and psm:
                    ratios_k.append(psm[0] / ibb[0])
                if ibb:
                    m = psm_ratio_matching(w, tau, ibb[0])
                    if m is not None:
                        matches.append(m)
            if matches:
                print(f"tau {tau:.5g}: PSM ratio matching ibb at {a.match} R: {fmt(matches)} "
                      f"(windows: {', '.join(f'{m:.3f}' for m in matches)})")
            if ratios_k:
                print(f"tau {tau:.5g}: k_psm({a.compare} R) / k_ibb({a.match} R): {fmt(ratios_k)} "
                      f"(windows: {', '.join(f'{m:.2f}' for m in ratios_k)})")


if __name__ == "__main__":
    main()
