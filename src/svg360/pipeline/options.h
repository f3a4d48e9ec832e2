// All options of one `svg360 run`, one struct per stage, each with documented defaults and a
// Check(). The resolved options are written next to every output as options.json.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "svg360/svg/drawing.h"

namespace svg360 {

struct RunOptions {
  InputOptions input;
  // Worker threads; 0 = all cores. Outputs are byte-identical whatever the count.
  int threads = 0;
  // Where every stage dumps its intermediates (PNG/JSON) for a person to look at; empty = none.
  std::filesystem::path debug_dir;
  // Replace an existing output folder.
  bool force = false;

  void Check() const;
  nlohmann::json ToJson() const;
};

}  // namespace svg360
