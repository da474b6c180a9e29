#!/usr/bin/env python3
"""What solving the parts' PCAs inside the clip's dominant time subspace
costs and saves, written between the `part-pca` markers of bench/results.md.

For each corpus entry and each generated kind, at 0.5 % and 0.1 % KG, the
default encoder runs twice in the same run, single-threaded (so the times
compare work, not scheduling): as shipped, and with `--exact-part-pca`
(each part's own full PCA). Columns give both files' sizes, their ratio,
and the time ratio. Every file must meet its target.

    python3 bench/part_pca_table.py build            # needs build/mpca-enc, build/mpca-gen
    python3 bench/part_pca_table.py build --no-write # print only
"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import CORPUS, ENTRIES, ROOT, replace_section  # noqa: E402
from encode_table import run  # noqa: E402

# Generated kinds the corpus lacks (cloth, waves, soft body, single-mesh
# characters, near-still and noisy meshes), at lengths where the subspace
# applies (it needs at least 128 frames).
GENERATED = [("flag", 32, 240), ("waves", 32, 240), ("soft-body", 16, 240), ("biped", 24, 240),
             ("quadruped", 24, 240), ("near-still", 24, 200), ("noisy-still", 16, 200), ("drape", 32, 240)]


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    write = "--no-write" not in sys.argv
    enc = os.path.join(build, "mpca-enc")
    work = tempfile.mkdtemp(prefix="mpca-part-pca-")
    inputs = []
    for entry in ENTRIES:
        path = os.path.join(CORPUS, entry, entry + ".pc2")
        if os.path.exists(path):
            inputs.append((entry, path))
    for kind, resolution, frames in GENERATED:
        path = os.path.join(work, f"gen-{kind}.pc2")
        subprocess.run([os.path.join(build, "mpca-gen"), "--kind", kind, "--resolution", str(resolution),
                        "--frames", str(frames), "-o", path, "-f"], check=True)
        inputs.append((f"generated {kind} ({frames} frames)", path))
    rows = ["| input | target % | exact bytes | subspace bytes | subspace / exact | exact s | subspace s "
            "| time ratio |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    byte_ratios, time_ratios = [], []
    for name, path in inputs:
        for target in ("0.5", "0.1"):
            figures = {}
            for label, extra in (("exact", ["--exact-part-pca"]), ("subspace", [])):
                out = os.path.join(work, f"out-{label}.mpca")
                r = run(enc, path, extra + ["--threads", "1"], out, target)
                if "error" in r or not r.get("target_met", False):
                    print(f"{name} {target} {label}: {r.get('error', 'target missed')}", file=sys.stderr)
                    return 1
                figures[label] = r
            e, s = figures["exact"], figures["subspace"]
            byte_ratios.append(s["bytes"] / e["bytes"])
            time_ratios.append(s["seconds"] / e["seconds"])
            rows.append(f"| {name} | {target} | {e['bytes']} | {s['bytes']} | {byte_ratios[-1]:.3f} | "
                        f"{e['seconds']:.2f} | {s['seconds']:.2f} | {time_ratios[-1]:.2f} |")
            print(rows[-1], flush=True)

    def geomean(v):
        product = 1.0
        for x in v:
            product *= x
        return product ** (1.0 / len(v))
    rows.append(f"| geometric mean | | | | {geomean(byte_ratios):.3f} | | | {geomean(time_ratios):.2f} |")
    table = "\n".join(rows)
    if write:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "part-pca", table, "bench/part_pca_table.py")
    else:
        print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
