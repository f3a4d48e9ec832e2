// The public interface over the pipeline driver (svg360/pipeline/pipeline.h).
#include "svg360/svg360.h"

#include "svg360/lift/asset.h"
#include "svg360/lift/inflate/shape.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"

namespace svg360 {

FamilyResult MakeFamily(const std::string& input_svg, const std::string& output_dir, const FamilyOptions& options) {
  FamilyResult result;
  try {
    RunOptions run;
    run.input.size = options.size;
    run.grid = options.grid;
    run.lifter = options.lifter;
    run.lift.shape = ValueNamed(kShapePriorNames, options.shape, "FamilyOptions::shape");
    run.frame = ValueNamed(kFrameModeNames, options.frame, "FamilyOptions::frame");
    run.threads = options.threads;
    run.output.force = options.force;
    const RunSummary summary = RunPipeline(input_svg, output_dir, run);
    result.ok = true;
    result.views = summary.views;
    result.parts = summary.parts;
    result.paths = summary.paths;
    result.seconds = summary.seconds.total;
  } catch (const InputError& e) {
    result.error = e.what();
    result.bad_input = true;
  } catch (const std::exception& e) {
    result.error = std::string("internal error: ") + e.what();
  }
  return result;
}

const char* Version() { return SVG360_VERSION; }

}  // namespace svg360
