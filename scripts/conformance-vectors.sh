#!/usr/bin/env bash
# Writes corpus/conformance/vectors.txt (adding files not yet listed,
# refusing to change a recorded line): for every released file in
# corpus/conformance/, the SHA-256 of its decoded frames (every frame, every
# vertex, x y z as little-endian binary32, in frame then vertex order),
# with its vertex and frame counts. Run once per file, when a release adds
# one; the conformance test then checks the decoder against these lines,
# and an independent decoder (web/, or anyone's) can check itself too.
#   scripts/conformance-vectors.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: conformance-vectors.sh BUILD_DIR}
cd "$(dirname "$0")/.."
work=$(mktemp -d "${TMPDIR:-/tmp}/mpca-vectors.XXXXXX")
out=corpus/conformance/vectors.txt
trap 'rm -rf "$work" "$out.partial"' EXIT
{
  echo "# sha256 of the decoded frames (binary32 LE, frame-major), vertices, frames, file"
  echo "# written by scripts/conformance-vectors.sh; see spec/mpca_format.md section 8"
  for f in corpus/conformance/*.mpca; do
    "$build/mpca-dec" "$f" -o "$work/x.pc2" -f >/dev/null
    # PC2: a 32-byte header, then the frames exactly as hashed.
    vertices=$(od -An -tu4 -j16 -N4 "$work/x.pc2" | tr -d ' ')
    frames=$(od -An -tu4 -j28 -N4 "$work/x.pc2" | tr -d ' ')
    digest=$(tail -c +33 "$work/x.pc2" | sha256sum | cut -d' ' -f1)
    line="$digest $vertices $frames $(basename "$f")"
    # A recorded vector is never rewritten: a released file's decoded frames
    # do not change, and if this decoder disagrees the decoder is wrong.
    recorded=$( { grep -v '^#' "$out" 2>/dev/null || true; } | awk -v n="$(basename "$f")" '$4 == n')
    if [ -n "$recorded" ] && [ "$recorded" != "$line" ]; then
      echo "conformance-vectors: $(basename "$f") decodes differently from its recorded vector; not rewritten" >&2
      exit 1
    fi
    echo "$line"
  done
} > "$out.partial"
mv "$out.partial" "$out"
cat "$out"
