#!/usr/bin/env bash
# Regenerates the reader and round-trip seeds in tests/fuzz/seeds from the
# project's own tools (the decode targets seed from corpus/ directly).
#   tests/fuzz/make_seeds.sh BUILD_DIR
set -euo pipefail
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
seeds=$here/seeds
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rm -rf "$seeds" && mkdir -p "$seeds"/{pc2,obj,gltf,roundtrip}
"$build/mpca-gen" -o "$work/creature.pc2" --rings 3 --sides 4 --frames 3
cp "$work/creature.pc2" "$seeds/pc2/"
cp "$work/creature.obj" "$seeds/obj/"
conformance=$here/../../corpus/conformance
"$build/mpca-dec" "$conformance/creature-v1.0.mpca" -o "$seeds/gltf/morph-two-nodes.glb" >/dev/null
"$build/mpca-dec" "$conformance/creature-v1.0.mpca" -o "$seeds/gltf/morph-quantized.glb" --quantize >/dev/null
# Round trip: any bytes are an animation; these are a few shapes of it.
head -c 64 "$work/creature.pc2" > "$seeds/roundtrip/pc2-head"
head -c 300 "$conformance/creature-v1.0.mpca" > "$seeds/roundtrip/mpca-head"
printf '\005\013\003\001' > "$seeds/roundtrip/still"
ls -l "$seeds"/*
