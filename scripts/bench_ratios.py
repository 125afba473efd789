#!/usr/bin/python3
"""The feature rows' ratio targets (spectra, sensor noise, attitude mode with
rotors) against case 3, timed in round robin.

scripts/bench.sh times each row's runs back to back, so a machine whose speed
drifts over seconds (a shared virtual machine) moves one row against another.
Here every round runs case 3 and then each feature row once, whole processes
as bench.sh starts them; a row's ratio is the median over the rounds of its
time divided by the same round's case 3. Prints a Markdown table and writes it
to results/bench_ratios.md.

    scripts/bench_ratios.py                 30 rounds, build/quadsim
    ROUNDS=15 QUADSIM=other/quadsim scripts/bench_ratios.py
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASE = ("case 3 (sign), --no-trajectory", "configs/case3.yaml --no-trajectory", None)
# label, arguments, target (at most this many times case 3)
ROWS = [
    ("case 3 + 6 x 256-component flat spectra",
     "configs/beyond/spectrum_bench.yaml --no-trajectory", 2.0),
    ("case 3 with sensor noise on all six channels",
     "configs/case3.yaml --no-trajectory --set sensors.noise=0.001", 1.6),
    ("case 3's closed loop in attitude mode with rotors (sign switching, case 3's gains)",
     "configs/beyond/helix_attitude.yaml --no-trajectory --set actuators.model=rotors"
     " --set controller.switching=sign --set controller.lambda=1 --set controller.k2=1", 1.5),
    ("helix_attitude.yaml with rotors (tanh switching, attitude gains 10)",
     "configs/beyond/helix_attitude.yaml --no-trajectory --set actuators.model=rotors", 1.5),
]


def timed(command):
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    return time.perf_counter() - start


def main():
    quadsim = os.environ.get("QUADSIM", "build/quadsim")
    rounds = int(os.environ.get("ROUNDS", "30"))
    if not (ROOT / quadsim).is_file():
        sys.exit(f"bench_ratios: {quadsim} not found; run scripts/setup.sh")
    load_before = Path("/proc/loadavg").read_text().split()[:3]
    runs = [BASE] + ROWS
    with tempfile.TemporaryDirectory() as out_dir:
        commands = [[quadsim, *args.split(), "-q", "-o", f"{out_dir}/row{i}.h5"]
                    for i, (_, args, _) in enumerate(runs)]
        seconds = [[] for _ in runs]
        for round_index in range(rounds + 1):  # round 0 warms the page cache, untimed
            for i, command in enumerate(commands):
                elapsed = timed(command)
                if round_index:
                    seconds[i].append(elapsed)
    base = seconds[0]
    table = ["| run | median [ms] | min [ms] | median of ratios to case 3 | target | met |",
             "|---|---|---|---|---|---|"]
    for (label, _, target), times in zip(runs, seconds):
        ratio = statistics.median(t / b for t, b in zip(times, base))
        shown = "1" if target is None else f"{ratio:.2f}"
        verdict = "" if target is None else ("yes" if ratio <= target else "no")
        limit = "" if target is None else f"≤ {target:g}"
        table.append(f"| {label} | {statistics.median(times) * 1e3:.1f} | "
                     f"{min(times) * 1e3:.1f} | {shown} | {limit} | {verdict} |")
    machine = (f"{os.cpu_count()} cores, load average {' '.join(load_before)} before")
    report = (f"Measured {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC on {machine}: "
              f"{rounds} rounds, each case 3 and then every row once "
              f"(`scripts/bench_ratios.py`).\n\n" + "\n".join(table))
    (ROOT / "results").mkdir(exist_ok=True)
    (ROOT / "results" / "bench_ratios.md").write_text(report + "\n")
    print(report)


if __name__ == "__main__":
    main()
