"""The Python module against the program: the same family, the same bytes, the views' rasters and
part masks consistent with the manifest, errors as svg360.InputError, the GIL released.

Run by ctest (python_module) with PYTHONPATH=<build>/python and SVG360_BIN=<build>/svg360."""

import filecmp
import os
import pathlib
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import svg360

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOLPHIN = ROOT / "examples" / "dolphin.svg"
RING = "yaw=0:360:90,pitch=-45:45:45"


@pytest.fixture(scope="module")
def dolphin():
    return svg360.make_family(DOLPHIN, size=128, grid=RING)


def folders_equal(a, b):
    """True when the two folders hold the same files with the same bytes, recursively."""
    cmp = filecmp.dircmp(a, b)
    if cmp.left_only or cmp.right_only or cmp.funny_files:
        return False
    _, mismatch, errors = filecmp.cmpfiles(a, b, cmp.common_files, shallow=False)
    return not mismatch and not errors and all(folders_equal(a / d, b / d) for d in cmp.common_dirs)


def test_views_and_manifest(dolphin):
    assert len(dolphin.views) == 12 == len(dolphin.manifest["views"])
    assert dolphin.manifest["input"] == "dolphin.svg"
    assert (dolphin.views[0].yaw, dolphin.views[0].pitch) == (0.0, 0.0)  # view 0 is the drawing's
    v = dolphin.views[5]
    assert (v.index, v.yaw, v.pitch) == (5, 90.0, 0.0)
    assert v.file == "views/005_yaw090_pitch+00.svg"
    assert v.svg.startswith("<svg") and v.svg.count('data-part="') == len(v.parts)
    assert repr(dolphin).startswith("<svg360.Family of dolphin.svg: 12 views")


def test_write_gives_the_programs_folder(dolphin, tmp_path):
    dolphin.write(tmp_path / "py")
    subprocess.run([os.environ["SVG360_BIN"], "run", str(DOLPHIN), "-o", str(tmp_path / "cli"), "--size", "128",
                    "--grid", RING], check=True, capture_output=True)
    assert folders_equal(tmp_path / "py", tmp_path / "cli")
    for view in dolphin.views:
        assert (tmp_path / "py" / view.file).read_text() == view.svg


def test_write_refuses_an_existing_folder_unless_forced(dolphin, tmp_path):
    out = tmp_path / "fam"
    out.mkdir()
    with pytest.raises(svg360.InputError, match="exists"):
        dolphin.write(out)
    assert list(out.iterdir()) == []
    dolphin.write(out, force=True)
    assert (out / "manifest.json").is_file()


def test_rasters_and_part_masks(dolphin):
    size = dolphin.manifest["size"]
    for view in dolphin.views:
        rgba, mask = dolphin.raster(view.index), dolphin.part_mask(view.index)
        assert rgba.shape == (size, size, 4) and rgba.dtype == np.uint8
        assert mask.shape == (size, size) and mask.dtype == np.uint16
        # Every part the view's SVG draws has pixels in the mask, and every part with more than
        # a speck there (potrace drops specks of up to turdsize = 2 px; a part seen edge-on can
        # show only a few scattered ones) is drawn.
        ids, counts = np.unique(mask, return_counts=True)
        shown = {dolphin.parts[k - 1]["id"] for k in ids if k}
        more_than_specks = {dolphin.parts[k - 1]["id"] for k, n in zip(ids, counts) if k and n > 8}
        assert more_than_specks <= set(view.parts) <= shown, view.file
        # The mask covers the drawn pixels.
        drawn = rgba[..., 3] >= 128
        assert (drawn & (mask > 0)).sum() >= 0.99 * drawn.sum()
    with pytest.raises(IndexError):
        dolphin.raster(len(dolphin.views))


def test_svg_text_is_the_same_family_as_its_file(dolphin):
    text = DOLPHIN.read_text()
    fam = svg360.make_family(text, size=128, grid=RING, name="dolphin.svg")
    assert [v.svg for v in fam.views] == [v.svg for v in dolphin.views]
    assert fam.manifest == dolphin.manifest
    assert svg360.make_family(text.encode(), size=128, grid=RING).manifest["input"] == "drawing.svg"
    # A byte-order mark before the text (as some editors save it) is still text.
    assert svg360.make_family("\ufeff" + text, size=128, grid=RING).views[0].svg == dolphin.views[0].svg
    assert svg360.make_family(b"\xef\xbb\xbf" + text.encode(), size=128, grid=RING).views[0].svg == dolphin.views[0].svg


def test_run_options_are_the_programs_flags(tmp_path):
    fam = svg360.make_family(DOLPHIN, size=96, grid="yaw=0:360:90,pitch=0", shape="extrude",
                             export_lottie=tmp_path / "ring.json", keep_rasters=True)
    assert (fam.manifest["lift"]["shape"], fam.manifest["lift"]["shape_reason"]) == ("extrude", "--shape extrude")
    fam.write(tmp_path / "out")
    assert (tmp_path / "ring.json").is_file() and len(list((tmp_path / "out" / "rasters").glob("*.png"))) == 4


def test_per_part_lift_controls(tmp_path):
    fam = svg360.make_family(DOLPHIN, size=96, grid="yaw=0:360:90,pitch=0", part_depth=["p001=2"], part_flat=["p003"],
                             depth_scale=0.8)
    parts = {p["id"]: p for p in fam.manifest["parts"]}
    assert parts["p001"]["depth"] == 2 and parts["p003"]["flat"] and parts["p003"]["role"] == "decal"
    assert fam.manifest["lift"]["depth_scale"] == 0.8
    fam.write(tmp_path / "out")
    assert (tmp_path / "out" / "source" / "dolphin.svg").read_bytes() == DOLPHIN.read_bytes()


def test_bad_input_raises_input_error_with_the_one_line_message(tmp_path):
    with pytest.raises(svg360.InputError, match=r"^drawing\.svg: not valid XML") as e:
        svg360.make_family("<svg")
    assert "\n" not in str(e.value) and isinstance(e.value, ValueError)
    with pytest.raises(svg360.InputError, match="missing.svg"):
        svg360.make_family(tmp_path / "missing.svg")
    with pytest.raises(svg360.InputError, match="--shape: expected auto"):
        svg360.make_family(DOLPHIN, shape="cube")
    with pytest.raises(svg360.InputError, match="no run option 'bogus'"):
        svg360.make_family(DOLPHIN, bogus=1)
    with pytest.raises(svg360.InputError, match="--size"):
        svg360.make_family(DOLPHIN, size=-4)
    with pytest.raises(TypeError):
        svg360.make_family(42)


def test_same_bytes_whatever_the_thread_count(dolphin):
    one = svg360.make_family(DOLPHIN, size=128, grid=RING, threads=1)
    assert [v.svg for v in one.views] == [v.svg for v in dolphin.views]


def test_the_gil_is_released_while_a_family_is_made():
    ticks = 0
    done = threading.Event()

    def make():
        svg360.make_family(DOLPHIN, size=256)
        done.set()

    worker = threading.Thread(target=make)
    start = time.monotonic()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # With the GIL held for the whole run this loop could not tick at all until it ended.
    assert time.monotonic() - start > 0.05 and ticks >= 20, ticks


def test_the_dataset_example(tmp_path):
    drawings = tmp_path / "in"
    drawings.mkdir()
    (drawings / "dolphin.svg").write_bytes(DOLPHIN.read_bytes())
    (drawings / "broken.svg").write_text("<svg")
    out = tmp_path / "dataset"
    run = subprocess.run([sys.executable, str(ROOT / "python" / "examples" / "make_dataset.py"), str(drawings), str(out),
                          "--size", "64", "--grid", "yaw=0:360:180,pitch=0"], capture_output=True, text=True, env=os.environ)
    assert run.returncode == 0, run.stderr
    assert "broken.svg: not valid XML" in run.stdout
    from PIL import Image
    mask_png = out / "dolphin" / "masks" / "000_yaw000_pitch+00.png"
    assert mask_png.read_bytes()[24] == 16  # the IHDR's bit depth
    mask = np.array(Image.open(mask_png))
    assert 1 <= mask.max() <= 4  # the dolphin's four parts
    assert len(list((out / "dolphin" / "rasters").glob("*.png"))) == 2
