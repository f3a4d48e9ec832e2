// The spatially sequential schedule and the spatial memory selector (SVG360 §3.2, eq. 1-2).
#include <algorithm>
#include <numeric>

#include "svg360/segment/segment.h"
#include "svg360/segment/segment_internal.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {

std::vector<std::vector<double>> DistanceMatrix(const std::vector<ViewAngle>& views) {
  std::vector<std::vector<double>> d(views.size(), std::vector<double>(views.size(), 0));
  for (size_t i = 0; i < views.size(); ++i)
    for (size_t j = i + 1; j < views.size(); ++j) d[i][j] = d[j][i] = AngularDistanceDeg(views[i], views[j]);
  return d;
}

}  // namespace

double TourLengthDeg(const std::vector<ViewAngle>& views, const std::vector<int>& order) {
  double length = 0;
  for (size_t i = 1; i < order.size(); ++i) length += AngularDistanceDeg(views[order[i - 1]], views[order[i]]);
  return length;
}

std::vector<int> NearestNeighbourSchedule(const std::vector<ViewAngle>& views) {
  const auto d = DistanceMatrix(views);
  std::vector<int> order;
  if (views.empty()) return order;
  std::vector<bool> visited(views.size(), false);
  order.push_back(0);
  visited[0] = true;
  while (order.size() < views.size()) {
    const int from = order.back();
    int best = -1;
    for (size_t j = 0; j < views.size(); ++j) {
      if (visited[j]) continue;
      // Strictly smaller wins, so ties go to the lower index: the schedule is deterministic.
      if (best < 0 || d[from][j] < d[from][best] - 1e-9) best = int(j);
    }
    visited[best] = true;
    order.push_back(best);
  }
  return order;
}

std::vector<int> SpatialSchedule(const std::vector<ViewAngle>& views) {
  std::vector<int> order = NearestNeighbourSchedule(views);
  const auto d = DistanceMatrix(views);
  const int n = static_cast<int>(order.size());
  auto edge = [&](int a, int b) { return (a < 0 || b < 0 || a >= n || b >= n) ? 0.0 : d[order[a]][order[b]]; };
  bool improved = true;
  while (improved) {
    improved = false;
    // 2-opt on an open path whose first view is fixed: reversing order[i..j] replaces the edges
    // (i-1, i) and (j, j+1) by (i-1, j) and (i, j+1).
    for (int i = 1; i < n - 1; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double before = edge(i - 1, i) + edge(j, j + 1);
        const double after = d[order[i - 1]][order[j]] + (j + 1 < n ? d[order[i]][order[j + 1]] : 0.0);
        if (after < before - 1e-9) {
          std::reverse(order.begin() + i, order.begin() + j + 1);
          improved = true;
        }
      }
    }
    // Or-opt: move a run of 1-3 views (either way round) to another place, which 2-opt alone
    // cannot do when the run belongs between two views far down the path.
    for (int length = 1; length <= 3 && !improved; ++length) {
      for (int i = 1; i + length <= n && !improved; ++i) {
        const int j = i + length - 1;  // run = order[i..j]
        const double removed = edge(i - 1, i) + edge(j, j + 1) - (j + 1 < n ? d[order[i - 1]][order[j + 1]] : 0.0);
        std::vector<int> run(order.begin() + i, order.begin() + j + 1);
        std::vector<int> rest(order.begin(), order.begin() + i);
        rest.insert(rest.end(), order.begin() + j + 1, order.end());
        for (int k = 0; k < int(rest.size()) && !improved; ++k) {  // insert after rest[k]
          if (k == i - 1) continue;
          const double next_gap = k + 1 < int(rest.size()) ? d[rest[k]][rest[k + 1]] : 0.0;
          for (bool reversed : {false, true}) {
            const int first = reversed ? run.back() : run.front(), last = reversed ? run.front() : run.back();
            const double added = d[rest[k]][first] + (k + 1 < int(rest.size()) ? d[last][rest[k + 1]] : 0.0) - next_gap;
            if (added < removed - 1e-9) {
              if (reversed) std::reverse(run.begin(), run.end());
              rest.insert(rest.begin() + k + 1, run.begin(), run.end());
              order = rest;
              improved = true;
              break;
            }
          }
        }
      }
    }
  }
  return order;
}

std::vector<int> SelectMemory(const std::vector<ViewAngle>& views, const std::vector<int>& processed, int target,
                              int k, double radius_deg) {
  CheckInvariant(target >= 0 && target < int(views.size()), "SelectMemory: target out of range");
  std::vector<std::pair<double, int>> candidates;
  for (int p : processed) {
    if (p == target) continue;
    candidates.push_back({AngularDistanceDeg(views[p], views[target]), p});
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<int> memory;
  for (const auto& [distance, view] : candidates) {
    if (int(memory.size()) >= k || distance > radius_deg + 1e-9) break;
    memory.push_back(view);
  }
  if (memory.empty() && !candidates.empty()) memory.push_back(candidates.front().second);
  return memory;
}

}  // namespace svg360
