#!/usr/bin/python3
"""Reproduction report of the paper's four cases: figures, quadsim's metrics beside
the paper's Tables 2-5, and the case-to-case findings the paper argues.

    scripts/report.py [--run] [-o results/report] [--results results]
                      [--quadsim build/quadsim] [--configs configs] [--set KEY=VALUE]...
                      [--convergence] [--beyond DIR]

With --run, runs `quadsim CONFIGS/caseN.yaml -o RESULTS/caseN.h5` for N = 1..4
(passing any --set on); without it, reads the existing RESULTS/caseN.h5. Writes
OUT/index.html and its Markdown twin OUT/report.md, with the figures of each case
in OUT/caseN/ (plot.py's), linked by relative paths: the folder opens in a browser
without a server and can be copied as a whole.

--convergence adds the section "Step-size convergence": the four cases at dt =
1e-4, 5e-5 and 2.5e-5 (12 more runs, metrics only, by scripts/convergence.py).
--beyond DIR adds a section per result in DIR (*.h5, e.g. the configs/beyond/
scenarios' results), with plot.py's figures in OUT/beyond/<result stem>/ and its
metric tables; a result plot.py cannot read is named in a warning and skipped.

Exit codes: 0 written; 2 a result is missing or is not a quadsim result with a
trajectory, or quadsim refused a configuration (a bad --set); 4 quadsim failed
otherwise, or the report could not be written.
"""

import argparse
import html
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import convergence  # noqa: E402  (scripts/convergence.py, beside this file)
import plot  # noqa: E402  (scripts/plot.py, beside this file)

REPO = Path(__file__).resolve().parent.parent
CASES = ("case1", "case2", "case3", "case4")
CHANNELS = plot.CHANNELS
ATTITUDE = ("phi", "theta", "psi")
CHANNEL_NAMES = {"phi": "φ", "theta": "θ", "psi": "ψ", "x": "x", "y": "y", "z": "z"}

# What the paper reports, as SPEC §11 recovers it: ISE and IAE per channel of its
# Tables 2-5, its FIT statements (a band, not per channel) and the attitude error
# amplitude it reads off Figure 3. `notes` flag entries known to be misprinted.
PAPER = {
    "case1": {
        "table": 2,
        "setting": "1.3 sin(0.5t) on all channels, no compensation, sign switching",
        "ISE": {"phi": 0.104884, "theta": 0.104884, "psi": 0.101693,
                "x": 0.101735, "y": 0.619259, "z": 0.101767},
        "IAE": {"phi": 0.918579, "theta": 0.918579, "psi": 0.845984,
                "x": 0.870135, "y": 1.704568, "z": 0.843183},
        "FIT": None,
        "attitude_error_p2p": 0.2,  # [rad] "peak-to-peak amplitudes close to 0.2 rad"
        "notes": {},
    },
    "case2": {
        "table": 3,
        "setting": "1.3 sin(0.5t) on all channels, STO compensation, sign switching",
        "ISE": {"phi": 0.005050, "theta": 0.005050, "psi": 0.101693,
                "x": 0.000500, "y": 0.531726, "z": 0.000000},
        "IAE": {"phi": 0.100597, "theta": 0.100597, "psi": 0.004308,
                "x": 0.032058, "y": 1.032139, "z": 0.000628},
        "FIT": (96.56, 96.57),
        "attitude_error_p2p": None,
        "notes": {("psi", "ISE"): "sic"},  # repeats case 1's value
    },
    "case3": {
        "table": 4,
        "setting": "1.3 sin(ω_i t), ω = 0.6 … 1.1 rad/s, STO compensation, sign switching",
        "ISE": {"phi": 0.004887, "theta": 0.004886, "psi": 0.000009,
                "x": 0.000523, "y": 0.532516, "z": 0.000000},
        "IAE": {"phi": 0.098933, "theta": 0.098899, "psi": 0.004316,
                "x": 0.032833, "y": 1.032802, "z": 0.000737},
        "FIT": (92.0, 95.0),
        "attitude_error_p2p": None,
        "notes": {},
    },
    "case4": {
        "table": 5,
        "setting": "as case 3, tanh(s/0.1) switching",
        "ISE": {"phi": 0.004682, "theta": 0.004717, "psi": 0.000021,
                "x": 0.000578, "y": 0.533590, "z": 0.000024},
        "IAE": {"phi": 0.105351, "theta": 0.107822, "psi": 0.015050,
                "x": 0.044468, "y": 1.041481, "z": 0.017045},
        "FIT": None,
        "attitude_error_p2p": None,
        "notes": {},
    },
}
PAPER_DURATION_S = 15.0
PAPER_DT_S = 1e-4

EXIT_BAD_INPUT = 2
EXIT_IO = 4


class ReportError(Exception):
    def __init__(self, message: str, exit_code: int):
        super().__init__(message)
        self.exit_code = exit_code


# --- A small document model, rendered once as HTML and once as Markdown, so the
# --- two files cannot drift apart.

@dataclass
class Heading:
    level: int
    text: str
    anchor: str


@dataclass
class Paragraph:
    text: str


@dataclass
class Bullets:
    items: list[str]


@dataclass
class Table:
    anchor: str
    caption: str
    header: list[str]
    rows: list[list[str]]


@dataclass
class Image:
    src: str  # relative to the report folder
    caption: str


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, block) -> None:
        self.blocks.append(block)


def render_html(document: Document) -> str:
    style = """
body { font-family: system-ui, sans-serif; max-width: 1320px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.92em; }
caption { text-align: left; font-weight: 600; padding-bottom: 0.3em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; }
th { background: #f0f0f0; }
td { text-align: right; font-variant-numeric: tabular-nums; }
td:first-child { text-align: left; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 0.92em; }
nav li { margin: 0.1em 0; }
.warning { background: #fff3cd; border: 1px solid #e0c36b; padding: 0.6em 1em; }
"""
    headings = [block for block in document.blocks if isinstance(block, Heading) and block.level == 2]
    contents = "".join(f'<li><a href="#{h.anchor}">{html.escape(h.text)}</a></li>' for h in headings)
    parts = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
             f"<title>{html.escape(document.title)}</title>", f"<style>{style}</style>",
             "</head>", "<body>", f"<h1>{html.escape(document.title)}</h1>",
             f"<nav><ul>{contents}</ul></nav>"]
    for block in document.blocks:
        if isinstance(block, Heading):
            parts.append(f'<h{block.level} id="{block.anchor}">{html.escape(block.text)}</h{block.level}>')
        elif isinstance(block, Paragraph):
            css = ' class="warning"' if block.text.startswith("Warning") else ""
            parts.append(f"<p{css}>{html.escape(block.text)}</p>")
        elif isinstance(block, Bullets):
            items = "".join(f"<li>{html.escape(item)}</li>" for item in block.items)
            parts.append(f"<ul>{items}</ul>")
        elif isinstance(block, Table):
            header = "".join(f"<th>{html.escape(cell)}</th>" for cell in block.header)
            rows = "".join("<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>"
                           for row in block.rows)
            parts.append(f'<table id="{block.anchor}"><caption>{html.escape(block.caption)}</caption>'
                         f"<thead><tr>{header}</tr></thead><tbody>{rows}</tbody></table>")
        elif isinstance(block, Image):
            parts.append(f'<figure><img src="{html.escape(block.src)}" alt="{html.escape(block.caption)}">'
                         f"<figcaption>{html.escape(block.caption)}</figcaption></figure>")
    parts += ["</body>", "</html>", ""]
    return "\n".join(parts)


def render_markdown(document: Document) -> str:
    lines = [f"# {document.title}", ""]
    for block in document.blocks:
        if isinstance(block, Heading):
            lines += [f"{'#' * block.level} {block.text}", ""]
        elif isinstance(block, Paragraph):
            lines += [block.text, ""]
        elif isinstance(block, Bullets):
            lines += [f"- {item}" for item in block.items] + [""]
        elif isinstance(block, Table):
            # The comment names the table for tools; it does not render.
            lines += [f"<!-- table: {block.anchor} -->", f"**{block.caption}**", "",
                      "| " + " | ".join(block.header) + " |",
                      "|" + "|".join("---" for _ in block.header) + "|"]
            lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |"
                      for row in block.rows]
            lines.append("")
        elif isinstance(block, Image):
            lines += [f"![{block.caption}]({block.src})", "", f"*{block.caption}*", ""]
    return "\n".join(lines)


# --- Numbers and names

def case_title(case: str) -> str:
    return f"Case {case.removeprefix('case')}"


def fixed6(value: float) -> str:
    """The paper's own format (six decimals), so columns compare digit by digit."""
    return "n/a" if not np.isfinite(value) else f"{value:.6f}"


def general(value: float) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:.6g}"


def ratio(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator != 0 else float("nan")


def ratio_text(value: float) -> str:
    if not np.isfinite(value):
        return "—"
    return f"{value:.0f}×" if value >= 1000 else f"{value:.3g}×"


def peak_to_peak(result: plot.Result, channel: str, since_s: float = 0.0) -> float:
    error, _ = plot.tracking_error(result, channel)
    window = error[result.time >= since_s]
    return float(np.ptp(window)) if window.size else float("nan")


def span_text(values: list[float], unit: str = "", digits: str = ".3g") -> str:
    finite = [value for value in values if np.isfinite(value)]
    if not finite:
        return "n/a"
    low, high = f"{min(finite):{digits}}", f"{max(finite):{digits}}"
    return f"{low}{unit}" if low == high else f"{low}–{high}{unit}"


# --- Sections

def runs_section(document: Document, results: dict[str, plot.Result]) -> None:
    document.add(Heading(2, "Runs", "runs"))
    rows = []
    for case, result in results.items():
        rows.append([case, PAPER[case]["setting"], result.status, f"{result.duration:g} s",
                     f"{result.time[1] - result.time[0]:g} s" if result.time.size > 1 else "—",
                     result.path.name])
    document.add(Table("runs", "The four cases (SPEC §11) and their results", [
        "case", "setting", "status", "duration", "stored every", "result"], rows))
    for case, result in results.items():
        if result.diverged:
            document.add(Paragraph(f"Warning: {case} diverged: {result.status_detail}"))
    short = [case for case, result in results.items()
             if not np.isclose(result.duration, PAPER_DURATION_S)]
    if short:
        document.add(Paragraph(
            f"Warning: {', '.join(short)} ran for a duration other than the paper's "
            f"{PAPER_DURATION_S:g} s, so the integral metrics below are not comparable with "
            "its tables; scripts/report.py --run without --set runs the full cases."))


def findings_section(document: Document, results: dict[str, plot.Result]) -> None:
    document.add(Heading(2, "Findings", "findings"))
    case1, case2, case3, case4 = (results[case] for case in CASES)

    reductions = {c: ratio(case1.metric("tracking", c, "ISE"), case2.metric("tracking", c, "ISE"))
                  for c in CHANNELS}
    fit = {case: [results[case].metric("disturbance", c, "FIT") for c in CHANNELS] for case in CASES}
    fit3 = fit["case3"]
    falling = all(a > b for a, b in zip(fit3, fit3[1:]))
    chattering = {u: ratio(case3.metric("control", u, "total_variation"),
                           case4.metric("control", u, "total_variation")) for u in plot.INPUTS}
    half = case1.duration / 2
    p2p_case1 = [peak_to_peak(case1, c, half) for c in ATTITUDE]
    paper_p2p = PAPER["case1"]["attitude_error_p2p"]
    document.add(Bullets([
        "Compensation (case 1 → case 2) divides the ISE by "
        + ", ".join(f"{CHANNEL_NAMES[c]} {ratio_text(reductions[c])}" for c in CHANNELS) + ".",
        f"Disturbance FIT: case 2 {span_text(fit['case2'], ' %', '.2f')} (paper "
        f"{PAPER['case2']['FIT'][0]:.2f}–{PAPER['case2']['FIT'][1]:.2f} %); case 3 "
        f"{span_text(fit3, ' %', '.2f')} (paper {PAPER['case3']['FIT'][0]:g}–"
        f"{PAPER['case3']['FIT'][1]:g} %), "
        + ("falling" if falling else "not falling monotonically")
        + " as the disturbance frequency rises from φ (0.6 rad/s) to z (1.1 rad/s).",
        f"tanh switching (case 4) divides the control total variation of case 3 (sign) by "
        f"{span_text(list(chattering.values()), '×')}.",
        f"Case 1's attitude errors swing {span_text(p2p_case1, ' rad')} peak to peak over the "
        f"second half of the run (paper, Figure 3: close to {paper_p2p:g} rad).",
    ]))

    document.add(Heading(3, "ISE reduction from compensation, case 1 → case 2", "compensation"))
    rows = []
    for c in CHANNELS:
        paper_reduction = ratio(PAPER["case1"]["ISE"][c], PAPER["case2"]["ISE"][c])
        sic = " (sic)" if (c, "ISE") in PAPER["case2"]["notes"] else ""
        rows.append([CHANNEL_NAMES[c], fixed6(case1.metric("tracking", c, "ISE")),
                     fixed6(case2.metric("tracking", c, "ISE")), ratio_text(reductions[c]),
                     f"{np.log10(reductions[c]):.2f}" if reductions[c] > 0 else "n/a",
                     ratio_text(paper_reduction) + sic])
    document.add(Table("findings-compensation",
                       "ISE without (case 1) and with (case 2) compensation; the paper's "
                       "reduction is undefined where it prints 0.000000",
                       ["channel", "case 1 ISE", "case 2 ISE", "reduction", "orders of magnitude",
                        "paper reduction"], rows))

    document.add(Heading(3, "Disturbance reconstruction FIT per channel", "fit"))
    rows = [[CHANNEL_NAMES[c]] + [f"{fit[case][i]:.2f}" if np.isfinite(fit[case][i]) else "n/a"
                                  for case in CASES] for i, c in enumerate(CHANNELS)]
    rows.append(["paper"] + ["—" if PAPER[case]["FIT"] is None else
                             f"{PAPER[case]['FIT'][0]:g}–{PAPER[case]['FIT'][1]:g}" for case in CASES])
    document.add(Table("findings-fit", "FIT [%] of the observer's estimate d̂ against d "
                       "(case 1 computes d̂ but does not feed it back)",
                       ["channel", *CASES], rows))

    document.add(Heading(3, "Chattering: control total variation, sign (case 3) against tanh (case 4)",
                         "chattering"))
    rows = [[u, general(case3.metric("control", u, "total_variation")),
             general(case4.metric("control", u, "total_variation")), ratio_text(chattering[u])]
            for u in plot.INPUTS]
    document.add(Table("findings-chattering", "Total variation Σ|u_k − u_(k−1)| of each input",
                       ["input", "case 3 (sign)", "case 4 (tanh)", "ratio sign / tanh"], rows))

    document.add(Heading(3, "Attitude error peak-to-peak", "attitude"))
    rows = []
    for case, result in results.items():
        whole = [peak_to_peak(result, c) for c in ATTITUDE]
        second_half = [peak_to_peak(result, c, result.duration / 2) for c in ATTITUDE]
        paper_value = PAPER[case]["attitude_error_p2p"]
        rows.append([case, *(f"{value:.4f}" for value in whole + second_half),
                     "—" if paper_value is None else f"≈ {paper_value:g}"])
    document.add(Table("findings-attitude",
                       "max e − min e [rad] of e = r − q over the stored trajectory: the whole "
                       "run, and its second half, after the initial transient",
                       ["case", "φ whole", "θ whole", "ψ whole", "φ 2nd half", "θ 2nd half",
                        "ψ 2nd half", "paper (Figure 3)"], rows))


def paper_tables_section(document: Document, results: dict[str, plot.Result]) -> None:
    document.add(Heading(2, "The paper's Tables 2–5 beside quadsim", "paper-tables"))
    document.add(Paragraph(
        "Ratio = quadsim / paper. Why they differ (docs/spec.md §11, docs/reproduction.md): "
        "x, y and θ start away from their references, and with gains of 1 those initial "
        "errors dominate the "
        "integrals; the paper's φ and θ rows are identical although their references differ; "
        "its ψ and z values in cases 2–4 are below what the observer's reconstruction lag "
        "allows; its case 2 ψ ISE repeats case 1's."))
    for case, result in results.items():
        paper = PAPER[case]
        document.add(Heading(3, f"{case_title(case)}: Table {paper['table']}", f"paper-{case}"))
        rows = []
        for c in CHANNELS:
            row = [CHANNEL_NAMES[c]]
            for metric in ("ISE", "IAE"):
                got, printed = result.metric("tracking", c, metric), paper[metric][c]
                note = paper["notes"].get((c, metric))
                row += [fixed6(printed) + (f" ({note})" if note else ""), fixed6(got),
                        ratio_text(ratio(got, printed))]
            rows.append(row)
        document.add(Table(f"paper-{case}", f"{case}: {paper['setting']}; ISE and IAE, "
                           f"paper Table {paper['table']} against quadsim",
                           ["var", "ISE paper", "ISE quadsim", "ratio", "IAE paper",
                            "IAE quadsim", "ratio"], rows))


def case_section(document: Document, case: str, result: plot.Result,
                 figures: list[plot.FigureFile], out_dir: Path) -> None:
    document.add(Heading(2, f"{case_title(case)}: figures and metrics", case))
    document.add(Paragraph(f"{PAPER[case]['setting']}. Result {result.path} ({result.status})."))
    for figure in figures:
        document.add(Image(figure.path.relative_to(out_dir).as_posix(),
                           f"{case}: {figure.caption}"))
    metric_tables(document, case, result)


# The first column's header of each /metrics table; a table not named here
# (a later addition) is shown with "name".
ROW_HEADERS = {"tracking": "channel", "disturbance": "channel", "control": "input",
               "actuators": "rotor"}


def metric_tables(document: Document, label: str, result: plot.Result) -> None:
    """Every /metrics table of the result, tracking, disturbance and control first."""
    order = [*ROW_HEADERS, *(table for table in result.metrics if table not in ROW_HEADERS)]
    for table in order:
        rows_by_name = result.metrics.get(table, {})
        if not rows_by_name:
            continue
        metrics = list(next(iter(rows_by_name.values())))
        rows = [[name, *(general(values[m]) for m in metrics)] for name, values in rows_by_name.items()]
        document.add(Table(f"{label}-{table}", f"{label}: quadsim's {table} table (SPEC §7)",
                           [ROW_HEADERS.get(table, "name"), *metrics], rows))


def convergence_section(document: Document, steps: convergence.Convergence) -> None:
    """The four cases at several steps (scripts/convergence.py): what dt = 1e-4
    resolves and what it does not."""
    document.add(Heading(2, "Step-size convergence", "convergence"))
    coarse, fine = steps.steps[0], steps.steps[1]
    document.add(Paragraph(
        f"Each case run again at dt = {', '.join(convergence.step_text(dt) for dt in steps.steps)} s "
        "(metrics only; `quadsim run S --verify-step` makes the first comparison for any "
        "scenario). Change = (value at the finer step − value at the coarser) / |coarser|. "
        "An ISE, IAE or FIT that moves by more than 1 % when the step halves is not resolved "
        f"at the coarser step."))
    moved, fits = [], []
    for case in steps.values:
        beyond = []
        for table, metric in convergence.METRICS:
            for channel in CHANNELS:
                change = steps.change(case, coarse, fine, table, channel, metric)
                if metric == "FIT":
                    fits.append(change)
                elif abs(change) > 0.01:
                    beyond.append(f"{CHANNEL_NAMES[channel]} {metric} {convergence.percent(change)}")
        moved.append(f"{case}: " + (", ".join(beyond) if beyond else "none"))
    document.add(Bullets([
        f"ISE and IAE moving by more than 1 % from dt = {convergence.step_text(coarse)} to "
        f"{convergence.step_text(fine)} s: " + "; ".join(moved) + ".",
        f"FIT moves by {span_text([100 * abs(f) for f in fits], ' %')} on every channel and case.",
    ]))
    for case in steps.values:
        header, rows = convergence.case_table(steps, case)
        document.add(Table(f"convergence-{case}", f"{case}: ISE, IAE and FIT per channel against "
                           "the step", header, rows))


def beyond_sections(document: Document, paths: list[Path], out_dir: Path) -> None:
    """A section per result beyond the paper's cases, with plot.py's figures."""
    document.add(Heading(2, "Beyond the paper", "beyond"))
    document.add(Paragraph(
        "Results outside the paper's four cases (SPEC §12–13), each with every figure its "
        "datasets allow: rotor speeds against their limits, applied against commanded inputs, "
        "measurement against truth, and the lumped disturbance beside d and d̂."))
    for path in paths:
        try:
            result = plot.load_result(path)
        except plot.ResultError as error:
            print(f"report.py: warning: skipped {path}: {error}", file=sys.stderr)
            document.add(Paragraph(f"Warning: skipped {path.name}: {error}"))
            continue
        label = f"beyond-{path.stem}"
        document.add(Heading(3, f"{result.name} ({path.name})", label))
        status = f" {result.status_detail}" if result.diverged else ""
        document.add(Paragraph(f"Result {path} ({result.status}).{status}"))
        if result.diverged:
            document.add(Paragraph(f"Warning: {path.name} diverged: {result.status_detail}"))
        for figure in plot.plot_result(result, out_dir / "beyond" / path.stem, "png"):
            document.add(Image(figure.path.relative_to(out_dir).as_posix(),
                               f"{result.name}: {figure.caption}"))
        metric_tables(document, label, result)


# --- Running and reading

def run_cases(quadsim: Path, configs: Path, results_dir: Path, overrides: list[str]) -> None:
    results_dir.mkdir(parents=True, exist_ok=True)
    for case in CASES:
        command = [str(quadsim), str(configs / f"{case}.yaml"), "-o", str(results_dir / f"{case}.h5"),
                   "--quiet"]
        for override in overrides:
            command += ["--set", override]
        try:
            completed = subprocess.run(command, capture_output=True, text=True)
        except OSError as error:
            raise ReportError(f"cannot run {quadsim}: {error}", EXIT_IO) from None
        # 3 = diverged: the result is written and the report shows it.
        if completed.returncode not in (0, 3):
            exit_code = EXIT_BAD_INPUT if completed.returncode == EXIT_BAD_INPUT else EXIT_IO
            raise ReportError(f"`{shlex.join(command)}` exited {completed.returncode}:\n"
                              f"{completed.stderr.strip()}", exit_code)
        print(f"report.py: ran {case}", file=sys.stderr)


def load_cases(results_dir: Path) -> dict[str, plot.Result]:
    results = {}
    for case in CASES:
        path = results_dir / f"{case}.h5"
        if not path.exists():
            raise ReportError(f"{path} not found; run with --run to make it", EXIT_BAD_INPUT)
        try:
            results[case] = plot.load_result(path)
        except plot.ResultError as error:  # exit 2, or 4 when corrupt
            raise ReportError(str(error), error.exit_code) from None
    return results


def build_report(results: dict[str, plot.Result], out_dir: Path,
                 steps: convergence.Convergence | None = None,
                 beyond: list[Path] = ()) -> Document:
    """Writes the figures into out_dir/<case>/ (and out_dir/beyond/<stem>/) and
    returns the report's document."""
    first = next(iter(results.values()))
    document = Document("quadsim: reproduction of Borja-Jaimes et al. (2026), cases 1–4")
    document.add(Paragraph(
        "Robust backstepping-sliding control of a quadrotor with super-twisting disturbance "
        f"compensation (Computation 2026, 14(2), 51), rerun by quadsim {first.quadsim_version} "
        f"from the results in {first.path.parent}/. Made by scripts/report.py; the paper's "
        "numbers are SPEC §11's."))
    runs_section(document, results)
    findings_section(document, results)
    paper_tables_section(document, results)
    if steps is not None:
        convergence_section(document, steps)
    for case, result in results.items():
        figures = plot.plot_result(result, out_dir / case, "png")
        case_section(document, case, result, figures, out_dir)
    if beyond:
        beyond_sections(document, list(beyond), out_dir)
    return document


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Reproduction report of the paper's four cases (HTML and Markdown).")
    parser.add_argument("--run", action="store_true",
                        help="run the four cases with quadsim first (else read existing results)")
    parser.add_argument("-o", "--output-dir", type=Path, default=Path("results/report"),
                        help="report folder (default results/report)")
    parser.add_argument("--results", type=Path, default=Path("results"),
                        help="folder of case1.h5 .. case4.h5 (default results)")
    parser.add_argument("--quadsim", type=Path, default=REPO / "build" / "quadsim",
                        help="quadsim executable for --run (default build/quadsim)")
    parser.add_argument("--configs", type=Path, default=REPO / "configs",
                        help="folder of case1.yaml .. case4.yaml for --run (default configs)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override passed to every run, e.g. simulation.duration=1.0 "
                             "(with --run or --convergence)")
    parser.add_argument("--convergence", action="store_true",
                        help="add the step-size convergence of the four cases (12 more runs)")
    parser.add_argument("--beyond", type=Path, metavar="DIR",
                        help="add a section per result (*.h5) in DIR, with its figures")
    args = parser.parse_args(argv)
    if args.overrides and not (args.run or args.convergence):
        parser.error("--set applies to --run and --convergence")

    try:
        if args.run:
            run_cases(args.quadsim, args.configs, args.results, args.overrides)
        results = load_cases(args.results)
        beyond = []
        if args.beyond:
            beyond = sorted(args.beyond.glob("*.h5"))
            if not beyond:
                raise ReportError(f"--beyond {args.beyond}: no result files (*.h5) there",
                                  EXIT_BAD_INPUT)
        steps = None
        if args.convergence:
            try:
                steps = convergence.run_convergence(
                    args.quadsim, args.configs, overrides=args.overrides,
                    log=lambda line: print(f"report.py: {line}", file=sys.stderr))
            except convergence.ConvergenceError as error:
                raise ReportError(str(error), error.exit_code) from None
        args.output_dir.mkdir(parents=True, exist_ok=True)
        document = build_report(results, args.output_dir, steps, beyond)
        (args.output_dir / "index.html").write_text(render_html(document), encoding="utf-8")
        (args.output_dir / "report.md").write_text(render_markdown(document), encoding="utf-8")
    except ReportError as error:
        print(f"report.py: error: {error}", file=sys.stderr)
        return error.exit_code
    except OSError as error:
        print(f"report.py: error: cannot write the report to {args.output_dir}: {error}",
              file=sys.stderr)
        return EXIT_IO
    print(args.output_dir / "index.html")
    print(args.output_dir / "report.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
