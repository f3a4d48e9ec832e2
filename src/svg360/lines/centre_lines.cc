#include "svg360/lines/centre_lines.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/util/opencv_extra.h"

namespace svg360::lines_internal {

namespace {

// The 8-neighbours of `p` on the skeleton, 4-neighbours first (a walk along a staircase then
// visits every pixel of it).
std::vector<cv::Point> SkeletonNeighbours(const cv::Mat& skeleton, cv::Point p) {
  static const cv::Point kOrder[] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  std::vector<cv::Point> out;
  for (const cv::Point& d : kOrder) {
    const cv::Point q = p + d;
    if (q.x >= 0 && q.y >= 0 && q.x < skeleton.cols && q.y < skeleton.rows && skeleton.at<uint8_t>(q)) out.push_back(q);
  }
  return out;
}

// The crossing number of `p`: how many separate runs of skeleton pixels its 8-neighbourhood
// holds (1 at an end, 2 along a line, 3 or more at a junction) — unlike the neighbour count it
// is 2 on the staircases thinning leaves.
int CrossingNumber(const cv::Mat& skeleton, cv::Point p) {
  static const cv::Point kCycle[] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  auto on = [&](int k) {
    const cv::Point q = p + kCycle[k % 8];
    return q.x >= 0 && q.y >= 0 && q.x < skeleton.cols && q.y < skeleton.rows && skeleton.at<uint8_t>(q) != 0;
  };
  int runs = 0;
  for (int k = 0; k < 8; ++k) runs += on(k) && !on(k + 1);
  return runs;
}

struct Branch {
  std::vector<cv::Point> pixels;  // from node `a` to node `b` (both included)
  int a = -1, b = -1;             // node indices; -1 on a loop
  bool removed = false;
};

// Node pixels (ends and junctions) by position; the value is the node: a junction is often a
// cluster of touching pixels, all one node.
using NodeIndex = std::map<std::pair<int, int>, int>;

int NodeOf(const NodeIndex& nodes, cv::Point p) {
  auto it = nodes.find({p.x, p.y});
  return it == nodes.end() ? -1 : it->second;
}

// Walks from node pixel `start` through `first` until it reaches a node pixel: of another node,
// or of its own after it has left it (a loop), or it runs into pixels already walked.
Branch WalkBranch(const cv::Mat& skeleton, const NodeIndex& nodes, cv::Mat& visited, cv::Point start, cv::Point first) {
  Branch branch;
  branch.pixels = {start};
  branch.a = NodeOf(nodes, start);
  cv::Point previous = start, current = first;
  while (true) {
    branch.pixels.push_back(current);
    if (NodeOf(nodes, current) >= 0) {
      branch.b = NodeOf(nodes, current);
      break;
    }
    visited.at<uint8_t>(current) = 1;
    // A node ends the branch, unless it is the start's own within the first steps (the pixels
    // beside a junction touch it more than once); else the next pixel not walked yet.
    cv::Point next(-1, -1);
    for (const cv::Point& q : SkeletonNeighbours(skeleton, current)) {
      const int node = NodeOf(nodes, q);
      if (q == previous || node < 0 || (node == branch.a && branch.pixels.size() <= 4)) continue;
      next = q;
      break;
    }
    if (next.x < 0) {
      for (const cv::Point& q : SkeletonNeighbours(skeleton, current)) {
        if (q == previous || NodeOf(nodes, q) >= 0 || visited.at<uint8_t>(q)) continue;
        next = q;
        break;
      }
    }
    if (next.x < 0) break;  // ran into pixels already walked
    previous = current;
    current = next;
  }
  if (branch.b < 0) branch.b = branch.a;
  return branch;
}

// The loops of a skeleton (pixels no walk from a node reached: every one has two neighbours) as
// branches without nodes. Leftovers of a few pixels are staircase corners, left out.
void AddLoops(const cv::Mat& skeleton, const NodeIndex& nodes, const std::vector<cv::Point>& pixels, cv::Mat& visited,
              std::vector<Branch>& branches) {
  for (const cv::Point& p : pixels) {
    if (NodeOf(nodes, p) >= 0 || visited.at<uint8_t>(p)) continue;
    Branch loop;
    cv::Point previous(-1, -1), current = p;
    while (true) {
      loop.pixels.push_back(current);
      visited.at<uint8_t>(current) = 1;
      cv::Point next(-1, -1);
      for (const cv::Point& q : SkeletonNeighbours(skeleton, current))
        if (q != previous && !visited.at<uint8_t>(q) && NodeOf(nodes, q) < 0) {
          next = q;
          break;
        }
      if (next.x < 0) break;
      previous = current;
      current = next;
    }
    if (loop.pixels.size() > 3) branches.push_back(std::move(loop));
  }
}

// The skeleton as branches between nodes (ends and junctions, by crossing number; touching node
// pixels are one node) and loops without nodes. Sets `node_count`.
std::vector<Branch> SkeletonBranches(const cv::Mat& skeleton, NodeIndex& nodes, int& node_count) {
  std::vector<cv::Point> pixels;
  cv::findNonZero(skeleton, pixels);
  std::sort(pixels.begin(), pixels.end(), [](cv::Point a, cv::Point b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  cv::Mat node_mask(skeleton.size(), CV_8U, cv::Scalar(0));
  for (const cv::Point& p : pixels)
    if (CrossingNumber(skeleton, p) != 2) node_mask.at<uint8_t>(p) = 255;
  cv::Mat clusters;
  node_count = cv::connectedComponents(node_mask, clusters, 8, CV_32S) - 1;
  for (const cv::Point& p : pixels)
    if (node_mask.at<uint8_t>(p)) nodes.emplace(std::make_pair(p.x, p.y), clusters.at<int>(p) - 1);
  cv::Mat visited(skeleton.size(), CV_8U, cv::Scalar(0));
  std::vector<Branch> branches;
  std::vector<bool> isolated_done(node_count, false);
  for (const cv::Point& p : pixels) {
    const int node = NodeOf(nodes, p);
    if (node < 0) continue;
    for (const cv::Point& first : SkeletonNeighbours(skeleton, p)) {
      const int other = NodeOf(nodes, first);
      if (other >= 0) continue;  // its own cluster: touching node pixels are one node
      if (visited.at<uint8_t>(first)) continue;
      Branch b = WalkBranch(skeleton, nodes, visited, p, first);
      if (b.a == b.b && b.pixels.size() <= 4) continue;  // back into its own junction
      branches.push_back(std::move(b));
    }
  }
  // A node no branch leaves (a dot, or a junction blob with no arms) is a branch of its own.
  std::vector<int> arms(node_count, 0);
  for (const Branch& b : branches) arms[b.a]++, arms[b.b]++;
  for (const cv::Point& p : pixels) {
    const int node = NodeOf(nodes, p);
    if (node >= 0 && arms[node] == 0 && !isolated_done[node]) {
      isolated_done[node] = true;
      branches.push_back({{p}, node, node});
    }
  }
  AddLoops(skeleton, nodes, pixels, visited, branches);
  return branches;
}

// Direction (unit) in which `b` leaves node `node`, over its first `reach` pixels.
cv::Point2f LeavingDirection(const Branch& b, int node, double reach) {
  std::vector<cv::Point> pixels = b.pixels;
  if (b.a != node) std::reverse(pixels.begin(), pixels.end());
  const size_t k = std::min(pixels.size() - 1, static_cast<size_t>(std::max(1.0, reach)));
  const cv::Point2f d(float(pixels[k].x - pixels[0].x), float(pixels[k].y - pixels[0].y));
  const float n = std::hypot(d.x, d.y);
  return n > 0 ? d / n : cv::Point2f(0, 0);
}

// Removes the spurs: branches from a junction to a free end shorter than `min_branch_px`. At a
// junction of three where the two long branches turn through a corner (under 135 degrees
// apart), a free branch shorter than `width_px` is the corner's apex (the skeleton of a sharp
// turn forks before it): removed too, its free end kept in `apex` so the joined line still
// reaches the corner.
void PruneSpurs(std::vector<Branch>& branches, int node_count, double min_branch_px, double width_px,
                std::map<int, cv::Point>& apex) {
  std::vector<int> degree(node_count, 0);
  for (const Branch& b : branches)
    if (b.a >= 0 && b.a != b.b) degree[b.a]++, degree[b.b]++;
  for (size_t i = 0; i < branches.size(); ++i) {
    Branch& b = branches[i];
    if (b.a < 0 || b.a == b.b) continue;
    const bool a_free = degree[b.a] == 1, b_free = degree[b.b] == 1;
    if (a_free == b_free) continue;  // not a branch from a junction to a free end
    const int junction = a_free ? b.b : b.a;
    const cv::Point tip = a_free ? b.pixels.front() : b.pixels.back();
    const double length = cv::arcLength(b.pixels, false);
    if (degree[junction] == 3 && length < width_px && !apex.count(junction)) {
      std::vector<cv::Point2f> others;
      for (size_t j = 0; j < branches.size(); ++j)
        if (j != i && !branches[j].removed && branches[j].a != branches[j].b &&
            (branches[j].a == junction || branches[j].b == junction))
          others.push_back(LeavingDirection(branches[j], junction, 0.5 * width_px));
      const double cos_135 = -0.7071;
      if (others.size() == 2 && others[0].dot(others[1]) > cos_135) {
        b.removed = true;
        apex[junction] = tip;
        continue;
      }
    }
    if (length < min_branch_px) b.removed = true;
  }
}

// Joins the live branches into lines through the nodes where exactly two of them meet (through
// a corner's apex where PruneSpurs kept one).
std::vector<TracedLine> JoinBranches(const std::vector<Branch>& branches, int node_count,
                                     const std::map<int, cv::Point>& apex) {
  std::vector<int> live(node_count, 0);
  for (const Branch& b : branches)
    if (!b.removed && b.a >= 0 && b.a != b.b) live[b.a]++, live[b.b]++;
  std::vector<bool> used(branches.size(), false);
  auto centre = [](cv::Point p) { return cv::Point2f(p.x + 0.5f, p.y + 0.5f); };
  std::vector<TracedLine> lines;
  for (size_t i = 0; i < branches.size(); ++i) {
    if (used[i] || branches[i].removed) continue;
    used[i] = true;
    std::vector<cv::Point> chain = branches[i].pixels;
    std::vector<size_t> corners;
    int head = branches[i].a, tail = branches[i].b;
    bool closed = branches[i].a < 0;
    for (int side = 0; side < 2 && !closed; ++side) {
      while (tail >= 0 && live[tail] == 2) {
        size_t next = branches.size();
        for (size_t j = 0; j < branches.size(); ++j)
          if (!used[j] && !branches[j].removed && (branches[j].a == tail || branches[j].b == tail)) next = j;
        if (next == branches.size()) break;
        used[next] = true;
        std::vector<cv::Point> more = branches[next].pixels;
        int other = branches[next].b;
        if (branches[next].a != tail) std::reverse(more.begin(), more.end()), other = branches[next].a;
        if (auto it = apex.find(tail); it != apex.end()) {
          corners.push_back(chain.size());
          chain.push_back(it->second);
        }
        chain.insert(chain.end(), more.begin() + 1, more.end());
        tail = other;
        if (tail == head) {
          closed = true;
          break;
        }
      }
      std::reverse(chain.begin(), chain.end());
      for (size_t& c : corners) c = chain.size() - 1 - c;
      std::swap(head, tail);
    }
    TracedLine line;
    line.free_front = !closed && head >= 0 && live[head] == 1;
    line.free_back = !closed && tail >= 0 && live[tail] == 1;
    line.corners = corners;
    std::sort(line.corners.begin(), line.corners.end());
    for (const cv::Point& p : chain) line.points.push_back(centre(p));
    line.closed = closed && line.points.size() > 2;
    lines.push_back(std::move(line));
  }
  return lines;
}

// Thinning eats into a stroke's free ends by about half its width; the true end lies one local
// half width (the distance to the edge where the end is) short of where the mask ends, straight
// on from the line's last `reach` pixels. Moves each free end there.
void ExtendFreeEnds(TracedLine& line, const cv::Mat& mask, const cv::Mat& inside, double reach) {
  auto extend = [&](bool front) {
    Polyline& p = line.points;
    if (p.size() < 2) return;
    const cv::Point2f end = front ? p.front() : p.back();
    const size_t k = std::min(p.size() - 1, static_cast<size_t>(std::max(1.0, reach)));
    const cv::Point2f from = front ? p[k] : p[p.size() - 1 - k];
    cv::Point2f d = end - from;
    const float n = std::hypot(d.x, d.y);
    if (n <= 0) return;
    d /= n;
    const cv::Point e(int(end.x), int(end.y));
    if (!cv::Rect(0, 0, mask.cols, mask.rows).contains(e)) return;
    const float radius = inside.at<float>(e);
    float run = 0;
    for (;; run += 0.5f) {
      const cv::Point q(int(end.x + d.x * (run + 0.5f)), int(end.y + d.y * (run + 0.5f)));
      if (!cv::Rect(0, 0, mask.cols, mask.rows).contains(q) || !mask.at<uint8_t>(q)) break;
    }
    const float gain = run - radius;
    if (gain <= 0.5f) return;
    if (front) p.insert(p.begin(), end + d * gain);
    else p.push_back(end + d * gain);
    if (front)
      for (size_t& c : line.corners) ++c;
  };
  if (line.free_front) extend(true);
  if (line.free_back) extend(false);
}

}  // namespace

std::vector<TracedLine> CentreLines(const cv::Mat& mask, double min_branch_px, double width_px) {
  const cv::Mat skeleton = ThinZhangSuen(mask);
  NodeIndex node_index;
  int node_count = 0;
  std::vector<Branch> branches = SkeletonBranches(skeleton, node_index, node_count);
  if (branches.empty()) return {};
  std::map<int, cv::Point> apex;
  PruneSpurs(branches, node_count, min_branch_px, width_px, apex);
  std::vector<TracedLine> lines = JoinBranches(branches, node_count, apex);
  cv::Mat inside;
  cv::distanceTransform(mask, inside, cv::DIST_L2, cv::DIST_MASK_5);
  for (TracedLine& line : lines) ExtendFreeEnds(line, mask, inside, 0.25 * width_px);
  if (lines.empty()) {
    const cv::Moments m = cv::moments(mask, true);
    if (m.m00 > 0) {
      TracedLine dot;  // the mask's centroid: a dot drawn as a zero-length line
      dot.points = {cv::Point2f(float(m.m10 / m.m00), float(m.m01 / m.m00))};
      lines.push_back(std::move(dot));
    }
  }
  return lines;
}

}  // namespace svg360::lines_internal
