// The SVG input stage, part 1: read, parse (pugixml) and sanitize one SVG file.
//
// Sanitizing removes everything that could run code or reach outside the file: <script>,
// <foreignObject>, on* event attributes, and any reference that is not to the same document
// (href, url(...)) except data: images. Every drawable element gets a stable id so that it can
// be rendered alone (librsvg's render_layer) and named in every output view.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "svg360/util/enum_names.h"

namespace svg360 {

// Limits that keep hostile files from exhausting the machine; each refusal names the limit.
struct LoadOptions {
  // Largest input file accepted, in bytes (default 32 MiB).
  size_t max_file_bytes = size_t{32} << 20;
  // Most element nodes in the file (default 50 000).
  int max_elements = 50000;
  // Deepest element nesting (default 256 levels).
  int max_depth = 256;
  // Most elements after expanding every <use> reference ("billion laughs" guard; default 200 000).
  int64_t max_expanded_elements = 200000;
  // Largest canvas side in user units or px, and largest aspect ratio (default 1e6 and 1000).
  double max_dimension = 1e6;
  double max_aspect = 1000.0;

  void Check() const;
};

// How drawable elements become parts.
enum class PartMode {
  kElements,  // one part per drawable leaf element (path, rect, circle, ..., text, image, use)
  kGroups,    // one part per top-level <g> (and per top-level leaf outside any group)
};
inline constexpr EnumNames<PartMode, 2> kPartModeNames{{{PartMode::kElements, "elements"}, {PartMode::kGroups, "groups"}}};
inline std::string ToString(PartMode value) { return NameOf(kPartModeNames, value); }

struct DrawableElement {
  std::string id;    // author's id when unique, else p001, p002, ... in document order
  std::string tag;   // local element name, e.g. "path"
  std::string name;  // what the author called it (see Document::PartName)
  pugi::xml_node node;
};

class Document {
 public:
  std::string source;  // the file name, for messages
  std::string text;    // the input's bytes as read (an output folder keeps them: source/NAME)
  // The canvas: the viewBox in user units (or 0 0 width height when there is none).
  double view_x = 0, view_y = 0, view_width = 0, view_height = 0;
  std::vector<std::string> warnings;  // what sanitizing removed

  const pugi::xml_document& xml() const { return *xml_; }
  pugi::xml_document& xml() { return *xml_; }
  // The sanitized document as text (what librsvg renders).
  std::string Serialize() const;
  // Element by id (same-document references), or an empty node.
  pugi::xml_node FindById(std::string_view id) const;
  // Drawable elements in paint (document) order, grouped as `mode` asks.
  std::vector<DrawableElement> Drawables(PartMode mode) const;
  // The name a designer gave the drawable with this id, as their tool shows it, first found of:
  // its inkscape:label, a <title> child, aria-label, data-name; its own id when the author wrote
  // one that is not an editor's serial (path123, rect7, g12); the same labels on its nearest
  // named ancestor group (an Inkscape layer, an Illustrator group); its id. Whitespace is
  // collapsed, at most 120 bytes.
  std::string PartName(const std::string& id) const;

 private:
  friend Document ParseSvg(std::string_view, const std::string&, const LoadOptions&);
  std::shared_ptr<pugi::xml_document> xml_ = std::make_shared<pugi::xml_document>();
  std::map<std::string, std::string> names_;  // drawable id -> name, set by ParseSvg
};

// Parses SVG text. Throws InputError("<source>: <problem>") for anything unusable.
Document ParseSvg(std::string_view text, const std::string& source, const LoadOptions& options);
// Reads and parses a file (refusing files over options.max_file_bytes).
Document LoadSvgFile(const std::filesystem::path& path, const LoadOptions& options);

// A name as svg360 shows it: whitespace collapsed and trimmed, control characters dropped, cut at
// 120 bytes on a UTF-8 character boundary.
std::string CleanName(std::string_view text);

// The local name of an element ("svg:path" -> "path").
std::string LocalName(const pugi::xml_node& node);
// The target id of a same-document reference ("#a" -> "a"; "url(#a)" -> "a"), or "".
std::string ReferenceId(std::string_view value);
// href or xlink:href of a node.
pugi::xml_attribute HrefAttribute(const pugi::xml_node& node);

}  // namespace svg360
