#!/usr/bin/env python3
"""Time-window length by measured rate (issue 12), written between the
`windows` markers of bench/results.md.

Long generated clips (the corpus has none over 400 frames) are encoded at
0.5 % KG whole (`--window 0`) and in windows of 128 to 1024 frames; the
table gives bpvf and encode seconds of each, from `mpca-enc --json` in this
one run, and the geometric mean of each length's size over the whole-clip
size. The encoder's default (codec/enc/enc_windows.cpp) is the length this
table favours among those that bound memory.

    python3 bench/windows.py build [FRAMES=3000] [--no-write]
Only the Python standard library is used.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import ROOT, replace_section  # noqa: E402

KINDS = ["biped", "quadruped", "waves", "flag", "soft-body"]
WINDOWS = [0, 128, 256, 512, 1024]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    build = args[0] if args else "build"
    frames = args[1] if len(args) > 1 else "3000"
    work = tempfile.mkdtemp(prefix="mpca-windows-")
    rows = ["| clip (%s frames) | %s |" % (frames, " | ".join("whole" if w == 0 else "%d" % w for w in WINDOWS)),
            "|---|" + "---:|" * len(WINDOWS)]
    ratios = {w: [] for w in WINDOWS}
    for kind in KINDS:
        pc2 = os.path.join(work, kind + ".pc2")
        subprocess.run([os.path.join(build, "mpca-gen"), "--kind", kind, "--frames", frames, "-o", pc2],
                       check=True, capture_output=True)
        cells, whole = [], None
        for w in WINDOWS:
            r = subprocess.run([os.path.join(build, "mpca-enc"), pc2, "-o", os.path.join(work, "o.mpca"), "-f",
                                "-q", "--json", "--window", str(w)], capture_output=True, text=True)
            if r.returncode != 0:
                cells.append("failed")
                continue
            j = json.loads(r.stdout)
            if w == 0:
                whole = j["bytes"]
            ratios[w].append(j["bytes"] / whole)
            cells.append("%.3f bpvf, %.0f s" % (j["bpvf"], j["seconds"]))
        rows.append("| %s | %s |" % (kind, " | ".join(cells)))
        print(rows[-1], flush=True)
    rows.append("| size / whole, geometric mean | %s |" % " | ".join(
        "%.2f" % math.exp(sum(map(math.log, ratios[w])) / len(ratios[w])) if ratios[w] else "—" for w in WINDOWS))
    table = "\n".join(rows)
    print(table)
    if "--no-write" not in sys.argv:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "windows", table, "bench/windows.py")


if __name__ == "__main__":
    main()
