#!/usr/bin/env bash
# ctest entry for the viewer's browser test: makes a real family with svg360, then drives its
# index.html in headless Chromium. `make test` installs chromium and playwright-core first.
# Usage: tests/browser/run.sh path/to/svg360 BROWSER_DIR   (BROWSER_DIR holds node_modules)
set -eu
BIN=$1
DIR=$2
HERE=$(cd "$(dirname "$0")" && pwd)
if [ ! -x /usr/bin/chromium ] || [ ! -d "$DIR/node_modules/playwright-core" ]; then
  echo "browser test: chromium or playwright-core missing; 'make test' installs them" >&2
  exit 1
fi
"$BIN" run "$HERE/../../examples/dolphin.svg" -o "$DIR/family" --force --size 256
cp "$HERE/viewer_test.mjs" "$DIR/viewer_test.mjs"
node "$DIR/viewer_test.mjs" "$DIR/family" "$DIR/shots"
