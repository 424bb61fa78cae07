#!/usr/bin/env python3
"""The gap between the two models decomposed into one-change steps (issue 16, point 5), from the results database.

A decomposition study (campaigns/gap_2500.json, campaigns/models_10000.json) holds, at one volume, submerged points
that each change one thing from the one before (physical -> water.buoyancy false -> + water.coupling ibb at 0.85 R
-> model paper_code) and one dry point per contact law, the dry twins. A run's point is its labels without the seed
(db/SCHEMA.md, as report/accuracy.py); the submerged points are taken in study order (first position); a point's
model is its resolved case's (absent = physical) and its contact law the case's contact.model (absent = tsuji).

Per submerged point, over its finished runs (seed mean, standard error sd/sqrt(n) and n):
  ke_peak_ratio    ke_peak_norm of the run over that of the dry twin of the same contact law: both KE peaks are
                   divided by the dry-weight E_0 = sum m g y (docs/METRICS.md), as the paper's ratio and claim
                   S2-ke-peak-ratio-0.6-0.7 (report/claims.json). Paired by seed (the mean of the per-seed
                   ratios) where the point and its twin share at least two seeds, else the ratio of the means with
                   the delta-method se, |r| sqrt((se_s/m_s)^2 + (se_d/m_d)^2);
  t_ke_peak_tau_c, froude_peak, pore_pressure_norm_tau_c, aoa_min_deg, aoa_max_deg: the run's metrics;
  front_1tau_c, front_3tau_c: the series runout_norm (contact front (L - L_i)/L_i) at 1 and 3 tau_c, linear between
                   samples; a series that ends earlier gives its last value only when the run settled (as
                   report/study_data.cpp's initiation metrics), else none (counted "not reached");
  runout_norm      the final run-out, only of runs that settled: a run that stopped at t_end before settling has no
                   final deposit, and the angles of one that also stopped before 3 tau_c are not at 3 tau_c
                   (report/study_data.hpp kNotSettled, kNotReached; the same rule as figures.py).
Per dry twin: ke_peak_norm, front_1tau_c, front_3tau_c, runout_norm.
Per step (point k against k - 1): the change of each number and its se, paired by seed (the mean and se of the
per-seed differences) where the two points share at least two seeds, since a seed's prepared column is the same at
every point and pairing removes the column-to-column scatter; else Welch, se = sqrt(se_k^2 + se_(k-1)^2). A change is
marked when |change| > 2 se (never when se is 0 or unknown). A step touching a point without finished runs has no
changes.

Writes OUT/gap.md (the tables), OUT/gap.json (the same numbers, null where none) and OUT/gap.png (one panel per
headline number against the points, seed mean +/- se, the paper's 0.6-0.7 KE ratio band shaded); prints the
tables. Points without a finished run are listed as missing. Reads the database only. Needs Debian's
python3-matplotlib. Exit codes: 0 ok, 2 bad input (missing database, unknown study, a study that is not a
decomposition).

Usage: gap.py --db DB --out DIR [--study gap_2500]
"""
import argparse
import bisect
import json
import math
import os
import pathlib
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from accuracy import fmt, load, mean_sd, write_atomic  # noqa: E402  (points by labels, seed statistics)
from figures import DRY, SUBMERGED, BadInput, connect_readonly, finish, plt, save, withhold_unsettled  # noqa: E402

DEFAULT_MODEL = "physical"  # docs/CASE.md: a resolved case leaves the default model and contact law out
DEFAULT_CONTACT_LAW = "tsuji"
FRONT_TIMES = (1.0, 3.0)  # tau_c
KE_RATIO_BAND = (0.60, 0.70)  # the paper's "30-40 % lower" (claim S2-ke-peak-ratio-0.6-0.7)
MIN_PAIRED = 2  # shared seeds needed for a paired se
MARK_SE = 2.0  # a change is marked when |change| > MARK_SE se

SUBMERGED_NUMBERS = (
    ("ke_peak_ratio", "KE peak ratio (sub / dry, dry E_0)"),
    ("t_ke_peak_tau_c", "t KE peak / tau_c"),
    ("front_1tau_c", "front at 1 tau_c / L_i"),
    ("front_3tau_c", "front at 3 tau_c / L_i"),
    ("runout_norm", "final run-out / L_i"),
    ("froude_peak", "Froude peak"),
    ("pore_pressure_norm_tau_c", "pore pressure at tau_c / (gamma_w H_i)"),
    ("aoa_min_deg", "AoA min (deg)"),
    ("aoa_max_deg", "AoA max (deg)"),
)
DRY_NUMBERS = (
    ("ke_peak_norm", "KE peak / E_0"),
    ("front_1tau_c", "front at 1 tau_c / L_i"),
    ("front_3tau_c", "front at 3 tau_c / L_i"),
    ("runout_norm", "final run-out / L_i"),
)
FIGURE_NUMBERS = ("ke_peak_ratio", "front_3tau_c", "runout_norm", "froude_peak")
METRIC_NUMBERS = ("t_ke_peak_tau_c", "froude_peak", "pore_pressure_norm_tau_c", "aoa_min_deg", "aoa_max_deg",
                  "ke_peak_norm", "runout_norm")
WITHHELD_WHY = {"runout_norm": "not settled", "aoa_min_deg": "not reached", "aoa_max_deg": "not reached",
                "front_1tau_c": "not reached", "front_3tau_c": "not reached"}


def front_key(t):
    return f"front_{t:g}tau_c"


def front_at(series, t, settled):
    """The series runout_norm at t (tau_c), linear between samples; past its end only after a settled stop."""
    times, values = series
    if not times or t < times[0]:
        return None
    if t > times[-1]:
        return values[-1] if settled else None
    k = bisect.bisect_left(times, t)
    if times[k] == t:
        return values[k]
    w = (t - times[k - 1]) / (times[k] - times[k - 1])
    return values[k - 1] + w * (values[k] - values[k - 1])


def load_study(con, study):
    """The study's points (accuracy.load) with each run's case facts, settled flag, fronts and withheld values."""
    points = load(con, study)
    runs = {r["id"]: r for entry in points.values() for r in entry["runs"]}
    for run_id, fluid, volume, model, law, stop_reason in con.execute(
        "SELECT r.id, json_extract(r.case_json, '$.fluid'), json_extract(r.case_json, '$.volume_cm3'), "
        "coalesce(json_extract(r.case_json, '$.model'), ?2), "
        "coalesce(json_extract(r.case_json, '$.contact.model'), ?3), "
        "(SELECT m.text_value FROM metrics m WHERE m.run_id = r.id AND m.name = 'stop_reason') "
        "FROM runs r JOIN study_runs sr ON sr.run_id = r.id WHERE sr.study = ?1",
        (study, DEFAULT_MODEL, DEFAULT_CONTACT_LAW),
    ):
        runs[run_id].update(fluid=fluid, volume=volume, model=model, law=law, settled=stop_reason == "settled")
    series = {}
    for run_id, t, value in con.execute(
        "SELECT s.run_id, s.t_tau_c, s.value FROM series s JOIN study_runs sr ON sr.run_id = s.run_id "
        "JOIN runs r ON r.id = s.run_id WHERE sr.study = ? AND r.status = 'done' AND s.name = 'runout_norm' "
        "AND s.value IS NOT NULL ORDER BY s.run_id, s.t_tau_c",
        (study,),
    ):
        times, values = series.setdefault(run_id, ([], []))
        times.append(t)
        values.append(value)
    withhold_unsettled(con, study, runs)  # drops runout_norm (and the angles) of runs that did not settle
    for run in runs.values():
        run.setdefault("withheld", [])
        if run["status"] != "done" or run["id"] not in series:
            continue
        for t in FRONT_TIMES:
            value = front_at(series[run["id"]], t, run["settled"])
            if value is None:
                run["withheld"].append(front_key(t))
            else:
                run["metrics"][front_key(t)] = value
    return points


def label_text(value):
    return value if isinstance(value, str) else json.dumps(value)


def describe(points, study):
    """Submerged points in study order and the dry twins by contact law; BadInput when not a decomposition."""
    ordered = sorted(points.items(), key=lambda kv: kv[1]["order"])
    volumes = sorted({r["volume"] for _, e in ordered for r in e["runs"]}, key=lambda v: (v is None, v))
    if len(volumes) != 1:
        raise BadInput(f"--study {study}: not a decomposition: its runs are at {len(volumes)} volumes "
                       f"({', '.join(str(v) for v in volumes)} cm^3); a decomposition compares points at one volume")
    described = []
    for key, entry in ordered:
        first = entry["runs"][0]
        described.append({"key": key, "labels": {k: json.loads(v) for k, v in key}, "fluid": first["fluid"],
                          "model": first["model"], "law": first["law"], "runs": entry["runs"]})
    submerged = [p for p in described if p["fluid"] == SUBMERGED]
    dry = [p for p in described if p["fluid"] == DRY]
    if len(submerged) < 2:
        raise BadInput(f"--study {study}: not a decomposition: {len(submerged)} submerged point(s) (fluid water); "
                       "a decomposition needs at least two, one step")
    if not dry:
        raise BadInput(f"--study {study}: not a decomposition: no dry point (fluid none), so no dry twin")
    twins = {}
    for p in dry:
        if p["law"] in twins:
            raise BadInput(f"--study {study}: not a decomposition: two dry points have the contact law {p['law']} "
                           "(one dry twin per contact law)")
        twins[p["law"]] = p
    # A point is named by the labels that differ between the submerged points (fluid and constant labels say
    # nothing about the step); the point with none of them set is the default.
    varying = [k for k in dict(submerged[0]["key"]) if len({dict(p["key"]).get(k) for p in submerged}) > 1]
    for p in submerged:
        changed = [f"{k} = {label_text(p['labels'][k])}" for k in varying if p["labels"].get(k) is not None]
        p["name"] = ", ".join(changed) if changed else "default"
    for p in dry:
        p["name"] = f"dry, {p['law']}"
    return volumes[0], submerged, twins


def by_seed(runs, metric):
    """(seed, value) of the finished runs that have `metric`, and how many finished runs had it withheld."""
    done = [r for r in runs if r["status"] == "done"]
    values = [(r["seed"], r["metrics"][metric]) for r in done if metric in r["metrics"]]
    withheld = sum(1 for r in done if metric in r["withheld"])
    return values, withheld


def unique_seeds(values):
    seeds = [s for s, _ in values]
    return dict(values) if None not in seeds and len(set(seeds)) == len(seeds) else {}


def summary(values, withheld=0):
    """Seed mean, se = sd / sqrt(n), n, the per-seed values (for pairing) and the withheld count."""
    m, sd = mean_sd([v for _, v in values])
    n = len(values)
    return {"mean": m, "se": sd / math.sqrt(n) if n >= 2 else math.nan, "n": n, "seeds": unique_seeds(values),
            "withheld": withheld}


def ke_ratio(sub_values, dry_values):
    sub, dry = unique_seeds(sub_values), unique_seeds(dry_values)
    shared = sorted(set(sub) & set(dry))
    if len(shared) >= MIN_PAIRED:
        result = summary([(s, sub[s] / dry[s]) for s in shared])
        result.update(method="paired", n_dry=len(shared))
        return result
    a, b = summary(sub_values), summary(dry_values)
    r = a["mean"] / b["mean"] if a["n"] and b["n"] and b["mean"] != 0 else math.nan
    se = abs(r) * math.hypot(a["se"] / a["mean"], b["se"] / b["mean"]) if not math.isnan(r) and a["mean"] else math.nan
    return {"mean": r, "se": se, "n": a["n"], "n_dry": b["n"], "seeds": {}, "withheld": 0,
            "method": "ratio of means"}


def numbers_of(point, twins):
    numbers = {}
    for metric in METRIC_NUMBERS + tuple(front_key(t) for t in FRONT_TIMES):
        numbers[metric] = summary(*by_seed(point["runs"], metric))
    if point["fluid"] == SUBMERGED:
        twin = twins.get(point["law"])
        point["twin"] = twin["name"] if twin else None
        numbers["ke_peak_ratio"] = (
            ke_ratio(by_seed(point["runs"], "ke_peak_norm")[0], by_seed(twin["runs"], "ke_peak_norm")[0]) if twin
            else {"mean": math.nan, "se": math.nan, "n": 0, "n_dry": 0, "seeds": {}, "withheld": 0,
                  "method": f"no dry twin of contact law {point['law']}"})
    wanted = SUBMERGED_NUMBERS if point["fluid"] == SUBMERGED else DRY_NUMBERS
    point["numbers"] = {name: numbers[name] for name, _ in wanted}
    for name, number in point["numbers"].items():
        number["why"] = WITHHELD_WHY.get(name, "")
    point["done"] = sum(1 for r in point["runs"] if r["status"] == "done")


def change(before, after):
    """after - before, paired by seed where they share MIN_PAIRED seeds, else Welch."""
    shared = sorted(set(before["seeds"]) & set(after["seeds"]))
    if len(shared) >= MIN_PAIRED:
        d = summary([(s, after["seeds"][s] - before["seeds"][s]) for s in shared])
        result = {"change": d["mean"], "se": d["se"], "n": d["n"], "method": "paired"}
    else:
        result = {"change": after["mean"] - before["mean"], "se": math.hypot(before["se"], after["se"]),
                  "n": [before["n"], after["n"]], "method": "Welch"}
    se = result["se"]
    result["moved"] = bool(not math.isnan(se) and se > 0 and abs(result["change"]) > MARK_SE * se)
    return result


def steps_of(submerged):
    steps = []
    for before, after in zip(submerged, submerged[1:]):
        changes = {}
        if before["done"] and after["done"]:
            changes = {name: change(before["numbers"][name], after["numbers"][name]) for name, _ in SUBMERGED_NUMBERS}
        steps.append({"from": before["name"], "to": after["name"], "changes": changes})
    return steps


def status_counts(runs):
    counts = {}
    for r in runs:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return counts


def missing_text(point):
    others = ", ".join(f"{n} {s}" for s, n in sorted(status_counts(point["runs"]).items()) if s != "done")
    return f"{point['name']} (model {point['model']}): no finished run of {len(point['runs'])} ({others})"


def cell(number):
    withheld = number.get("withheld", 0)
    why = number.get("why", "")
    if number["n"] == 0:
        return f"{why} ({withheld})" if withheld else "n/a"
    text = fmt(number["mean"]) + ("" if math.isnan(number["se"]) else f" ± {fmt(number['se'], 2)}")
    n = str(number["n"])
    if number.get("method") == "ratio of means":
        n = f"{number['n']}/{number['n_dry']}, ratio of means"
    elif number.get("method") == "paired":
        n += ", paired"
    if withheld:
        n += f"; +{withheld} {why}"
    return f"{text} ({n})"


def change_cell(c):
    if not c or math.isnan(c["change"]):
        return "n/a"
    n = c["n"] if c["method"] == "paired" else "/".join(str(k) for k in c["n"])
    text = f"{c['change']:+.3g}" + ("" if math.isnan(c["se"]) else f" ± {fmt(c['se'], 2)}")
    text = f"**{text}**" if c["moved"] else text
    return f"{text} ({n}, {c['method']})"


def markdown(study, volume, submerged, twins, steps):
    lines = [
        f"Study `{study}`, {volume:g} cm^3: the gap decomposed, one change per step (report/gap.py). Each cell: seed "
        "mean ± standard error (n); KE peak ratio = the point's ke_peak_norm over its dry twin's (the dry run of the "
        "same contact law), both by the dry-weight E_0, paired by seed unless marked \"ratio of means\" (n/n_dry); "
        "fronts from the series runout_norm; the final run-out of settled runs only (\"not settled\": runs that "
        "stopped at t_end before settling).",
        "",
        "| point | model | contact law | dry twin | runs done | "
        + " | ".join(label for _, label in SUBMERGED_NUMBERS) + " |",
        "|---" * (5 + len(SUBMERGED_NUMBERS)) + "|",
    ]
    for p in submerged:
        cells = [p["name"], p["model"], p["law"], p["twin"] or "none", f"{p['done']} / {len(p['runs'])}"]
        cells += [cell(p["numbers"][name]) if p["done"] else "missing" for name, _ in SUBMERGED_NUMBERS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Dry twins (one per contact law):", "",
              "| dry twin | model | contact law | runs done | " + " | ".join(label for _, label in DRY_NUMBERS) + " |",
              "|---" * (4 + len(DRY_NUMBERS)) + "|"]
    for p in twins.values():
        cells = [p["name"], p["model"], p["law"], f"{p['done']} / {len(p['runs'])}"]
        cells += [cell(p["numbers"][name]) if p["done"] else "missing" for name, _ in DRY_NUMBERS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"Which step moves which number: the change (point k - point k-1) ± its se (n, paired by seed or "
              f"Welch n_before/n_after); **bold**: |change| > {MARK_SE:g} se (not marked where the se is 0 or "
              "unknown).", "",
              "| step | " + " | ".join(label for _, label in SUBMERGED_NUMBERS) + " |",
              "|---" * (1 + len(SUBMERGED_NUMBERS)) + "|"]
    for s in steps:
        cells = [f"{s['from']} -> {s['to']}"]
        cells += [change_cell(s["changes"].get(name)) for name, _ in SUBMERGED_NUMBERS]
        lines.append("| " + " | ".join(cells) + " |")
    missing = [missing_text(p) for p in submerged + list(twins.values()) if not p["done"]]
    lines += ["", "Missing points: " + ("; ".join(missing) if missing else "none") + "."]
    return "\n".join(lines) + "\n"


def finite(x):
    return None if isinstance(x, float) and math.isnan(x) else x


def number_json(number):
    out = {k: finite(v) for k, v in number.items() if k not in ("seeds", "why")}
    if number.get("withheld"):
        out["withheld_as"] = number["why"]  # "not settled" or "not reached"
    out["seeds"] = {str(s): v for s, v in sorted(number["seeds"].items())}
    return out


def point_json(p):
    return {"point": p["name"], "labels": p["labels"], "model": p["model"], "contact_law": p["law"],
            **({"dry_twin": p["twin"]} if "twin" in p else {}), "runs": len(p["runs"]), "done": p["done"],
            "status": status_counts(p["runs"]), "missing": not p["done"],
            "numbers": {name: number_json(n) for name, n in p["numbers"].items()}}


def to_json(study, volume, submerged, twins, steps):
    return {
        "study": study,
        "volume_cm3": volume,
        "ke_peak_ratio": "ke_peak_norm of the submerged run / ke_peak_norm of the dry twin of the same contact law, "
                         "both by the dry-weight E_0 (docs/METRICS.md); paired by seed, else the ratio of the means "
                         "with the delta-method se",
        "mark": f"|change| > {MARK_SE:g} se",
        "points": [point_json(p) for p in submerged],
        "dry_twins": [point_json(p) for p in twins.values()],
        "steps": [{"from": s["from"], "to": s["to"],
                   "changes": {k: {kk: finite(vv) for kk, vv in c.items()} for k, c in s["changes"].items()}}
                  for s in steps],
        "missing": [p["name"] for p in submerged + list(twins.values()) if not p["done"]],
    }


def figure(study, volume, submerged, twins, out):
    labels = dict(SUBMERGED_NUMBERS)
    fig, axes = plt.subplots(1, len(FIGURE_NUMBERS), figsize=(4.2 * len(FIGURE_NUMBERS), 4.4))
    x = list(range(len(submerged)))
    for ax, name in zip(axes, FIGURE_NUMBERS):
        if name == "ke_peak_ratio":
            ax.axhspan(*KE_RATIO_BAND, color="0.85", label="paper: 0.6-0.7")
        for law, twin in twins.items():
            if name in twin["numbers"] and twin["numbers"][name]["n"]:
                ax.axhline(twin["numbers"][name]["mean"], ls="--", lw=1, color="tab:orange" if law != "tsuji"
                           else "tab:green", label=f"dry, {law}")
        for i, p in enumerate(submerged):
            n = p["numbers"][name]
            if n["n"]:
                ax.errorbar([i], [n["mean"]], yerr=[0.0 if math.isnan(n["se"]) else n["se"]], fmt="o",
                            color="tab:blue", capsize=3)
                ax.annotate(f"n={n['n']}", (i, n["mean"]), fontsize=6, xytext=(4, 4), textcoords="offset points")
            else:
                text = "missing" if not p["done"] else (f"{n['why']} ({n['withheld']})" if n["withheld"] else "n/a")
                ax.annotate(text, (i, 0.5), xycoords=("data", "axes fraction"),
                            fontsize=7, ha="center", color="0.4")
        ax.set_xticks(x)
        ax.set_xticklabels([p["name"].replace(", ", ",\n") for p in submerged], fontsize=6, rotation=30, ha="right")
        ax.set_xlim(-0.5, len(submerged) - 0.5)
        ax.set_title(labels[name], fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
    fig.suptitle(f"{study}, {volume:g} cm^3: seed mean ± se per point (submerged), dry twins dashed", fontsize=10)
    finish(fig, [])
    save(fig, str(out), "gap.png", [])


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--db", required=True, help="results database (SQLite)")
    parser.add_argument("--study", default="gap_2500", help="study name (default: gap_2500)")
    parser.add_argument("--out", required=True, help="directory for gap.md, gap.json and gap.png")
    args = parser.parse_args(argv)
    try:
        con = connect_readonly(args.db)
        points = load_study(con, args.study)
        volume, submerged, twins = describe(points, args.study)
    except BadInput as e:
        print(f"gap.py: {e}", file=sys.stderr)
        return 2
    for p in submerged + list(twins.values()):
        numbers_of(p, twins)
    steps = steps_of(submerged)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = markdown(args.study, volume, submerged, twins, steps)
    write_atomic(out / "gap.md", text)
    write_atomic(out / "gap.json", json.dumps(to_json(args.study, volume, submerged, twins, steps), indent=1,
                                               allow_nan=False) + "\n")
    figure(args.study, volume, submerged, twins, out)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
