#!/usr/bin/env python3
"""Segmentation table: for every corpus entry, mpca-seg's parts, up axis,
ARI/NMI where ground truth exists (walker's bones), and the border length
(cut edge length over the root of the area) before and after Eq. 6
boundary smoothing; and the codec's bytes and encode time at 0.5 % KG
with --no-smooth-boundaries and at the default (which tries smoothing),
same run, same machine, so the codec's default is decided by measurement. Written between the `seg`
markers of bench/results.md.

    python3 bench/seg_table.py build             # needs build/mpca-seg, build/mpca-enc
    python3 bench/seg_table.py build --no-write  # print only
Only the Python standard library is used.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import CORPUS, ENTRIES, ROOT, replace_section  # noqa: E402


def seg(build, entry, work):
    path = os.path.join(CORPUS, entry, entry + ".pc2")
    cmd = [os.path.join(build, "mpca-seg"), path, "-o", os.path.join(work, entry), "--json", "--size", "64"]
    labels = os.path.join(CORPUS, entry, entry + ".labels")
    if os.path.exists(labels):
        cmd += ["--labels", labels]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{entry}: {out.stderr.strip()}")
    return json.loads(out.stdout)


def encode(build, entry, work, extra):
    path = os.path.join(CORPUS, entry, entry + ".pc2")
    cmd = [os.path.join(build, "mpca-enc"), path, "-o", os.path.join(work, entry + ".mpca"), "-f", "-q", "--json",
           "--target-error", "0.5"] + extra
    start = time.monotonic()
    out = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if out.returncode != 0:
        raise SystemExit(f"{entry}: {out.stderr.strip()}")
    r = json.loads(out.stdout)
    r["seconds"] = seconds
    return r


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    write = "--no-write" not in sys.argv
    if not os.path.isdir(CORPUS):
        print("../shared/corpus is absent: nothing to measure", file=sys.stderr)
        return 0
    work = tempfile.mkdtemp(prefix="mpca-seg-table-")
    rows = ["| entry | up | parts | ARI | NMI | border grown | border smoothed | smoothed / grown "
            "| codec bytes, --no-smooth-boundaries | default (smoothing tried) | bytes ratio | time ratio |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for entry in ENTRIES:
        s = seg(build, entry, work)
        plain = encode(build, entry, work, ["--no-smooth-boundaries"])
        smooth = encode(build, entry, work, [])
        grown, smoothed = s["border_length_grown"], s["border_length"]
        ari = f"{s['ari']:.3f}" if "ari" in s else "—"
        nmi = f"{s['nmi']:.3f}" if "nmi" in s else "—"
        ratio = f"{smoothed / grown:.2f}" if grown > 0 else "—"
        rows.append(f"| {entry} | +{s['up']} | {s['parts']} | {ari} | {nmi} | {grown:.2f} | {smoothed:.2f} | {ratio} "
                    f"| {plain['bytes']} | {smooth['bytes']} | {smooth['bytes'] / plain['bytes']:.3f} "
                    f"| {smooth['seconds'] / plain['seconds']:.2f} |")
    table = "\n".join(rows) + "\n"
    print(table)
    if write:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "seg", table, "bench/seg_table.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
