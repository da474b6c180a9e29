#!/usr/bin/env bash
# Exports mpca files to .glb (float and --quantize), then has the Khronos
# glTF validator check them and three.js play them against mpca-dec's PC2.
#   run_players.sh TOOLS_DIR JS_DIR SOURCE_DIR [SHARED_CORPUS]
# Exit 77 (skip) when the npm tools are not installed.
set -euo pipefail
tools=$1 js=$2 source=$3 corpus=${4:-}
if [ ! -d "$js/node_modules/three" ] || [ ! -d "$js/node_modules/gltf-validator" ]; then
  echo "skipped: npm tools not installed (see tests/js/setup.sh output)"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/mpca-players.XXXXXX")
trap 'rm -rf "$work"' EXIT
# Time-windowed (3.0) files have no glTF mapping yet (mpca-dec refuses them).
files=()
for f in "$source"/corpus/conformance/*.mpca "$source"/corpus/golden/*.mpca; do
  case $f in *-v3.*) ;; *) files+=("$f") ;; esac
done
if [ -n "$corpus" ] && [ -f "$corpus/CesiumMan/CesiumMan.glb" ]; then
  # Parts with their own maps and blended borders: the correction targets.
  "$tools/mpca-enc" -q "$corpus/CesiumMan/CesiumMan.glb" -o "$work/CesiumMan.mpca"
  files+=("$work/CesiumMan.mpca")
else
  echo "../shared/corpus absent: CesiumMan case skipped"
fi
glbs=()
for f in "${files[@]}"; do
  name=$(basename "$f" .mpca)
  "$tools/mpca-dec" "$f" -o "$work/$name.pc2" >/dev/null
  "$tools/mpca-dec" "$f" -o "$work/$name.glb"
  "$tools/mpca-dec" "$f" -o "$work/$name-q.glb" --quantize
  glbs+=("$work/$name.glb" "$work/$name-q.glb")
done
# Scripts run from the install folder so that Node resolves its packages.
cp "$source/tests/js/validate.mjs" "$source/tests/js/three_play.mjs" "$js/"
node "$js/validate.mjs" "${glbs[@]}"
for f in "${files[@]}"; do
  name=$(basename "$f" .mpca)
  node "$js/three_play.mjs" "$work/$name.glb" "$work/$name.pc2" 1e-4
  node "$js/three_play.mjs" "$work/$name-q.glb" "$work/$name.pc2" 1e-4
done
