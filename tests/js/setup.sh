#!/usr/bin/env bash
# Installs the test-only npm tools (tests/js/package.json, pinned by its
# lock file) into DEST. Without npm, or without the registry, it says so
# and succeeds: the tests that need the tools then skip.
#   setup.sh SOURCE_JS_DIR DEST
set -uo pipefail
src=$1 dest=$2
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  echo "npm/node not found: glTF validator and three.js tests will be skipped"
  exit 0
fi
mkdir -p "$dest"
cp "$src/package.json" "$src/package-lock.json" "$dest/"
if [ -d "$dest/node_modules/three" ] && [ -d "$dest/node_modules/gltf-validator" ] &&
   cmp -s "$src/package-lock.json" "$dest/node_modules/.package-lock.json.src" 2>/dev/null; then
  echo "npm tools already installed in $dest"
  exit 0
fi
if (cd "$dest" && timeout 300 npm ci --no-audit --no-fund --loglevel=error); then
  cp "$src/package-lock.json" "$dest/node_modules/.package-lock.json.src"
  echo "installed gltf-validator and three into $dest"
else
  rm -rf "$dest/node_modules"
  echo "npm ci failed (no registry?): glTF validator and three.js tests will be skipped"
fi
exit 0
