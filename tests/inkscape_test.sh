#!/usr/bin/env bash
# Cross-editor rendering: views converted with Inkscape (headless) match librsvg's rendering
# (alpha IoU >= 0.98), and part names survive Inkscape. Usage: tests/inkscape_test.sh path/to/svg360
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
# Part names reach Inkscape (issue 17): a view opened in Inkscape and saved again keeps each
# part group's inkscape:label (what the Objects panel lists) and <title>.
cat > "$T/named.svg" <<'SVG'
<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" viewBox="0 0 100 100">
  <rect id="path10" inkscape:label="car body" x="10" y="30" width="80" height="40" fill="#c62828"/>
  <circle id="path11" cx="30" cy="72" r="12" fill="#212121"><title>rear wheel</title></circle>
  <circle id="front_wheel" cx="70" cy="72" r="12" fill="#424242"/>
</svg>
SVG
"$BIN" run "$T/named.svg" -o "$T/named" --size 256 --grid "0/0;45/0" || exit 1
for svg in "$T"/named/views/*.svg; do
  inkscape "$svg" --export-type=svg --export-filename="$T/resaved.svg" >/dev/null 2>&1
  missing=""
  for name in "car body" "rear wheel" "front_wheel"; do
    grep -q "inkscape:label=\"$name\"" "$T/resaved.svg" || missing="$missing '$name'"
  done
  grep -q "<title" "$T/resaved.svg" || missing="$missing <title>"
  if [ -z "$missing" ] && [ -s "$T/resaved.svg" ]; then
    passed=$((passed+1)); echo "$(basename "$svg"): names kept by Inkscape"
  else
    echo "FAIL: $(basename "$svg"): Inkscape's copy lacks$missing"; fail=$((fail+1))
  fi
done
echo "inkscape: $passed passed, $fail failed"
[ "$fail" -eq 0 ]
