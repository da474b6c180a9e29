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
# The runtime library carries no encoder-only code.
lib=$(find "$prefix" -name libmpca_decoder.a)
if nm -C "$lib" | grep -E ' [TtWw] .*(tinygltf|Eigen::|mpca::enc::|mpca::Encode)' | head -3 | grep .; then
  echo "encoder-only code in $lib"; exit 1
fi
if find "$prefix" -name '*.h' ! -name mpca.h | grep -q .; then
  echo "internal headers were installed:"; find "$prefix" -name '*.h'; exit 1
fi

cmake -S "$source/tests/consumer" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" \
  -DMPCA_EXAMPLE="$source/examples/playback.c" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/cmake" >/dev/null
"$work/cmake/version_cpp"
"$work/cmake/playback" "$file" --quiet

pc_dir=$(dirname "$(find "$prefix" -name mpca-decoder.pc)")
export PKG_CONFIG_PATH=$pc_dir
cc -std=c99 -Wall -Wextra -pedantic -Werror "$source/examples/playback.c" -o "$work/playback-pc" \
  $(pkg-config --cflags --libs mpca-decoder)
"$work/playback-pc" "$file" --quiet
echo "consumer: CMake package and pkg-config builds both play $file"
