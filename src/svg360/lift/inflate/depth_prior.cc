#include "svg360/lift/inflate/depth_prior.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>

#include "svg360/svg/document.h"

namespace svg360 {

namespace {

struct DepthPriorTable {
  std::map<std::string, double> word_log_factor;  // word -> log of its depth factor
};

// The fitted table (written by scripts/fit-depth-prior.py from the corpus' train packs).
const DepthPriorTable& Table() {
  static const DepthPriorTable table = [] {
    DepthPriorTable t;
#include "svg360/lift/inflate/depth_prior_table.inc"
    return t;
  }();
  return table;
}

// The word as the table keys it, or "" when it is left out.
std::string TableWord(std::string word) {
  const bool number = std::all_of(word.begin(), word.end(), [](unsigned char c) { return std::isdigit(c); });
  if (number || word.size() < 3) return "";
  for (char& c : word) c = char(std::tolower(static_cast<unsigned char>(c)));
  const char before_s = word.size() > 3 && word.back() == 's' ? word[word.size() - 2] : 's';
  if (before_s != 's' && before_s != 'u' && before_s != 'i') word.pop_back();  // rocks; not grass, cactus, axis
  return word;
}

}  // namespace

std::string DrawingName(const Document& doc) {
  const pugi::xml_node root = doc.xml().document_element();
  for (const pugi::xml_node& child : root.children())
    if (LocalName(child) == "title") {
      const std::string title = CleanName(child.text().get());
      if (!title.empty()) return title;
    }
  if (const std::string label = CleanName(root.attribute("aria-label").value()); !label.empty()) return label;
  return std::filesystem::path(doc.source).stem().string();
}

std::vector<std::string> NameWords(const std::string& name) {
  std::vector<std::string> words;
  std::string current;
  auto flush = [&] {
    if (std::string w = TableWord(current); !w.empty()) words.push_back(w);
    current.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!current.empty()) {
      const unsigned char prev = static_cast<unsigned char>(current.back());
      const bool case_change = std::islower(prev) && std::isupper(c);
      const bool digit_change = bool(std::isdigit(prev)) != bool(std::isdigit(c));
      if (case_change || digit_change) flush();
    }
    current += char(c);
  }
  flush();
  return words;
}

DepthPrior LookUpDepthPrior(const std::string& name) {
  const DepthPriorTable& table = Table();
  DepthPrior prior;
  prior.name = name;
  double sum = 0;
  for (const std::string& word : NameWords(name))
    if (const auto it = table.word_log_factor.find(word); it != table.word_log_factor.end()) {
      prior.words.push_back(word);
      sum += it->second;
    }
  if (!prior.words.empty())
    prior.factor = std::clamp(std::exp(sum / double(prior.words.size())), kDepthPriorRange[0], kDepthPriorRange[1]);
  return prior;
}

}  // namespace svg360
