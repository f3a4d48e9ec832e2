#!/usr/bin/env bash
# Installs svg360 for the current user: the program into $PREFIX/bin (default ~/.local/bin) and
# the Inkscape extension (Extensions > svg360 > Turntable views) into Inkscape's user extensions
# folder (default ${XDG_CONFIG_HOME:-~/.config}/inkscape/extensions/svg360).
# Usage: scripts/install.sh path/to/built/svg360
set -euo pipefail
BIN=${1:?usage: scripts/install.sh path/to/svg360}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PREFIX=${PREFIX:-$HOME/.local}
EXTENSIONS=${INKSCAPE_EXTENSIONS:-${XDG_CONFIG_HOME:-$HOME/.config}/inkscape/extensions/svg360}
[ -x "$BIN" ] || { echo "install: $BIN is not a built svg360" >&2; exit 2; }
install -d "$PREFIX/bin" "$EXTENSIONS"
install -m 755 "$BIN" "$PREFIX/bin/svg360"
install -m 644 "$ROOT/extensions/inkscape/svg360_turntable.inx" "$EXTENSIONS/"
install -m 755 "$ROOT/extensions/inkscape/svg360_turntable.py" "$EXTENSIONS/"
echo "installed $PREFIX/bin/svg360 and the Inkscape extension in $EXTENSIONS"
case ":$PATH:" in
  *":$PREFIX/bin:"*) ;;
  *) echo "note: $PREFIX/bin is not on PATH; add it, or give the program's path in the extension's Advanced tab" ;;
esac
