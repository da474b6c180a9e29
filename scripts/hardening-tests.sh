#!/usr/bin/env bash
# The hardened half of CI: the whole test suite built with clang under
# AddressSanitizer + UndefinedBehaviorSanitizer (with the libFuzzer targets
# in the same build), then every fuzz target for a bounded time.
#   scripts/hardening-tests.sh [SECONDS_PER_FUZZ_TARGET=60]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${MPCA_HARDENED_BUILD:-build-hardened}
bash scripts/install-deps.sh --hardening
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DMPCA_SANITIZE=ON -DMPCA_FUZZ=ON -DMPCA_BUILD_BENCH=OFF
cmake --build "$build" -j2
# The compression-ratio tests on the corpus (MotionCorpus: three or four
# full encodes per entry to compare sizes; the decomposition choice on
# chickenCrossing took 263 s under the sanitizers) and the corpus in three time windows
# are left to the Release suite: under the sanitizers they repeat encoder
# paths the corpus round trips already run, at twenty times the time. The
# windowed decoder itself runs here (windows_test, format_test's 3.0 file).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$build" --output-on-failure -j2 \
    -E '^((Articulated/)?MotionCorpus\.(SmallerThanSinglePassPca|FlagIsCoded|ChoosesTheSmallestDecomposition)|Entries/CorpusRoundTrip\.InThreeWindows)'

bash tests/fuzz/run_fuzzers.sh "$build" "$seconds"
