// `svg360 eval OUT`: the family metrics (see eval/metrics.h), printed and written to OUT/metrics.json.
#include <fstream>
#include <iostream>

#include "svg360/eval/metrics.h"
#include "svg360/exe/commands.h"
#include "svg360/util/output_dir.h"

namespace svg360::cli {

Action AddEvalCommand(CLI::App& cmd, const GlobalOptions&) {
  auto folder = std::make_shared<std::string>();
  cmd.add_option("output", *folder, "an output folder of svg360 run")->required();
  return [folder]() {
    const nlohmann::json metrics = EvaluateFamily(*folder);
    WriteFileAtomic(std::filesystem::path(*folder) / "metrics.json", metrics.dump(2) + "\n");
    std::cout << metrics.dump(2) << "\n";
    return 0;
  };
}

}  // namespace svg360::cli
