#!/usr/bin/env bash
# Installs what the web decoder's tests need, when missing: the npm packages
# of web/package.json (pinned by its lock file) into web/node_modules, and,
# as root on Debian, the chromium package for the browser test. Without
# npm, the registry or apt it says so and succeeds: the tests that need the
# missing piece then skip with a message.
#   setup.sh WEB_DIR
set -uo pipefail
web=$1
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  echo "npm/node not found: the web decoder's tests will be skipped"
  exit 0
fi
stamp="$web/node_modules/.package-lock.json.src"
if [ -d "$web/node_modules/fzstd" ] && [ -d "$web/node_modules/draco3d" ] &&
   cmp -s "$web/package-lock.json" "$stamp" 2>/dev/null; then
  echo "npm packages already installed in $web/node_modules"
elif (cd "$web" && timeout 300 npm ci --no-audit --no-fund --loglevel=error); then
  cp "$web/package-lock.json" "$stamp"
  echo "installed the web decoder's npm packages into $web/node_modules"
else
  rm -rf "$web/node_modules"
  echo "npm ci failed (no registry?): the web decoder's tests will be skipped"
fi
if [ ! -x /usr/bin/chromium ]; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
    echo "installing Debian's chromium for the browser test"
    DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -qq --no-install-recommends chromium \
      >/dev/null 2>&1 ||
      { apt-get update -qq >/dev/null 2>&1 &&
        DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -qq --no-install-recommends chromium \
          >/dev/null 2>&1; } ||
      echo "chromium could not be installed: the browser test will be skipped"
  else
    echo "chromium absent and not root: the browser test will be skipped"
  fi
fi
exit 0
