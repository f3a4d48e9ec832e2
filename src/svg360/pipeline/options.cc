#include "svg360/pipeline/options.h"

#include "svg360/util/error.h"

namespace svg360 {

void RunOptions::Check() const {
  input.Check();
  CheckOption(threads >= 0 && threads <= 1024, "--threads", "must be between 0 (all cores) and 1024");
}

nlohmann::json RunOptions::ToJson() const {
  return {{"input",
           {{"size", input.size},
            {"parts", ToString(input.parts)},
            {"max_file_bytes", input.load.max_file_bytes},
            {"max_elements", input.load.max_elements},
            {"max_depth", input.load.max_depth},
            {"max_expanded_elements", input.load.max_expanded_elements}}},
          {"threads", threads},
          {"force", force}};
}

}  // namespace svg360
