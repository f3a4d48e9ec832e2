#!/usr/bin/env bash
# The command-line contract: exit codes (0 ok, 2 bad input/usage), one clear line on stderr that
# names the file, and nothing written for bad input. Usage: cli_test.sh path/to/svg360
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0; passed=0

expect() {  # expect CODE PATTERN -- command...
  local code=$1 pattern=$2; shift 3
  "$@" >"$T/stdout" 2>"$T/stderr"
  local got=$?
  if [ "$got" -ne "$code" ] || { [ -n "$pattern" ] && ! grep -qE -- "$pattern" "$T/stderr" "$T/stdout"; }; then
    echo "FAIL: $* -> exit $got (want $code), stderr: $(head -c 300 "$T/stderr")"; fail=$((fail+1))
  else
    passed=$((passed+1))
  fi
}

good='<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="10" height="5" fill="#c33"/><circle cx="5" cy="5" r="3" fill="#33c"/></svg>'
echo "$good" >"$T/good.svg"
: >"$T/empty.svg"
echo "this is not xml <" >"$T/notxml.svg"
echo '<html><body/></html>' >"$T/html.svg"
head -c 60 "$T/good.svg" >"$T/truncated.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 -5 10"/>' >"$T/negative.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" width="0" height="0"/>' >"$T/zero.svg"
{ printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'; for i in $(seq 1 100000); do printf '<rect width="1" height="1"/>'; done; printf '</svg>'; } >"$T/many.svg"
{ printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'; for i in $(seq 1 10000); do printf '<g>'; done; for i in $(seq 1 10000); do printf '</g>'; done; printf '</svg>'; } >"$T/deep.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><g id="a"><use href="#b"/></g><g id="b"><use href="#a"/></g></svg>' >"$T/cycle.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 10 10"><image xlink:href="http://example.com/x.png" width="10" height="10"/><rect width="5" height="5"/></svg>' >"$T/external.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><script>alert(1)</script><rect width="5" height="5"/></svg>' >"$T/script.svg"

expect 0 "Usage|usage" -- "$BIN" --help
expect 0 "--size.*512" -- "$BIN" run --help
expect 0 "--parts.*elements" -- "$BIN" run --help
expect 2 "svg360" -- "$BIN"
expect 2 "svg360" -- "$BIN" frobnicate
expect 2 "--size" -- "$BIN" inspect "$T/good.svg" --size 3
expect 2 "--parts" -- "$BIN" inspect "$T/good.svg" --parts wholes
expect 0 "palette" -- "$BIN" inspect "$T/good.svg"
expect 0 '"parts"' -- "$BIN" inspect --json "$T/good.svg"
expect 2 "missing.svg: no such file" -- "$BIN" inspect "$T/missing.svg"
expect 2 "empty.svg: empty file" -- "$BIN" inspect "$T/empty.svg"
expect 2 "notxml.svg: not valid XML" -- "$BIN" inspect "$T/notxml.svg"
expect 2 "html.svg: not an SVG document" -- "$BIN" inspect "$T/html.svg"
expect 2 "truncated.svg: not valid XML" -- "$BIN" inspect "$T/truncated.svg"
expect 2 "negative.svg: the canvas size must be positive" -- "$BIN" inspect "$T/negative.svg"
expect 2 "zero.svg: the canvas size must be positive" -- "$BIN" inspect "$T/zero.svg"
expect 2 "many.svg: more than 50000 elements" -- "$BIN" inspect "$T/many.svg"
expect 2 "deep.svg: elements nested deeper" -- "$BIN" inspect "$T/deep.svg"
expect 2 "cycle.svg: <use> reference cycle" -- "$BIN" inspect "$T/cycle.svg"
expect 0 "removed external reference http://example.com" -- "$BIN" inspect "$T/external.svg"
expect 0 "removed <script>" -- "$BIN" inspect "$T/script.svg"

# Propagation modes: bad names are usage errors; a good one writes its record into the manifest.
expect 2 "--segmentation: expected labels, spatial" -- "$BIN" run "$T/good.svg" -o "$T/out-seg" --segmentation magic
expect 2 "--memory-read: expected auto" -- "$BIN" run "$T/good.svg" -o "$T/out-seg" --segmentation spatial --memory-read psychic
expect 2 "--memory-views" -- "$BIN" run "$T/good.svg" -o "$T/out-seg" --segmentation spatial --memory-views 0
[ -e "$T/out-seg" ] && { echo "FAIL: a refused run left $T/out-seg"; fail=$((fail+1)); }
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/out-seg" --size 96 --grid "yaw=0:360:90,pitch=0" --segmentation spatial
if grep -q '"schedule"' "$T/out-seg/manifest.json"; then passed=$((passed+1)); else echo "FAIL: no schedule in the manifest"; fail=$((fail+1)); fi

# Bad input through `run` writes nothing at all.
for bad in empty notxml html truncated negative many deep cycle; do
  expect 2 "$bad.svg" -- "$BIN" run "$T/$bad.svg" -o "$T/out-$bad"
  if [ -e "$T/out-$bad" ] || ls -a "$T" | grep -q "^\.out-$bad"; then
    echo "FAIL: run on $bad.svg left output behind"; fail=$((fail+1))
  fi
done
# A drawing that draws nothing is refused by name, before any work.
printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="0" height="0"/><path d="M1 1" fill="red"/></svg>' >"$T/nothing.svg"
expect 2 "nothing.svg: nothing is drawn" -- "$BIN" run "$T/nothing.svg" -o "$T/out-nothing"
[ -e "$T/out-nothing" ] && { echo "FAIL: run on nothing.svg left output behind"; fail=$((fail+1)); }
# A good run writes options.json; a second run refuses to overwrite without --force.
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/out"
[ -f "$T/out/options.json" ] || { echo "FAIL: no options.json"; fail=$((fail+1)); }
expect 2 "exists.*--force" -- "$BIN" run "$T/good.svg" -o "$T/out"
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/out" --force

# The full family: 51 SVG views, a manifest, a contact sheet; byte-identical whatever the thread count.
expect 0 "" -- "$BIN" --threads 1 run "$T/good.svg" -o "$T/t1" --size 128 --keep-rasters
expect 0 "" -- "$BIN" --threads 2 run "$T/good.svg" -o "$T/t2" --size 128 --keep-rasters
n=$(ls "$T/t1/views" | grep -c '\.svg$')
[ "$n" -eq 51 ] || { echo "FAIL: $n views, want 51"; fail=$((fail+1)); }
for f in manifest.json contact.png views/000_yaw000_pitch+00.svg rasters/050_yaw000_pitch-90.png; do
  [ -f "$T/t1/$f" ] || { echo "FAIL: missing $f"; fail=$((fail+1)); }
done
if ! diff -r -x options.json "$T/t1" "$T/t2" >/dev/null; then
  echo "FAIL: outputs differ between --threads 1 and --threads 2"; fail=$((fail+1))
fi
expect 0 "rmse_path" -- "$BIN" eval "$T/t1"
[ -f "$T/t1/metrics.json" ] || { echo "FAIL: eval wrote no metrics.json"; fail=$((fail+1)); }
expect 2 "no manifest.json" -- "$BIN" eval "$T"
expect 2 "--grid" -- "$BIN" run "$T/good.svg" -o "$T/badgrid" --grid "yaw=0:360"
[ -e "$T/badgrid" ] && { echo "FAIL: bad grid wrote output"; fail=$((fail+1)); }

# Limits refused with a clear message and no output.
expect 2 "max-memory" -- "$BIN" run "$T/good.svg" -o "$T/mem" --size 4096 --max-memory 100000000
expect 2 "max-views" -- "$BIN" run "$T/good.svg" -o "$T/views" --grid "yaw=0:360:1,pitch=-80:80:10" --max-views 500
expect 2 "max-triangles" -- "$BIN" run "$T/good.svg" -o "$T/tris" --max-triangles 1000
for d in mem views tris; do [ -e "$T/$d" ] && { echo "FAIL: refused run left $d"; fail=$((fail+1)); }; done

# Imported 3D (--lifter): bad files refused with the file named, exit 2, nothing written.
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 9\nproperty float x\nend_header\n' >"$T/bad.ply"
expect 2 "bad.ply: vertex property 'y' is missing" -- "$BIN" run "$T/good.svg" -o "$T/badply" --lifter "ply:$T/bad.ply"
printf 'v 0 0 0\nf 1 2 3\n' >"$T/bad.obj"
expect 2 "bad.obj: face 0" -- "$BIN" run "$T/good.svg" -o "$T/badobj" --lifter "mesh:$T/bad.obj"
expect 2 "cameras.json" -- "$BIN" run "$T/good.svg" -o "$T/badviews" --lifter "views:$T"
expect 2 "--lifter: unknown kind" -- "$BIN" run "$T/good.svg" -o "$T/badlifter" --lifter "nerf:x"
for d in badply badobj badviews badlifter; do [ -e "$T/$d" ] && { echo "FAIL: refused import left $d"; fail=$((fail+1)); }; done
# A good round trip: our own Gaussians back in, part ids from their `part` property.
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/lifted" --size 128 --grid "0/0;90/0" --export-gaussians "$T/good.ply" --export-gaussians-count 20000
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/fromply" --size 128 --grid "0/0;90/0" --lifter "ply:$T/good.ply"
grep -q '"kind": "gaussians"' "$T/fromply/manifest.json" || { echo "FAIL: ply import not in the manifest"; fail=$((fail+1)); }
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/lifted2" --size 128 --grid "0/0;90/0" --export-views "$T/goodviews"
expect 2 "carries no part labels" -- "$BIN" run "$T/good.svg" -o "$T/labels" --lifter "views:$T/goodviews" --segmentation labels
expect 0 "" -- "$BIN" run "$T/good.svg" -o "$T/fromviews" --lifter "views:$T/goodviews"
[ -e "$T/labels" ] && { echo "FAIL: refused labels run left output"; fail=$((fail+1)); }

# Ctrl-C / SIGTERM midway: exit 130, nothing half-written, an existing output folder intact.
mkdir -p "$T/keep" && echo old >"$T/keep/marker"
for sig in INT TERM; do
  # Killed once the lift is done (its log line), well before the views are: a 2048 px run with
  # 4 x 4 samples takes seconds, so the signal lands mid-run whatever the machine's speed.
  "$BIN" run examples/dolphin.svg -o "$T/keep" --force --size 2048 --supersample 4 -v >"$T/sig.out" 2>&1 &
  pid=$!
  for _ in $(seq 200); do grep -q "lift:" "$T/sig.out" && break; sleep 0.05; done
  kill -$sig $pid
  wait $pid
  rc=$?
  if [ "$rc" -ne 130 ]; then echo "FAIL: SIG$sig run exited $rc, want 130"; fail=$((fail+1)); else passed=$((passed+1)); fi
  [ -f "$T/keep/marker" ] || { echo "FAIL: SIG$sig damaged the existing output"; fail=$((fail+1)); }
  if ls -a "$T" | grep -q '^\.keep\.tmp'; then echo "FAIL: SIG$sig left a temporary folder"; fail=$((fail+1)); fi
done

echo "cli: $passed passed, $fail failed"
[ "$fail" -eq 0 ]
