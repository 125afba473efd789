#!/usr/bin/python3
"""Heat map of one metric over two swept parameters, from a sweep's aggregate table.

    scripts/plot_sweep.py SUMMARY.csv --x KEY --y KEY --metric COLUMN
                          [--where KEY=VALUE]... [--log-x] [--log-y] [--log-metric]
                          [-o FILE.png|.svg|.pdf]

SUMMARY.csv is `quadsim sweep`'s summary.csv, or one built by a shell loop with
scripts/collect_runs.py: columns `run`, `hash`, `status`, each swept parameter
under its dotted key (controller.k1), each metric as <table>.<name>.<metric>
(tracking.phi.ISE). One cell per distinct (x, y) pair: numeric axes are placed
at their values (on a log scale with --log-x/--log-y), other values (true/false)
in order of appearance. A cell is blank when the table has no such run or no
value; a run that did not complete is blank and labelled with its status. When
a third parameter varies, fix it with --where KEY=VALUE. Exit codes: 0 written,
2 bad table or options, 4 the figure could not be written.
"""

import argparse
import csv
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: batch machines have no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm, Normalize  # noqa: E402
from matplotlib.ticker import NullLocator  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from collect_runs import FIXED_COLUMNS, is_metric  # noqa: E402  (beside this file)

DPI = 100
FIGSIZE = (8.0, 6.0)  # inches: 800 x 600 px at DPI
ANNOTATE_MAX_CELLS = 150  # beyond this the numbers no longer fit in their cells


class SweepError(Exception):
    """The table or the options cannot make the requested heat map."""


@dataclass
class Axis:
    key: str
    labels: list[str]           # distinct values as written in the table
    values: np.ndarray | None   # their numbers, None when categorical
    log: bool

    def index(self, label: str) -> int:
        return self.labels.index(label)

    def edges(self) -> np.ndarray:
        """Cell boundaries: midway between neighbouring values (in log space on a
        log axis), half a step beyond the ends; categories at -0.5 .. n - 0.5."""
        if self.values is None:
            return np.arange(len(self.labels) + 1) - 0.5
        points = np.log10(self.values) if self.log else self.values
        if points.size == 1:  # one value: a cell one decade (log) or one unit wide
            steps = np.array([1.0 if self.log else max(abs(points[0]), 1.0)])
        else:
            steps = np.diff(points)
        middles = (points[:-1] + points[1:]) / 2
        edges = np.concatenate([[points[0] - steps[0] / 2], middles, [points[-1] + steps[-1] / 2]])
        return 10.0 ** edges if self.log else edges

    def centres(self) -> np.ndarray:
        return self.values if self.values is not None else np.arange(len(self.labels))


@dataclass
class Grid:
    x: Axis
    y: Axis
    values: np.ndarray        # [len(y), len(x)], NaN where blank
    status: list[list[str]]   # per cell: "" (no run), or the run's status


def read_table(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    try:
        with path.open(newline="") as file:
            reader = csv.DictReader(file)
            rows = list(reader)
            columns = list(reader.fieldnames or [])
    except OSError as error:
        raise SweepError(f"{path}: cannot read ({error})") from None
    if "status" not in columns:
        raise SweepError(f"{path}: not a sweep table (no `status` column)")
    return columns, rows


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _matches(cell: str, wanted: str) -> bool:
    a, b = _number(cell), _number(wanted)
    return a == b if a is not None and b is not None else cell == wanted


def make_axis(key: str, rows: list[dict[str, str]], log: bool) -> Axis:
    labels = list(dict.fromkeys(row[key] for row in rows))
    numbers = [_number(label) for label in labels]
    if any(number is None for number in numbers):
        if log:
            raise SweepError(f"--log on {key}: its values are not all numbers")
        return Axis(key, labels, None, log)
    order = np.argsort(numbers)
    values = np.array(numbers)[order]
    if log and np.any(values <= 0):
        raise SweepError(f"--log on {key}: it has values <= 0")
    return Axis(key, [labels[i] for i in order], values, log)


def build_grid(columns: list[str], rows: list[dict[str, str]], x: str, y: str, metric: str,
               where: dict[str, str], log_x: bool = False, log_y: bool = False) -> Grid:
    parameters = [c for c in columns if c not in FIXED_COLUMNS and not is_metric(c)]
    for key in (x, y, *where):
        if key not in columns:
            raise SweepError(f"no column {key}; parameters: {', '.join(parameters) or 'none'}")
    if metric not in columns:
        raise SweepError(f"no metric column {metric}; metrics look like tracking.phi.ISE")
    rows = [row for row in rows if all(_matches(row[k], v) for k, v in where.items())]
    if not rows:
        raise SweepError("no row matches the --where filters")
    x_axis, y_axis = make_axis(x, rows, log_x), make_axis(y, rows, log_y)

    values = np.full((len(y_axis.labels), len(x_axis.labels)), np.nan)
    status = [["" for _ in x_axis.labels] for _ in y_axis.labels]
    for row in rows:
        j, i = y_axis.index(row[y]), x_axis.index(row[x])
        if status[j][i]:
            others = [c for c in parameters if c not in (x, y, *where)
                      and len({r[c] for r in rows}) > 1]
            raise SweepError(f"several runs at {x} = {row[x]}, {y} = {row[y]}; "
                             f"fix the other parameters with --where ({', '.join(others) or 'none vary'})")
        status[j][i] = row["status"]
        value = _number(row[metric]) if row["status"] == "completed" else None
        if value is not None and np.isfinite(value):
            values[j, i] = value
    return Grid(x_axis, y_axis, values, status)


def plot_grid(grid: Grid, metric: str, title: str, log_metric: bool) -> plt.Figure:
    figure, ax = plt.subplots(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    finite = grid.values[np.isfinite(grid.values)]
    if log_metric and np.any(finite <= 0):
        raise SweepError(f"--log-metric: {metric} has values <= 0")
    if finite.size == 0:
        norm = Normalize(0.0, 1.0)
    elif log_metric:
        norm = LogNorm(finite.min(), max(finite.max(), finite.min() * (1 + 1e-12)))
    else:
        norm = Normalize(finite.min(), finite.max() if finite.max() > finite.min() else finite.min() + 1)
    colour_map = plt.get_cmap("viridis")
    mesh = ax.pcolormesh(grid.x.edges(), grid.y.edges(), np.ma.masked_invalid(grid.values),
                         cmap=colour_map, norm=norm, edgecolors="white", linewidth=0.8)
    bar = figure.colorbar(mesh, ax=ax)
    bar.set_label(metric)

    for axis, set_scale, set_ticks, set_labels, minor in (
            (grid.x, ax.set_xscale, ax.set_xticks, ax.set_xticklabels, ax.xaxis),
            (grid.y, ax.set_yscale, ax.set_yticks, ax.set_yticklabels, ax.yaxis)):
        if axis.log:
            set_scale("log")
        set_ticks(axis.centres())
        set_labels([label or "(not set)" for label in axis.labels])  # runs without the key
        minor.set_minor_locator(NullLocator())  # ticks only at the swept values
    ax.set_xlabel(grid.x.key)
    ax.set_ylabel(grid.y.key)
    ax.set_title(title, fontsize=11)

    annotate = grid.values.size <= ANNOTATE_MAX_CELLS
    for j, y in enumerate(grid.y.centres()):
        for i, x in enumerate(grid.x.centres()):
            value, status = grid.values[j, i], grid.status[j][i]
            if np.isfinite(value) and annotate:
                red, green, blue, _ = colour_map(norm(value))
                light = 0.299 * red + 0.587 * green + 0.114 * blue > 0.5
                ax.text(x, y, f"{value:.3g}", ha="center", va="center", fontsize=8,
                        color="black" if light else "white")
            elif status and status != "completed":
                ax.text(x, y, status, ha="center", va="center", fontsize=8, color="#d62728")
    return figure


def parse_where(assignments: list[str]) -> dict[str, str]:
    where = {}
    for assignment in assignments:
        key, separator, value = assignment.partition("=")
        if not separator or not key:
            raise SweepError(f"--where {assignment}: expected KEY=VALUE")
        where[key] = value
    return where


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Heat map of one metric over two swept parameters of a sweep's summary.csv.")
    parser.add_argument("table", type=Path, help="aggregate table (summary.csv)")
    parser.add_argument("--x", required=True, metavar="KEY", help="parameter on the x axis")
    parser.add_argument("--y", required=True, metavar="KEY", help="parameter on the y axis")
    parser.add_argument("--metric", required=True, metavar="COLUMN",
                        help="metric column, e.g. tracking.phi.ISE")
    parser.add_argument("--where", action="append", default=[], metavar="KEY=VALUE",
                        help="keep only rows with this parameter value (repeatable)")
    parser.add_argument("--log-x", action="store_true", help="logarithmic x axis")
    parser.add_argument("--log-y", action="store_true", help="logarithmic y axis")
    parser.add_argument("--log-metric", action="store_true", help="logarithmic colour scale")
    parser.add_argument("-o", "--output", type=Path,
                        help="image file, format from its extension (default: beside the table, "
                             "<table stem>_<metric>.png)")
    args = parser.parse_args(argv)
    output = args.output or args.table.with_name(f"{args.table.stem}_{args.metric}.png")

    try:
        where = parse_where(args.where)
        columns, rows = read_table(args.table)
        grid = build_grid(columns, rows, args.x, args.y, args.metric, where, args.log_x, args.log_y)
        filters = "".join(f", {k} = {v}" for k, v in where.items())
        title = f"{args.metric} over {args.x} × {args.y}{filters}\n{args.table.name}: blank = no run or no value"
        figure = plot_grid(grid, args.metric, title, args.log_metric)
    except SweepError as error:
        print(f"plot_sweep.py: error: {error}", file=sys.stderr)
        return 2
    try:
        figure.savefig(output, dpi=DPI)
    except (OSError, ValueError) as error:  # ValueError: an unknown image format
        print(f"plot_sweep.py: error: cannot write {output}: {error}", file=sys.stderr)
        return 4
    finally:
        plt.close(figure)
    print(output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
