#!/usr/bin/env bash
# ctest entry for the page of `svg360 serve`: starts a server on a free port with a fresh data
# folder, drives the page in headless Chromium (serve_test.mjs), stops the server.
# Usage: tests/browser/serve_run.sh path/to/svg360 BROWSER_DIR SHARED_DATA
set -eu
BIN=$1
DIR=$2
DATA=$3
HERE=$(cd "$(dirname "$0")" && pwd)
if [ ! -x /usr/bin/chromium ] || [ ! -d "$DIR/node_modules/playwright-core" ]; then
  echo "serve browser test: chromium or playwright-core missing; 'make test' installs them" >&2
  exit 1
fi
SVG="$DATA/dev/twemoji-file__dolphin.svg"
[ -f "$SVG" ] || SVG="$HERE/../../examples/dolphin.svg"
WORK=$(mktemp -d)
trap 'kill $PID 2>/dev/null || true; wait $PID 2>/dev/null || true; rm -rf "$WORK"' EXIT
"$BIN" serve --port 0 --data "$WORK/data" --size 256 > "$WORK/out" 2> "$WORK/err" &
PID=$!
for _ in $(seq 100); do grep -q "http://" "$WORK/out" && break; sleep 0.1; done
URL=$(grep -o 'http://[^ ]*' "$WORK/out" | head -1)
[ -n "$URL" ] || { echo "serve did not start:"; cat "$WORK/err"; exit 1; }
cp "$HERE/serve_test.mjs" "$DIR/serve_test.mjs"
node "$DIR/serve_test.mjs" "$URL" "$SVG" "$DIR/serve-shots"
