#!/usr/bin/env bash
# Prints the bad-input table of docs/robustness.md from real runs: each class of bad input, the
# exit code and the message svg360 gives. Usage: scripts/robustness-table.sh build/svg360
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
: >"$T/empty.svg"
echo "this is not xml <" >"$T/notxml.svg"
echo '<html><body/></html>' >"$T/html.svg"
printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="5"' >"$T/truncated.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg"><rect width="5" height="5"/></svg>' >"$T/nosize.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 -5 10"/>' >"$T/negative.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1e12 1"/>' >"$T/absurd.svg"
{ printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'; for i in $(seq 1 100000); do printf '<rect width="1" height="1"/>'; done; printf '</svg>'; } >"$T/many.svg"
{ printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'; for i in $(seq 1 10000); do printf '<g>'; done; for i in $(seq 1 10000); do printf '</g>'; done; printf '</svg>'; } >"$T/deep.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><g id="a"><use href="#b"/></g><g id="b"><use href="#a"/></g></svg>' >"$T/cycle.svg"
{ printf '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><defs><rect id="l0" width="1" height="1"/>'; for l in $(seq 1 10); do printf '<g id="l%d">' $l; for k in $(seq 1 10); do printf '<use href="#l%d"/>' $((l-1)); done; printf '</g>'; done; printf '</defs><use href="#l10"/></svg>'; } >"$T/laughs.svg"
head -c 40000000 /dev/zero | tr '\0' ' ' >"$T/huge.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 10 10"><image xlink:href="http://example.com/x.png" width="10" height="10"/><rect width="5" height="5"/></svg>' >"$T/external.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10" onload="alert(1)"><script>alert(1)</script><rect width="5" height="5"/></svg>' >"$T/script.svg"
printf '<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]><svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><text>&x;</text></svg>' >"$T/entity.svg"
echo '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="5" height="5"/></svg>' >"$T/good.svg"

row() {  # row CLASS -- command...
  local what=$1; shift 2
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  local msg
  msg=$(grep -v '^svg360: info' "$T/err" | head -n 2 | tr '\n' ' ' | sed "s#$T/##g; s/|/\\\\|/g" | cut -c1-150)
  [ -z "$msg" ] && msg="(no error)"
  echo "| $what | $rc | $msg |"
}
echo "| bad input | exit | message (stderr) |"
echo "|---|---|---|"
row "missing file" -- "$BIN" run "$T/missing.svg" -o "$T/o1"
row "empty file" -- "$BIN" run "$T/empty.svg" -o "$T/o1"
row "not XML" -- "$BIN" run "$T/notxml.svg" -o "$T/o1"
row "XML that is not SVG" -- "$BIN" run "$T/html.svg" -o "$T/o1"
row "truncated file" -- "$BIN" run "$T/truncated.svg" -o "$T/o1"
row "no size (no viewBox, no width/height)" -- "$BIN" run "$T/nosize.svg" -o "$T/o1"
row "negative size" -- "$BIN" run "$T/negative.svg" -o "$T/o1"
row "absurd size" -- "$BIN" run "$T/absurd.svg" -o "$T/o1"
row "file over 32 MiB" -- "$BIN" run "$T/huge.svg" -o "$T/o1"
row "100 000 elements" -- "$BIN" run "$T/many.svg" -o "$T/o1"
row "10 000 nested groups" -- "$BIN" run "$T/deep.svg" -o "$T/o1"
row "<use> cycle" -- "$BIN" run "$T/cycle.svg" -o "$T/o1"
row "billion laughs of <use> (10^10)" -- "$BIN" run "$T/laughs.svg" -o "$T/o1"
row "external entity in a DOCTYPE (not expanded)" -- "$BIN" inspect "$T/entity.svg"
row "external href (removed, run goes on)" -- "$BIN" inspect "$T/external.svg"
row "<script> and on* (removed, run goes on)" -- "$BIN" inspect "$T/script.svg"
row "bad --grid" -- "$BIN" run "$T/good.svg" -o "$T/o1" --grid "yaw=0:360"
row "too many views" -- "$BIN" run "$T/good.svg" -o "$T/o1" --grid "yaw=0:360:1,pitch=-80:80:10"
row "canvas over --size 4096" -- "$BIN" run "$T/good.svg" -o "$T/o1" --size 8192
row "planned memory over --max-memory" -- "$BIN" run "$T/good.svg" -o "$T/o1" --size 4096 --max-memory 100000000
row "mesh over --max-triangles" -- "$BIN" run "$T/good.svg" -o "$T/o1" --max-triangles 1000
row "existing output without --force" -- bash -c "mkdir -p '$T/exists' && '$BIN' run '$T/good.svg' -o '$T/exists'"
row "edit: unknown part" -- bash -c "'$BIN' run '$T/good.svg' -o '$T/fam' --size 64 --grid '0/0' && '$BIN' edit '$T/fam' --part nosuch --remove"
row "edit: bad colour" -- "$BIN" edit "$T/fam" --part p001 --fill notacolour
row "edit: not an output folder" -- "$BIN" edit "$T" --part p001 --remove
[ -e "$T/o1" ] && echo "!! a refused run left output behind"
exit 0
