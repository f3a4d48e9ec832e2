// Decal classification and body textures (steps 2 and 6 of inflate.h).
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "svg360/lift/inflate/inflate.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

namespace svg360 {

namespace {

// A part's mask on its layer: where it is drawn (DrawnAlpha: at least half the layer's own peak
// alpha, so parts drawn with opacity < 1 keep their full shape; all of a part that fades).
cv::Mat LayerMask(const Layer& layer, const Part& part) {
  cv::Mat alpha;
  cv::extractChannel(layer.rgba, alpha, 3);
  return alpha >= DrawnAlpha(part);
}

// Fills colour (and labels) of texels whose alpha is below half the peak (below 1 with
// `whole`: a body that fades keeps its faint colours) from the nearest texel above it, so that
// sampling at the silhouette never reads undefined colour ("rims take the colour of the nearest
// contour texel").
void BleedOutward(cv::Mat& rgba, cv::Mat& labels, bool whole = false) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  double peak = 0;
  cv::minMaxLoc(alpha, nullptr, &peak);
  const cv::Mat solid = alpha >= (whole ? 1.0 : std::max(1.0, peak * 0.5));
  if (cv::countNonZero(solid) == 0) return;
  const cv::Mat nearest = NearestSourcePixel(solid);
  for (int y = 0; y < rgba.rows; ++y) {
    for (int x = 0; x < rgba.cols; ++x) {
      if (solid.at<uint8_t>(y, x)) continue;
      const cv::Vec2i n = nearest.at<cv::Vec2i>(y, x);
      if (n[0] < 0) continue;
      const cv::Point s(n[0], n[1]);
      cv::Vec4b& px = rgba.at<cv::Vec4b>(y, x);
      const cv::Vec4b& src = rgba.at<cv::Vec4b>(s);
      px = {src[0], src[1], src[2], px[3]};
      labels.at<uint16_t>(y, x) = labels.at<uint16_t>(s);
    }
  }
}

// A see-through part (shading, a veil) over several earlier parts, none of which holds it alone,
// is a decal when their union holds it: its parent is the earliest of them, so that it is
// painted on every body after that one it covers (PlanBodies) and drawn over them (issue 40 §3).
// 0 when the union does not hold it.
int SeeThroughParent(const std::vector<cv::Mat>& masks, const Drawing& drawing, int i, double inside_fraction) {
  const cv::Rect ri = drawing.layers[i].roi;
  cv::Mat under(ri.size(), CV_8U, cv::Scalar(0));
  int earliest = -1;
  for (int j = i - 1; j >= 0; --j) {
    const cv::Rect both = ri & drawing.layers[j].roi;
    if (both.area() == 0 || masks[j].empty()) continue;
    const cv::Mat shared = masks[i](both - ri.tl()) & masks[j](both - drawing.layers[j].roi.tl());
    if (cv::countNonZero(shared) < 4) continue;
    under(both - ri.tl()) |= shared;
    earliest = j;
  }
  if (earliest < 0 || cv::countNonZero(under) < inside_fraction * cv::countNonZero(masks[i])) return 0;
  return earliest + 1;
}

}  // namespace

namespace {

// A part made flat (--part-flat): the 1-based label of the earlier part it overlaps most (the
// latest of equals), or an InputError when it overlaps none.
int FlatPartParent(const std::vector<cv::Mat>& masks, const Drawing& drawing, int i) {
  int best = 0, best_shared = 0;
  const cv::Rect ri = drawing.layers[i].roi;
  for (int j = i - 1; j >= 0; --j) {
    const cv::Rect both = ri & drawing.layers[j].roi;
    if (both.area() == 0) continue;
    const int shared = cv::countNonZero(masks[i](both - ri.tl()) & masks[j](both - drawing.layers[j].roi.tl()));
    if (shared > best_shared) best = j + 1, best_shared = shared;
  }
  if (best == 0)
    throw InputError("--part-flat: part '" + drawing.parts[i].id + "' of " + drawing.doc.source +
                     " lies over no part painted before it (nothing to be a sticker on)");
  return best;
}

}  // namespace

std::vector<int> ClassifyDecals(const Drawing& drawing, double inside_fraction, const std::vector<int>& flat) {
  const int n = static_cast<int>(drawing.parts.size());
  std::vector<cv::Mat> masks(n);
  std::vector<int> areas(n);
  for (int i = 0; i < n; ++i) {
    masks[i] = LayerMask(drawing.layers[i], drawing.parts[i]);
    areas[i] = cv::countNonZero(masks[i]);
  }
  std::vector<int> parent(n, 0);  // 1-based label of the direct parent, 0 = body
  for (int i = 0; i < n; ++i) {
    if (areas[i] == 0) continue;
    if (std::find(flat.begin(), flat.end(), i) != flat.end()) {
      parent[i] = FlatPartParent(masks, drawing, i);
      continue;
    }
    const cv::Rect ri = drawing.layers[i].roi;
    // Of the earlier parts that contain it, the decal is painted on the latest one: that is the
    // surface directly beneath it in the input (a part with the largest overlap may be hidden
    // behind later bodies, e.g. a guitar's white underlay beneath its red body).
    for (int j = i - 1; j >= 0; --j) {
      const cv::Rect both = ri & drawing.layers[j].roi;
      if (both.area() == 0 || areas[j] == 0) continue;
      const cv::Mat a = masks[i](both - ri.tl()), b = masks[j](both - drawing.layers[j].roi.tl());
      if (cv::countNonZero(a & b) >= inside_fraction * areas[i]) {
        parent[i] = j + 1;
        break;
      }
    }
    if (parent[i] == 0 && IsSeeThrough(drawing.parts[i])) parent[i] = SeeThroughParent(masks, drawing, i, inside_fraction);
  }
  // Chains resolve to the root body.
  std::vector<int> root(n, 0);
  for (int i = 0; i < n; ++i) {
    int p = parent[i];
    while (p != 0 && parent[p - 1] != 0) p = parent[p - 1];
    root[i] = p;
  }
  return root;
}

// Each texel's part: the member with the largest contribution, front to back over `members`
// (the part-map rule of the input stage, restricted to this body and its decals, with a
// see-through part's contribution taken at its coverage, a part that fades covering all it is
// painted over); with `skip_see_through`, the see-through decals taken away (what lies under
// them), and the body itself where it fades over the parts it is painted over.
template <class HiddenAt>
cv::Mat TexelLabels(const Drawing& drawing, const std::vector<int>& members, const cv::Rect& roi, int body_label,
                    const HiddenAt& hidden_at, bool skip_see_through) {
  cv::Mat labels(roi.size(), CV_16U, cv::Scalar(body_label));
  cv::Mat best(roi.size(), CV_32F, cv::Scalar(0)), trans(roi.size(), CV_32F, cv::Scalar(1));
  std::vector<float> opacity(drawing.parts.size());
  for (size_t i = 0; i < opacity.size(); ++i) opacity[i] = float(std::clamp(SeeThroughOpacity(drawing.parts[i]), 1e-3, 1.0));
  for (auto it = members.rbegin(); it != members.rend(); ++it) {
    const Part& part = drawing.parts[*it - 1];
    if (skip_see_through && IsSeeThrough(part) && (*it != body_label || part.fades)) continue;
    const Layer& layer = drawing.layers[*it - 1];
    const cv::Rect both = layer.roi & roi;
    for (int y = both.y; y < both.y + both.height; ++y) {
      for (int x = both.x; x < both.x + both.width; ++x) {
        const float a = layer.rgba.at<cv::Vec4b>(y - layer.roi.y, x - layer.roi.x)[3] / 255.f;
        if (a <= 0 || hidden_at(*it, y, x)) continue;
        const int ty = y - roi.y, tx = x - roi.x;
        float& t = trans.at<float>(ty, tx);
        // A see-through part competes by its coverage, not its opacity: a veil at 0.45 shows
        // wherever it is drawn over the parts under it, a glow wherever it paints.
        const float weight = (part.fades ? 1.f : std::min(1.f, a / opacity[*it - 1])) * t;
        if (weight > best.at<float>(ty, tx)) {
          best.at<float>(ty, tx) = weight;
          labels.at<uint16_t>(ty, tx) = static_cast<uint16_t>(*it);
        }
        t *= 1 - a;
      }
    }
  }
  return labels;
}

BodyTexture ComposeBodyTexture(const Drawing& drawing, int body_label, const std::vector<int>& members,
                               BackMode back,
                               const std::map<int, cv::Mat>& hidden) {
  const Layer& body_layer = drawing.layers[body_label - 1];
  BodyTexture tex;
  tex.part_label = body_label;
  tex.roi = body_layer.roi;
  const cv::Rect roi = tex.roi;
  // Straight-alpha "over" compositing in paint order, in float; labels by largest contribution.
  cv::Mat color(roi.size(), CV_32FC3, cv::Scalar::all(0)), alpha(roi.size(), CV_32F, cv::Scalar(0));
  // Where a member is not painted on this body (a decal that a later body carries there).
  auto hidden_at = [&](int label, int y, int x) {
    const auto found = hidden.find(label);
    if (found == hidden.end()) return false;
    const Layer& layer = drawing.layers[label - 1];
    return found->second.at<uint8_t>(y - layer.roi.y, x - layer.roi.x) != 0;
  };
  for (int label : members) {
    const Layer& layer = drawing.layers[label - 1];
    const cv::Rect both = layer.roi & roi;
    for (int y = both.y; y < both.y + both.height; ++y) {
      for (int x = both.x; x < both.x + both.width; ++x) {
        const cv::Vec4b s = layer.rgba.at<cv::Vec4b>(y - layer.roi.y, x - layer.roi.x);
        const float a = s[3] / 255.f;
        if (a <= 0 || hidden_at(label, y, x)) continue;
        const int ty = y - roi.y, tx = x - roi.x;
        cv::Vec3f& c = color.at<cv::Vec3f>(ty, tx);
        float& da = alpha.at<float>(ty, tx);
        const float out_a = a + da * (1 - a);
        for (int k = 0; k < 3; ++k) c[k] = (s[k] * a + c[k] * da * (1 - a)) / out_a;
        da = out_a;
      }
    }
  }
  tex.front_labels = TexelLabels(drawing, members, roi, body_label, hidden_at, /*skip_see_through=*/false);
  const Part& body = drawing.parts[body_label - 1];
  // See-through decals, or a body that fades over the parts it is painted over (PlanBodies).
  const bool see_through_decal = std::any_of(members.begin(), members.end(), [&](int label) {
    return label != body_label ? IsSeeThrough(drawing.parts[label - 1]) : body.fades && label != members.front();
  });
  if (see_through_decal) tex.front_under_labels = TexelLabels(drawing, members, roi, body_label, hidden_at, true);
  tex.front_rgba = cv::Mat(roi.size(), CV_8UC4);
  for (int y = 0; y < roi.height; ++y) {
    for (int x = 0; x < roi.width; ++x) {
      const cv::Vec3f c = color.at<cv::Vec3f>(y, x);
      tex.front_rgba.at<cv::Vec4b>(y, x) = {cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                            cv::saturate_cast<uint8_t>(c[2]),
                                            cv::saturate_cast<uint8_t>(alpha.at<float>(y, x) * 255.f)};
    }
  }
  if (see_through_decal) {
    cv::Mat rgba = tex.front_rgba.clone();  // bled the same way as the labels it stands beside
    BleedOutward(rgba, tex.front_under_labels, body.fades);
  }
  BleedOutward(tex.front_rgba, tex.front_labels, body.fades);
  if (back == BackMode::kMirror) {
    tex.back_rgba = tex.front_rgba;
    tex.back_labels = tex.front_labels;
    tex.back_under_labels = tex.front_under_labels;
  } else {
    tex.back_rgba = body_layer.rgba.clone();
    tex.back_labels = cv::Mat(roi.size(), CV_16U, cv::Scalar(body_label));
    BleedOutward(tex.back_rgba, tex.back_labels, body.fades);
  }
  tex.opacity = static_cast<float>(std::clamp(body.opacity, 0.0, 1.0));
  tex.fades = body.fades;
  return tex;
}

}  // namespace svg360
