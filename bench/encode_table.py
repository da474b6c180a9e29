#!/usr/bin/env python3
"""Encode time, peak memory and size per corpus entry, written between the
`encode-table` markers of bench/results.md.

Each row is one `mpca-enc` process at 0.5 % KG (input reading included):
wall time, the child's own peak RSS (os.wait4's ru_maxrss, so one row's
figure never includes another's), the file's bytes and bpvf from
`mpca-enc --json`, and whether the target was met. Methods: the default
(motion and single pass side by side, the smaller file kept) and
`--method pca` (single pass alone), in the same run, so the ratio column
compares like with like on this machine.

    python3 bench/encode_table.py build            # needs build/mpca-enc, build/mpca-gen
    python3 bench/encode_table.py build --no-write # print only
    python3 bench/encode_table.py build --no-large # corpus rows only

The last row is a generated stand-in for issue 12's large character: a
skinned biped of 33 802 vertices, 1047 frames (35 s at 30 fps), 405 MiB
of PC2, written to a temporary folder (about five minutes to encode).
Only the Python standard library is used.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import CORPUS, ENTRIES, ROOT, replace_section  # noqa: E402

METHODS = [("default", []), ("pca", ["--method", "pca"])]


def run(enc, path, extra, out, target="0.5"):
    """One encode: wall time, the child's own peak RSS (wait4) and its JSON report."""
    cmd = [enc, path, "-o", out, "-f", "-q", "--json", "--target-error", target] + extra
    start = time.monotonic()
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stdout = child.stdout.read()
    stderr = child.stderr.read()
    _, status, usage = os.wait4(child.pid, 0)
    seconds = time.monotonic() - start
    child.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    if child.returncode != 0:
        return {"error": stderr.strip()}
    r = json.loads(stdout)
    r["seconds"] = seconds
    r["rss"] = usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux
    return r


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    write = "--no-write" not in sys.argv
    enc = os.path.join(build, "mpca-enc")
    if not os.path.isdir(CORPUS):
        print("../shared/corpus is absent: nothing to measure", file=sys.stderr)
        return 0
    work = tempfile.mkdtemp(prefix="mpca-encode-table-")
    rows = ["| entry | vertices × frames | default s | default MiB | default bpvf | pca s | pca MiB | pca bpvf "
            "| default time / pca time |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    inputs = [(entry, os.path.join(CORPUS, entry, entry + ".pc2")) for entry in ENTRIES]
    if "--no-large" not in sys.argv:
        large = os.path.join(work, "biped-large.pc2")
        subprocess.run([os.path.join(build, "mpca-gen"), "--kind", "biped", "--resolution", "130", "--frames",
                        "1047", "-o", large, "-f"], check=True, stdout=subprocess.DEVNULL)
        inputs.append(("generated biped (large character stand-in)", large))
    for entry, path in inputs:
        if not os.path.exists(path):
            continue
        figures = {}
        for name, extra in METHODS:
            out = os.path.join(work, f"out-{name}.mpca")
            r = run(enc, path, extra, out)
            if "error" in r:
                print(f"{entry} {name}: {r['error']}", file=sys.stderr)
                return 1
            if not r.get("target_met", True):
                print(f"{entry} {name}: target missed", file=sys.stderr)
                return 1
            figures[name] = r
        d, p = figures["default"], figures["pca"]
        rows.append(f"| {entry} | {d['vertices']} × {d['frames']} | {d['seconds']:.2f} | {d['rss']:.0f} | "
                    f"{d['bpvf']:.3f} | {p['seconds']:.2f} | {p['rss']:.0f} | {p['bpvf']:.3f} | "
                    f"{d['seconds'] / p['seconds']:.2f} |")
        print(rows[-1], flush=True)
    shutil.rmtree(work, ignore_errors=True)
    table = "\n".join(rows)
    if write:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "encode-table", table,
                        "bench/encode_table.py")
    else:
        print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
