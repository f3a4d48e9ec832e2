// How deep the object is, as its name says (issue 36 §3, semantics). Icon sets name every file
// ("sword.svg", "traffic-light.svg"), and what a thing is tells a depth its outline cannot: a sign
// or a sword is thinner than the lift's rules make it, a bush deeper. A table fitted on the CC0
// corpus' train packs (depth_prior_table.inc, written by scripts/fit-depth-prior.py: make
// fit-depth-prior; docs/corpus.md) gives each word a factor on the whole object's depth over what
// the rules made of the train cases so named; a name with no word in the table changes nothing.
// Applied only where the rules chose the shape (--shape auto, the object model), the depth the
// table was fitted against.
#pragma once

#include <string>
#include <vector>

namespace svg360 {

class Document;

// The factors the fit tried (bench-3d rows depth:0.25 to depth:2); a name's factor stays within them.
inline constexpr double kDepthPriorRange[2] = {0.25, 2.0};

struct DepthPrior {
  std::string name;                // what the drawing is called (see DrawingName)
  std::vector<std::string> words;  // the table's words found in it, in the name's order
  double factor = 1;               // the whole object's depth x factor
};

// The drawing's name: the root <svg>'s <title>, else its aria-label, else the file's stem
// (Document::source). Whitespace collapsed.
std::string DrawingName(const Document& doc);

// The words of a name, as the table keys them: split at anything not a letter or digit, at a
// lower-to-upper case change ("TrafficLight") and between letters and digits ("Fish1"); lower
// case; plural "-s" dropped ("rocks" -> "rock"; not "-ss", "-us", "-is", nor words of 3 letters); words shorter
// than 3 letters and numbers left out.
std::vector<std::string> NameWords(const std::string& name);

// The prior for a drawing called `name`: the geometric mean of its known words' factors (1 when
// none is known), within kDepthPriorRange.
DepthPrior LookUpDepthPrior(const std::string& name);

}  // namespace svg360
