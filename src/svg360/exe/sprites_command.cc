// `svg360 sprites OUT -o S.png`: the sprite sheet of a family as its view SVGs draw it now (after
// `svg360 edit`, unlike --export-sprites, which packs the renders the views were traced from).
#include <iostream>

#include "svg360/exe/commands.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/pipeline/sprites.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace svg360::cli {

Action AddSpritesCommand(CLI::App& cmd, const GlobalOptions&) {
  struct State {
    std::string folder, png;
    double pitch = 0;
    int size = 0;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("output", state->folder, "an output folder of svg360 run")->required();
  cmd.add_option("-o,--sprites", state->png, "the sheet (.png; its TexturePacker data beside it as .json)")->required();
  cmd.add_option("--pitch", state->pitch, "the ring of views to pack")->capture_default_str();
  cmd.add_option("--size", state->size, "frame size in pixels (0 = the family's view size)")->capture_default_str();
  return [state]() {
    const std::filesystem::path folder = state->folder;
    const nlohmann::json manifest = ReadManifest(folder);
    std::vector<ViewAngle> angles;
    for (const nlohmann::json& v : manifest.at("views")) angles.push_back({v.at("yaw").get<double>(), v.at("pitch").get<double>()});
    const int size = state->size > 0 ? state->size : manifest.at("size").get<int>();
    CheckOption(size <= 4096, "--size", "must be at most 4096");
    std::vector<SpriteFrame> frames;
    for (size_t i : RingViews(angles, state->pitch, "--pitch")) {
      const std::filesystem::path file = folder / manifest.at("views")[i].at("file").get<std::string>();
      const Document doc = ParseSvg(ReadFileLimited(file, size_t{64} << 20), file.string(), LoadOptions{});
      frames.push_back({SpriteName(angles[i].yaw), SvgRenderer(doc, size).RenderDocument()});
    }
    WriteSpriteSheet(state->png, PackSpriteSheet(frames, std::filesystem::path(state->png).filename().string(), "turntable"));
    std::cout << "wrote " << state->png << " (" << frames.size() << " frames)\n";
    return 0;
  };
}

}  // namespace svg360::cli
