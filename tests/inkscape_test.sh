#!/usr/bin/env bash
# Cross-editor rendering: views converted with Inkscape (headless) match librsvg's rendering
# (alpha IoU >= 0.98). Usage: tests/inkscape_test.sh path/to/svg360
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0; passed=0
"$BIN" run examples/dolphin.svg -o "$T/family" --size 256 --grid "0/0;60/0;150/45;0/90" || exit 1
"$BIN" run ../shared/data/dev/noto__motor-scooter.svg -o "$T/scooter" --size 256 --grid "0/0;45/45" || exit 1
for svg in "$T"/family/views/*.svg "$T"/scooter/views/*.svg; do
  png="$T/$(basename "$(dirname "$(dirname "$svg")")")_$(basename "$svg" .svg).png"
  inkscape "$svg" --export-type=png --export-filename="$png" --export-width=256 --export-height=256 \
    --export-background-opacity=0 >/dev/null 2>&1
  if result=$("$BIN" compare "$svg" "$png" --min-iou 0.98); then
    passed=$((passed+1))
  else
    echo "FAIL: $(basename "$svg"): $result"; fail=$((fail+1))
  fi
  echo "$(basename "$svg"): $result"
done
echo "inkscape: $passed passed, $fail failed"
[ "$fail" -eq 0 ]
