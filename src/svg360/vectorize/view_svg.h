// A traced view written as an SVG document (the family's views/NNN.svg): part groups named as the
// designer's tool shows them, explicit attributes on every path, coordinates in the input's user
// units (VectorView::frame).
#pragma once

#include <string>
#include <vector>

#include "svg360/svg/drawing.h"
#include "svg360/vectorize/vectorize.h"

namespace svg360 {

// The root's width and height attributes of every view (issue 17 §1: the input's, grown as its
// canvas was). Empty: the raster's side in pixels.
struct SvgSize {
  std::string width, height;
};

// The view as a standalone SVG document: one <g id="part-ID" data-part="ID" data-name="NAME"
// inkscape:label="NAME"> with a <title>NAME</title> (the part's name: Part::name, else its id)
// per visible part, back to front, holding <path d fill fill-rule [fill-opacity]/> layers. The
// viewBox is the view's raster square in the coordinates of view.frame.
// With `outline`, every path is drawn as a thin black outline without fill: the path
// visualization of the paper's figures.
std::string WriteViewSvg(const VectorView& view, const std::vector<Part>& parts, const SvgSize& svg_size = {},
                         bool outline = false);

// "part-" + a part id made safe for XML ids and CSS selectors.
std::string PartElementId(const std::string& part_id);

}  // namespace svg360
