#!/usr/bin/env bash
# --export-gif and --export-webp read back by an independent decoder (Pillow, Debian's
# python3-pil): the frame count, the delays, the loop, and each frame against the view raster it
# came from (alpha IoU >= 0.98, colours within a level or two over the opaque pixels); the
# background option makes every frame opaque; a wrong extension is refused (issue 39 §2); the
# Lottie export's frames and layers, and its flags refused when wrong (its pixels are checked by
# Lottie.* with rlottie and by tests/browser/lottie_test.mjs with lottie-web).
# Usage: animation_test.sh path/to/svg360
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$(dirname "$0")/check.sh"
PY=/usr/bin/python3

check "run with both animations" "$BIN" run examples/dolphin.svg -o "$T/out" --size 200 \
  --grid "yaw=0:360:45,pitch=-45:0:45" --keep-rasters --export-gif "$T/ring.gif" --export-webp "$T/ring.webp" --animation-fps 12
check "GIF over a background" "$BIN" run examples/dolphin.svg -o "$T/bg" --size 96 --grid "yaw=0:360:90" \
  --export-gif "$T/white.gif" --background '#ffffff'

cat >"$T/read.py" <<'PY'
import glob, sys
from PIL import Image, ImageSequence
path, rasters, delay, opaque = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4] == "opaque"
views = sorted(glob.glob(rasters + "/*_pitch+00.png"))
im = Image.open(path)
assert im.n_frames == len(views), (im.n_frames, len(views))
assert im.info.get("loop") == 0, im.info
for k, frame in enumerate(ImageSequence.Iterator(im)):
    frame.load()  # Pillow's WebP reader fills in a frame's duration when it decodes it
    assert abs(frame.info["duration"] - delay) <= 1, (k, frame.info)
    ours = frame.convert("RGBA")
    truth = Image.open(views[k]).convert("RGBA")
    assert ours.size == truth.size, (ours.size, truth.size)
    a, b = ours.getdata(), truth.getdata()
    inter = union = 0
    diff = n = 0
    for p, q in zip(a, b):
        po, qo = p[3] >= 128, q[3] >= 128
        inter += po and qo
        union += po or qo
        if po and qo and q[3] == 255:
            diff += sum(abs(p[c] - q[c]) for c in range(3)); n += 1
    iou = inter / max(union, 1)
    assert iou >= 0.98, (k, iou)
    assert diff / max(n, 1) <= 6, (k, diff / max(n, 1))
    if opaque:
        assert min(p[3] for p in a) == 255, k
print(path, im.n_frames, "frames ok")
PY
check "GIF: 8 frames, 80 ms, loop, each frame its view" $PY "$T/read.py" "$T/ring.gif" "$T/out/rasters" 80 transparent
check "WebP: 8 frames, 83 ms, loop, each frame its view" $PY "$T/read.py" "$T/ring.webp" "$T/out/rasters" 83 transparent
cat >"$T/opaque.py" <<'PY'
import sys
from PIL import Image, ImageSequence
im = Image.open(sys.argv[1])
assert im.n_frames == 4, im.n_frames
for frame in ImageSequence.Iterator(im):
    assert "transparency" not in frame.info, frame.info
    assert min(p[3] for p in frame.convert("RGBA").getdata()) == 255
PY
check "GIF over white has no transparency" $PY "$T/opaque.py" "$T/white.gif"
"$BIN" run examples/dolphin.svg -o "$T/bad" --size 64 --export-gif "$T/ring.png" >"$T/bad.log" 2>&1
rc=$?
check "a .png for --export-gif is refused with exit 2" test "$rc" -eq 2
check "the refusal says why" grep -q "must name a .gif file" "$T/bad.log"
check "nothing written for the refused run" test ! -e "$T/bad"
# --export-lottie: one frame per ring view at --lottie-fps, and its flags refused when wrong.
check "run with a Lottie export" "$BIN" run examples/dolphin.svg -o "$T/lottie" --size 96 --grid "yaw=0:360:90,pitch=0:45:45" \
  --export-lottie "$T/ring.json" --lottie-fps 8
check "the Lottie file has 4 frames at 8 fps, a layer per visible part" $PY -c '
import json, sys
a = json.load(open(sys.argv[1]))
m = json.load(open(sys.argv[2]))
assert (a["fr"], a["ip"], a["op"], a["w"]) == (8, 0, 4, m["size"]), a
ring = sorted((v for v in m["views"] if v["pitch"] == 0), key=lambda v: v["yaw"] % 360)
for k, v in enumerate(ring):
    names = [l["cl"] for l in a["layers"] if l["ip"] == k]
    assert len(names) == len(v["parts_visible"]), (k, names, v["parts_visible"])
' "$T/ring.json" "$T/lottie/manifest.json"
"$BIN" run examples/dolphin.svg -o "$T/bad2" --size 64 --export-lottie "$T/ring.lottie" >"$T/bad2.log" 2>&1
check "a .lottie name for --export-lottie is refused with exit 2" test "$?" -eq 2
check "the refusal says why" grep -q "must name a .json file" "$T/bad2.log"
"$BIN" run examples/dolphin.svg -o "$T/bad3" --size 64 --export-lottie "$T/r.json" --lottie-pitch 10 >"$T/bad3.log" 2>&1
check "a pitch outside the grid is refused with exit 2" test "$?" -eq 2
check "that refusal names --lottie-pitch" grep -q "\-\-lottie-pitch.*no view at pitch 10" "$T/bad3.log"
check "nothing written for the refused runs" test ! -e "$T/bad2" -a ! -e "$T/bad3" -a ! -e "$T/r.json"
check_summary animation
