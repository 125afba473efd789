#!/usr/bin/python3
"""Figures of a `quadsim tune` folder (SPEC §14.3), from its evaluations.csv.

One objective: the best feasible objective so far against the generation
(best_per_generation.png). Two objectives: every evaluated point, feasible and
infeasible marked apart, with the front of pareto.csv drawn through them
(front.png), and the best of each objective per generation. --point marks a
run beside the front from its metrics in `--format csv` form (a golden table
such as tests/golden/case3.csv, or `quadsim run S.yaml --format csv` saved).

    /usr/bin/python3 scripts/plot_tune.py results/tune-chattering_front [-o DIR]
        [--point "LABEL=METRICS.csv"]...
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIXED = ("generation", "index", "status", "diverged_seeds", "rank")


def read_rows(path):
    with open(path, newline="") as table:
        return list(csv.DictReader(table))


def objectives_of(folder):
    """The objective metric(s), from the resolved tuning file in manifest.yaml."""
    import yaml

    with open(os.path.join(folder, "manifest.yaml")) as manifest:
        tune = yaml.safe_load(manifest)["tune"]
    if "objectives" in tune:
        return tune["objectives"], "minimize"
    return [tune["objective"]], tune.get("direction", "minimize")


def best_per_generation(rows, metric, direction):
    pick = max if direction == "maximize" else min
    best, generations, values = None, [], []
    for generation in sorted({int(row["generation"]) for row in rows}):
        for row in rows:
            if int(row["generation"]) == generation and row["status"] == "feasible":
                value = float(row[metric])
                if not math.isnan(value):
                    best = value if best is None else pick(best, value)
        if best is not None:
            generations.append(generation)
            values.append(best)
    return generations, values


def read_metrics(path):
    """table.name.metric -> value of a `--format csv` table."""
    with open(path, newline="") as table:
        return {f"{r['table']}.{r['name']}.{r['metric']}": float(r["value"])
                for r in csv.DictReader(table)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="a tuning folder (quadsim tune -o DIR)")
    parser.add_argument("-o", "--output", help="where the figures go (default: the folder)")
    parser.add_argument("--point", action="append", default=[], metavar="LABEL=METRICS.csv",
                        help="mark a run's metrics (--format csv) beside the front")
    args = parser.parse_args()
    marked = []
    for given in args.point:
        label, separator, path = given.rpartition("=")
        if not separator or not label:
            sys.exit(f"plot_tune: --point {given}: expected LABEL=METRICS.csv")
        marked.append((label, read_metrics(path)))
    rows = read_rows(os.path.join(args.folder, "evaluations.csv"))
    if not rows:
        sys.exit("plot_tune: evaluations.csv has no rows")
    objectives, direction = objectives_of(args.folder)
    output = args.output or args.folder
    os.makedirs(output, exist_ok=True)
    written = []

    figure, axes = plt.subplots(1, len(objectives), figsize=(5.5 * len(objectives), 4), squeeze=False)
    for axis, metric in zip(axes[0], objectives):
        generations, values = best_per_generation(rows, metric, direction)
        axis.plot(generations, values, marker="o", markersize=3)
        axis.set_xlabel("generation (0: the initial population)")
        axis.set_ylabel(f"best feasible {metric}")
        if values and min(values) > 0 and max(values) / min(values) > 20:
            axis.set_yscale("log")
        axis.grid(True, alpha=0.3)
    figure.tight_layout()
    path = os.path.join(output, "best_per_generation.png")
    figure.savefig(path, dpi=120)
    written.append(path)

    if len(objectives) == 2:
        first, second = objectives
        figure, axis = plt.subplots(figsize=(6, 4.5))
        for status, style in (("infeasible", dict(marker="x", color="tab:red")),
                              ("feasible", dict(marker="o", color="tab:gray", alpha=0.5))):
            points = [(float(r[first]), float(r[second])) for r in rows if r["status"] == status]
            if points:
                axis.scatter(*zip(*points), s=12, label=f"{status} ({len(points)})", **style)
        front_path = os.path.join(args.folder, "pareto.csv")
        if os.path.exists(front_path):
            front = [(float(r[first]), float(r[second])) for r in read_rows(front_path)]
            if front:
                axis.plot(*zip(*front), color="tab:blue", marker="o", markersize=4,
                          label=f"front ({len(front)})")
        for label, metrics in marked:
            if first not in metrics or second not in metrics:
                sys.exit(f"plot_tune: --point {label}: no {first} or {second} in its table")
            axis.scatter([metrics[first]], [metrics[second]], marker="*", s=120, zorder=3,
                         label=label)
        axis.set_xlabel(first)
        axis.set_ylabel(second)
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.grid(True, alpha=0.3)
        axis.legend()
        figure.tight_layout()
        path = os.path.join(output, "front.png")
        figure.savefig(path, dpi=120)
        written.append(path)
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
