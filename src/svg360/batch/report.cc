#include "svg360/batch/report.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/text.h"

namespace fs = std::filesystem;

namespace svg360::batch {

namespace {

// Nearest-rank percentile of sorted values.
double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * sorted.size()));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

// A relative link from the page's folder, each path segment percent-encoded where needed.
std::string Link(const fs::path& target, const fs::path& page_dir) {
  const std::string relative = fs::relative(target, page_dir).generic_string();
  std::string out;
  static const char* kHex = "0123456789ABCDEF";
  for (const unsigned char c : relative) {
    if (std::isalnum(c) || std::strchr("/-_.~", c)) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

}  // namespace

BatchReport MergeLedgers(const std::vector<fs::path>& outdirs) {
  BatchReport report;
  std::map<std::string, ReportItem> by_key;
  std::map<std::string, fs::path> folder_of_key;
  for (const fs::path& outdir : outdirs) {
    if (!fs::is_directory(outdir)) throw InputError(outdir.string() + ": no such folder");
    const std::vector<LedgerEntry> entries = ReadLedgers(outdir);
    if (entries.empty()) throw InputError(outdir.string() + ": no batch ledger (batch*.jsonl) here");
    const std::map<std::string, LedgerEntry> latest = LatestByKey(entries);
    for (const auto& [key, entry] : latest) {
      const auto seen = folder_of_key.find(key);
      if (seen != folder_of_key.end() && seen->second != outdir) {
        throw InputError("item '" + key + "' is in the ledgers of both " + seen->second.string() + " and " + outdir.string());
      }
      folder_of_key[key] = outdir;
      by_key[key].entry = entry;
      by_key[key].outdir = outdir;
    }
    std::map<std::string, int> ok_runs;  // key + input + options hashes: the same work
    for (const LedgerEntry& e : entries) {
      ++by_key[e.key].attempts;
      if (e.status != "ok") continue;
      const int same = ++ok_runs[e.key + "\n" + e.input_sha256 + "\n" + e.options_sha256];
      by_key[e.key].ok_lines = std::max(by_key[e.key].ok_lines, same);
    }
  }
  std::vector<double> seconds;
  for (auto& [key, item] : by_key) {
    const LedgerEntry& e = item.entry;
    if (e.status == "ok") ++report.ok;
    if (e.status == "failed") ++report.failed;
    if (e.status == "skipped") ++report.skipped;
    if (e.status != "skipped") seconds.push_back(e.seconds);
    if (item.ok_lines > 1) ++report.done_twice;
    report.total_seconds += e.seconds;
    report.views += e.views;
    report.paths += e.paths;
    report.items.push_back(item);
  }
  std::sort(seconds.begin(), seconds.end());
  report.p50_seconds = Percentile(seconds, 50);
  report.p95_seconds = Percentile(seconds, 95);
  return report;
}

nlohmann::json BatchReport::ToJson() const {
  nlohmann::json failures = nlohmann::json::array();
  nlohmann::json status = nlohmann::json::object();
  for (const ReportItem& item : items) {
    if (item.entry.status != "ok") failures.push_back(item.entry.ToJson());
    status[item.entry.key] = item.entry.status + " " + item.entry.exit_class;
  }
  return {{"items", items.size()}, {"ok", ok},           {"failed", failed},
          {"skipped", skipped},    {"done_twice", done_twice},
          {"seconds", {{"p50", p50_seconds}, {"p95", p95_seconds}, {"total", total_seconds}}},
          {"views", views},        {"paths", paths},     {"failures", failures},
          {"status", status}};
}

std::string BatchReport::ToText() const {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%zu items: %d ok, %d failed, %d skipped; seconds per item p50 %.2f, p95 %.2f (%.1f in all); %d views, %d paths\n",
                items.size(), ok, failed, skipped, p50_seconds, p95_seconds, total_seconds, views, paths);
  out << line;
  if (done_twice > 0) out << "warning: " << done_twice << " items were ledgered ok more than once\n";
  for (const ReportItem& item : items) {
    if (item.entry.status == "ok") continue;
    out << "  " << item.entry.status << " " << item.entry.key << " (" << item.entry.exit_class << "): " << item.entry.message << "\n";
  }
  return out.str();
}

void WriteCatalogueHtml(const BatchReport& report, const fs::path& html_path) {
  const fs::path page_dir = fs::absolute(html_path).parent_path();
  std::ostringstream html;
  html << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>svg360 catalogue</title>\n"
       << "<style>body{font:14px system-ui,sans-serif;margin:24px;color:#222}"
          "ul.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(160px,1fr));gap:12px;list-style:none;padding:0}"
          "ul.grid li{border:1px solid #ddd;border-radius:6px;padding:8px;text-align:center}"
          "ul.grid img{width:144px;height:144px;object-fit:contain}"
          "ul.grid a{color:inherit;text-decoration:none;word-break:break-all}"
          "table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:4px 8px;text-align:left}"
          ".failed{color:#a00}</style></head><body>\n";
  html << "<h1>svg360 catalogue</h1>\n<p id=\"summary\">" << XmlEscape(report.ToText().substr(0, report.ToText().find('\n')))
       << "</p>\n";
  if (report.failed + report.skipped > 0) {
    html << "<h2 class=\"failed\">Not done</h2>\n<table id=\"failures\"><tr><th>item</th><th>status</th><th>class</th><th>message</th></tr>\n";
    for (const ReportItem& item : report.items) {
      if (item.entry.status == "ok") continue;
      html << "<tr><td>" << XmlEscape(item.entry.key) << "</td><td>" << item.entry.status << "</td><td>"
           << XmlEscape(item.entry.exit_class) << "</td><td>" << XmlEscape(item.entry.message) << "</td></tr>\n";
    }
    html << "</table>\n";
  }
  html << "<h2>Families</h2>\n<ul class=\"grid\" id=\"families\">\n";
  for (const ReportItem& item : report.items) {
    if (item.entry.status != "ok") continue;
    const fs::path family = fs::absolute(item.outdir / item.entry.key);
    char caption[64];
    std::snprintf(caption, sizeof caption, "%d views, %d paths, %.1f s", item.entry.views, item.entry.paths, item.entry.seconds);
    html << "<li><a href=\"" << Link(family / "index.html", page_dir) << "\"><img src=\""
         << Link(family / "turntable.svg", page_dir) << "\" alt=\"" << XmlEscape(item.entry.key)
         << "\" loading=\"lazy\"><br>" << XmlEscape(item.entry.key) << "</a><br><small>" << caption << "</small></li>\n";
  }
  html << "</ul>\n</body></html>\n";
  WriteFileAtomic(html_path, html.str());
}

}  // namespace svg360::batch
