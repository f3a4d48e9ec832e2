#!/usr/bin/env bash
# ctest entry for the Lottie export in lottie-web: a fill family (the dolphin) and a line icon
# with --export-lottie, their pitch-0 views rendered by rsvg-convert as the references, then
# lottie_test.mjs in headless Chromium. `make test` installs chromium, playwright-core and
# lottie-web first. Usage: tests/browser/lottie_run.sh path/to/svg360 BROWSER_DIR [SHARED_DATA]
set -eu
BIN=$1
DIR=$2
HERE=$(cd "$(dirname "$0")" && pwd)
if [ ! -x /usr/bin/chromium ] || [ ! -d "$DIR/node_modules/playwright-core" ] || [ ! -d "$DIR/node_modules/lottie-web" ]; then
  echo "lottie test: chromium, playwright-core or lottie-web missing; 'make test' installs them" >&2
  exit 1
fi
cp "$HERE/lottie_test.mjs" "$DIR/lottie_test.mjs"
inputs=("$HERE/../../examples/dolphin.svg" "$HERE/../data/line_cup.svg")
for input in "${inputs[@]}"; do
  name=$(basename "$input" .svg)
  out="$DIR/lottie/$name"
  rm -rf "$out"
  mkdir -p "$out"
  "$BIN" run "$input" -o "$out/family" --size 256 --export-lottie "$out/$name.json"
  size=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["w"])' "$out/$name.json")
  mkdir -p "$out/reference"
  for svg in "$out"/family/views/*_pitch+00.svg; do
    rsvg-convert -w "$size" -h "$size" -o "$out/reference/$(basename "$svg" .svg).png" "$svg"
  done
  echo "lottie: $name.json is $(stat -c %s "$out/$name.json") bytes"
  node "$DIR/lottie_test.mjs" "$out/family" "$out/$name.json" "$out/reference" "$out/shots"
done
