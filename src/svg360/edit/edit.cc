#include "svg360/edit/edit.h"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <set>
#include <sstream>

#include "svg360/color/color.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/pipeline/viewer.h"
#include "svg360/refine/refine.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

Rgb ParseFill(const std::string& text, const std::string& what) {
  const auto c = ParseCssColor(text);
  if (!c || c->alpha < 1.0) throw InputError(what + ": '" + text + "' is not an opaque CSS colour");
  return c->rgb;
}

// The new colour of a path whose colour was `old`, when the part's colour goes from `from` to
// `to`: the same CIELAB offset, so a shaded part keeps its shading.
Rgb Recolor(Rgb old, Rgb from, Rgb to) {
  if (old == from) return to;
  const Lab o = ToLab(old), f = ToLab(from), t = ToLab(to);
  return ToRgb({std::clamp(o.L + t.L - f.L, 0.0, 100.0), o.a + t.a - f.a, o.b + t.b - f.b});
}

// A part group's name lives in data-name, inkscape:label and its <title> (see WriteViewSvg).
void RenameGroup(pugi::xml_node g, const std::string& name) {
  for (const char* attribute : {"data-name", "inkscape:label"}) {
    pugi::xml_attribute a = g.attribute(attribute);
    if (!a) a = g.append_attribute(attribute);
    a.set_value(name.c_str());
  }
  pugi::xml_node title = g.child("title");
  if (!title) title = g.prepend_child("title");
  title.text().set(name.c_str());
}

}  // namespace

PartEdit ParsePartEdit(const std::string& text) {
  const size_t colon = text.rfind(':', text.find('=') == std::string::npos ? std::string::npos : text.find('='));
  if (colon == std::string::npos || colon == 0) {
    throw InputError("--edit '" + text + "': expected ID:fill=COLOR, ID:remove or ID:rename=NAME");
  }
  PartEdit edit;
  edit.part = text.substr(0, colon);
  const std::string rest = text.substr(colon + 1);
  if (rest == "remove") {
    edit.action = PartEdit::Action::kRemove;
  } else if (rest.rfind("fill=", 0) == 0) {
    edit.action = PartEdit::Action::kFill;
    edit.value = rest.substr(5);
    ParseFill(edit.value, "--edit '" + text + "'");
  } else if (rest.rfind("rename=", 0) == 0 && rest.size() > 7) {
    edit.action = PartEdit::Action::kRename;
    edit.value = rest.substr(7);
  } else {
    throw InputError("--edit '" + text + "': expected ID:fill=COLOR, ID:remove or ID:rename=NAME");
  }
  return edit;
}

std::string ResolvePartId(const nlohmann::json& manifest, const std::string& wanted, const fs::path& folder) {
  std::vector<std::string> named;
  for (const nlohmann::json& p : manifest.value("parts", nlohmann::json::array())) {
    if (p.value("id", std::string()) == wanted) return wanted;
    if (p.value("name", std::string()) == wanted) named.push_back(p.value("id", std::string()));
  }
  if (named.size() == 1) return named[0];
  if (named.empty()) throw InputError(folder.string() + ": no part with id or name '" + wanted + "' (see manifest.json)");
  std::string ids;
  for (const std::string& id : named) ids += (ids.empty() ? "" : ", ") + id;
  throw InputError(folder.string() + ": " + std::to_string(named.size()) + " parts are named '" + wanted + "' (" + ids +
                   "): give the id");
}

nlohmann::json EditToJson(const PartEdit& edit) {
  switch (edit.action) {
    case PartEdit::Action::kFill: return {{"part", edit.part}, {"fill", edit.value}};
    case PartEdit::Action::kRename: return {{"part", edit.part}, {"rename", edit.value}};
    case PartEdit::Action::kRemove: break;
  }
  return {{"part", edit.part}, {"remove", true}};
}

std::vector<PartEdit> RecordedEdits(const nlohmann::json& manifest) {
  std::vector<PartEdit> edits;
  if (!manifest.contains("edits")) return edits;
  for (const nlohmann::json& j : manifest.at("edits")) {
    PartEdit e;
    e.part = j.value("part", std::string());
    if (j.contains("fill")) {
      e.action = PartEdit::Action::kFill;
      e.value = j.at("fill").get<std::string>();
    } else if (j.contains("rename")) {
      e.action = PartEdit::Action::kRename;
      e.value = j.at("rename").get<std::string>();
    } else {
      e.action = PartEdit::Action::kRemove;
    }
    edits.push_back(e);
  }
  return edits;
}

EditSummary EditFamily(const fs::path& folder, const std::vector<PartEdit>& requested) {
  const fs::path manifest_path = folder / "manifest.json";
  nlohmann::json manifest = ReadManifest(folder);
  std::map<std::string, nlohmann::json*> parts;
  for (auto& p : manifest["parts"]) parts[p["id"].get<std::string>()] = &p;
  std::vector<PartEdit> edits = requested;
  for (PartEdit& e : edits) e.part = ResolvePartId(manifest, e.part, folder);

  // Load every view, apply every edit in memory.
  EditSummary summary;
  std::map<std::string, std::string> new_files;  // relative path -> contents
  for (auto& view : manifest["views"]) {
    const std::string file = view["file"].get<std::string>();
    pugi::xml_document doc;
    if (!doc.load_file((folder / file).c_str())) throw InputError((folder / file).string() + ": cannot parse");
    bool changed = false;
    std::map<std::string, Rgb> current;  // each part's colour as the edits so far left it
    for (const auto& [id, p] : parts) current[id] = ParseFill((*p)["color"].get<std::string>(), manifest_path.string());
    for (const PartEdit& e : edits) {
      const std::string element_id = (*parts[e.part])["element"].get<std::string>();
      pugi::xml_node g = doc.find_node([&](const pugi::xml_node& n) { return element_id == n.attribute("id").value(); });
      if (!g) continue;
      changed = true;
      switch (e.action) {
        case PartEdit::Action::kRemove: {
          view["paths"] = view["paths"].get<int>() - int(std::distance(g.children("path").begin(), g.children("path").end()));
          g.parent().remove_child(g);
          auto& visible = view["parts_visible"];
          for (auto it = visible.begin(); it != visible.end(); ++it)
            if (*it == e.part) {
              visible.erase(it);
              break;
            }
          break;
        }
        case PartEdit::Action::kRename: RenameGroup(g, e.value); break;
        case PartEdit::Action::kFill: {
          const Rgb from = current[e.part];
          const Rgb to = ParseFill(e.value, "--fill");
          current[e.part] = to;
          // A part drawn with a gradient keeps it: its stops move as its colour does.
          for (pugi::xml_node gradient : g.children()) {
            const std::string name = gradient.name();
            if (name != "linearGradient" && name != "radialGradient") continue;
            for (pugi::xml_node stop : gradient.children("stop")) {
              pugi::xml_attribute color = stop.attribute("stop-color");
              const auto old = ParseCssColor(color.value());
              color.set_value(ToHex(Recolor(old ? old->rgb : from, from, to)).c_str());
            }
          }
          for (pugi::xml_node path : g.children("path")) {
            if (std::string_view(path.attribute("fill").value()).rfind("url(", 0) == 0) {
              ++summary.paths_changed;  // its gradient's stops changed above
              continue;
            }
            // A line family's paths are stroked, not filled: their stroke takes the colour.
            const bool stroked = std::string(path.attribute("fill").value()) == "none" && path.attribute("stroke");
            pugi::xml_attribute paint = path.attribute(stroked ? "stroke" : "fill");
            const auto old = ParseCssColor(paint.value());
            paint.set_value(ToHex(Recolor(old ? old->rgb : from, from, to)).c_str());
            ++summary.paths_changed;
          }
          break;
        }
      }
    }
    if (changed) {
      std::ostringstream out;
      doc.save(out, "  ", pugi::format_default | pugi::format_no_declaration);
      new_files[file] = out.str();
      ++summary.views_changed;
    }
  }
  // Manifest.
  for (const PartEdit& e : edits) {
    nlohmann::json& p = *parts[e.part];
    if (e.action == PartEdit::Action::kFill) p["color"] = ToHex(ParseFill(e.value, "--fill"));
    if (e.action == PartEdit::Action::kRename) p["name"] = e.value;
    if (e.action == PartEdit::Action::kRemove) p["removed"] = true;
    manifest["edits"].push_back(EditToJson(e));  // what a re-lift applies again (RecordedEdits)
  }
  new_files["manifest.json"] = manifest.dump(2) + "\n";
  std::vector<std::string> all_views;
  for (const auto& view : manifest["views"]) {
    const std::string file = view["file"].get<std::string>();
    all_views.push_back(new_files.count(file) ? new_files[file] : ReadFileLimited(folder / file, size_t{256} << 20));
  }

  // Atomic: a complete copy of the folder with the new files, swapped in at the end.
  AtomicOutputDir out(folder, /*force=*/true);
  fs::copy(folder, out.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  for (const auto& [file, contents] : new_files) {
    std::ofstream f(out.path() / file, std::ios::binary | std::ios::trunc);
    f << contents;
    if (!f) throw std::runtime_error("cannot write " + (out.path() / file).string());
  }
  WriteFamilyPages(out.path(), manifest, all_views);  // the viewer and turntable embed the views
  out.Commit();
  return summary;
}

}  // namespace svg360
