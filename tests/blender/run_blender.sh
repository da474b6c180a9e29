#!/usr/bin/env bash
# Blender as a glTF player: generates skinned single meshes, encodes them
# (default parts and maps, and forced affine maps), exports .glb (float and
# --quantize) and has Blender's own glTF importer play each one
# (blender_play.py) against mpca-dec's PC2 at every keyframe.
#   run_blender.sh TOOLS_DIR SOURCE_DIR [SHARED_CORPUS]
# Exit 77 (skip) when Blender, or the numpy its glTF importer needs, is not
# installed (Debian: apt-get install blender python3-numpy).
set -euo pipefail
tools=$1 source=$2 corpus=${3:-}
tolerance=1e-4  # as three.js; measured: float <= 9e-6, quantized <= 1.3e-5
if ! command -v blender >/dev/null; then
  echo "skipped: blender not installed"
  exit 77
fi
if ! blender -b --factory-startup --python-exit-code 3 \
       --python-expr "import numpy, io_scene_gltf2" >/dev/null 2>&1; then
  echo "skipped: Blender's Python cannot load numpy or its glTF add-on (python3-numpy missing?)"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/mpca-blender.XXXXXX")
trap 'rm -rf "$work"' EXIT
files=()
for kind in biped quadruped creature; do
  # The biped at issue 11's size (5.6k vertices: its default encode is a 2-joint skin).
  size=(); [ "$kind" = biped ] && size=(--resolution 53)
  "$tools/mpca-gen" --kind "$kind" "${size[@]}" -o "$work/src-$kind.pc2" >/dev/null
  if [ "$kind" != creature ]; then
    # Default: parts with their own maps (a skin) where the encoder finds them.
    "$tools/mpca-enc" "$work/src-$kind.pc2" -o "$work/$kind.mpca" >/dev/null
    files+=("$work/$kind.mpca")
  fi
  # Affine maps: two nested nodes per sheared map (under a skin joint for the creature).
  "$tools/mpca-enc" "$work/src-$kind.pc2" -o "$work/$kind-affine.mpca" --align affine >/dev/null
  files+=("$work/$kind-affine.mpca")
done
if [ -n "$corpus" ] && [ -f "$corpus/CesiumMan/CesiumMan.glb" ]; then
  # Three joints and blended borders: the correction targets.
  "$tools/mpca-enc" -q "$corpus/CesiumMan/CesiumMan.glb" -o "$work/CesiumMan.mpca"
  files+=("$work/CesiumMan.mpca")
else
  echo "shared corpus absent: CesiumMan case skipped"
fi
failed=0
for f in "${files[@]}"; do
  name=$(basename "$f" .mpca)
  "$tools/mpca-dec" "$f" -o "$work/$name.pc2" >/dev/null
  "$tools/mpca-dec" "$f" -o "$work/$name.glb" | head -1
  "$tools/mpca-dec" "$f" -o "$work/$name-q.glb" --quantize >/dev/null
  for glb in "$work/$name.glb" "$work/$name-q.glb"; do
    # Blender's own messages go to the log; the result line is printed.
    if blender -b --factory-startup --python-exit-code 2 --python "$source/tests/blender/blender_play.py" \
         -- "$glb" "$work/$name.pc2" "$tolerance" >"$work/log" 2>&1; then
      grep "max error" "$work/log"
    else
      cat "$work/log"
      echo "FAILED: $glb"
      failed=1
    fi
  done
done
exit $failed
