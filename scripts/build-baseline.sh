#!/usr/bin/env bash
# Builds svg360 as it was at commit REV into build-baseline/svg360, for `make bench` to time
# against in the same run (svg360 bench --baseline). About 6 minutes on 2 cores.
# usage: scripts/build-baseline.sh REV
set -euo pipefail
cd "$(dirname "$0")/.."
REV=${1:?usage: scripts/build-baseline.sh REV}
SRC=$(mktemp -d)
trap 'git worktree remove --force "$SRC" >/dev/null 2>&1 || rm -rf "$SRC"' EXIT
git worktree add --detach "$SRC" "$REV" >/dev/null
cmake -S "$SRC" -B build-baseline -DCMAKE_BUILD_TYPE=Release -DSVG360_BUILD_TESTS=OFF >/dev/null
cmake --build build-baseline -j2 --target svg360 >/dev/null
echo "build-baseline/svg360: svg360 at $(git rev-parse --short "$REV")"
