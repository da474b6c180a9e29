#!/usr/bin/env bash
# Installs the decoder component of BUILD into a scratch prefix, then builds
# programs against it from outside the source tree, with CMake
# (find_package) and with pkg-config, and plays FILE with each.
#   run.sh BUILD_DIR SOURCE_DIR FILE.mpca
set -euo pipefail
build=$1 source=$2 file=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/mpca-consumer.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" --component decoder >/dev/null
test -f "$prefix/include/mpca/mpca.h"
# The runtime library, and what a consumer links from it, carry no
# encoder-only code. Fails closed: nm's output is captured first (set -e
# stops on an nm failure), and the match is tested by its text, not by a
# pipeline whose status SIGPIPE could turn into a pass.
encoder_only=' [TtWw] .*(tinygltf|Eigen::|mpca::enc::|mpca::Encode|ParseMetadata)'
check_no_encoder_code() {
  local symbols leaks
  symbols=$(nm -C "$1")
  test -n "$symbols"
  leaks=$(printf '%s\n' "$symbols" | grep -E "$encoder_only" || true)
  if [ -n "$leaks" ]; then
    echo "encoder-only code in $1:"; printf '%s\n' "$leaks" | sed -n 1,5p; exit 1
  fi
}
# What the final link of an engine gets: the process must not load
# libdraco.so (which exports Draco and an older tinygltf), and the
# executable carries no encoder code.
check_final_link() {
  local needed
  needed=$(readelf -d "$1")
  test -n "$needed"
  if printf '%s\n' "$needed" | grep -q 'NEEDED.*libdraco'; then
    echo "$1 needs libdraco.so:"; printf '%s\n' "$needed" | grep NEEDED; exit 1
  fi
  check_no_encoder_code "$1"
}
lib=$(find "$prefix" -name libmpca_decoder.a)
test -n "$lib"
check_no_encoder_code "$lib"
# Only the C API is global in the installed archive (Draco's symbols are
# local). GNU-unique ("u") statics of standard-library templates stay
# global by design: the dynamic linker merges them, so they cannot clash.
globals=$(nm -g --defined-only "$lib" | awk 'NF == 3 && !($2 == "u" && $3 ~ /^_ZZ?NSt/) {print $3}')
test -n "$globals"
others=$(printf '%s\n' "$globals" | grep -v '^mpca_' || true)
if [ -n "$others" ]; then
  echo "non-API global symbols in $lib:"; printf '%s\n' "$others" | sed -n 1,5p; exit 1
fi
headers=$(find "$prefix" -name '*.h' ! -name mpca.h)
if [ -n "$headers" ]; then
  echo "internal headers were installed:"; find "$prefix" -name '*.h'; exit 1
fi

cmake -S "$source/tests/consumer" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" \
  -DMPCA_EXAMPLE="$source/examples/playback.c" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/cmake" >/dev/null
"$work/cmake/version_cpp"
"$work/cmake/playback" "$file" --quiet
check_final_link "$work/cmake/playback"
check_final_link "$work/cmake/version_cpp"

pc_dir=$(dirname "$(find "$prefix" -name mpca-decoder.pc)")
export PKG_CONFIG_PATH=$pc_dir
cc -std=c99 -Wall -Wextra -pedantic -Werror "$source/examples/playback.c" -o "$work/playback-pc" \
  $(pkg-config --cflags --libs mpca-decoder)
"$work/playback-pc" "$file" --quiet
check_final_link "$work/playback-pc"
echo "consumer: CMake package and pkg-config builds both play $file"
