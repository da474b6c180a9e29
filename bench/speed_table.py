#!/usr/bin/env python3
"""Encoder and decoder speed from one run of build/bench/mpca_bench, written
between the `speed` markers of bench/results.md.

Every figure comes from the JSON of that one run (median of the
repetitions); the ratio rows divide two benchmarks of the same run, which
is the only comparison this shared VM supports (single timings vary by
about ±20 % between runs).

    python3 bench/speed_table.py build            # needs build/bench/mpca_bench
    python3 bench/speed_table.py build --no-write # print only
    python3 bench/speed_table.py build --no-large # without the large-character stand-in (its encode takes minutes)
Only the Python standard library is used.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import ROOT, replace_section  # noqa: E402

# Benchmarks in the table, with what each measures.
ROWS = [
    ("BM_EncodePca/50", "single-pass PCA encode, 0.5 % KG"),
    ("BM_EncodePca/10", "single-pass PCA encode, 0.1 % KG"),
    ("BM_MotionAnalysis", "motion analysis and decomposition"),
    ("BM_EncodeMotion/50", "motion encode, 0.5 % KG"),
    ("BM_EncodeDefault/50", "default encode (motion and single pass side by side), 0.5 % KG"),
    ("BM_DecoderCreate/0", "open the default file (mpca_decoder_create)"),
    ("BM_DecoderCreate/1", "open the same input's file without mesh prediction and rANS (the 2.0 layout of v0.3.0)"),
    ("BM_DecodeFrame", "decode one frame"),
    ("BM_DecodeFrameToHalf", "decode one frame, then convert to an engine's half-float vertex buffer"),
    ("BM_DecodeTimeWithNormals/0", "a fractional time (two frames blended)"),
    ("BM_DecodeTimeWithNormals/1", "the same plus area-weighted normals, interleaved"),
    ("BM_DecodeSequence", "decode the whole sequence"),
    ("BM_RooflineEigenProduct", "Eigen float product of one frame's multiply-adds"),
    ("BM_RooflineMemcpy", "memcpy of one frame's output"),
    ("BM_RooflineReadFrameSet", "read bandwidth over one frame's working set"),
    ("BM_RooflineWriteSequence", "write bandwidth over a whole decoded sequence"),
    ("BM_RooflineMultiplyAdd", "multiply-add rate, portable vectorized code"),
]
# (numerator, denominator, what the ratio says)
RATIOS = [
    ("BM_MotionAnalysis", "BM_EncodePca/50", "motion analysis / single-pass encode"),
    ("BM_EncodeMotion/50", "BM_EncodePca/50", "motion encode / single-pass encode"),
    ("BM_EncodeDefault/50", "BM_EncodePca/50", "default encode / single-pass encode (issue 12: at most 2)"),
    ("BM_DecodeFrame", "BM_RooflineEigenProduct", "decode frame / Eigen product"),
    ("BM_DecoderCreate/0", "BM_DecoderCreate/1", "open with the coding tools / open without (issue 14: at most 2)"),
    ("BM_DecodeTimeWithNormals/0", "BM_DecodeFrame", "fractional time / one frame"),
    ("BM_DecodeFrameToHalf", "BM_DecodeFrame", "decode + half-float conversion / decode"),
    ("BM_RooflineMemcpy", "BM_DecodeFrameToHalf",
     "what a decoder-side half variant could save (one frame's memcpy) / decode + conversion"),
]
UNITS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def pretty(seconds):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)):
        if seconds >= scale:
            return "%.3g %s" % (seconds / scale, unit)
    return "%.3g ns" % (seconds / 1e-9)


def roofline(median, counters):
    """The decoder against the machine's limits measured in the same run:
    bound = max(bytes touched / bandwidth, multiply-adds / multiply-add rate)."""
    need = ["BM_DecodeFrame", "BM_DecodeSequence", "BM_RooflineReadFrameSet", "BM_RooflineWriteSequence",
            "BM_RooflineMultiplyAdd"]
    if not all(n in median for n in need):
        return []
    frame = counters["BM_DecodeFrame"]
    read_bw = counters["BM_RooflineReadFrameSet"]["bytes_per_second"]
    write_bw = counters["BM_RooflineWriteSequence"]["bytes_per_second"]
    rate = counters["BM_RooflineMultiplyAdd"]["madds/s"]
    frames = counters["BM_DecodeSequence"]["frames"]
    bytes_touched, madds = frame["bytes_touched"], frame["madds"]
    out_bytes = median["BM_RooflineWriteSequence"] * write_bw / frames  # one frame's output bytes
    one_bw = bytes_touched / read_bw
    seq_bw = frames * (bytes_touched - out_bytes) / read_bw + frames * out_bytes / write_bw
    one = max(one_bw, madds / rate)
    seq = max(seq_bw, frames * madds / rate)
    # The multiply-add rate is portable code's (SSE2 here); a kernel with
    # this machine's FMA and wider vectors would leave the bandwidth bound
    # alone, so that ratio is reported beside it.
    return ["", "| roofline (same run) | bound | decoder | decoder / bound | bandwidth bound alone | decoder / it |",
            "|---|---:|---:|---:|---:|---:|",
            "| one frame: %.3g MB touched, %.3g M multiply-adds | %s | %s | %.2f | %s | %.2f |" % (
                bytes_touched / 1e6, madds / 1e6, pretty(one), pretty(median["BM_DecodeFrame"]),
                one / median["BM_DecodeFrame"], pretty(one_bw), one_bw / median["BM_DecodeFrame"]),
            "| whole sequence (%d frames, output to memory) | %s | %s | %.2f | %s | %.2f |" % (
                frames, pretty(seq), pretty(median["BM_DecodeSequence"]), seq / median["BM_DecodeSequence"],
                pretty(seq_bw), seq_bw / median["BM_DecodeSequence"]),
            "", "Read %.3g GB/s over one frame's working set, write %.3g GB/s to memory, %.3g G multiply-adds/s "
            "(portable code, no -march)." % (read_bw / 1e9, write_bw / 1e9, rate / 1e9)]


# Decode and roofline rows measured again on the large-character stand-in
# (issue 12: the decoder's bound holds on chickenCrossing and on it).
LARGE_ROWS = ["BM_DecodeFrame", "BM_DecodeSequence", "BM_RooflineReadFrameSet", "BM_RooflineWriteSequence",
              "BM_RooflineMultiplyAdd"]


def run_bench(bench, names, env=None):
    """One run of the benchmarks named: medians (seconds), counters, context."""
    cmd = [bench, "--benchmark_format=json", "--benchmark_repetitions=3",
           "--benchmark_report_aggregates_only=true", "--benchmark_filter=^(%s)(/min_time:.*)?$" % "|".join(names)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(r.stderr)
    report = json.loads(r.stdout)
    median = {}
    counters = {}
    for b in report["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        name = b["run_name"].split("/min_time:")[0]
        median[name] = b["real_time"] * UNITS[b["time_unit"]]
        counters[name] = {k: v for k, v in b.items()
                          if k in ("K", "parts", "bytes", "frames", "bytes_touched", "madds", "madds/s",
                                   "vertices/s", "bytes_per_second")}
    return median, counters, report["context"]


def rows_of(names, what, median, counters):
    lines = ["| benchmark | what | time | counters |", "|---|---|---:|---|"]
    for name in names:
        if name not in median:
            continue
        extra = ", ".join("%s %s" % (k, ("%.3g" % v) if isinstance(v, float) else v) for k, v in counters[name].items())
        lines.append("| %s | %s | %s | %s |" % (name, what[name], pretty(median[name]), extra))
    return lines


def large_stand_in(build):
    """The stand-in's decode against its own roofline: generated and encoded
    with the default options here (the encode takes minutes), then decoded
    through MPCA_BENCH_FILE."""
    work = tempfile.mkdtemp(prefix="mpca-speed-table-")
    try:
        pc2, mpca = os.path.join(work, "biped-large.pc2"), os.path.join(work, "biped-large.mpca")
        subprocess.run([os.path.join(build, "mpca-gen"), "--kind", "biped", "--resolution", "130", "--frames",
                        "1047", "-o", pc2, "-f"], check=True, stdout=subprocess.DEVNULL)
        subprocess.run([os.path.join(build, "mpca-enc"), pc2, "-o", mpca, "-f", "-q"], check=True)
        os.remove(pc2)
        env = dict(os.environ, MPCA_BENCH_FILE=mpca)
        return run_bench(os.path.join(build, "bench", "mpca_bench"), LARGE_ROWS, env)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    write = "--no-write" not in sys.argv
    bench = os.path.join(build, "bench", "mpca_bench")
    what = dict(ROWS)
    try:
        median, counters, ctx = run_bench(bench, [n for n, _ in ROWS])
    except RuntimeError as e:
        print(e, file=sys.stderr)
        return 1
    lines = ["Run: %s, %d CPUs at %s MHz, median of 3 repetitions; input %s." % (
        ctx.get("date", "?"), ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"),
        "chickenCrossing (3030 vertices × 400 frames)" if os.path.isdir(
            os.path.join(os.path.dirname(ROOT), "shared", "corpus", "chickenCrossing")) else "the generated creature"),
        ""]
    lines += rows_of([n for n, _ in ROWS], what, median, counters)
    lines += ["", "| ratio (same run) | value |", "|---|---:|"]
    for num, den, text in RATIOS:
        if num in median and den in median:
            lines.append("| %s | %.2f |" % (text, median[num] / median[den]))
    lines += roofline(median, counters)
    if "--no-large" not in sys.argv:
        try:
            large, large_counters, _ = large_stand_in(build)
        except (RuntimeError, subprocess.CalledProcessError) as e:
            print(e, file=sys.stderr)
            return 1
        lines += ["", "Large-character stand-in (generated biped, 33 802 vertices × 1047 frames, default encode), "
                  "the same binary right after; a frame's work is counted from the parts of the file's first "
                  "time window (the C API's view of a windowed file):", ""]
        lines += rows_of(LARGE_ROWS, what, large, large_counters)
        lines += roofline(large, large_counters)
    table = "\n".join(lines)
    print(table)
    if write:
        replace_section(os.path.join(ROOT, "bench", "results.md"), "speed", table, "bench/speed_table.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
