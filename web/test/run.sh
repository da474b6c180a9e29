#!/usr/bin/env bash
# Runs one of the web decoder's node:test files against a build's tools.
#   run.sh TEST_FILE TOOLS_DIR ORACLE [SHARED_CORPUS]
# Exit 77 (skip) when node or the npm packages are absent (see setup.sh).
set -uo pipefail
test_file=$1 tools=$2 oracle=$3 corpus=${4:-}
web=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v node >/dev/null || [ ! -d "$web/node_modules/fzstd" ] || [ ! -d "$web/node_modules/draco3d" ]; then
  echo "skipped: node or the web decoder's npm packages are not installed (see web/test/setup.sh output)"
  exit 77
fi
export MPCA_TOOLS_DIR=$tools MPCA_ORACLE=$oracle
[ -n "$corpus" ] && export MPCA_SHARED_CORPUS=$corpus
# topology.test.mjs is opt-in outside ctest: draco3d's encoder module can
# keep the process alive after the tests pass, hence --test-force-exit.
export MPCA_WEB_TOPOLOGY=1
# A file whose every test skipped (no oracle, no tools, no chromium) is a
# skip for ctest (77), not a pass. (The spec reporter's summary is read from
# its output: --test-force-exit cuts a second, file reporter short.)
log=$(mktemp "${TMPDIR:-/tmp}/mpca-web-test.XXXXXX")
trap 'rm -f "$log"' EXIT
node --test --test-force-exit --test-reporter=spec "$test_file" | tee "$log"
status=${PIPESTATUS[0]}
[ "$status" -ne 0 ] && exit "$status"
pass=$(grep -ao 'pass [0-9]*$' "$log" | grep -o '[0-9]*$' | tail -1)
skipped=$(grep -ao 'skipped [0-9]*$' "$log" | grep -o '[0-9]*$' | tail -1)
if [ "${pass:-0}" -eq 0 ] && [ "${skipped:-0}" -gt 0 ]; then
  echo "skipped: every test of $(basename "$test_file") skipped (see the messages above)"
  exit 77
fi
exit 0
