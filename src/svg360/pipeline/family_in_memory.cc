#include "svg360/pipeline/family_in_memory.h"

#include <tbb/parallel_for.h>

#include "svg360/pipeline/family_files.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/pipeline/view_canvas.h"
#include "svg360/util/progress.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

FamilyInMemory MakeFamilyInMemory(const fs::path& source, const RunOptions& options, const fs::path& input) {
  options.Check();
  ThreadScope threads(options.threads);
  FamilyInMemory family;
  family.input = input.empty() ? source : input;
  family.options = options;
  family.results = RunStages(source, options);
  const StageResults& r = family.results;
  family.svg_size = GrownSvgSize(r.drawing.doc, UserUnitFrame(r.drawing.canvas, r.asset), r.asset.view_size);
  family.svgs.resize(r.vectors.size());
  tbb::parallel_for(size_t(0), r.vectors.size(),
                    [&](size_t i) { family.svgs[i] = WriteViewSvg(r.vectors[i], r.parts, family.svg_size); });
  family.manifest = FamilyManifest(family.input, r, options, ListViewFiles(r, options, family.svgs).manifest);
  return family;
}

void WriteFamilyInMemory(const FamilyInMemory& family, const fs::path& output, bool force) {
  RunOptions options = family.options;
  options.output.force = force;
  ThreadScope threads(options.threads);
  AtomicOutputDir out(output, force);
  MakeViewFolders(out.path(), options);
  const StageResults& r = family.results;
  tbb::parallel_for(size_t(0), r.vectors.size(), [&](size_t i) { WriteOneView(out.path(), r, i, family.svg_size, options); });
  WriteExports(r, family.input, options.output);
  WriteFamilyFiles(out.path(), family.input, r, options, ListViewFiles(r, options, family.svgs));
  ThrowIfInterrupted();
  out.Commit();
}

}  // namespace svg360
