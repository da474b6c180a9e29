#!/usr/bin/env python3
"""Compares two mpca-enc binaries file by file: what a change to the
encoder does to sizes (and, roughly, to encode time) over the corpus and
the generated families, at 0.5 % and 0.1 % KG.

The families are generated at 200 frames (resolution 48, the creature at
its defaults), so that the paths that start at 128 frames (the clip's time
subspace, the map trial's sketch) run. Every file must meet its target;
one that misses is reported as such. Encodes alternate between the two
binaries, so that a drift of the machine's speed affects both alike; the
time ratio is still only a hint on a shared VM (bench/results.md: compare
times within one benchmark run).

    python3 bench/compare_encoders.py OLD/mpca-enc NEW/mpca-enc [-- extra mpca-enc flags]
    python3 bench/compare_encoders.py build/mpca-enc build/mpca-enc -- --no-rans   # flags on NEW only

Prints one row per input and target (bytes, ratio new / old, seconds) and
the geometric means. Needs mpca-gen beside NEW. Only the Python standard
library is used.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import CORPUS, ENTRIES  # noqa: E402

FAMILIES = ["creature", "rigid-pieces", "biped", "quadruped", "waves", "flag", "drape", "soft-body",
            "noisy-still", "near-still"]
TARGETS = ["0.5", "0.1"]


def encode(enc, path, target, extra, out):
    cmd = [enc, path, "-o", out, "-f", "-q", "--json", "--target-error", target] + extra
    start = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if r.returncode != 0:
        return {"error": r.stderr.strip() or "exit %d" % r.returncode, "seconds": seconds}
    result = json.loads(r.stdout)
    result["seconds"] = seconds
    return result


def main():
    args = sys.argv[1:]
    extra = []
    if "--" in args:
        extra = args[args.index("--") + 1:]
        args = args[:args.index("--")]
    if len(args) != 2:
        raise SystemExit(__doc__)
    old, new = args
    gen = os.path.join(os.path.dirname(new), "mpca-gen")
    work = tempfile.mkdtemp(prefix="mpca-compare-")
    inputs = []
    if os.path.isdir(CORPUS):
        inputs += [(e, os.path.join(CORPUS, e, e + ".pc2")) for e in ENTRIES]
    else:
        print("../shared/corpus is absent: generated families only", file=sys.stderr)
    for f in FAMILIES:
        path = os.path.join(work, f + ".pc2")
        cmd = [gen, "--kind", f, "--frames", "200", "-o", path, "-f"]
        if f != "creature":
            cmd += ["--resolution", "48"]
        subprocess.run(cmd, check=True)
        inputs.append(("gen:" + f, path))
    out = os.path.join(work, "out.mpca")
    print("| input | target | old bytes | new bytes | new / old | old s | new s |")
    print("|---|---|---:|---:|---:|---:|---:|")
    size_logs, time_logs, misses = [], [], 0
    for name, path in inputs:
        for t in TARGETS:
            a = encode(old, path, t, [], out)
            b = encode(new, path, t, extra, out)
            cells = []
            for r in (a, b):
                if "error" in r:
                    cells.append("error")
                    misses += 1
                elif not r["target_met"]:
                    cells.append("%d (miss)" % r["bytes"])
                    misses += 1
                else:
                    cells.append("%d" % r["bytes"])
            ratio = "—"
            if "bytes" in a and "bytes" in b:
                ratio = "%.4f" % (b["bytes"] / a["bytes"])
                size_logs.append(math.log(b["bytes"] / a["bytes"]))
                time_logs.append(math.log(b["seconds"] / a["seconds"]))
            print("| %s | %s %% | %s | %s | %s | %.2f | %.2f |" % (name, t, cells[0], cells[1], ratio, a["seconds"],
                                                                   b["seconds"]), flush=True)
    if size_logs:
        print("\ngeometric mean, new / old: bytes %.4f, seconds %.3f (%d files; %d errors or misses)" % (
            math.exp(sum(size_logs) / len(size_logs)), math.exp(sum(time_logs) / len(time_logs)), len(size_logs),
            misses))


if __name__ == "__main__":
    main()
