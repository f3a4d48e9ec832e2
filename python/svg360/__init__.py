"""svg360: one SVG in, a family of editable SVGs of the same object seen from many viewpoints.

    import svg360
    fam = svg360.make_family("cat.svg", size=256, grid="default", shape="revolve")
    fam.views[0].svg        # view 0's SVG text (a named group per part)
    fam.manifest["parts"]   # the part table, as manifest.json has it
    fam.raster(3)           # view 3 as rendered from the 3D: numpy uint8, height x width x 4 (RGBA)
    fam.part_mask(3)        # its part ids: numpy uint16, 0 = background, k = fam.parts[k - 1]
    fam.write("out/cat")    # the folder `svg360 run` writes, same bytes

Bad input raises svg360.InputError (a ValueError) with svg360's one-line message.
"""

import json
import os
from dataclasses import dataclass, field

from . import _svg360
from ._svg360 import InputError

__version__ = _svg360.__version__
__all__ = ["make_family", "Family", "View", "InputError", "__version__"]


@dataclass(frozen=True)
class View:
    """One view of a family: its index in the grid, its angles in degrees, the file name it has in
    the output folder, its SVG text and the ids of the parts it shows."""

    index: int
    yaw: float
    pitch: float
    file: str
    svg: str = field(repr=False)
    parts: tuple


class Family:
    """A family made by make_family(), held in memory."""

    def __init__(self, native):
        self._native = native
        self.manifest = json.loads(native.manifest_json())
        self.views = tuple(
            View(v["index"], v["yaw"], v["pitch"], v["file"], v["svg"], tuple(v["parts"]))
            for v in (native.view(i) for i in range(native.view_count))
        )

    @property
    def parts(self):
        """The part table (manifest["parts"]): part_mask value k is parts[k - 1]."""
        return self.manifest["parts"]

    def raster(self, index):
        """View `index` as the lift rendered it (what was traced): uint8 RGBA, straight alpha."""
        return self._native.raster(index)

    def part_mask(self, index):
        """The part id of every pixel of raster(index): uint16, 0 = background."""
        return self._native.part_mask(index)

    def write(self, folder, force=False):
        """Writes the folder `svg360 run` writes (and the export files the run options named)."""
        self._native.write(os.fspath(folder), force)

    def __len__(self):
        return len(self.views)

    def __repr__(self):
        return f"<svg360.Family of {self.manifest['input']}: {len(self.views)} views, {len(self.parts)} parts>"


def _flags(run_options):
    """keyword arguments as `svg360 run` flags: shape="revolve" -> --shape revolve; True -> the flag
    alone; False or None -> left out; a list or tuple -> the flag once per item."""
    args = []
    for key, value in run_options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            for item in value:
                args += [flag, os.fspath(item) if isinstance(item, os.PathLike) else str(item)]
        else:
            args += [flag, os.fspath(value) if isinstance(value, os.PathLike) else str(value)]
    return args


def make_family(svg, size=512, grid="default", *, name="drawing.svg", threads=0, debug_dir=None, verbose=False,
                **run_options):
    """Lifts `svg` (a path, or SVG text as str or bytes) and makes every view of `grid`.

    run_options are `svg360 run`'s flags with underscores (svg360 run --help lists them):
    shape="revolve", lifter="mesh:asset.glb", style="lines", part_shape=["p001=round"],
    export_gif="ring.gif", keep_rasters=True, ... `name` is the input's file name when `svg` is
    text. `threads` = worker threads (0 = all cores; the bytes are the same whatever the count).
    The GIL is released while the family is made, so other Python threads run meanwhile.
    """
    if isinstance(svg, bytes):
        svg = svg.decode("utf-8-sig")
    if isinstance(svg, os.PathLike):
        svg, is_text = os.fspath(svg), False
    elif isinstance(svg, str):
        is_text = svg.lstrip("\ufeff \t\r\n").startswith("<")  # SVG text (a byte-order mark allowed)
    else:
        raise TypeError(f"make_family: svg must be a path or SVG text, not {type(svg).__name__}")
    args = ["--size", str(size), "--grid", str(grid)] + _flags(run_options)
    native = _svg360.make_family(svg, is_text, name, args, int(threads), os.fspath(debug_dir or ""), bool(verbose))
    return Family(native)
