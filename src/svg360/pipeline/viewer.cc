#include "svg360/pipeline/viewer.h"

#include <algorithm>
#include <pugixml.hpp>
#include <fstream>
#include <sstream>
#include <string_view>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

extern const char* const kViewerTemplate;

std::string Base64(const std::vector<uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = (uint32_t(bytes[i]) << 16) | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

std::string ViewerHtml(const nlohmann::json& manifest, const std::vector<std::string>& views,
                       const std::vector<uint8_t>& input_png) {
  nlohmann::json data = {{"manifest", manifest}, {"views", views},
                         {"input_png", "data:image/png;base64," + Base64(input_png)}};
  const std::string json = data.dump();
  const std::string_view page = kViewerTemplate, marker = "/*SVG360_DATA*/";
  const size_t at = page.find(marker);
  CheckInvariant(at != std::string_view::npos, "viewer template has no data marker");
  // Built in one pass: replacing each "</" in place moved the rest of a 4 MB string every time
  // (about a thousand times for 51 views).
  std::string html;
  html.reserve(page.size() + json.size() + json.size() / 32);
  html.append(page.substr(0, at));
  for (size_t from = 0;;) {
    // Inside <script>, "</" would end the element early; "<\/" is the same JSON string.
    const size_t pos = json.find("</", from);
    if (pos == std::string::npos) {
      html.append(json, from);
      break;
    }
    html.append(json, from, pos - from).append("<\\/");
    from = pos + 2;
  }
  html.append(page.substr(at + marker.size()));
  return html;
}

std::string TurntableSvg(const std::vector<std::string>& frames, double seconds_per_frame) {
  std::ostringstream out;
  const double total = seconds_per_frame * std::max<size_t>(1, frames.size());
  pugi::xml_document first;
  const pugi::xml_node root =
      !frames.empty() && first.load_string(frames[0].c_str()) ? first.document_element() : pugi::xml_node();
  auto attribute = [&](const char* name) {
    const char* value = root.attribute(name).value();
    return std::string(*value ? value : "0 0 512 512");
  };
  // The frames' part groups keep their names (inkscape:label), so the prefix is declared here.
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" viewBox=\""
      << attribute("viewBox") << "\"";
  for (const char* name : {"width", "height"}) {
    if (*root.attribute(name).value()) out << " " << name << "=\"" << root.attribute(name).value() << "\"";
  }
  out << ">\n";
  for (size_t i = 0; i < frames.size(); ++i) {
    pugi::xml_document doc;
    if (!doc.load_string(frames[i].c_str())) continue;
    out << "  <g visibility=\"" << (i == 0 ? "visible" : "hidden") << "\">\n";
    // Discrete visibility animation: frame i is visible during [i, i+1) / N of the cycle.
    const double a = double(i) / frames.size(), b = double(i + 1) / frames.size();
    out << "    <animate attributeName=\"visibility\" calcMode=\"discrete\" dur=\"" << FormatNumber(total, 3)
        << "s\" repeatCount=\"indefinite\" values=\"" << (i == 0 ? "visible;hidden" : "hidden;visible;hidden")
        << "\" keyTimes=\"" << (i == 0 ? "0;" + FormatNumber(b, 4) : "0;" + FormatNumber(a, 4) + ";" + FormatNumber(b, 4))
        << "\"/>\n";
    for (pugi::xml_node g : doc.document_element().children("g")) {
      const std::string id = g.attribute("id").value();
      g.remove_attribute("id");
      g.prepend_attribute("class").set_value(id.c_str());
      std::ostringstream part;
      g.print(part, "", pugi::format_raw);
      out << "    " << part.str() << "\n";
    }
    out << "  </g>\n";
  }
  out << "</svg>\n";
  return out.str();
}

void WriteFamilyPages(const std::filesystem::path& folder, const nlohmann::json& manifest,
                      const std::vector<std::string>& views) {
  const std::string png = ReadFileLimited(folder / "input.png", size_t{256} << 20);
  WriteFile(folder / "index.html", ViewerHtml(manifest, views, std::vector<uint8_t>(png.begin(), png.end())));
  std::vector<std::string> ring;
  std::vector<std::pair<double, size_t>> order;
  for (size_t i = 0; i < views.size(); ++i) {
    if (manifest["views"][i]["pitch"].get<double>() == 0) order.push_back({manifest["views"][i]["yaw"].get<double>(), i});
  }
  std::sort(order.begin(), order.end());
  for (const auto& [yaw, i] : order) ring.push_back(views[i]);
  WriteFile(folder / "turntable.svg", TurntableSvg(ring));
}

}  // namespace svg360
