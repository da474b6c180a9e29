#!/usr/bin/env python3
"""Ablation of the coding tools (issue 14), written between the
`coding-tools` markers of bench/results.md.

For every corpus entry at 0.5 % and 0.1 % KG, in one run: the default
file's bytes per chunk type (read from the file itself), and the file
size with each coding tool switched off, so each tool's gain is measured
rather than assumed. Tools: mesh prediction of means and bases
(`--no-mesh-prediction`, version 4.0 files), rANS residual coding
(`--no-rans`, version 5.0 files), map references in PALN
(`--no-map-references`, version 6.0 files), table references, a rANS
array coding with the tables an earlier array of its chunk left
(`--no-table-references`, version 7.0 files), twins, split copies of a
vertex predicted from their twin and the rest over the welded mesh
(`--no-twins`, version 8.0 files), and all off (the 1.0 and 2.0 files of
v0.3.0).

    python3 bench/coding_tools.py build            # needs build/mpca-enc
    python3 bench/coding_tools.py build --no-write # print only

Only the Python standard library is used.
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import CORPUS, ENTRIES, ROOT, replace_section  # noqa: E402

TARGETS = ["0.5", "0.1"]
TOOLS = [("mesh prediction", ["--no-mesh-prediction"]), ("rANS", ["--no-rans"]),
         ("map references", ["--no-map-references"]), ("table references", ["--no-table-references"]),
         ("twins", ["--no-twins"]),
         ("all", ["--no-mesh-prediction", "--no-rans", "--no-map-references", "--no-table-references", "--no-twins"])]
CHUNKS = ["TOPO", "ALGN", "PART", "MEAN", "BASE", "COEF", "PALN"]


def encode(enc, path, target, extra, out):
    cmd = [enc, path, "-o", out, "-f", "-q", "--json", "--target-error", target] + extra
    report = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    if not report.get("target_met", True):
        raise SystemExit(f"{path} at {target} %: target missed")
    return report


def chunk_bytes(path):
    """Framed bytes per chunk type of an mpca file (9-byte header, payload, CRC)."""
    data = open(path, "rb").read()
    at, sizes = 12, {}
    while at + 9 <= len(data):
        kind = data[at:at + 4].decode("latin-1")
        length = struct.unpack_from("<I", data, at + 4)[0]
        sizes[kind] = sizes.get(kind, 0) + 9 + length + 4
        at += 9 + length + 4
    return sizes, struct.unpack_from("<H", data, 8)[0]


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    enc = os.path.join(build, "mpca-enc")
    work = tempfile.mkdtemp(prefix="mpca-coding-tools-")
    header = ("| entry | target | bytes | bpvf | version | " + " | ".join(CHUNKS) + " | " +
              " | ".join(f"without {name}" for name, _ in TOOLS) + " |")
    rows = [header, "|" + "---|" * (5 + len(CHUNKS) + len(TOOLS))]
    ratios = {name: [] for name, _ in TOOLS}
    try:
        for entry in ENTRIES:
            path = os.path.join(CORPUS, entry, entry + ".pc2")
            if not os.path.exists(path):
                continue
            for target in TARGETS:
                out = os.path.join(work, "default.mpca")
                report = encode(enc, path, target, [], out)
                sizes, major = chunk_bytes(out)
                total = os.path.getsize(out)
                cells = [entry, target + " %", str(total), "%.3f" % report["bpvf"], "%d.0" % major]
                cells += [str(sizes.get(c, 0)) if c in sizes else "—" for c in CHUNKS]
                for name, flags in TOOLS:
                    off = os.path.join(work, "off.mpca")
                    encode(enc, path, target, flags, off)
                    off_total = os.path.getsize(off)
                    ratios[name].append(total / off_total)
                    cells.append("%d (%.3f)" % (off_total, total / off_total))
                rows.append("| " + " | ".join(cells) + " |")
                print(rows[-1], flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    lines = rows + [""]
    for name, values in ratios.items():
        if values:
            product = 1.0
            for v in values:
                product *= v
            lines.append("With %s: geometric mean %.3f of the size without it, %.3f to %.3f over %d files." % (
                name, product ** (1 / len(values)), min(values), max(values), len(values)))
    table = "\n".join(lines)
    print(table)
    if "--no-write" not in sys.argv:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "coding-tools", table, "bench/coding_tools.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
