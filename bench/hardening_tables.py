#!/usr/bin/env python3
"""Hardening figures for bench/results.md, each written between its markers:

- `corrupt-cases`: the corrupt-file cases each test of corrupt_file_test
  builds, from the `[ cases ]` lines the test prints in this run;
- `fuzz-campaign` (with --fuzz SUMMARY.md): the table tests/fuzz/run_fuzzers.sh
  wrote for a campaign (MPCA_FUZZ_RUNS=1000000). Summaries after
  --continued are runs that resumed an earlier run's corpus of the same
  target: their seconds, executions and findings add to that target's row.

    python3 bench/hardening_tables.py build [--fuzz CAMPAIGN/summary.md... [--continued RUN/summary.md...]]
Only the Python standard library is used.
"""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_common import ROOT, replace_section  # noqa: E402


def corrupt_cases(build):
    program = os.path.join(build, "tests", "corrupt_file_test")
    r = subprocess.run([program], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("corrupt_file_test failed:\n" + r.stdout[-2000:])
    rows = ["| test | cases |", "|---|---|"]
    test = None
    for line in r.stdout.splitlines():
        m = re.match(r"\[ RUN +\] (\S+)", line)
        if m:
            test = m.group(1)
        m = re.match(r"\[ cases +\] (.*)", line)
        if m and test:
            rows.append("| %s | %s |" % (test, m.group(1)))
    return "\n".join(rows)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    results = os.path.join(ROOT, "bench", "results.md")
    replace_section(results, "corrupt-cases", corrupt_cases(build), "bench/hardening_tables.py")
    # --fuzz SUMMARY.md [SUMMARY.md...]: one table, a row per target, from
    # the campaign runs in the order given (a target run twice keeps its last row).
    if "--fuzz" in sys.argv:
        args = sys.argv[sys.argv.index("--fuzz") + 1:]
        continued = args[args.index("--continued") + 1:] if "--continued" in args else []
        fresh = args[:args.index("--continued")] if "--continued" in args else args
        rows, header = {}, None

        def cells(line):  # target, seconds, executions, exec/s, corpus, findings
            return [c.strip() for c in line.strip().strip("|").split("|")]
        for summary, resumed in [(f, False) for f in fresh] + [(f, True) for f in continued]:
            lines = open(summary, encoding="utf-8").read().strip().splitlines()
            header = lines[:2]
            for line in lines[2:]:
                c = cells(line)
                if resumed and c[0] in rows:
                    before = rows[c[0]]
                    seconds = int(before[1]) + int(c[1])
                    executions = int(before[2]) + int(c[2])
                    c = [c[0], str(seconds), str(executions), str(executions // max(1, seconds)), c[4],
                         str(int(before[5]) + int(c[5]))]
                rows[c[0]] = c
        table = "\n".join(header + ["| " + " | ".join(c) + " |" for c in rows.values()])
        replace_section(results, "fuzz-campaign", table, "bench/hardening_tables.py --fuzz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
