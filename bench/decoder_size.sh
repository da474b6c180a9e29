#!/usr/bin/env bash
# Stripped sizes of the runtime decoder, for bench/results.md.
#   bench/decoder_size.sh [BUILD_DIR]   (a Release build; default build)
# Prints: the static library stripped; the playback example stripped with
# Draco and zstd as shared libraries (the decoder code it really links);
# and the same example with Debian's static libdraco.a and libzstd.a linked
# in, so only the Draco decoder objects it uses count; and the installed
# archive (build/dist: Draco's decoder prelinked inside, only mpca_* global).
# Into bench/results.md:
#   bench/decoder_size.sh build | python3 bench/bench_common.py bench/results.md decoder-size bench/decoder_size.sh
set -euo pipefail
build=${1:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bytes() { stat -c %s "$1"; }
text() { size -A "$1" | awk '$1 == ".text" { print $2 }'; }

cp "$build/libmpca_decoder.a" "$work/lib.a" && strip --strip-unneeded "$work/lib.a"
cp "$build/examples/playback" "$work/playback" && strip "$work/playback"
cc -std=c99 -O2 -c "$(dirname "$0")/../examples/playback.c" -I"$(dirname "$0")/../include" -o "$work/playback.o"
c++ -O2 -o "$work/playback-static" "$work/playback.o" "$build/libmpca_decoder.a" \
  /usr/lib/x86_64-linux-gnu/libdraco.a /usr/lib/x86_64-linux-gnu/libzstd.a
strip "$work/playback-static"
printf '| what | stripped bytes | .text bytes |\n|---|---:|---:|\n'
printf '| libmpca_decoder.a (all objects) | %s | — |\n' "$(bytes "$work/lib.a")"
cp "$build/dist/libmpca_decoder.a" "$work/dist.a" && strip --strip-unneeded "$work/dist.a"
printf '| installed libmpca_decoder.a (Draco decoder prelinked) | %s | %s |\n' "$(bytes "$work/dist.a")" "$(size -A "$work/dist.a" | awk '$1 == ".text" { t += $2 } END { print t }')"
printf '| playback, Draco + zstd shared | %s | %s |\n' "$(bytes "$work/playback")" "$(text "$work/playback")"
printf '| playback, Draco + zstd static | %s | %s |\n' "$(bytes "$work/playback-static")" "$(text "$work/playback-static")"
