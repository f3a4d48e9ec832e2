#!/usr/bin/env bash
# The Inkscape extension (issue 17 §3), installed by scripts/install.sh (what `make install` runs)
# into a scratch HOME and run by Debian's Inkscape itself, headless (--batch-process under Xvfb,
# since Inkscape 1.2 registers extension actions only with a window): the saved document holds
# the drawing and one group per view of the ring, each with svg360's part groups under the
# designer's names. Then the same script under inkex with other settings: layers layout, a
# selection, and the failures a user can meet (no svg360, a drawing svg360 refuses), which must
# leave a message and no output. Usage: tests/inkscape_extension_test.sh path/to/svg360
set -u
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap "rm -rf \"$T\"" EXIT; [ -n "${KEEP:-}" ] && trap - EXIT
# Inkscape runs extensions with the first python3 on PATH; Debian's has inkex's modules.
export PATH="/usr/bin:$PATH" HOME="$T/home"
fail=0; passed=0
check() {  # check NAME EXIT-CODE (capture it in a variable first: $(...) in NAME resets $?)
  if [ "$2" -eq 0 ]; then passed=$((passed+1)); echo "ok: $1"; else fail=$((fail+1)); echo "FAIL: $1"; fi
}
count() { grep -o -- "$1" "$2" 2>/dev/null | wc -l; }

PREFIX="$T/prefix" bash "$ROOT/scripts/install.sh" "$BIN" >/dev/null || { echo "FAIL: install"; exit 1; }
EXT="$HOME/.config/inkscape/extensions/svg360"
test -f "$EXT/svg360_turntable.inx" -a -x "$EXT/svg360_turntable.py" -a -x "$T/prefix/bin/svg360"
check "scripts/install.sh puts the program and the extension in place" $?
export PATH="$T/prefix/bin:$PATH"

cat > "$T/car.svg" <<'SVG'
<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" viewBox="0 0 100 100" width="100" height="100">
  <rect id="path10" inkscape:label="car body" x="10" y="30" width="80" height="40" fill="#c62828"/>
  <circle id="path11" cx="30" cy="72" r="12" fill="#212121"><title>rear wheel</title></circle>
  <circle id="front_wheel" cx="70" cy="72" r="12" fill="#424242"/>
</svg>
SVG

# 1. Inkscape itself: Extensions > svg360 > Turntable views with its defaults (yaw step 45,
#    pitch 0, grid beside the drawing), then File > Save.
timeout 600 xvfb-run -a inkscape --batch-process \
  --actions="org.svg360.turntable.noprefs;export-filename:$T/grid.svg;export-do" "$T/car.svg" >"$T/inkscape.log" 2>&1
views=$(count 'inkscape:label="yaw [0-9]*, pitch 0"' "$T/grid.svg")
test "$views" -eq 8; r=$?; check "Inkscape ran the extension: 8 view groups (got $views)" $r
groups=$(count 'data-part="' "$T/grid.svg")
for name in "car body" "rear wheel" "front_wheel"; do
  n=$(count "data-name=\"$name\"" "$T/grid.svg"); labelled=$(count "inkscape:label=\"$name\"" "$T/grid.svg")
  # Each part shows in at least 6 of the 8 views (a wheel hides behind the body seen side-on);
  # every part group carries the name as inkscape:label too ("car body" also labels the drawing's rect).
  test "$n" -ge 6 -a "$labelled" -ge "$n"; r=$?
  check "part '$name' is named in $n of 8 views" $r
done
titles=$(count '<title' "$T/grid.svg")  # one is the drawing's own (the rear wheel's)
test "$titles" -eq $((groups + 1)); r=$?; check "every part group keeps its <title> ($((titles - 1)) of $groups)" $r
test "$(count 'id="path10"' "$T/grid.svg")" -eq 1; r=$?; check "the drawing is still there" $r
dups=$(grep -o ' id="[^"]*"' "$T/grid.svg" | sort | uniq -d | wc -l)
test "$dups" -eq 0; r=$?; check "no duplicate ids ($dups)" $r

# 2. The same script under inkex, as Inkscape calls it, with the other settings.
run_ext() { PYTHONPATH=/usr/share/inkscape/extensions python3 "$EXT/svg360_turntable.py" "$@"; }
run_ext --layout=layers --yaw_step=90 --pitch=30 --size=128 --output="$T/layers.svg" "$T/car.svg" 2>"$T/layers.err"
layers=$(count 'inkscape:groupmode="layer"' "$T/layers.svg")
hidden=$(count 'display:none' "$T/layers.svg")
test "$layers" -eq 4 -a "$hidden" -eq 4; r=$?
check "layers layout: 4 hidden layers for yaw step 90 at pitch 30 ($layers, $hidden hidden)" $r
grep -q 'label="svg360 yaw 90, pitch 30"' "$T/layers.svg"; r=$?; check "layers are named by their view" $r

run_ext --id=path11 --yaw_step=120 --size=128 --output="$T/selection.svg" "$T/car.svg" 2>"$T/selection.err"
wheel=$(count 'data-part="path11"' "$T/selection.svg"); body=$(count 'data-part="path10"' "$T/selection.svg")
test "$wheel" -eq 3 -a "$body" -eq 0; r=$?
check "a selection lifts only the selected part ($wheel views of the rear wheel, $body of the body)" $r

run_ext --program=/nonexistent/svg360 --output="$T/none.svg" "$T/car.svg" 2>"$T/none.err"
rc=$?
test $rc -ne 0 -a ! -s "$T/none.svg" && grep -q "was not found" "$T/none.err"; r=$?
check "no svg360: refused with '$(tail -1 "$T/none.err")'" $r

cat > "$T/empty.svg" <<'SVG'
<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="0" height="0"/></svg>
SVG
run_ext --output="$T/empty_out.svg" "$T/empty.svg" 2>"$T/empty.err"
rc=$?
test $rc -ne 0 -a ! -s "$T/empty_out.svg" && grep -q "svg360 could not make the views: .*empty.svg: nothing is drawn" "$T/empty.err"; r=$?
check "svg360's own error reaches the user: '$(tail -1 "$T/empty.err")'" $r

echo "$passed passed, $fail failed"
[ "$fail" -eq 0 ]
