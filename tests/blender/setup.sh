#!/usr/bin/env bash
# Installs Debian's Blender (and python3-numpy, which its glTF importer
# needs but the package does not depend on) for the Blender player test,
# when missing and when this runs as root with apt-get (as CI does). About
# 220 MB of packages, 2 minutes; otherwise it says so and succeeds, and the
# test then skips.
set -uo pipefail
if command -v blender >/dev/null && python3 -c "import numpy" 2>/dev/null; then
  echo "blender and python3-numpy already installed"
  exit 0
fi
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
  echo "not root or no apt-get: Blender player test will be skipped (apt-get install blender python3-numpy)"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
if timeout 600 apt-get install -y -q blender python3-numpy >/dev/null 2>&1 ||
   { timeout 300 apt-get update -q >/dev/null 2>&1 &&
     timeout 600 apt-get install -y -q blender python3-numpy >/dev/null 2>&1; }; then
  echo "installed blender and python3-numpy"
else
  echo "apt-get could not install blender: Blender player test will be skipped"
fi
exit 0
