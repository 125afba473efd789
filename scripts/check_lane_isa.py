#!/usr/bin/python3
"""Checks that a binary's code built for AVX2 or AVX-512F is only the batch
kernels' own (docs/design.md, "Batches"): every function that uses a VEX or
EVEX instruction must be a kernel's entry (batch_kernels::run_lanes_N), take
lanes of 4 or 8 doubles (its name holds `__vector(4)` or `__vector(8)`) or be
a function-multiversioning clone (`[clone .avx2]`). A copy of a shared inline function built for AVX-512F that
the linker picked for every caller would stop the program on an AVX2 machine.

    scripts/check_lane_isa.py BINARY
"""
import re
import subprocess
import sys


def main(binary):
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary],
                             capture_output=True, text=True, check=True).stdout
    function = None
    kernels = 0
    offending = {}
    for line in listing.splitlines():
        header = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if header:
            function = header.group(1)
            continue
        fields = line.split("\t")
        if function is None or len(fields) < 2 or not fields[1].strip():
            continue
        mnemonic = fields[1].split()[0]
        if not mnemonic.startswith("v") or mnemonic in ("verr", "verw"):
            continue
        if ("__vector(4)" in function or "__vector(8)" in function
                or function.startswith("quadsim::batch_kernels::run_lanes_")):
            kernels += 1
        elif "[clone .avx2]" not in function:
            offending.setdefault(function, mnemonic)
    for function, mnemonic in sorted(offending.items()):
        print(f"{binary}: {function} uses {mnemonic} outside the batch kernels")
    if kernels == 0:
        print(f"{binary}: no batch kernel found (is simulate_batch linked?)")
        return 1
    print(f"{binary}: {kernels} AVX instructions, all in the batch kernels")
    return 1 if offending else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
