#!/usr/bin/python3
"""Heat map of one metric over two swept parameters, from a sweep's aggregate table;
or a metric's mean with its 95 % confidence band over one swept key, from the
sweep's statistics (or paired) table.

    scripts/plot_sweep.py SUMMARY.csv --x KEY --y KEY --metric COLUMN
                          [--where KEY=VALUE]... [--log-x] [--log-y] [--log-metric]
                          [-o FILE.png|.svg|.pdf]
    scripts/plot_sweep.py STATISTICS.csv --x KEY --metric COLUMN [--series KEY]
                          [--where KEY=VALUE]... [--log-x] [--log-metric] [-o FILE]

SUMMARY.csv is `quadsim sweep`'s summary.csv, or one built by a shell loop with
scripts/collect_runs.py: columns `run`, `hash`, `status`, each swept parameter
under its dotted key (controller.k1), each metric as <table>.<name>.<metric>
(tracking.phi.ISE). One cell per distinct (x, y) pair: numeric axes are placed
at their values (on a log scale with --log-x/--log-y), other values (true/false)
in order of appearance. A cell is blank when the table has no such run or no
value; a run that did not complete is blank and labelled with its status (a red
× where the word does not fit its cell). Cell labels shrink to fit their cells
and are left out below a readable size. When a third parameter varies, fix it
with --where KEY=VALUE.

STATISTICS.csv is `quadsim sweep`'s statistics.csv (or `quadsim collect
--statistics`): a row per group of swept keys and metric with `mean`, `ci_low`,
`ci_high` and `n`. The plot draws the mean over --x with the interval as a band,
one line per value of --series; a point with n < 2 has no band, one with n = 0
no point. A paired table (paired.csv: a `baseline` column) draws the mean
difference against the baseline the same way, with the zero line. Exit codes:
0 written, 2 bad table or options, 4 the figure could not be written.
"""

import argparse
import csv
import sys
import textwrap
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
TITLE_SIZE = 11
LABEL_SIZES = (8, 7, 6)  # points: cell labels shrink to fit, never below 6 (readable)
CELL_FILL = 0.88  # a label may take this share of its cell's width and height
STATISTICS_COLUMNS = ("metric", "n", "mean", "ci_low", "ci_high")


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
    if "status" not in columns and not is_statistics_table(columns):
        raise SweepError(f"{path}: not a sweep table (no `status` column) nor a statistics "
                         f"table (no {', '.join(STATISTICS_COLUMNS)})")
    return columns, rows


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _tick_label(text: str) -> str:
    """A swept value as a tick: numbers to 4 significant digits (a logspace's
    0.013572088082974531 reads 0.01357), a run without the key as "(not set)"."""
    if not text:
        return "(not set)"
    number = _number(text)
    return f"{number:.4g}" if number is not None else text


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


def text_size(renderer, text: str, points: float) -> tuple[float, float]:
    """Width and height in pixels of one line of `text` at `points`."""
    from matplotlib.font_manager import FontProperties
    width, height, _ = renderer.get_text_width_height_descent(
        text, FontProperties(size=points), ismath=False)
    return width, height


def wrap_to_width(line: str, fits) -> list[str]:
    """`line` broken at spaces (and inside a word too long for a line, after its
    dots: dotted keys such as controller.compensation) into lines that fit."""
    words = []
    for word in line.split(" "):
        if fits(word) or "." not in word:
            words.append(word)
            continue
        piece = ""
        for part in word.split("."):
            candidate = f"{piece}.{part}" if piece else part
            if piece and not fits(candidate + "."):
                words.append(piece + ".")
                candidate = part
            piece = candidate
        words.append(piece)
    lines, current = [], ""
    for word in words:
        joined = f"{current} {word}" if current and not current.endswith(".") else current + word
        if current and not fits(joined):
            lines.append(current)
            current = word
        else:
            current = joined
    return lines + [current]


def set_fitted_title(figure: plt.Figure, title: str) -> None:
    """The title as the figure's suptitle (the constrained layout keeps room for
    it), wrapped so that every line fits inside the figure: an axes title wider
    than the figure is cut off at both edges."""
    renderer = figure.canvas.get_renderer()
    limit = 0.95 * figure.bbox.width
    for points in (TITLE_SIZE, 10, 9, 8):
        def fits(text: str) -> bool:
            return text_size(renderer, text, points)[0] <= limit
        lines = [wrapped for line in title.split("\n") for wrapped in wrap_to_width(line, fits)]
        if all(fits(line) for line in lines):
            break
    else:  # an unbreakable word: cut it by characters
        lines = [piece for line in lines
                 for piece in textwrap.wrap(line, max(10, int(len(line) * limit /
                                                              text_size(renderer, line, points)[0])))]
    figure.suptitle("\n".join(lines), fontsize=points)


def cell_pixels(ax, x_edges: np.ndarray, y_edges: np.ndarray, i: int, j: int) -> tuple[float, float]:
    """Width and height in pixels of cell (i, j) as the axes are laid out now."""
    corners = ax.transData.transform([(x_edges[i], y_edges[j]), (x_edges[i + 1], y_edges[j + 1])])
    return abs(corners[1][0] - corners[0][0]), abs(corners[1][1] - corners[0][1])


def fitted_label(renderer, candidates: list[str], width: float, height: float):
    """The first candidate text, at the largest of LABEL_SIZES, that fits a cell of
    width x height pixels; None when none does."""
    for text in candidates:
        for points in LABEL_SIZES:
            w, h = text_size(renderer, text, points)
            if w <= CELL_FILL * width and h <= CELL_FILL * height:
                return text, points
    return None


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
        set_labels([_tick_label(label) for label in axis.labels])
        minor.set_minor_locator(NullLocator())  # ticks only at the swept values
    ax.set_xlabel(grid.x.key)
    ax.set_ylabel(grid.y.key)
    if len(grid.x.labels) > 8 or len(grid.y.labels) > 8:
        ax.tick_params(labelsize=8)
    set_fitted_title(figure, title)

    # Labels sized to the cells as laid out: draw once, measure, then annotate.
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    x_edges, y_edges = grid.x.edges(), grid.y.edges()
    for j, y in enumerate(grid.y.centres()):
        for i, x in enumerate(grid.x.centres()):
            value, status = grid.values[j, i], grid.status[j][i]
            width, height = cell_pixels(ax, x_edges, y_edges, i, j)
            if np.isfinite(value):
                fitted = fitted_label(renderer, [f"{value:.3g}", f"{value:.2g}"], width, height)
                if fitted:
                    red, green, blue, _ = colour_map(norm(value))
                    light = 0.299 * red + 0.587 * green + 0.114 * blue > 0.5
                    ax.text(x, y, fitted[0], ha="center", va="center", fontsize=fitted[1],
                            color="black" if light else "white")
            elif status and status != "completed":
                fitted = fitted_label(renderer, [status, "×"], width, height)
                text, points = fitted or ("×", LABEL_SIZES[-1])
                ax.text(x, y, text, ha="center", va="center", fontsize=points, color="#d62728",
                        clip_on=True)
    return figure


@dataclass
class Band:
    """One line of the statistics plot: the mean and its interval over --x."""
    label: str              # the --series value, "" without --series
    mean: np.ndarray        # per x label, NaN where no group or n = 0
    low: np.ndarray         # NaN where n < 2
    high: np.ndarray


@dataclass
class StatisticsPlot:
    x: Axis
    series: str | None
    bands: list[Band]
    compared: str | None    # a paired table's key, None for statistics
    baseline: str | None


def is_statistics_table(columns: list[str]) -> bool:
    return all(column in columns for column in STATISTICS_COLUMNS)


def build_bands(columns: list[str], rows: list[dict[str, str]], x: str, metric: str,
                series: str | None, where: dict[str, str], log_x: bool = False) -> StatisticsPlot:
    """The bands of `metric` over `x`, one per value of `series`; every other key
    must be fixed by `where` or take one value."""
    keys = columns[:columns.index("metric")]
    compared = keys[-2] if keys and keys[-1] == "baseline" else None
    keys = [key for key in keys if key != "baseline"]
    if series is None and compared is not None and x != compared:
        series = compared  # a paired table: a line per compared value
    for key in (x, *([series] if series else []), *where):
        if key not in keys:
            raise SweepError(f"no key column {key}; keys: {', '.join(keys) or 'none'}")
    rows = [row for row in rows if row["metric"] == metric]
    if not rows:
        raise SweepError(f"no rows of metric {metric}; metrics look like tracking.phi.ISE")
    rows = [row for row in rows if all(_matches(row[k], v) for k, v in where.items())]
    if not rows:
        raise SweepError("no row matches the --where filters")
    others = [k for k in keys if k not in (x, series, *where) and len({r[k] for r in rows}) > 1]
    if others:
        raise SweepError(f"several groups at each {x}: fix {', '.join(others)} with --where "
                         f"or draw one as --series")
    x_axis = make_axis(x, rows, log_x)
    labels = list(dict.fromkeys(row[series] for row in rows)) if series else [""]
    bands = []
    for label in labels:
        band = Band(label, *(np.full(len(x_axis.labels), np.nan) for _ in range(3)))
        for row in rows:
            if series and row[series] != label:
                continue
            i = x_axis.index(row[x])
            n = int(row["n"])
            if n >= 1:
                band.mean[i] = _number(row["mean"])
            if n >= 2:
                band.low[i], band.high[i] = _number(row["ci_low"]), _number(row["ci_high"])
        bands.append(band)
    baseline = rows[0]["baseline"] if compared else None
    return StatisticsPlot(x_axis, series, bands, compared, baseline)


def plot_bands(plot: StatisticsPlot, metric: str, title: str, log_metric: bool) -> plt.Figure:
    figure, ax = plt.subplots(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    centres = plot.x.centres()
    for band in plot.bands:
        label = f"{plot.series} = {band.label}" if plot.series else None
        # Error bars too: a band between missing neighbours would have no width.
        bars = ax.errorbar(centres, band.mean, yerr=[band.mean - band.low, band.high - band.mean],
                           marker="o", capsize=3, label=label)
        ax.fill_between(centres, band.low, band.high, where=np.isfinite(band.low),
                        color=bars.lines[0].get_color(), alpha=0.25, linewidth=0)
    if plot.compared:
        ax.axhline(0.0, color="black", linewidth=0.8)
    if plot.x.log:
        ax.set_xscale("log")
    if log_metric:
        ax.set_yscale("log", nonpositive="clip")
    ax.set_xticks(centres)
    ax.set_xticklabels([_tick_label(label) for label in plot.x.labels])
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel(plot.x.key)
    ax.set_ylabel(f"Δ {metric}" if plot.compared else metric)
    ax.grid(True, alpha=0.3)
    if plot.series:
        ax.legend(fontsize=8)
    set_fitted_title(figure, title)
    return figure


def statistics_title(plot: StatisticsPlot, metric: str, where: dict[str, str], table: Path) -> str:
    filters = "".join(f", {k} = {v}" for k, v in where.items())
    if plot.compared:
        what = (f"{metric}: mean paired difference against {plot.compared} = {plot.baseline} "
                f"over the seeds, with its 95 % confidence interval, along {plot.x.key}{filters}")
    else:
        what = (f"{metric}: mean over the seeds with its 95 % confidence interval, "
                f"along {plot.x.key}{filters}")
    return f"{what}\n{table.name}: band = mean ± t·s/√n over the n runs that completed"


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
        description="Heat map of one metric over two swept parameters of a sweep's summary.csv, "
                    "or its mean and 95 % confidence band over one key from statistics.csv "
                    "(or paired.csv).")
    parser.add_argument("table", type=Path,
                        help="aggregate table (summary.csv) or statistics table (statistics.csv, "
                             "paired.csv)")
    parser.add_argument("--x", required=True, metavar="KEY", help="parameter on the x axis")
    parser.add_argument("--y", metavar="KEY", help="parameter on the y axis (heat map)")
    parser.add_argument("--series", metavar="KEY",
                        help="statistics: one line per value of this key")
    parser.add_argument("--metric", required=True, metavar="COLUMN",
                        help="metric column, e.g. tracking.phi.ISE")
    parser.add_argument("--where", action="append", default=[], metavar="KEY=VALUE",
                        help="keep only rows with this parameter value (repeatable)")
    parser.add_argument("--log-x", action="store_true", help="logarithmic x axis")
    parser.add_argument("--log-y", action="store_true", help="logarithmic y axis")
    parser.add_argument("--log-metric", action="store_true",
                        help="logarithmic colour scale (statistics: logarithmic y axis)")
    parser.add_argument("-o", "--output", type=Path,
                        help="image file, format from its extension (default: beside the table, "
                             "<table stem>_<metric>.png)")
    args = parser.parse_args(argv)
    output = args.output or args.table.with_name(f"{args.table.stem}_{args.metric}.png")

    try:
        where = parse_where(args.where)
        columns, rows = read_table(args.table)
        if is_statistics_table(columns):
            if args.y:
                raise SweepError("--y: a statistics table draws one key (--x) and --series")
            plot = build_bands(columns, rows, args.x, args.metric, args.series, where, args.log_x)
            figure = plot_bands(plot, args.metric, statistics_title(plot, args.metric, where,
                                                                    args.table), args.log_metric)
        else:
            if not args.y or args.series:
                raise SweepError("a summary table draws a heat map: give --y (and no --series)")
            grid = build_grid(columns, rows, args.x, args.y, args.metric, where, args.log_x,
                              args.log_y)
            filters = "".join(f", {k} = {v}" for k, v in where.items())
            failed = any(status not in ("", "completed") for line in grid.status for status in line)
            legend = "; red = the status of a run that did not complete" if failed else ""
            title = (f"{args.metric} over {args.x} × {args.y}{filters}\n"
                     f"{args.table.name}: blank = no run or no value{legend}")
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
