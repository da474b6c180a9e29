#!/usr/bin/env python3
"""Compares two mpca-enc binaries file by file: what a change to the
encoder does to sizes (and, roughly, to encode time) over the corpus and
the generated families, at 0.5 % and 0.1 % KG.

The families are generated at 200 frames (resolution 48, the creature at
its defaults), so that the paths that start at 128 frames (the clip's time
subspace, the map trial's sketch) run. Every file must meet its target: a
miss or an error is reported (with mpca-enc's message on stderr), kept out
of the means, and makes the exit status 1. The two binaries take turns
going first, row by row, so that a drift of the machine's speed affects
both alike; the time ratio is still only a hint on a shared VM
(bench/results.md: compare times within one benchmark run).

    python3 bench/compare_encoders.py OLD/mpca-enc NEW/mpca-enc [--both FLAGS...] [--new FLAGS...]

    --both FLAGS...  mpca-enc flags for both binaries (e.g. --threads 1)
    --new FLAGS...   flags for NEW only (e.g. --no-rans, to measure a tool)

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
from bench_common import survey_inputs  # noqa: E402

FAMILIES = ["creature", "rigid-pieces", "biped", "quadruped", "waves", "flag", "drape", "soft-body",
            "noisy-still", "near-still", "seamed-biped"]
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


def ok(r):
    return "error" not in r and r["target_met"]


def cell(r):
    if "error" not in r:
        return "%d" % r["bytes"] + ("" if r["target_met"] else " (miss)")
    return "miss" if "target" in r["error"] else "error"


def parse(args):
    """OLD NEW [--both FLAGS...] [--new FLAGS...] -> (old, new, both, new_only)"""
    binaries, flags, current = [], {"--both": [], "--new": []}, None
    for arg in args:
        if arg in flags:
            current = arg
        elif current:
            flags[current].append(arg)
        else:
            binaries.append(arg)
    if len(binaries) != 2:
        raise SystemExit(__doc__)
    return binaries[0], binaries[1], flags["--both"], flags["--new"]


def main():
    old, new, both, new_only = parse(sys.argv[1:])
    gen = os.path.join(os.path.dirname(new), "mpca-gen")
    with tempfile.TemporaryDirectory(prefix="mpca-compare-") as work:
        inputs = survey_inputs(gen, work, FAMILIES, frames=200, resolution=48)
        out = os.path.join(work, "out.mpca")
        print("| input | target | old bytes | new bytes | new / old | old s | new s |")
        print("|---|---|---:|---:|---:|---:|---:|")
        size_logs, time_logs, failed, row = [], [], 0, 0
        for name, path in inputs:
            for t in TARGETS:
                runs = [(old, both), (new, both + new_only)]
                order = [0, 1] if row % 2 == 0 else [1, 0]  # who goes first alternates
                row += 1
                res = [None, None]
                for i in order:
                    res[i] = encode(runs[i][0], path, t, runs[i][1], out)
                a, b = res
                for label, r in (("old", a), ("new", b)):
                    if "error" in r:
                        print("%s %s %%, %s: %s" % (name, t, label, r["error"]), file=sys.stderr)
                ratio = "—"
                if ok(a) and ok(b):
                    ratio = "%.4f" % (b["bytes"] / a["bytes"])
                    size_logs.append(math.log(b["bytes"] / a["bytes"]))
                    time_logs.append(math.log(b["seconds"] / a["seconds"]))
                else:
                    failed += 1
                print("| %s | %s %% | %s | %s | %s | %.2f | %.2f |" % (name, t, cell(a), cell(b), ratio,
                                                                       a["seconds"], b["seconds"]), flush=True)
    means = "no file met its target in both" if not size_logs else "bytes %.4f, seconds %.3f" % (
        math.exp(sum(size_logs) / len(size_logs)), math.exp(sum(time_logs) / len(time_logs)))
    print("\ngeometric mean, new / old, over the %d rows where both met the target: %s; %d rows with a miss or "
          "an error" % (len(size_logs), means, failed))
    if failed:
        sys.exit(1)


if __name__ == "__main__":
    main()
