#!/usr/bin/env python3
"""Extensions > svg360 > Turntable views (issue 17 section 3).

Runs the installed svg360 on the current document, or on the selection, for one ring of views
(every yaw step at one pitch) and inserts the views into the document: in a grid beside the
drawing, or each as a hidden layer over it. svg360 writes every view in the input's own user
units, so a view needs no scaling: yaw 0 covers the drawing exactly. Each view keeps svg360's
part groups with their names (inkscape:label), so the Objects panel lists "rear wheel" in
every view. On failure the document is left as it was and Inkscape shows svg360's message.
"""
import copy
import json
import math
import os
import shutil
import subprocess
import tempfile

import inkex
from lxml import etree

INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"


class TurntableViews(inkex.EffectExtension):
    def add_arguments(self, pars):
        pars.add_argument("--tab", default="views")
        pars.add_argument("--yaw_step", type=int, default=45)
        pars.add_argument("--pitch", type=int, default=0)
        pars.add_argument("--layout", default="grid", choices=["grid", "layers"])
        pars.add_argument("--selection_only", type=inkex.Boolean, default=True)
        pars.add_argument("--size", type=int, default=512)
        pars.add_argument("--program", default="svg360")

    def effect(self):
        program = self.find_program()
        with tempfile.TemporaryDirectory(prefix="svg360-inkscape-") as work:
            source = os.path.join(work, "input.svg")
            self.write_input(source)
            family = os.path.join(work, "family")
            self.run_svg360(program, source, family)
            self.insert_views(family)

    def find_program(self):
        program = self.options.program.strip() or "svg360"
        found = shutil.which(program) or shutil.which(os.path.expanduser(program))
        if not found:
            raise inkex.AbortExtension(
                f"svg360: the program '{program}' was not found. Install it with `make install` "
                "(it goes to ~/.local/bin) or give its full path under Advanced.")
        return found

    def write_input(self, path):
        """The document, or a document holding only the selection on a canvas around it."""
        selected = list(self.svg.selection.values()) if self.options.selection_only else []
        if not selected:
            self.document.write(path)
            return
        root = copy.deepcopy(self.svg)
        for child in list(root):
            if not isinstance(child, inkex.Defs):
                root.remove(child)
        for element in selected:
            clone = copy.deepcopy(element)
            # Where the element lies in user units, whatever groups and layers held it.
            clone.transform = element.composed_transform()
            root.append(clone)
        box = self.svg.selection.bounding_box()
        if box is None or box.width <= 0 or box.height <= 0:
            raise inkex.AbortExtension("svg360: the selection has no visible extent")
        pad = 0.02 * max(box.width, box.height)
        root.set("viewBox", f"{box.left - pad} {box.top - pad} {box.width + 2 * pad} {box.height + 2 * pad}")
        for attribute in ("width", "height"):
            root.attrib.pop(attribute, None)
        with open(path, "wb") as out:
            out.write(etree.tostring(root, xml_declaration=True, encoding="utf-8"))

    def run_svg360(self, program, source, family):
        step = self.options.yaw_step
        if not 1 <= step <= 360:
            raise inkex.AbortExtension(f"svg360: the yaw step must be 1 to 360 degrees, not {step}")
        pitch = self.options.pitch
        if not -90 <= pitch <= 90:
            raise inkex.AbortExtension(f"svg360: the pitch must be -90 to 90 degrees, not {pitch}")
        # svg360's grids always hold the input view (0, 0); another ring is listed after it, and
        # insert_views leaves the input view out again.
        yaws = range(0, 360, step)
        grid = f"yaw=0:360:{step},pitch=0" if pitch == 0 else ";".join(["0/0"] + [f"{y}/{pitch}" for y in yaws])
        command = [program, "run", source, "-o", family, "--size", str(self.options.size), "--grid", grid]
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=900)
        except subprocess.TimeoutExpired:
            raise inkex.AbortExtension("svg360: gave up after 15 minutes")
        if done.returncode != 0:
            lines = [line for line in done.stderr.splitlines() if line.strip()]
            reason = lines[-1] if lines else f"exit code {done.returncode}"
            # Name the user's document, not our temporary copy of it.
            # Inkscape hands extensions a temporary file too; sodipodi:docname is the user's name.
            name = self.svg.get("sodipodi:docname") or os.path.basename(self.options.input_file or "the document")
            reason = reason.replace(source, name)
            raise inkex.AbortExtension(f"svg360 could not make the views: {reason}")

    def insert_views(self, family):
        with open(os.path.join(family, "manifest.json"), encoding="utf-8") as f:
            manifest = json.load(f)
        views = [v for v in manifest["views"] if v["pitch"] == self.options.pitch]
        box = [float(v) for v in manifest["frame"]["view_box"]]
        side = box[2]
        gap = 0.08 * side
        columns = max(1, math.ceil(math.sqrt(len(views))))
        page = self.svg.get_viewbox()
        origin_x, origin_y = page[0] + page[2] + gap, page[1]
        holder = None
        if self.options.layout == "grid":
            holder = self.svg.add(inkex.Layer.new(f"svg360 turntable ({len(views)} views)"))
        for i, view in enumerate(views):
            label = f"yaw {view['yaw']:g}, pitch {view['pitch']:g}"
            if holder is not None:
                group = holder.add(inkex.Group())
                group.set(INKSCAPE_LABEL, label)
                row, column = divmod(i, columns)
                group.transform = inkex.Transform(
                    translate=(origin_x + column * (side + gap) - box[0], origin_y + row * (side + gap) - box[1]))
            else:
                group = self.svg.add(inkex.Layer.new(f"svg360 {label}"))
                group.style["display"] = "none"
            stem = os.path.splitext(os.path.basename(view["file"]))[0]
            self.copy_parts(os.path.join(family, view["file"]), group, stem)

    def copy_parts(self, path, into, stem):
        """The view's part groups, with ids made unique across views (data-part keeps the part)."""
        document = inkex.load_svg(path).getroot()
        for part in document:
            if not isinstance(part, inkex.Group):
                continue
            clone = copy.deepcopy(part)
            for node in clone.iter():
                if node.get("id"):
                    node.set("id", f"svg360-{stem}-{node.get('id')}")
            into.append(clone)


if __name__ == "__main__":
    TurntableViews().run()
