// View 0 of the line path as the input's own strokes (internal to lines/): which stroked
// elements can be written back exactly, and how their outlines are shared out among the parts
// view 0 shows.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "svg360/lines/centre_lines.h"
#include "svg360/lines/lines.h"

namespace svg360::lines_internal {

// The input's stroked elements as InputStrokes (in the root's user units), or an empty list
// with `why` set when one of them cannot be written back exactly. `fills_kept`: filled elements
// stay filled parts (--style auto), so they are not in the way.
std::vector<InputStroke> CollectInputStrokes(const Drawing& drawing, bool fills_kept, std::string& why);

// View 0 as the input's strokes: each contour sampled along its length, every sample given to
// the part whose traced line (`traced`: per label, in view pixels; outlines and centre lines,
// no creases) lies nearest, runs shorter than a stroke width given to their longer neighbour,
// and the contour cut between runs (inside a segment, so joins stay whole). Every part's pieces
// are one stroked path per input element. `filled`: the kFill parts as traced, kept as they are;
// `order`: the view's parts back to front.
VectorView InputStrokeView(const ViewRender& view, const std::vector<InputStroke>& strokes,
                           const std::map<int, std::vector<TracedLine>>& traced, std::vector<PartVector> filled,
                           const std::vector<int>& order, const PathFrame& frame);

}  // namespace svg360::lines_internal
