#!/usr/bin/env bash
# The checked-in WebAssembly kernel (web/kernel/recon.wasm.js) is what
# web/kernel/build.sh makes from web/kernel/recon.c: rebuilt in a temporary
# folder and compared byte for byte. Exit 77 (skip) without clang's wasm32
# target or wasm-ld.
set -uo pipefail
kernel=$(cd "$(dirname "$0")/../kernel" && pwd)
if ! command -v clang >/dev/null || ! command -v wasm-ld >/dev/null ||
   ! echo 'int f(void){return 0;}' | clang --target=wasm32 -c -x c - -o /dev/null 2>/dev/null; then
  echo "skipped: clang with the wasm32 target and wasm-ld are needed to rebuild the kernel"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/mpca-kernel.XXXXXX")
trap 'rm -rf "$work"' EXIT
cp "$kernel/recon.c" "$kernel/build.sh" "$work/"
sh "$work/build.sh" >/dev/null || { echo "web/kernel/build.sh failed"; exit 1; }
if cmp -s "$work/recon.wasm.js" "$kernel/recon.wasm.js"; then
  echo "web/kernel/recon.wasm.js is reproduced from recon.c ($(clang --version | head -1))"
else
  echo "web/kernel/recon.wasm.js differs from what build.sh makes of recon.c: rebuild and commit it"
  exit 1
fi
