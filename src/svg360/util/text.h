// Small text helpers shared by the writers (SVG, HTML).
#pragma once

#include <string>

namespace svg360 {

// Escapes & < > " for XML and HTML text and double-quoted attribute values.
std::string XmlEscape(const std::string& text);

}  // namespace svg360
