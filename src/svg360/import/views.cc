// `--lifter views:DIR`: a folder of rendered views with their cameras, and its writer.
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "svg360/import/import.h"
#include "svg360/util/error.h"
#include "svg360/util/opencv_extra.h"
#include "svg360/util/image.h"

namespace svg360 {

namespace {

constexpr int kMaxViews = 1000;

double NumberField(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number()) throw InputError(where + ": '" + key + "' must be a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": '" + key + "' is not finite");
  return v;
}

}  // namespace

ImportedViews ReadViewsFolder(const std::filesystem::path& dir) {
  const std::filesystem::path cameras_path = dir / "cameras.json";
  const std::string where = cameras_path.string();
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": views: expects a folder");
  std::string why;
  if (std::error_code ec; std::filesystem::exists(cameras_path, ec) && !IsReadableReferencedFile(cameras_path, &why)) throw InputError(where + ": " + why);
  std::ifstream in(cameras_path);
  if (!in) throw InputError(where + ": cannot open (a views folder needs cameras.json)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("views") || !j["views"].is_array() || j["views"].empty()) {
    throw InputError(where + ": expected an object with a non-empty 'views' array");
  }
  if (j["views"].size() > kMaxViews) throw InputError(where + ": more than 1000 views");
  ImportedViews out;
  double near = 0, far = 0;
  if (j.contains("depth_range_px")) {
    const auto& r = j["depth_range_px"];
    if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number()) throw InputError(where + ": 'depth_range_px' must be [near, far]");
    near = r[0].get<double>(), far = r[1].get<double>();
    if (!(far > near) || !std::isfinite(near) || !std::isfinite(far)) throw InputError(where + ": 'depth_range_px' needs near < far");
  }
  int with_depth = 0;
  for (size_t i = 0; i < j["views"].size(); ++i) {
    const auto& v = j["views"][i];
    const std::string at = where + ": views[" + std::to_string(i) + "]";
    if (!v.is_object() || !v.contains("file") || !v["file"].is_string()) throw InputError(at + ": needs a 'file'");
    ViewAngle angle{NumberField(v, "yaw", at), NumberField(v, "pitch", at)};
    if (angle.pitch < -90 || angle.pitch > 90) throw InputError(at + ": pitch must be in [-90, 90]");
    const std::filesystem::path file = dir / v["file"].get<std::string>();
    if (std::error_code ec; std::filesystem::exists(file, ec) && !IsReadableReferencedFile(file, &why)) throw InputError(at + ": " + why);
    const cv::Mat image = ReadImageFile(file.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw InputError(file.string() + ": cannot read the view PNG");
    if (image.rows != image.cols) throw InputError(file.string() + ": views must be square, got " + std::to_string(image.cols) + "x" + std::to_string(image.rows));
    if (image.channels() != 4) throw InputError(file.string() + ": views need an alpha channel (RGBA with a transparent background)");
    if (out.size == 0) out.size = image.cols;
    if (image.cols != out.size) throw InputError(file.string() + ": every view must have the size of the first (" + std::to_string(out.size) + " px)");
    ViewRender r;
    r.view = angle;
    cv::cvtColor(image.depth() == CV_16U ? [&] { cv::Mat e; image.convertTo(e, CV_8U, 1.0 / 257); return e; }() : image, r.rgba,
                 cv::COLOR_BGRA2RGBA);
    cv::Mat alpha;
    cv::extractChannel(r.rgba, alpha, 3);
    r.labels = cv::Mat(out.size, out.size, CV_16U, cv::Scalar(0));
    r.labels.setTo(1, alpha >= 128);
    r.depth = cv::Mat(out.size, out.size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
    r.supersample = 1;
    if (v.contains("depth")) {
      if (far <= near) throw InputError(at + ": has a depth PNG but cameras.json has no 'depth_range_px'");
      if (!v["depth"].is_string()) throw InputError(at + ": 'depth' must be a file name");
      const std::filesystem::path depth_file = dir / v["depth"].get<std::string>();
      if (std::error_code ec; std::filesystem::exists(depth_file, ec) && !IsReadableReferencedFile(depth_file, &why)) throw InputError(at + ": " + why);
      const cv::Mat d = ReadImageFile(depth_file.string(), cv::IMREAD_ANYDEPTH);
      if (d.empty() || d.type() != CV_16U) throw InputError(depth_file.string() + ": depth must be a 16-bit grey PNG");
      if (d.size() != r.rgba.size()) throw InputError(depth_file.string() + ": depth size differs from its view");
      for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
          const uint16_t value = d.at<uint16_t>(y, x);
          if (value) r.depth.at<float>(y, x) = float(near + (value - 1) / 65534.0 * (far - near));  // pixels, for now
        }
      ++with_depth;
    }
    out.views.push_back(angle);
    out.renders.push_back(r);
  }
  if (with_depth && with_depth != int(out.views.size())) throw InputError(where + ": depth PNGs for some views but not all");
  out.has_depth = with_depth > 0;
  // View (0, 0) first.
  size_t front = out.views.size();
  for (size_t i = 0; i < out.views.size(); ++i)
    if (std::abs(out.views[i].yaw) < 1e-9 && std::abs(out.views[i].pitch) < 1e-9) front = i;
  if (front == out.views.size()) throw InputError(where + ": no view at yaw 0, pitch 0 (the input view)");
  std::rotate(out.views.begin(), out.views.begin() + front, out.views.begin() + front + 1);
  std::rotate(out.renders.begin(), out.renders.begin() + front, out.renders.begin() + front + 1);
  if (j.contains("scale") || j.contains("center")) {
    out.scale = NumberField(j, "scale", where);
    if (!(out.scale > 0)) throw InputError(where + ": 'scale' must be positive");
    const auto& c = j["center"];
    if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number()) throw InputError(where + ": 'center' must be [x, y]");
    out.center = {c[0].get<double>(), c[1].get<double>()};
    out.has_frame = true;
  }
  return out;
}

void WriteViewsFolder(const std::filesystem::path& dir, const std::vector<ViewRender>& renders, double scale,
                      const Eigen::Vector2d& center) {
  std::filesystem::create_directories(dir);
  // One depth range for all views, in pixels (object depth times the scale).
  double near = std::numeric_limits<double>::infinity(), far = -near;
  for (const ViewRender& r : renders)
    for (int y = 0; y < r.depth.rows; ++y)
      for (int x = 0; x < r.depth.cols; ++x) {
        const float d = r.depth.at<float>(y, x);
        if (std::isfinite(d)) near = std::min(near, d * scale), far = std::max(far, d * scale);
      }
  const bool depth = far > near;
  nlohmann::json views = nlohmann::json::array();
  for (size_t i = 0; i < renders.size(); ++i) {
    const ViewRender& r = renders[i];
    const std::string stem = ViewStem(int(i), r.view);
    WritePng(dir / (stem + ".png"), r.rgba);
    nlohmann::json v = {{"file", stem + ".png"}, {"yaw", r.view.yaw}, {"pitch", r.view.pitch}};
    if (depth) {
      cv::Mat d(r.depth.size(), CV_16U, cv::Scalar(0));
      for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
          const float z = r.depth.at<float>(y, x);
          if (std::isfinite(z)) d.at<uint16_t>(y, x) = uint16_t(1 + std::lround((z * scale - near) / (far - near) * 65534));
        }
      WritePng(dir / (stem + "_depth.png"), d);
      v["depth"] = stem + "_depth.png";
    }
    views.push_back(v);
  }
  nlohmann::json j = {{"scale", scale}, {"center", {center.x(), center.y()}}, {"views", views}};
  if (depth) j["depth_range_px"] = {near, far};
  std::ofstream out(dir / "cameras.json");
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + (dir / "cameras.json").string());
}

Asset3D ViewsFrame(const ImportedViews& views, const Drawing& drawing, AlignmentReport* report) {
  Asset3D frame;
  frame.size = views.size;
  frame.view_size = views.size;
  frame.has_labels = false;
  cv::Mat alpha;
  cv::extractChannel(drawing.raster, alpha, 3);
  // Both boxes from the half-covered pixels, so that antialiasing counts the same on both sides.
  const cv::Rect input_box = cv::boundingRect(alpha >= 128);
  if (input_box.area() == 0) throw InputError("the input drawing is empty: nothing to match view 0 with");
  cv::Mat view_alpha;
  cv::extractChannel(views.renders[0].rgba, view_alpha, 3);
  const cv::Rect view_box = cv::boundingRect(view_alpha >= 128);
  if (view_box.area() == 0) throw InputError("view (0, 0) of the views folder is empty");
  // view pixel = center + k (input pixel - input_center) with k = scale / size.
  const Eigen::Vector2d input_c(input_box.x + input_box.width / 2.0, input_box.y + input_box.height / 2.0);
  const Eigen::Vector2d view_c(view_box.x + view_box.width / 2.0, view_box.y + view_box.height / 2.0);
  if (views.has_frame) {
    frame.scale = views.scale;
    frame.center = views.center;
    const double k = frame.scale / frame.size;
    frame.input_center = input_c - (view_c - frame.center) / k;
  } else {
    const double k = std::sqrt(double(view_box.width) * view_box.height / (double(input_box.width) * input_box.height));
    frame.scale = k * frame.size;
    frame.center = view_c;
    frame.input_center = input_c;
  }
  if (report) {
    // How well the input, mapped by that frame, covers view 0's silhouette.
    const double k = frame.scale / frame.size;
    cv::Mat m = (cv::Mat_<double>(2, 3) << k, 0, frame.center.x() - k * frame.input_center.x(), 0, k,
                 frame.center.y() - k * frame.input_center.y());
    cv::Mat warped;
    cv::warpAffine(alpha, warped, m, view_alpha.size(), cv::INTER_AREA);
    const cv::Mat a = warped >= 128, b = view_alpha >= 128;
    const double uni = cv::countNonZero(a | b);
    report->iou = uni > 0 ? cv::countNonZero(a & b) / uni : 0;
    report->rotation_name = "views: none (cameras given)";
    report->scale = k;
    report->low_iou = report->iou < 0.8;
  }
  return frame;
}

}  // namespace svg360
