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
exec node --test --test-force-exit --test-reporter=spec "$test_file"
