// `svg360 compare A B`: how alike two renderings are (PNG files, or SVG files rendered with
// librsvg at the size of the other / --size): alpha IoU, SSIM and mean CIEDE2000 on the union of
// their foregrounds. Used to check that other editors (Inkscape) render our SVGs as librsvg does.
#include <cstdio>

#include "svg360/eval/roundtrip.h"
#include "svg360/exe/commands.h"
#include "svg360/svg/drawing.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

namespace svg360::cli {

namespace {
cv::Mat Load(const std::string& path, int size) {
  if (path.size() > 4 && path.substr(path.size() - 4) == ".svg") {
    InputOptions options;
    options.size = size;
    return SvgRenderer(LoadSvgFile(path, options.load), size).RenderDocument();
  }
  return ReadPngRgba(path);
}
}  // namespace

Action AddCompareCommand(CLI::App& cmd, const GlobalOptions&) {
  struct State {
    std::string a, b;
    int size = 512;
    double min_iou = 0;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("a", state->a, "PNG or SVG")->required();
  cmd.add_option("b", state->b, "PNG or SVG")->required();
  cmd.add_option("--size", state->size, "render size for SVGs (a PNG's size wins)")->capture_default_str();
  cmd.add_option("--min-iou", state->min_iou, "exit 1 when the alpha IoU is below this")->capture_default_str();
  return [state]() {
    cv::Mat a = Load(state->a, state->size);
    cv::Mat b = Load(state->b, a.cols);
    if (a.size() != b.size()) a = Load(state->a, b.cols);
    if (a.size() != b.size()) throw InputError(state->a + " and " + state->b + ": sizes differ");
    const cv::Mat fa = AlphaMask(a), fb = AlphaMask(b);
    const double iou = MaskIou(fa, fb), ssim = Ssim(a, b), de = MeanDeltaE(a, b, fa | fb);
    std::printf("alpha_iou %.4f ssim %.4f mean_delta_e %.3f\n", iou, ssim, de);
    return iou >= state->min_iou ? 0 : 1;
  };
}

}  // namespace svg360::cli
