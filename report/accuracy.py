#!/usr/bin/env python3
"""Run time against error for a one-at-a-time study (campaigns/accuracy.json), from the results database.

Each study run carries its labels (the varied case paths and the values of its entry; db/SCHEMA.md). A run's
point is its labels without the seed. The point whose labels are all null is the default; the point of the
study's first run is the reference (the finest setting). For every point and metric (runout_norm,
ke_peak_norm, t_ke_peak_tau_c) the error is its seed mean minus the reference's; the noise floor is the seed
standard deviation at the default. When the default has more seeds than the reference, a second default row
uses only the reference's seeds (the same prepared columns): its error is the discretisation's alone, paired
like the one-seed points, while the all-seed mean also carries the seed scatter. Cost is the wall time of the run after the column's preparation (the
coupled rest and the collapse: wall_time_rest_s + wall_time_collapse_s), so that a cached column does not make
a point look cheap.

Writes OUT/accuracy.md (the table) and OUT/accuracy_pareto.png (|error| against cost, one panel per metric,
the noise floor as a band); prints the table. Points without a finished run are listed as missing. Reads the
database only. Needs Debian's python3-matplotlib for the PNG. Exit codes: 0 ok, 2 bad input.

Usage: accuracy.py --db DB --out DIR [--study accuracy]
"""
import argparse
import json
import math
import os
import pathlib
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from figures import BadInput, connect_readonly  # noqa: E402  (the same read-only database access)

METRICS = (
    ("runout_norm", "run-out (L_f - L_i)/L_i"),
    ("ke_peak_norm", "KE peak / E_0"),
    ("t_ke_peak_tau_c", "t of KE peak / tau_c"),
)
COST = ("wall_time_rest_s", "wall_time_collapse_s")
PAIRED_DEFAULT = (("paired-default", "true"),)


def work(metrics):
    """Load-independent cost of a run: (fluid node-updates, DEM atom-steps) of its coupled rest + collapse,
    from lbm_nx * lbm_ny * fluid_steps and n_discs * dem_steps (NaN where a metric is missing). Wall times on a
    shared machine vary with its load; these counts do not."""
    fluid = metrics.get("lbm_nx", math.nan) * metrics.get("lbm_ny", math.nan) * metrics.get("fluid_steps", math.nan)
    dem = metrics.get("n_discs", math.nan) * metrics.get("dem_steps", math.nan)
    return fluid, dem  # the key of the default's row on the reference's seeds


def point_key(labels):
    """The point of a run: its non-seed labels, as a hashable, ordered tuple."""
    return tuple((k, json.dumps(v)) for k, v in labels.items() if k != "seed")


def point_name(key):
    changed = [f"{k} = {json.loads(v)}" for k, v in key if json.loads(v) is not None]
    return ", ".join(changed) if changed else "default"


def load(con, study):
    if con.execute("SELECT 1 FROM studies WHERE name = ?", (study,)).fetchone() is None:
        names = [r[0] for r in con.execute("SELECT name FROM studies ORDER BY name")]
        raise BadInput(f"--study {study}: no such study (the database holds: {', '.join(names) or 'none'})")
    points = {}  # key -> {"order": first position, "runs": [{id, status, seed, metrics}]}
    rows = con.execute(
        "SELECT sr.position, sr.labels_json, r.id, r.status FROM study_runs sr JOIN runs r ON r.id = sr.run_id "
        "WHERE sr.study = ? ORDER BY sr.position",
        (study,),
    ).fetchall()
    for position, labels_json, run_id, status in rows:
        labels = json.loads(labels_json)
        key = point_key(labels)
        entry = points.setdefault(key, {"order": position, "runs": []})
        metrics = {}
        if status == "done":
            for name, value in con.execute(
                "SELECT name, value FROM metrics WHERE run_id = ? AND value IS NOT NULL", (run_id,)
            ):
                metrics[name] = value
        entry["runs"].append({"id": run_id, "status": status, "seed": labels.get("seed"), "metrics": metrics})
    if not points:
        raise BadInput(f"--study {study}: the study has no runs")
    return points


def mean_sd(values):
    if not values:
        return math.nan, math.nan
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, math.nan
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))


def summarise(points):
    """Per point: seeds done, cost mean, metric means; errors against the reference; the noise floor."""
    ordered = sorted(points.items(), key=lambda kv: kv[1]["order"])
    reference_key = ordered[0][0]
    default_key = next((k for k, _ in ordered if all(json.loads(v) is None for _, v in k)), None)
    table = []
    for key, entry in ordered:
        done = [r for r in entry["runs"] if r["status"] == "done"]
        row = {"key": key, "name": point_name(key), "runs": len(entry["runs"]), "done": len(done)}
        costs = [sum(r["metrics"].get(c, math.nan) for c in COST) for r in done]
        row["cost_s"] = mean_sd(costs)[0]
        row["work"] = tuple(mean_sd([work(r["metrics"])[k] for r in done])[0] for k in (0, 1))
        for metric, _ in METRICS:
            row[metric] = mean_sd([r["metrics"][metric] for r in done if metric in r["metrics"]])
        table.append(row)
    by_key = {row["key"]: row for row in table}
    reference = by_key[reference_key]
    # The default on the reference's own seeds (the same prepared column): the discretisation error without
    # the seed-to-seed scatter that its mean over all seeds carries. The one-seed points are paired already.
    if default_key is not None:
        ref_seeds = {r["seed"] for r in points[reference_key]["runs"] if r["status"] == "done"}
        paired = [r for r in points[default_key]["runs"] if r["status"] == "done" and r["seed"] in ref_seeds]
        if paired and len(paired) < by_key[default_key]["done"]:
            seeds = ", ".join(str(s) for s in sorted(ref_seeds))
            row = {"key": PAIRED_DEFAULT, "name": f"default, seed {seeds} (paired with the reference)",
                   "runs": len(paired), "done": len(paired),
                   "cost_s": mean_sd([sum(r["metrics"].get(c, math.nan) for c in COST) for r in paired])[0],
                   "work": tuple(mean_sd([work(r["metrics"])[k] for r in paired])[0] for k in (0, 1))}
            for metric, _ in METRICS:
                row[metric] = mean_sd([r["metrics"][metric] for r in paired if metric in r["metrics"]])
            table.insert(table.index(by_key[default_key]) + 1, row)
    for row in table:
        for metric, _ in METRICS:
            row["error_" + metric] = row[metric][0] - reference[metric][0]
    noise = {m: (by_key[default_key][m][1] if default_key else math.nan) for m, _ in METRICS}
    return table, reference_key, default_key, noise


def fmt(x, digits=4):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def markdown(table, reference_key, default_key, noise, study):
    lines = [
        f"Study `{study}`: error = seed mean - the reference's (`{point_name(reference_key)}`); noise floor = seed "
        f"sd at the default ({'present' if default_key else 'no default point'}). Cost = wall time of the coupled "
        "rest + collapse per run (s), as measured on a shared machine; the node-update and atom-step counts are the "
        "load-independent cost.",
        "",
        "| point | runs done | cost (s) | " + " | ".join(f"{m} (mean)" for m, _ in METRICS) + " | "
        + " | ".join(f"error {m}" for m, _ in METRICS) + " | fluid node-updates | DEM atom-steps |",
        "|---" * (5 + 2 * len(METRICS)) + "|",
    ]
    for row in table:
        tag = " (reference)" if row["key"] == reference_key else (" (default)" if row["key"] == default_key else "")
        cells = [row["name"] + tag, f"{row['done']} / {row['runs']}", fmt(row["cost_s"], 3)]
        cells += [fmt(row[m][0]) for m, _ in METRICS]
        cells += [fmt(row["error_" + m], 3) if row["key"] != reference_key else "-" for m, _ in METRICS]
        cells += [fmt(w, 3) for w in row["work"]]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(
        "| noise floor (default, seed sd) | | | " + " | ".join(fmt(noise[m], 3) for m, _ in METRICS) + " | | | | | |"
    )
    return "\n".join(lines) + "\n"


def write_atomic(path, data, binary=False):
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name)
    with os.fdopen(fd, "wb" if binary else "w") as f:
        f.write(data)
    os.replace(tmp, path)


def pareto_figure(table, reference_key, noise, study, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METRICS), figsize=(5.0 * len(METRICS), 4.2), constrained_layout=True)
    for ax, (metric, label) in zip(axes, METRICS):
        for row in table:
            if row["key"] == reference_key or math.isnan(row["cost_s"]) or math.isnan(row["error_" + metric]):
                continue
            ax.plot(row["cost_s"], abs(row["error_" + metric]), "o", color="tab:blue")
            ax.annotate(row["name"], (row["cost_s"], abs(row["error_" + metric])), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
        if not math.isnan(noise[metric]):
            ax.axhspan(0.0, noise[metric], color="0.85", label="noise floor (seed sd at default)")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_xscale("log")
        ax.set_xlabel("wall time per run after preparation (s)")
        ax.set_ylabel(f"|error| of {label}")
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"{study}: error against the reference ({point_name(reference_key)}) vs cost", fontsize=10)
    tmp = out / ".accuracy_pareto.tmp.png"
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, out / "accuracy_pareto.png")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--db", required=True, help="results database (SQLite)")
    parser.add_argument("--study", default="accuracy", help="study name (default: accuracy)")
    parser.add_argument("--out", required=True, help="directory for accuracy.md and accuracy_pareto.png")
    args = parser.parse_args(argv)
    try:
        con = connect_readonly(args.db)
        points = load(con, args.study)
    except BadInput as e:
        print(f"accuracy.py: {e}", file=sys.stderr)
        return 2
    table, reference_key, default_key, noise = summarise(points)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = markdown(table, reference_key, default_key, noise, args.study)
    write_atomic(out / "accuracy.md", text)
    pareto_figure(table, reference_key, noise, args.study, out)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
