// Small text helpers shared by the writers (SVG, HTML) and the command line's parsers.
#pragma once

#include <cstddef>
#include <string>

namespace svg360 {

// Escapes & < > " for XML and HTML text and double-quoted attribute values.
std::string XmlEscape(const std::string& text);

// The number `text` starts with (std::stod: C locale, leading spaces); `used` receives how many
// characters it took, 0 when `text` does not start with a number (then the result is 0).
double LeadingNumber(const std::string& text, size_t& used);

}  // namespace svg360
