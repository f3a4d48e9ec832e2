"""A small multiview data set from a folder of SVGs: for every drawing, every view's SVG, its
raster (RGBA PNG) and its part mask (16-bit PNG of part numbers, 0 = background), and one
index.json listing them with their angles and part tables.

    PYTHONPATH=build/python python3 python/examples/make_dataset.py ../shared/data/dev out/dataset --size 256
"""

import argparse
import json
import pathlib

import numpy as np
from PIL import Image

import svg360


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("svgs", type=pathlib.Path, help="a folder of .svg files")
    parser.add_argument("out", type=pathlib.Path, help="the data set's folder")
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--grid", default="default")
    args = parser.parse_args()

    index = {"size": args.size, "grid": args.grid, "drawings": []}
    for path in sorted(args.svgs.glob("*.svg")):
        try:
            fam = svg360.make_family(path, size=args.size, grid=args.grid)
        except svg360.InputError as error:
            print(f"skipped: {error}")
            continue
        folder = args.out / path.stem
        for sub in ("views", "rasters", "masks"):
            (folder / sub).mkdir(parents=True, exist_ok=True)
        entries = []
        for view in fam.views:
            stem = pathlib.Path(view.file).stem
            (folder / "views" / f"{stem}.svg").write_text(view.svg)
            Image.fromarray(fam.raster(view.index), "RGBA").save(folder / "rasters" / f"{stem}.png")
            Image.fromarray(fam.part_mask(view.index).astype(np.uint16)).save(folder / "masks" / f"{stem}.png")
            entries.append({"index": view.index, "yaw": view.yaw, "pitch": view.pitch, "stem": stem, "parts": list(view.parts)})
        # mask value k is parts[k - 1]
        index["drawings"].append({"name": path.stem, "parts": [p["id"] for p in fam.parts], "views": entries})
        print(f"{path.name}: {len(fam.views)} views, {len(fam.parts)} parts")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "index.json").write_text(json.dumps(index, indent=1) + "\n")


if __name__ == "__main__":
    main()
