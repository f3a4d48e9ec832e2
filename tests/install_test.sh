#!/usr/bin/env bash
# svg360 installed like a library (issue 19): `cmake --install` into a temporary prefix, then
# examples/consumer built against it with find_package(svg360) and again with pkg-config, each
# run on the bundled example; the Python package imports and runs from the prefix; libsvg360 exports only its public interface; `cpack -G DEB` builds a
# .deb that holds the same files and names its shared-library dependencies.
# Usage: install_test.sh BUILD_DIR
set -u
BUILD=$(readlink -f "$1")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$(dirname "$0")/check.sh"

P=$T/prefix
check "cmake --install" cmake --install "$BUILD" --prefix "$P"
for f in bin/svg360 lib/libsvg360.so include/svg360/svg360.h lib/cmake/svg360/svg360Config.cmake \
         lib/cmake/svg360/svg360ConfigVersion.cmake lib/cmake/svg360/svg360Targets.cmake lib/pkgconfig/svg360.pc \
         share/svg360/inkscape/svg360_turntable.inx lib/svg360/libsvg360_opencv_extra.so; do
  check "installed $f" [ -e "$P/$f" ]
done
check "the installed program runs" "$P/bin/svg360" run "$ROOT/examples/dolphin.svg" -o "$T/cli" --size 128 --grid "yaw=0:359:90,pitch=0:0:1"
# imgcodecs and ximgproc (~110 libraries) are not loaded at start, only through the module.
check "the program does not link imgcodecs or ximgproc" bash -c '! readelf -d "$1" | grep -qE "opencv_(imgcodecs|ximgproc)"' _ "$P/bin/svg360"
check "the installed program finds its module (a line icon is thinned through it)" env -u SVG360_MODULE_DIR \
  "$P/bin/svg360" run "$ROOT/../shared/data/lines/tabler__automatic-gearbox.svg" -o "$T/lines" --size 128 --grid "yaw=0:359:90,pitch=0:0:1"
check "and says where it is not" bash -c 'd="$1/moved"; mkdir -p "$d/bin" && cp "$2" "$d/bin/"; \
  ! env -u SVG360_MODULE_DIR "$d/bin/svg360" run "$3" -o "$1/lines2" --size 128 2>"$1/err" && grep -q "SVG360_MODULE_DIR" "$1/err" && [ ! -e "$1/lines2" ]' \
  _ "$T" "$P/bin/svg360" "$ROOT/../shared/data/lines/tabler__automatic-gearbox.svg"

# The Python module, where Debian's Python finds it under the prefix, with its own OpenCV module
# (the sanitized build has none: src/svg360/python/CMakeLists.txt).
PYPKG=$P/lib/python3/dist-packages
if [ -d "$BUILD/python/svg360" ]; then
  check "installed the Python package" bash -c 'ls "$1"/svg360/_svg360.*.so "$1"/svg360/__init__.py "$1"/svg360/modules/libsvg360_opencv_extra.so' _ "$PYPKG"
  check "the installed module makes a family and finds its OpenCV module (a line icon is thinned through it)" \
    env -u SVG360_MODULE_DIR PYTHONPATH="$PYPKG" /usr/bin/python3 -c 'import sys, svg360
fam = svg360.make_family(sys.argv[1], size=96, grid="yaw=0:360:90,pitch=0")
assert len(fam.views) == 4 and fam.raster(0).shape[2] == 4, fam' "$ROOT/../shared/data/lines/tabler__automatic-gearbox.svg"
else
  echo "install: this build has no Python module (sanitized); its checks are skipped"
fi

# find_package(svg360) -> svg360::svg360
check "consumer configures with find_package(svg360)" cmake -S "$ROOT/examples/consumer" -B "$T/consumer" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release
check "consumer builds" cmake --build "$T/consumer"
check "consumer makes a family" "$T/consumer/turntable" "$ROOT/examples/dolphin.svg" "$T/family" 128
check "its family has 51 view SVGs and a manifest" bash -c '[ "$(ls "$1"/views/*.svg | wc -l)" -eq 51 ] && [ -f "$1/manifest.json" ]' _ "$T/family"
check "its views are the program's views (same options, same bytes)" bash -c \
  '"$1" run "$2" -o "$3" --size 128 --force && diff -r "$3/views" "$4/views"' _ "$P/bin/svg360" "$ROOT/examples/dolphin.svg" "$T/cli128" "$T/family"
check "bad input: exit 2 and one line naming the file" bash -c \
  'echo "<svg" >"$2/bad.svg"; "$1" "$2/bad.svg" "$2/badout" 2>"$2/err"; [ $? -eq 2 ] && grep -q "bad.svg" "$2/err" && [ ! -e "$2/badout" ]' _ "$T/consumer/turntable" "$T"

# pkg-config
export PKG_CONFIG_PATH=$P/lib/pkgconfig
check "pkg-config knows svg360" pkg-config --exists svg360
check "consumer builds with pkg-config" bash -c 'g++ -std=c++17 -o "$1/pc-turntable" "$2/examples/consumer/main.cc" $(pkg-config --cflags --libs svg360)' _ "$T" "$ROOT"
check "and runs" env LD_LIBRARY_PATH="$P/lib" "$T/pc-turntable" "$ROOT/examples/dolphin.svg" "$T/family-pc" 128

# The library's interface is its header: no OpenCV, TBB or stage symbols leak out of it.
check "libsvg360 exports svg360::MakeFamily" bash -c 'nm -DC --defined-only "$1" | grep -q "svg360::MakeFamily"' _ "$P/lib/libsvg360.so"
check "and nothing of the stages or OpenCV" bash -c '! nm -DC --defined-only "$1" | grep -E " (T|W) " | grep -vE "svg360::(MakeFamily|Version)" | grep -qE "svg360::|cv::"' _ "$P/lib/libsvg360.so"

# cpack -G DEB
check "cpack builds a .deb" bash -c 'cd "$1" && cpack -G DEB -B "$2/deb"' _ "$BUILD" "$T"
deb=$(ls "$T"/deb/svg360_*.deb 2>/dev/null | head -1)
check "the .deb holds the program, library, header, CMake package and .pc" bash -c \
  'c=$(dpkg-deb -c "$1"); for f in ./usr/bin/svg360 ./usr/lib/libsvg360.so ./usr/lib/svg360/libsvg360_opencv_extra.so ./usr/include/svg360/svg360.h ./usr/lib/cmake/svg360/svg360Config.cmake ./usr/lib/pkgconfig/svg360.pc; do echo "$c" | grep -q " $f" || { echo "missing $f"; exit 1; }; done' _ "$deb"
[ -d "$BUILD/python/svg360" ] && check "the .deb holds the Python package" bash -c \
  'dpkg-deb -c "$1" | grep -qE " ./usr/lib/python3/dist-packages/svg360/_svg360\..*\.so$"' _ "$deb"
check "the .deb depends on the shared libraries it links (dpkg-shlibdeps)" bash -c 'dpkg-deb -f "$1" Depends | grep -q "libopencv"' _ "$deb"
check "and on those its module links (ximgproc)" bash -c 'dpkg-deb -f "$1" Depends | grep -q "libopencv-contrib"' _ "$deb"

check_summary install
