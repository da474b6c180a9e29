#!/usr/bin/env python3
"""Writes the README's results table from an mpca-rd table (bench/rd.csv).

bpvf at 0.5 % KG for each entry and method, interpolated in log KG between
the two nearest measured points exactly as mpca-rd's summary.md does, and in
brackets the ratio to `pca` (the best single-pass file). Rows that missed
their target are left out. The table goes between the `rd-table` markers of
README.md.

    python3 bench/rd_table.py bench/rd.csv            # rewrite README.md
    python3 bench/rd_table.py bench/rd.csv --no-write # print only
Only the Python standard library is used.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import ROOT, replace_section  # noqa: E402

METHODS = ["pca", "pca-affine", "motion3", "iframe-pframe", "draco-per-frame", "float32-zstd"]
ORDER = ["chickenCrossing", "CesiumMan", "walker", "Fox", "horse-gallop", "pcow", "flag", "AnimatedMorphSphere",
         "MorphStressTest", "RiggedSimple", "AnimatedMorphCube"]
KG = 0.5


def bpvf_at(rows, entry, method, kg):
    points = sorted((math.log(float(r["kg_percent"])), float(r["bpvf"])) for r in rows
                    if r["input"] == entry and r["method"] == method and float(r["kg_percent"]) > 0
                    and r["target_met"] != "0")
    x = math.log(kg)
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x0 <= x <= x1:
            t = (x - x0) / max(1e-12, x1 - x0)
            return y0 + t * (y1 - y0)
    for r in rows:  # a lossless method is at every error
        if r["input"] == entry and r["method"] == method and float(r["kg_percent"]) == 0:
            return float(r["bpvf"])
    return None


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "bench", "rd.csv")
    rows = list(csv.DictReader(open(path, encoding="utf-8")))
    versions = sorted({r["encoder"] for r in rows})
    entries = [e for e in ORDER if any(r["input"] == e for r in rows)]
    lines = ["| entry | " + " | ".join(METHODS) + " |", "|---" * (len(METHODS) + 1) + "|"]
    for e in entries:
        base = bpvf_at(rows, e, "pca", KG)
        cells = []
        for m in METHODS:
            b = bpvf_at(rows, e, m, KG)
            if b is None:
                cells.append("—")
            elif m == "pca" or not base:
                cells.append("%.3f" % b)
            else:
                cells.append("%.3f (%.2f)" % (b, b / base))
        lines.append("| %s | %s |" % (e, " | ".join(cells)))
    table = "\n".join(lines) + "\n\n" + "(%s, from `%s`.)\n" % (", ".join(versions), os.path.relpath(path, ROOT))
    print(table)
    if "--no-write" in sys.argv:
        return
    replace_section(os.path.join(ROOT, "README.md"), "rd-table", table, "bench/rd_table.py")

if __name__ == "__main__":
    main()
