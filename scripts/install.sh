#!/usr/bin/env bash
# Installs svg360 from a build folder: `cmake --install` into $PREFIX (default ~/.local) puts the
# program in bin/, libsvg360 in lib/ with <svg360/svg360.h>, the CMake package
# (lib/cmake/svg360) and pkg-config file (lib/pkgconfig/svg360.pc); then the Inkscape extension
# (Extensions > svg360 > Turntable views) goes into Inkscape's user extensions folder (default
# ${XDG_CONFIG_HOME:-~/.config}/inkscape/extensions/svg360).
# Usage: scripts/install.sh BUILD_DIR (or the built BUILD_DIR/svg360)
set -euo pipefail
ARG=${1:?usage: scripts/install.sh BUILD_DIR}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$ARG
[ -d "$BUILD" ] || BUILD=$(dirname "$ARG")
PREFIX=${PREFIX:-$HOME/.local}
EXTENSIONS=${INKSCAPE_EXTENSIONS:-${XDG_CONFIG_HOME:-$HOME/.config}/inkscape/extensions/svg360}
[ -x "$BUILD/svg360" ] && [ -f "$BUILD/cmake_install.cmake" ] || { echo "install: $BUILD is not an svg360 build folder" >&2; exit 2; }
cmake --install "$BUILD" --prefix "$PREFIX" >/dev/null
install -d "$EXTENSIONS"
install -m 644 "$ROOT/extensions/inkscape/svg360_turntable.inx" "$EXTENSIONS/"
install -m 755 "$ROOT/extensions/inkscape/svg360_turntable.py" "$EXTENSIONS/"
# The Python package lies in PREFIX/lib/python3/dist-packages (where Debian's Python looks under
# /usr); for the default ~/.local prefix a .pth file in the user's site-packages points there.
PYPKG=$PREFIX/lib/python3/dist-packages
python_note=""
if [ -d "$PYPKG/svg360" ] && [ -x /usr/bin/python3 ]; then
  if [ "$PREFIX" = "$HOME/.local" ]; then
    site=$(/usr/bin/python3 -c 'import site; print(site.getusersitepackages())')
    install -d "$site"
    echo "$PYPKG" >"$site/svg360.pth"
    python_note=", the Python package ($PYPKG, on the user's path through $site/svg360.pth)"
  else
    python_note=", the Python package (add $PYPKG to PYTHONPATH)"
  fi
fi
echo "installed $PREFIX/bin/svg360, libsvg360 (lib/, include/svg360/)$python_note and the Inkscape extension in $EXTENSIONS"
case ":$PATH:" in
  *":$PREFIX/bin:"*) ;;
  *) echo "note: $PREFIX/bin is not on PATH; add it, or give the program's path in the extension's Advanced tab" ;;
esac
