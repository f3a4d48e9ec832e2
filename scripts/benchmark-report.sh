#!/usr/bin/env bash
# `make bench`: the whole benchmark report. Runs svg360 bench over the dev set, the single-view
# comparison with the baselines over the dev set and the multiview comparison over a subset
# (MULTIVIEW_SVGS, default 8 dev SVGs), then regenerates docs/benchmarks.md from what they wrote.
set -euo pipefail
cd "$(dirname "$0")/.."
DEV=../shared/data/dev
mkdir -p bench
# BASELINE: an earlier svg360 binary timed on every file in the same run (scripts/build-baseline.sh
# builds one from a commit into build-baseline/); the report then gives the speedup.
BASELINE=${BASELINE:-$([ -x build-baseline/svg360 ] && echo build-baseline/svg360 || true)}
build/svg360 bench "$DEV" --json bench/results.json ${BASELINE:+--baseline "$BASELINE"}
bash scripts/scaling.sh examples/dolphin.svg build/svg360 bench/scaling.json ${BASELINE:+"$BASELINE" bench/scaling-baseline.json}
if [ -n "$BASELINE" ]; then bash scripts/run-wall.sh "$DEV" build/svg360 "$BASELINE" bench/run-wall.json >/dev/null; fi
if command -v perf >/dev/null; then bash scripts/profile.sh examples/dolphin.svg build/svg360 >/dev/null; fi
bash scripts/single-view-comparison.sh "$DEV" docs/single-view.md >/dev/null
MULTIVIEW_SVGS=${MULTIVIEW_SVGS:-"$DEV/twemoji-file__dolphin.svg $DEV/fluent-emoji-flat__automobile.svg $DEV/fluent-emoji-flat__hamburger.svg $DEV/noto__teapot.svg $DEV/twemoji-file__penguin.svg $DEV/fluent-emoji-flat__butterfly.svg $DEV/noto__guitar.svg $DEV/twemoji-file__trophy.svg"}
# shellcheck disable=SC2086
bash scripts/multiview-comparison.sh bench/multiview.json $MULTIVIEW_SVGS
build/svg360 bench-splat examples/dolphin.svg --count 530000 --splat-filter reference --json bench/splat-reference.json
build/svg360 bench-splat examples/dolphin.svg --count 530000 --splat-filter antialiased --no-single-thread --json bench/splat-antialiased.json
python3 scripts/benchmark_report.py
