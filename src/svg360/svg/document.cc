#include "svg360/svg/document.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace svg360 {

namespace {

// Containers whose content is only drawn when referenced, never in place.
const std::set<std::string> kNonRendered = {
    "defs",  "clipPath", "mask", "pattern", "symbol", "marker", "linearGradient", "radialGradient",
    "filter", "style",   "title", "desc",   "metadata", "font", "font-face", "cursor"};
// Leaf elements that paint something.
const std::set<std::string> kDrawable = {"path",    "rect",     "circle", "ellipse", "line",
                                         "polyline", "polygon", "text",   "image",   "use"};
// Elements removed outright.
const std::set<std::string> kForbidden = {"script", "foreignObject", "handler", "listener",
                                          "iframe", "embed",         "object"};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsLocalReference(std::string_view value) {
  size_t i = 0;
  while (i < value.size() && std::isspace(static_cast<unsigned char>(value[i]))) ++i;
  return i < value.size() && value[i] == '#';
}

// True when every url(...) in `value` points into the same document.
bool UrlsAreLocal(std::string_view value) {
  const std::string lower = Lower(std::string(value));
  size_t pos = 0;
  while ((pos = lower.find("url(", pos)) != std::string::npos) {
    size_t i = pos + 4;
    while (i < lower.size() && (std::isspace(static_cast<unsigned char>(lower[i])) || lower[i] == '\'' ||
                                lower[i] == '"'))
      ++i;
    if (i >= lower.size() || lower[i] != '#') return false;
    pos = i;
  }
  return lower.find("@import") == std::string::npos;
}

std::vector<double> ParseNumberList(std::string_view text) {
  std::string s(text);
  std::replace(s.begin(), s.end(), ',', ' ');
  std::istringstream in(s);
  std::vector<double> out;
  double v;
  while (in >> v) out.push_back(v);
  return out;
}

// A length attribute in px; nullopt for percentages, empty or unparsable values.
std::optional<double> ParseLengthPx(const char* text) {
  if (!text || !*text) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || !std::isfinite(v)) return std::nullopt;
  std::string unit = Lower(std::string(end));
  unit.erase(std::remove_if(unit.begin(), unit.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }),
             unit.end());
  if (unit.empty() || unit == "px") return v;
  if (unit == "pt") return v * 96.0 / 72.0;
  if (unit == "pc") return v * 16.0;
  if (unit == "mm") return v * 96.0 / 25.4;
  if (unit == "cm") return v * 96.0 / 2.54;
  if (unit == "in") return v * 96.0;
  if (unit == "em") return v * 16.0;
  if (unit == "ex") return v * 8.0;
  return std::nullopt;  // %, or garbage
}

struct Sanitizer {
  const std::string& source;
  const LoadOptions& options;
  std::vector<std::string>& warnings;
  int removed_elements = 0;

  void Warn(const std::string& message) {
    if (warnings.size() < 50) warnings.push_back(message);
  }

  void Run(pugi::xml_node root) {
    // Iterative walk: nesting depth is checked before this runs, but no recursion is needed.
    std::vector<pugi::xml_node> stack{root};
    while (!stack.empty()) {
      pugi::xml_node node = stack.back();
      stack.pop_back();
      for (pugi::xml_node child = node.first_child(); child;) {
        pugi::xml_node next = child.next_sibling();
        if (child.type() == pugi::node_element) {
          const std::string name = LocalName(child);
          if (kForbidden.count(name)) {
            Warn("removed <" + name + ">");
            node.remove_child(child);
          } else if (name == "style" && !UrlsAreLocal(child.text().get())) {
            Warn("removed a <style> that references external resources");
            node.remove_child(child);
          } else {
            SanitizeAttributes(child, name);
            stack.push_back(child);
          }
        } else if (child.type() == pugi::node_pi || child.type() == pugi::node_doctype) {
          node.remove_child(child);
        }
        child = next;
      }
    }
  }

  void SanitizeAttributes(pugi::xml_node node, const std::string& name) {
    for (pugi::xml_attribute attr = node.first_attribute(); attr;) {
      pugi::xml_attribute next = attr.next_attribute();
      const std::string attr_name = Lower(attr.name());
      const std::string_view value = attr.value();
      bool remove = false;
      if (attr_name.rfind("on", 0) == 0) {
        Warn("removed event attribute " + attr_name + " on <" + name + ">");
        remove = true;
      } else if (attr_name == "href" || attr_name == "xlink:href" ||
                 (attr_name.size() > 5 && attr_name.substr(attr_name.size() - 5) == ":href")) {
        const bool data_image = name == "image" && Lower(std::string(value.substr(0, 5))) == "data:";
        if (!IsLocalReference(value) && !data_image) {
          Warn("removed external reference " + std::string(value.substr(0, 80)) + " on <" + name + ">");
          remove = true;
        }
      } else if (!UrlsAreLocal(value)) {
        Warn("removed attribute " + attr_name + " with an external url() on <" + name + ">");
        remove = true;
      }
      if (remove) node.remove_attribute(attr);
      attr = next;
    }
  }
};

// Depth and element count, iteratively (a 10 000-deep file must not overflow the stack).
void CheckTreeLimits(const pugi::xml_node& root, const std::string& source, const LoadOptions& options) {
  int elements = 0;
  std::vector<std::pair<pugi::xml_node, int>> stack{{root, 1}};
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    ++elements;
    if (elements > options.max_elements) {
      throw InputError(source + ": more than " + std::to_string(options.max_elements) +
                       " elements (limit --max-elements)");
    }
    if (depth > options.max_depth) {
      throw InputError(source + ": elements nested deeper than " + std::to_string(options.max_depth) +
                       " levels (limit --max-depth)");
    }
    for (pugi::xml_node child = node.first_child(); child; child = child.next_sibling()) {
      if (child.type() == pugi::node_element) stack.push_back({child, depth + 1});
    }
  }
}

// Counts the elements a renderer would instantiate with every <use> expanded, refusing cycles
// and counts above the limit. Memoised, so a "billion laughs" chain costs linear time.
class UseExpansion {
 public:
  UseExpansion(const Document& doc, const LoadOptions& options) : doc_(doc), options_(options) {}

  int64_t Count(pugi::xml_node node, int depth) {
    if (depth > options_.max_depth * 2) {
      throw InputError(doc_.source + ": <use> references nested too deeply");
    }
    const auto key = node.internal_object();
    if (auto it = memo_.find(key); it != memo_.end()) return it->second;
    if (active_.count(key)) {
      throw InputError(doc_.source + ": <use> reference cycle through #" +
                       std::string(node.attribute("id").value()));
    }
    active_.insert(key);
    int64_t total = 1;
    for (pugi::xml_node child = node.first_child(); child; child = child.next_sibling()) {
      if (child.type() == pugi::node_element) total = Saturate(total + Count(child, depth + 1));
    }
    if (LocalName(node) == "use") {
      const std::string target_id = ReferenceId(HrefAttribute(node).value());
      if (!target_id.empty()) {
        pugi::xml_node target = doc_.FindById(target_id);
        if (target) total = Saturate(total + Count(target, depth + 1));
      }
    }
    active_.erase(key);
    memo_[key] = total;
    if (total > options_.max_expanded_elements) {
      throw InputError(doc_.source + ": <use> references expand to more than " +
                       std::to_string(options_.max_expanded_elements) + " elements (limit --max-expanded)");
    }
    return total;
  }

 private:
  static int64_t Saturate(int64_t v) { return std::min<int64_t>(v, int64_t{1} << 60); }
  const Document& doc_;
  const LoadOptions& options_;
  std::unordered_map<const void*, int64_t> memo_;
  std::unordered_set<const void*> active_;
};

bool IsRenderedContainer(const std::string& name) {
  return name == "g" || name == "a" || name == "switch" || name == "svg";
}

bool IsDisplayNone(const pugi::xml_node& node) {
  if (std::string_view(node.attribute("display").value()) == "none") return true;
  const std::string style = node.attribute("style").value();
  std::string compact;
  for (char c : style)
    if (!std::isspace(static_cast<unsigned char>(c))) compact += static_cast<char>(std::tolower(c));
  return compact.find("display:none") != std::string::npos;
}

}  // namespace

void LoadOptions::Check() const {
  CheckOption(max_file_bytes > 0, "--max-file-bytes", "must be positive");
  CheckOption(max_elements > 0, "--max-elements", "must be positive");
  CheckOption(max_depth > 0, "--max-depth", "must be positive");
  CheckOption(max_expanded_elements > 0, "--max-expanded", "must be positive");
  CheckOption(max_dimension > 0 && max_aspect >= 1, "canvas limits", "must be positive");
}

std::string LocalName(const pugi::xml_node& node) {
  std::string name = node.name();
  const size_t colon = name.find(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

std::string ReferenceId(std::string_view value) {
  std::string s(value);
  const size_t hash = s.find('#');
  if (hash == std::string::npos) return "";
  std::string id = s.substr(hash + 1);
  while (!id.empty() && (id.back() == ')' || id.back() == '\'' || id.back() == '"' ||
                         std::isspace(static_cast<unsigned char>(id.back()))))
    id.pop_back();
  return id;
}

pugi::xml_attribute HrefAttribute(const pugi::xml_node& node) {
  pugi::xml_attribute a = node.attribute("href");
  return a ? a : node.attribute("xlink:href");
}

std::string Document::Serialize() const {
  std::ostringstream out;
  xml_->save(out, "", pugi::format_raw | pugi::format_no_declaration);
  return out.str();
}

pugi::xml_node Document::FindById(std::string_view id) const {
  if (id.empty()) return {};
  return xml_->find_node([&](const pugi::xml_node& n) {
    return n.type() == pugi::node_element && id == n.attribute("id").value();
  });
}

std::vector<DrawableElement> Document::Drawables(PartMode mode) const {
  std::vector<DrawableElement> out;
  const pugi::xml_node root = xml_->document_element();
  // Explicit stack in reverse child order gives document order without recursion.
  std::vector<std::pair<pugi::xml_node, int>> stack;
  for (pugi::xml_node c = root.last_child(); c; c = c.previous_sibling()) stack.push_back({c, 1});
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    if (node.type() != pugi::node_element || IsDisplayNone(node)) continue;
    const std::string name = LocalName(node);
    if (kNonRendered.count(name)) continue;
    const bool group_part = mode == PartMode::kGroups && depth == 1 && IsRenderedContainer(name);
    if (kDrawable.count(name) || group_part) {
      const std::string id = node.attribute("id").value();
      out.push_back({id, name, PartName(id), node});
      continue;
    }
    if (IsRenderedContainer(name)) {
      for (pugi::xml_node c = node.last_child(); c; c = c.previous_sibling()) stack.push_back({c, depth + 1});
    }
  }
  return out;
}

std::string CleanName(std::string_view text) {
  std::string out;
  bool space = false;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) continue;  // control characters
    if (space) out += ' ';
    space = false;
    out += c;
  }
  if (out.size() > 120) {
    size_t cut = 120;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
    out.resize(cut);
  }
  return out;
}

namespace {

// What a designer's tool shows as an element's name: inkscape:label, a <title> child,
// aria-label, data-name (Illustrator's name when it is not a valid id). Empty when none.
std::string LabelOf(const pugi::xml_node& node) {
  if (std::string label = CleanName(node.attribute("inkscape:label").value()); !label.empty()) return label;
  for (pugi::xml_node child : node.children()) {
    if (child.type() == pugi::node_element && LocalName(child) == "title") {
      if (std::string title = CleanName(child.text().get()); !title.empty()) return title;
    }
  }
  for (const char* attribute : {"aria-label", "data-name"}) {
    if (std::string label = CleanName(node.attribute(attribute).value()); !label.empty()) return label;
  }
  return "";
}

// An id an editor made up rather than a person: path123, rect-7, g12, circle3_1, layer1.
bool IsEditorSerialId(const std::string& id) {
  static const std::regex serial("(path|rect|circle|ellipse|line|polyline|polygon|text|tspan|image|use|g|svg|layer)[-_]?[0-9][0-9_-]*",
                                 std::regex::icase);
  return std::regex_match(id, serial);
}

// Name of a drawable (see Document::PartName); `author_id` tells whether its id is the author's.
std::string NameDrawable(const pugi::xml_node& node, bool author_id) {
  if (std::string label = LabelOf(node); !label.empty()) return label;
  const std::string id = node.attribute("id").value();
  if (author_id && !IsEditorSerialId(id)) return CleanName(id);
  for (pugi::xml_node up = node.parent(); up && up.parent() && up.parent().type() == pugi::node_element; up = up.parent())
    if (std::string label = LabelOf(up); !label.empty()) return label;
  return id;
}

}  // namespace

std::string Document::PartName(const std::string& id) const {
  const auto it = names_.find(id);
  return it != names_.end() ? it->second : id;
}

Document ParseSvg(std::string_view text, const std::string& source, const LoadOptions& options) {
  Document doc;
  doc.source = source;
  doc.text = std::string(text);
  if (std::all_of(text.begin(), text.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); })) {
    throw InputError(source + ": empty file");
  }
  // parse_default has no DOCTYPE/entity expansion beyond the five XML entities, and no PIs.
  const pugi::xml_parse_result result =
      doc.xml_->load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_auto);
  if (!result) {
    throw InputError(source + ": not valid XML (" + result.description() + " at byte " +
                     std::to_string(result.offset) + ")");
  }
  pugi::xml_node root = doc.xml_->document_element();
  if (!root) throw InputError(source + ": no root element");
  if (LocalName(root) != "svg") {
    throw InputError(source + ": not an SVG document (root element is <" + std::string(root.name()) + ">)");
  }
  CheckTreeLimits(root, source, options);

  Sanitizer sanitizer{source, options, doc.warnings};
  sanitizer.SanitizeAttributes(root, "svg");
  sanitizer.Run(root);
  for (const auto& w : doc.warnings) spdlog::warn("{}: {}", source, w);

  UseExpansion(doc, options).Count(root, 0);

  // Canvas size: viewBox, else width/height.
  const std::vector<double> vb = ParseNumberList(root.attribute("viewBox").value());
  if (vb.size() == 4) {
    doc.view_x = vb[0];
    doc.view_y = vb[1];
    doc.view_width = vb[2];
    doc.view_height = vb[3];
  } else {
    const auto w = ParseLengthPx(root.attribute("width").value());
    const auto h = ParseLengthPx(root.attribute("height").value());
    if (!w || !h) throw InputError(source + ": the document has no size (no viewBox and no width/height)");
    doc.view_width = *w;
    doc.view_height = *h;
  }
  const double w = doc.view_width, h = doc.view_height;
  if (!(std::isfinite(w) && std::isfinite(h)) || w <= 0 || h <= 0) {
    throw InputError(source + ": the canvas size must be positive (got " + std::to_string(w) + " x " +
                     std::to_string(h) + ")");
  }
  if (w > options.max_dimension || h > options.max_dimension ||
      std::max(w / h, h / w) > options.max_aspect || !std::isfinite(doc.view_x) || !std::isfinite(doc.view_y)) {
    throw InputError(source + ": absurd canvas size " + std::to_string(w) + " x " + std::to_string(h));
  }

  // Stable ids: keep the author's id when it is unique, else p001, p002, ... in document order.
  std::unordered_map<std::string, int> id_count;
  for (pugi::xpath_node xn : doc.xml_->select_nodes("//*[@id]")) id_count[xn.node().attribute("id").value()]++;
  std::unordered_set<std::string> used;
  int next = 1;
  auto assign = [&](pugi::xml_node node) {
    pugi::xml_attribute id = node.attribute("id");
    const std::string current = id ? id.value() : "";
    if (!current.empty() && id_count[current] == 1 && !used.count(current)) {
      used.insert(current);
      return true;  // the author's id
    }
    std::string fresh;
    do {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "p%03d", next++);
      fresh = buffer;
    } while (id_count.count(fresh) || used.count(fresh));
    used.insert(fresh);
    if (!id) id = node.append_attribute("id");
    id.set_value(fresh.c_str());
    return false;
  };
  for (PartMode mode : {PartMode::kElements, PartMode::kGroups}) {
    for (const DrawableElement& d : doc.Drawables(mode)) {
      if (used.count(d.node.attribute("id").value())) continue;
      const bool author_id = assign(d.node);
      doc.names_[d.node.attribute("id").value()] = NameDrawable(d.node, author_id);
    }
  }
  return doc;
}

Document LoadSvgFile(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string text = ReadFileLimited(path, options.max_file_bytes);
  return ParseSvg(text, path.string(), options);
}

}  // namespace svg360
