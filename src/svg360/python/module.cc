// svg360's Python module (`import svg360`; this is its native part, svg360._svg360): a family made
// in memory with `svg360 run`'s options, its views, manifest, rasters and part masks as Python
// and numpy objects, and the folder `svg360 run` writes. python/svg360/__init__.py wraps it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <random>

#include "svg360/exe/run_flags.h"
#include "svg360/pipeline/family_in_memory.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace svg360 {
namespace {

// `args` (flags as `svg360 run` takes them, e.g. {"--size", "256", "--shape", "revolve"}) as
// checked RunOptions, through the same CLI11 registration as the program.
RunOptions ParseRunFlags(const std::vector<std::string>& args, int threads, const std::string& debug_dir) {
  CLI::App app("make_family");
  cli::GlobalOptions global;
  global.threads = threads;
  global.debug_dir = debug_dir;
  const cli::RunOptionSet set = cli::AddRunOptions(app, global, /*with_exports=*/true);
  for (const std::string& arg : args) {
    if (arg.rfind("--", 0) == 0 && !app.get_option_no_throw(arg)) {
      std::string keyword = arg.substr(2);
      std::replace(keyword.begin(), keyword.end(), '-', '_');
      throw InputError("make_family: no run option '" + keyword + "' (svg360 run --help lists them; write - as _)");
    }
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses a reversed vector
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError(std::string("make_family: ") + e.what());
  }
  return set.resolve();
}

// A private temporary folder, removed with its contents when it goes out of scope.
class TempFolder {
 public:
  TempFolder() {
    std::random_device random;
    path_ = fs::temp_directory_path() / ("svg360-py-" + std::to_string(random()) + std::to_string(random()));
    fs::create_directories(path_);
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The family of an SVG file, or of SVG text (written to a temporary file named `name`; messages
// name `name`, not the temporary folder).
FamilyInMemory MakeFamily(const std::string& svg, bool is_text, const std::string& name, const std::vector<std::string>& args,
                          int threads, const std::string& debug_dir) {
  const RunOptions options = ParseRunFlags(args, threads, debug_dir);
  if (!is_text) return MakeFamilyInMemory(svg, options);
  if (name.empty() || fs::path(name).filename() != fs::path(name)) throw InputError("make_family: name must be a file name, got '" + name + "'");
  TempFolder temp;
  const fs::path file = temp.path() / name;
  WriteFile(file, svg);
  try {
    return MakeFamilyInMemory(file, options, name);
  } catch (const InputError& e) {
    std::string message = e.what();
    const std::string prefix = temp.path().string() + "/";
    for (size_t at; (at = message.find(prefix)) != std::string::npos;) message.erase(at, prefix.size());
    throw InputError(message);
  }
}

// A view's image as a numpy array (a copy: the family may be dropped while the array lives).
template <typename T>
py::array_t<T> ToNumpy(const cv::Mat& image) {
  const int channels = image.channels();
  std::vector<py::ssize_t> shape{image.rows, image.cols};
  if (channels > 1) shape.push_back(channels);
  py::array_t<T> array(shape);
  const size_t row_bytes = size_t(image.cols) * channels * sizeof(T);
  for (int y = 0; y < image.rows; ++y) std::memcpy(reinterpret_cast<uint8_t*>(array.mutable_data()) + y * row_bytes, image.ptr(y), row_bytes);
  return array;
}

const ViewRender& RenderAt(const FamilyInMemory& family, py::ssize_t index) {
  const auto& renders = family.results.renders;
  if (index < 0 || size_t(index) >= renders.size()) throw py::index_error("view index " + std::to_string(index) + " out of range");
  return renders[size_t(index)];
}

py::dict ViewInfo(const FamilyInMemory& family, py::ssize_t index) {
  RenderAt(family, index);
  const nlohmann::json& entry = family.manifest.at("views").at(size_t(index));
  py::dict view;
  view["index"] = index;
  view["yaw"] = entry.at("yaw").get<double>();
  view["pitch"] = entry.at("pitch").get<double>();
  view["file"] = entry.at("file").get<std::string>();
  view["parts"] = entry.at("parts_visible").get<std::vector<std::string>>();
  view["svg"] = family.svgs[size_t(index)];
  return view;
}

}  // namespace
}  // namespace svg360

PYBIND11_MODULE(_svg360, m) {
  using namespace svg360;
  m.doc() = "svg360's native part: see the svg360 package";
  spdlog::set_level(spdlog::level::warn);
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    }
  });
  py::class_<FamilyInMemory>(m, "NativeFamily")
      .def_property_readonly("view_count", [](const FamilyInMemory& f) { return f.results.renders.size(); })
      .def("view", &ViewInfo, py::arg("index"))
      .def("manifest_json", [](const FamilyInMemory& f) { return f.manifest.dump(); })
      .def("raster", [](const FamilyInMemory& f, py::ssize_t i) { return ToNumpy<uint8_t>(RenderAt(f, i).rgba); }, py::arg("index"))
      .def("part_mask", [](const FamilyInMemory& f, py::ssize_t i) { return ToNumpy<uint16_t>(RenderAt(f, i).labels); },
           py::arg("index"))
      .def("write", [](const FamilyInMemory& f, const std::string& folder, bool force) {
             py::gil_scoped_release release;
             WriteFamilyInMemory(f, folder, force);
           }, py::arg("folder"), py::arg("force") = false);
  m.def("make_family", [](const std::string& svg, bool is_text, const std::string& name, const std::vector<std::string>& args,
                          int threads, const std::string& debug_dir, bool verbose) {
          py::gil_scoped_release release;  // other Python threads run while the family is made
          spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);
          return MakeFamily(svg, is_text, name, args, threads, debug_dir);
        }, py::arg("svg"), py::arg("is_text"), py::arg("name"), py::arg("args"), py::arg("threads"), py::arg("debug_dir"),
        py::arg("verbose"));
  m.attr("__version__") = SVG360_VERSION;
}
