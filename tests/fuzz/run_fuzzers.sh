#!/usr/bin/env bash
# Runs every libFuzzer target for a bounded time (or, with MPCA_FUZZ_RUNS=N,
# until N executions: a campaign) and prints a table of executions and
# findings. A finding fails the run and is left in
# OUT/findings/<target>/ (copy it to tests/fuzz/regressions/<target>/ once
# fixed, so that ctest replays it forever).
#   run_fuzzers.sh BUILD_DIR [SECONDS_PER_TARGET=60] [OUT=BUILD_DIR/fuzz-run] [TARGET...]
# MPCA_FUZZ_TIMEOUT=S sets the per-input hang limit (default 20 s); a
# campaign that is paused (SIGSTOP) while benchmarks run needs it above the pause.
set -uo pipefail
build=$1 seconds=${2:-60} out=${3:-$1/fuzz-run}
runs=${MPCA_FUZZ_RUNS:-}
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../..
targets=(decode decode_chunks roundtrip info pc2 obj gltf)
if [ $# -gt 3 ]; then targets=("${@:4}"); fi
seeds_for() {
  case $1 in
    decode|decode_chunks|info) echo "$root/corpus/conformance $root/corpus/golden" ;;
    *) echo "$here/seeds/$1" ;;
  esac
}
mkdir -p "$out"
failed=0
printf '| target | seconds | executions | exec/s | corpus | findings |\n|---|---:|---:|---:|---:|---:|\n' > "$out/summary.md"
for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/fuzz_$t
  [ -x "$bin" ] || { echo "missing $bin (configure with CC=clang CXX=clang++ -DMPCA_FUZZ=ON)"; exit 2; }
  mkdir -p "$out/corpus/$t" "$out/findings/$t"
  limit=(-max_total_time="$seconds")
  [ -n "$runs" ] && limit+=(-runs="$runs")
  started=$SECONDS
  # shellcheck disable=SC2046
  "$bin" "${limit[@]}" -timeout="${MPCA_FUZZ_TIMEOUT:-20}" -rss_limit_mb=3072 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$out/findings/$t/" "$out/corpus/$t" $(seeds_for "$t") "$here/regressions/$t" \
    > "$out/$t.log" 2>&1
  status=$?
  elapsed=$((SECONDS - started))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/$t.log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$out/$t.log" | grep -o '[0-9]*$' | tail -1)
  units=$(find "$out/corpus/$t" -type f | wc -l)
  # slow-unit-* are libFuzzer's notes of inputs over 10 s of wall time (a paused or loaded
  # machine writes them too); crashes, timeouts, leaks and out-of-memory are the findings.
  found=$(find "$out/findings/$t" -type f ! -name 'slow-unit-*' | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$t" "$elapsed" "${execs:-?}" "${rate:-?}" "$units" "$found" >> "$out/summary.md"
  if [ "$status" -ne 0 ] || [ "$found" -ne 0 ]; then
    failed=1
    echo "fuzz_$t: finding(s) in $out/findings/$t (log: $out/$t.log)"
    grep -E "ERROR|SUMMARY|Test unit written" "$out/$t.log" | head -5
  fi
done
cat "$out/summary.md"
exit $failed
