#!/usr/bin/env bash
# Installs exactly the Debian 12 packages that svg360's build, tests and demo need.
# Idempotent: when every package is already installed it only runs dpkg-query (well under a second).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  librsvg2-dev libcairo2-dev librsvg2-bin
  libpugixml-dev
  libopencv-dev
  libpng-dev
  libeigen3-dev
  libpotrace-dev
  liblcms2-dev
  nlohmann-json3-dev
  libcli11-dev
  libspdlog-dev libfmt-dev
  libtbb-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libtinyobjloader-dev libtinygltf-dev
  libgif-dev libwebp-dev
  librlottie-dev
  python3-pil
  pybind11-dev python3-dev python3-numpy python3-pytest
  libssl-dev
  libcpp-httplib-dev libzip-dev
  parallel
)

# --fuzz: also clang and its runtime (libFuzzer, sanitizers) for `make fuzz`.
if [ "${1:-}" = "--fuzz" ]; then
  PACKAGES+=(clang libclang-rt-14-dev)
fi
# --editors: Inkscape, to check that other editors render our SVGs as librsvg does, and the
# Python its extensions (ours included) run on.
if [ "${1:-}" = "--editors" ]; then
  PACKAGES+=(inkscape python3-lxml python3-numpy python3-cssselect xvfb xauth)
fi
# --baselines: potrace/netpbm and Node.js/npm for scripts/single-view-comparison.sh.
if [ "${1:-}" = "--baselines" ]; then
  PACKAGES+=(potrace netpbm bc python3)
  command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)
fi
# --scale: a single-node Slurm cluster for `make test-slurm` (slurmctld, slurmd, munge) and
# kubectl for checking the Kubernetes Job (Debian's kubernetes-client, unless a kubectl is there).
if [ "${1:-}" = "--scale" ]; then
  PACKAGES+=(slurmctld slurmd slurm-client munge)
  command -v kubectl >/dev/null 2>&1 || PACKAGES+=(kubernetes-client)
fi
# --browser: Debian's Chromium and Node.js/npm for the viewer's browser test.
if [ "${1:-}" = "--browser" ]; then
  PACKAGES+=(chromium unzip)
  command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# apt lists may be absent on a fresh machine; update before installing.
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
