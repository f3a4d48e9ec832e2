// --grid parsing: every malformed spec is refused with the reason.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "svg360/camera/camera.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}

double Number(const std::string& text, const std::string& spec) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (...) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) {
    throw InputError("--grid '" + spec + "': '" + text + "' is not a number");
  }
  return v;
}

// "A:B:STEP" or "A". `inclusive` includes B.
std::vector<double> Range(const std::string& text, bool inclusive, const std::string& spec, int max_views) {
  const auto parts = Split(text, ':');
  if (parts.size() == 1) return {Number(parts[0], spec)};
  if (parts.size() != 3) throw InputError("--grid '" + spec + "': a range is START:END:STEP, got '" + text + "'");
  const double a = Number(parts[0], spec), b = Number(parts[1], spec), step = Number(parts[2], spec);
  if (step <= 0) throw InputError("--grid '" + spec + "': the step must be positive");
  if (b < a) throw InputError("--grid '" + spec + "': END is below START in '" + text + "'");
  if ((b - a) / step > max_views) throw InputError("--grid '" + spec + "': more than " + std::to_string(max_views) + " views (limit --max-views)");
  std::vector<double> out;
  for (int i = 0;; ++i) {
    const double v = a + i * step;
    if (inclusive ? v > b + 1e-9 : v >= b - 1e-9) break;
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--grid '" + spec + "': the range '" + text + "' is empty");
  return out;
}

bool SameView(const ViewAngle& a, const ViewAngle& b) { return AngularDistanceDeg(a, b) < 1e-6; }

}  // namespace

std::vector<ViewAngle> ParseGrid(const std::string& spec, int max_views) {
  std::vector<ViewAngle> views;
  if (spec.empty() || spec == "default") {
    views = DefaultGrid();
  } else if (spec.find('=') != std::string::npos) {
    std::vector<double> yaws{0}, pitches{0};
    for (const std::string& item : Split(spec, ',')) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos) throw InputError("--grid '" + spec + "': expected KEY=RANGE, got '" + item + "'");
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (key == "yaw") {
        yaws = Range(value, false, spec, max_views);
      } else if (key == "pitch") {
        pitches = Range(value, true, spec, max_views);
      } else {
        throw InputError("--grid '" + spec + "': unknown key '" + key + "' (use yaw= and pitch=)");
      }
    }
    if (double(yaws.size()) * pitches.size() > max_views) throw InputError("--grid '" + spec + "': more than " + std::to_string(max_views) + " views (limit --max-views)");
    for (double pitch : pitches) {
      // At the poles every yaw is the same view: keep one.
      if (std::abs(std::abs(pitch) - 90) < 1e-9) {
        views.push_back({0, pitch});
        continue;
      }
      for (double yaw : yaws) views.push_back({yaw, pitch});
    }
  } else {
    for (const std::string& item : Split(spec, ';')) {
      const auto pair = Split(item, '/');
      if (pair.size() != 2) throw InputError("--grid '" + spec + "': expected YAW/PITCH, got '" + item + "'");
      views.push_back({Number(pair[0], spec), Number(pair[1], spec)});
    }
  }
  for (const ViewAngle& v : views) {
    if (v.pitch < -90 || v.pitch > 90) throw InputError("--grid '" + spec + "': pitch must be within -90..90");
  }
  // Drop repeats (keeping the first), then put the input view first.
  std::vector<ViewAngle> unique;
  for (const ViewAngle& v : views) {
    if (std::none_of(unique.begin(), unique.end(), [&](const ViewAngle& u) { return SameView(u, v); })) unique.push_back(v);
  }
  auto front = std::find_if(unique.begin(), unique.end(), [](const ViewAngle& v) { return SameView(v, ViewAngle{0, 0}); });
  if (front == unique.end()) {
    throw InputError("--grid '" + spec + "': the grid must contain the input view yaw 0 / pitch 0");
  }
  std::rotate(unique.begin(), front, front + 1);
  if (static_cast<int>(unique.size()) > max_views) {
    throw InputError("--grid '" + spec + "': " + std::to_string(unique.size()) + " views, over the limit of " +
                     std::to_string(max_views) + " (--max-views)");
  }
  return unique;
}

std::string GridSpec(const std::vector<ViewAngle>& views) {
  std::string spec;
  char pair[64];
  for (const ViewAngle& v : views) {
    std::snprintf(pair, sizeof pair, "%s%.17g/%.17g", spec.empty() ? "" : ";", v.yaw, v.pitch);
    spec += pair;
  }
  return spec;
}

}  // namespace svg360
