#!/usr/bin/python3
"""Adds one `quadsim --format csv` run to a sweep's aggregate table, for sweeps
written as a plain shell loop:

    for k1 in 0.5 1 2; do
      for alpha in 4 8 16; do
        build/quadsim configs/case3.yaml --set controller.k1=$k1 --set observer.alpha=$alpha \\
          --no-trajectory -o /tmp/sweep/run.h5 --format csv > /tmp/sweep/run.csv
        scripts/collect_runs.py /tmp/sweep/summary.csv /tmp/sweep/run.csv --exit-code $? \\
          --set controller.k1=$k1 --set observer.alpha=$alpha
      done
    done
    scripts/plot_sweep.py /tmp/sweep/summary.csv --x controller.k1 --y observer.alpha \\
      --metric tracking.phi.ISE

The table has the columns of `quadsim sweep`'s summary.csv: `run` (0, 1, ... in
the order added), `hash` (the first 12 hex digits of the SHA-1 of the run's
sorted KEY=VALUE overrides; quadsim sweep hashes the resolved scenario instead),
`status` (completed, diverged, or failed from the exit code), each parameter under
its dotted key, then each metric as <table>.<name>.<metric> from the long CSV
form table,name,metric,value. Values are copied as quadsim printed them. The
table is rewritten whole (through a temporary file), so a run that adds a column
keeps the table rectangular; run the loop sequentially.
"""

import argparse
import csv
import hashlib
import os
import sys
from pathlib import Path

STATUS_BY_EXIT_CODE = {0: "completed", 3: "diverged"}  # quadsim's exit codes (SPEC §8)
FIXED_COLUMNS = ["run", "hash", "status"]
METRIC_FIELDS = {  # SPEC §9's /metrics fields
    "tracking": ("ISE", "IAE", "ITAE", "RMSE", "max_abs", "final_abs"),
    "disturbance": ("FIT", "RMSE"),
    "control": ("total_variation", "energy", "max_abs"),
}


def is_metric(column: str) -> bool:
    """<table>.<name>.<metric> with SPEC §9's field names; anything else, such as
    disturbance.phi.offset, is a parameter."""
    parts = column.split(".")
    return len(parts) == 3 and parts[2] in METRIC_FIELDS.get(parts[0], ())


def read_metrics(path: Path) -> dict[str, str]:
    """The long form as {"tracking.phi.ISE": "0.0012...", ...}; a failed run
    printed nothing, which gives no metrics."""
    if not path.exists() or path.stat().st_size == 0:
        return {}
    with path.open(newline="") as file:
        reader = csv.DictReader(file)
        if reader.fieldnames != ["table", "name", "metric", "value"]:
            raise ValueError(f"{path}: not quadsim's metric CSV (header table,name,metric,value)")
        return {f"{row['table']}.{row['name']}.{row['metric']}": row["value"] for row in reader}


def parse_overrides(assignments: list[str]) -> dict[str, str]:
    overrides = {}
    for assignment in assignments:
        key, separator, value = assignment.partition("=")
        if not separator or not key:
            raise ValueError(f"--set {assignment}: expected KEY=VALUE")
        overrides[key] = value
    return overrides


def append_run(summary: Path, overrides: dict[str, str], metrics: dict[str, str], status: str) -> None:
    """Adds the row as run number len(rows) and rewrites the table."""
    rows, parameters, metric_columns = [], [], []
    if summary.exists():
        with summary.open(newline="") as file:
            reader = csv.DictReader(file)
            rows = list(reader)
            for column in reader.fieldnames or []:
                if column in FIXED_COLUMNS:
                    continue
                (metric_columns if is_metric(column) else parameters).append(column)
    run = len(rows)
    digest = hashlib.sha1("\n".join(f"{k}={v}" for k, v in sorted(overrides.items())).encode())
    rows.append({"run": str(run), "hash": digest.hexdigest()[:12], "status": status,
                 **overrides, **metrics})
    parameters += [key for key in overrides if key not in parameters]
    metric_columns += [key for key in metrics if key not in metric_columns]

    temporary = summary.with_name(f".{summary.name}.tmp-{os.getpid()}")
    with temporary.open("w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=FIXED_COLUMNS + parameters + metric_columns,
                                restval="")
        writer.writeheader()
        writer.writerows(rows)
    temporary.replace(summary)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("summary", type=Path, help="aggregate table to create or extend")
    parser.add_argument("metrics", type=Path, help="the run's `quadsim --format csv` output")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a swept parameter of this run, as given to quadsim (repeatable)")
    parser.add_argument("--exit-code", type=int, default=0,
                        help="quadsim's exit code: 0 completed, 3 diverged, else failed")
    args = parser.parse_args(argv)
    try:
        overrides = parse_overrides(args.overrides)
        metrics = read_metrics(args.metrics)
        status = STATUS_BY_EXIT_CODE.get(args.exit_code, "failed")
        append_run(args.summary, overrides, metrics, status)
    except ValueError as error:
        print(f"collect_runs.py: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"collect_runs.py: error: {error}", file=sys.stderr)
        return 4
    return 0


if __name__ == "__main__":
    sys.exit(main())
