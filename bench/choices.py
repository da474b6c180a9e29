#!/usr/bin/env python3
"""Measures the encoder's rate-driven choices (issue 10) and writes the
table between the `choices` markers of bench/results.md.

For every corpus entry and every generated family, at 0.5 % and 0.1 % KG:
the default file, the best single-pass file (`--method pca`, alignment by
rate), single-pass PCA forced without and with affine maps, and v0.3.0's
default choices (`--align affine` with the fixed thresholds). Every figure
comes from `mpca-enc --json` in this one run; KG is measured by the encoder
on its decoded output and the file must meet its target.

    python3 bench/choices.py build            # needs build/mpca-enc, build/mpca-gen
    python3 bench/choices.py build --no-write # print only
Only the Python standard library is used.
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import ROOT, replace_section, survey_inputs  # noqa: E402

FAMILIES = ["rigid-pieces", "crossing", "biped", "quadruped", "waves", "flag", "drape", "soft-body", "noisy-still",
            "near-still"]
CONFIGS = [
    ("default", []),
    ("pca", ["--method", "pca"]),
    ("pca-none", ["--method", "pca", "--align", "none"]),
    ("pca-affine", ["--method", "pca", "--align", "affine"]),
    # v0.3.0's default: always affine, the fixed thresholds (a hand-set
    # threshold turns the decomposition search off).
    ("v0.3.0-like", ["--align", "affine", "--grow-threshold", "0.8"]),
]
TARGETS = ["0.5", "0.1"]


def encode(enc, path, target, extra, out):
    cmd = [enc, path, "-o", out, "-f", "-q", "--json", "--target-error", target] + extra
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip()}
    return json.loads(r.stdout)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    write = "--no-write" not in sys.argv
    enc = os.path.join(build, "mpca-enc")
    gen = os.path.join(build, "mpca-gen")
    work = tempfile.mkdtemp(prefix="mpca-choices-")
    inputs = survey_inputs(gen, work, FAMILIES, frames=120, resolution=24)
    lines = ["| input | target | default bpvf | parts | best single pass | ratio | pca none | pca affine | "
             "v0.3.0-like | default s | v0.3.0-like s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    out = os.path.join(work, "out.mpca")
    for name, path in inputs:
        for t in TARGETS:
            res = {c: encode(enc, path, t, extra, out) for c, extra in CONFIGS}
            print(name, t, {c: (r.get("bpvf"), r.get("parts"), r.get("target_met")) for c, r in res.items()},
                  file=sys.stderr, flush=True)

            def cell(c):
                r = res[c]
                if "error" in r:
                    return "miss" if "target" in r["error"] else "error"
                return "%.3f" % r["bpvf"] + ("" if r["target_met"] else " (miss)")

            d, p = res["default"], res["pca"]
            ratio = "%.2f" % (d["bpvf"] / p["bpvf"]) if "bpvf" in d and "bpvf" in p else "—"
            lines.append("| %s | %s %% | %s | %s | %s | %s | %s | %s | %s | %.1f | %s |" % (
                name, t, cell("default"), d.get("parts", "—"), cell("pca"), ratio, cell("pca-none"),
                cell("pca-affine"), cell("v0.3.0-like"), d.get("seconds", float("nan")),
                "%.1f" % res["v0.3.0-like"]["seconds"] if "seconds" in res["v0.3.0-like"] else "—"))
    table = "\n".join(lines) + "\n"
    print(table)
    if write:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "choices", table, "bench/choices.py")

if __name__ == "__main__":
    main()
