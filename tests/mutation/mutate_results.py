#!/usr/bin/python3
"""Mutation test of quadsim's result reader (docs/reliability.md, "Corrupt results").

    tests/mutation/mutate_results.py QUADSIM [--mutants N] [--seed S] [-j JOBS]
                                     [--keep-failures DIR] [--result FILE]

Writes a real result (configs/case3.yaml shortened to 1 s, so the file is small
but holds every dataset), or takes --result FILE, then makes N mutants of it
from a fixed seed and runs `QUADSIM metrics --format csv` on each, 10 s at most.
The mutants, in turn:

    flip_any         1 to 3 bit flips at uniform offsets over the whole file
    flip_metadata    1 to 3 bit flips outside the /trajectory chunks (headers,
                     group and chunk indexes, attributes, heaps)
    flip_metrics     a bit flip inside the bytes of a /metrics table
    flip_attribute   a bit flip inside the text of a root string attribute
    bytes_20k        20 random bytes in the first 20 kB changed
    truncate         the file cut at a random length
    zero_page        a 4096-byte page zeroed
    foreign          a file written by h5py (another HDF5 program), some of them
                     dressed up with quadsim's root attributes

Each outcome is one of
    identical        exit 0, stdout and stderr byte-identical to the original's
    refused          exit 4 with a message on stderr
or a failure:
    signal, hang, exit_<n>, different (exit 0 with other output), refused_silently
Prints the count per kind and outcome, and exits 1 when any mutant failed.
"""

import argparse
import collections
import concurrent.futures
import os
import resource
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

SOURCE = Path(__file__).resolve().parents[2]
TIMEOUT_S = 10.0
MEMORY_LIMIT = 2 << 30  # a corrupt size field must not take the shared machine's memory
OUTCOMES_OK = ("identical", "refused")
KINDS = ("flip_any", "flip_metadata", "flip_metrics", "flip_attribute", "bytes_20k",
         "truncate", "zero_page", "foreign")
# Share of the mutants per kind (the rest of the division goes to flip_metadata).
WEIGHTS = {"flip_any": 0.22, "flip_metadata": 0.24, "flip_metrics": 0.14, "flip_attribute": 0.12,
           "bytes_20k": 0.10, "truncate": 0.08, "zero_page": 0.06, "foreign": 0.04}
ROOT_STRING_ATTRIBUTES = ("format", "quadsim_version", "scenario_name", "scenario_yaml",
                          "status", "status_detail", "integrator")


# Under scripts/sanitize.sh (ASAN_OPTIONS set) ASan reserves terabytes of address
# space, so it limits memory itself; leaks inside uninstrumented HDF5 on the
# error paths of corrupt input are not what this test is about.
SANITIZED = "ASAN_OPTIONS" in os.environ
CHILD_ENV = dict(os.environ, ASAN_OPTIONS=os.environ.get("ASAN_OPTIONS", "") +
                 f":detect_leaks=0:allocator_may_return_null=1:hard_rss_limit_mb={MEMORY_LIMIT >> 20}"
                 ) if SANITIZED else None


def limit_memory():
    if not SANITIZED:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_metrics(quadsim: str, path: Path):
    """(returncode or "hang", stdout, stderr) of `quadsim metrics --format csv`."""
    try:
        completed = subprocess.run([quadsim, "metrics", "--format", "csv", str(path)],
                                   capture_output=True, timeout=TIMEOUT_S, preexec_fn=limit_memory,
                                   env=CHILD_ENV)
    except subprocess.TimeoutExpired:
        return "hang", b"", b""
    return completed.returncode, completed.stdout, completed.stderr


def classify(result, original) -> str:
    code, stdout, stderr = result
    if code == "hang":
        return "hang"
    if code < 0:
        return f"signal_{-code}"
    if code == 0:
        return "identical" if (stdout, stderr) == original[1:] else "different"
    if code == 4:
        return "refused" if stderr.strip() else "refused_silently"
    return f"exit_{code}"


# ---------------------------------------------------------------------------
# Where things are in the original file

def chunk_ranges(path: Path) -> list[tuple[int, int]]:
    """(offset, size) of every raw /trajectory chunk."""
    ranges = []
    with h5py.File(path, "r") as file:
        for dataset in file.get("trajectory", {}).values():
            if dataset.chunks is None:
                continue
            for i in range(dataset.id.get_num_chunks()):
                info = dataset.id.get_chunk_info(i)
                ranges.append((info.byte_offset, info.size))
    return ranges


def metrics_ranges(path: Path, data: bytes) -> list[tuple[int, int]]:
    """Where the bytes of each /metrics table are (found by their content, so
    that contiguous and compact layouts alike are found)."""
    ranges = []
    with h5py.File(path, "r") as file:
        for dataset in file["metrics"].values():
            packed = dataset[()].tobytes()
            offset = data.find(packed)
            if offset >= 0:
                ranges.append((offset, len(packed)))
    return ranges


def attribute_ranges(path: Path, data: bytes) -> list[tuple[int, int]]:
    """Where the text of each root string attribute is."""
    ranges = []
    with h5py.File(path, "r") as file:
        for name in ROOT_STRING_ATTRIBUTES:
            value = file.attrs[name]
            text = value if isinstance(value, bytes) else str(value).encode()
            offset = data.find(text) if text else -1
            if offset >= 0:
                ranges.append((offset, len(text)))
    return ranges


class Layout:
    def __init__(self, path: Path):
        self.data = path.read_bytes()
        raw = np.zeros(len(self.data), dtype=bool)
        for offset, size in chunk_ranges(path):
            raw[offset:offset + size] = True
        self.metadata = np.flatnonzero(~raw)
        self.metrics = metrics_ranges(path, self.data)
        self.attributes = attribute_ranges(path, self.data)
        if len(self.metrics) != 3 or len(self.attributes) < 5:
            raise SystemExit(f"mutate_results.py: found {len(self.metrics)} metric tables and "
                             f"{len(self.attributes)} attributes in {path}; expected 3 and >= 5")


# ---------------------------------------------------------------------------
# Mutants

def flip_bits(data: bytearray, offsets, rng) -> None:
    for offset in offsets:
        data[int(offset)] ^= 1 << int(rng.integers(8))


def offset_in(ranges, rng) -> int:
    offset, size = ranges[int(rng.integers(len(ranges)))]
    return offset + int(rng.integers(size))


def write_foreign(path: Path, rng, variant: int) -> None:
    """A file of another HDF5 program: h5py, with its own layout; variants 1 and 2
    carry quadsim's root attributes (2 also a /metrics group of other tables)."""
    with h5py.File(path, "w") as file:
        file["trajectory/time"] = np.arange(float(rng.integers(1, 100)))
        file["data"] = rng.normal(size=(int(rng.integers(1, 50)), 3))
        file.attrs["title"] = "not a quadsim result"
        if variant >= 1:
            file.attrs["format"] = "quadsim-result"
            file.attrs["format_version"] = np.int32(1)
        if variant >= 2:
            for name in ("quadsim_version", "scenario_name", "scenario_yaml", "status",
                         "status_detail", "integrator"):
                file.attrs[name] = "completed" if name == "status" else "x"
            for name in ("dt", "duration"):
                file.attrs[name] = 1.0
            file.attrs["steps"] = np.int64(1)
            file["metrics/tracking"] = rng.normal(size=6)
            file["metrics/disturbance"] = np.zeros((6, 2))


def make_mutant(kind: str, layout: Layout, rng, path: Path) -> None:
    data = bytearray(layout.data)
    if kind == "flip_any":
        flip_bits(data, rng.integers(len(data), size=int(rng.integers(1, 4))), rng)
    elif kind == "flip_metadata":
        flip_bits(data, rng.choice(layout.metadata, size=int(rng.integers(1, 4))), rng)
    elif kind == "flip_metrics":
        flip_bits(data, [offset_in(layout.metrics, rng)], rng)
    elif kind == "flip_attribute":
        flip_bits(data, [offset_in(layout.attributes, rng)], rng)
    elif kind == "bytes_20k":
        for offset in rng.integers(min(len(data), 20_000), size=20):
            data[int(offset)] = int(rng.integers(256))
    elif kind == "truncate":
        data = data[:int(rng.integers(len(data)))]
    elif kind == "zero_page":
        page = int(rng.integers((len(data) + 4095) // 4096))
        data[page * 4096:(page + 1) * 4096] = bytes(len(data[page * 4096:(page + 1) * 4096]))
    elif kind == "foreign":
        write_foreign(path, rng, int(rng.integers(3)))
        return
    path.write_bytes(bytes(data))


def plan(count: int) -> list[str]:
    kinds = []
    for kind in KINDS:
        kinds += [kind] * int(WEIGHTS[kind] * count)
    kinds += ["flip_metadata"] * (count - len(kinds))
    return kinds


def original_result(quadsim: str, folder: Path) -> Path:
    path = folder / "original.h5"
    subprocess.run([quadsim, str(SOURCE / "configs" / "case3.yaml"), "--set",
                    "simulation.duration=1.0", "--every", "10", "-o", str(path), "--quiet"],
                   check=True)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("quadsim", help="the quadsim executable")
    parser.add_argument("--mutants", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=10)
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("--result", type=Path, help="mutate this result instead of a fresh one")
    parser.add_argument("--keep-failures", type=Path, help="copy failing mutants here")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="quadsim-mutants-") as work:
        folder = Path(work)
        source = args.result or original_result(args.quadsim, folder)
        layout = Layout(source)
        original = run_metrics(args.quadsim, source)
        if original[0] != 0:
            raise SystemExit(f"mutate_results.py: the original {source} gives exit {original[0]}")
        rng = np.random.default_rng(args.seed)
        kinds = plan(args.mutants)
        paths = []
        for i, kind in enumerate(kinds):
            path = folder / f"mutant-{i:05}-{kind}.h5"
            make_mutant(kind, layout, rng, path)
            paths.append(path)

        def outcome(path: Path) -> str:
            result = classify(run_metrics(args.quadsim, path), original)
            if result in OUTCOMES_OK:
                path.unlink()
            return result

        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            outcomes = list(pool.map(outcome, paths))

        counts = collections.Counter(zip(kinds, outcomes))
        totals = collections.Counter(outcomes)
        print(f"mutation test: {len(kinds)} mutants of {source.name} ({len(layout.data)} bytes), "
              f"seed {args.seed}, {args.quadsim}")
        names = sorted(totals, key=lambda name: (name not in OUTCOMES_OK, name))
        print(f"{'kind':<16}" + "".join(f"{name:>12}" for name in names))
        for kind in KINDS:
            print(f"{kind:<16}" + "".join(f"{counts[(kind, name)]:>12}" for name in names))
        print(f"{'total':<16}" + "".join(f"{totals[name]:>12}" for name in names))
        failures = [(path, result) for path, result in zip(paths, outcomes)
                    if result not in OUTCOMES_OK]
        if args.keep_failures and failures:
            args.keep_failures.mkdir(parents=True, exist_ok=True)
            for path, _ in failures:
                shutil.move(path, args.keep_failures / path.name)
        for path, result in failures[:20]:
            print(f"FAILED {result}: {path.name}", file=sys.stderr)
        print(f"mutation test: {len(failures)} failures")
        return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
