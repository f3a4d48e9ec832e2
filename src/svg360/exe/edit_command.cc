// `svg360 edit OUT`: one edit reaches every view of a family through the shared part ids. Colour,
// removal and names edit the view SVGs; depth, shape and sticker edits lift the family's stored
// input again (issue 38 §1) and give it back its earlier colour, removal and name edits.
#include <algorithm>
#include <iostream>

#include "svg360/edit/edit.h"
#include "svg360/exe/commands.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/text.h"

namespace svg360::cli {

namespace fs = std::filesystem;

namespace {

// What a lift edit changes for one part (empty = unchanged).
struct LiftEdit {
  std::string part;   // the part's id
  std::string depth;  // a number: --part-depth ID=S (1 takes the override away)
  std::string shape;  // inflate | revolve | extrude | round, or auto (no override)
  int flat = -1;      // 1: --part-flat ID; 0: no longer flat
};

// `flags` without the entries of `flag` for `part`, then `value` for it when not empty.
void SetPartFlag(std::vector<std::string>& flags, const std::string& flag, const std::string& part, const std::string& value) {
  const std::string prefix = flag + "=" + part;
  flags.erase(std::remove_if(flags.begin(), flags.end(),
                             [&](const std::string& f) { return f == prefix || f.rfind(prefix + "=", 0) == 0; }),
              flags.end());
  if (!value.empty()) flags.push_back(value == "-" ? prefix : prefix + "=" + value);
}

// Lifts the family in `folder` again from its stored input and flags with `edit` applied, then
// applies the colour, removal and name edits its manifest records; swapped in when complete.
void LiftFamilyAgain(const fs::path& folder, const LiftEdit& edit, const GlobalOptions& global) {
  const nlohmann::json manifest = ReadManifest(folder);
  const fs::path options_path = folder / "options.json";
  const nlohmann::json ran = nlohmann::json::parse(ReadFileLimited(options_path, size_t{16} << 20), nullptr, false);
  const fs::path source = folder / "source" / manifest.value("input", std::string());
  if (ran.is_discarded() || !ran.contains("flags") || !fs::is_regular_file(source))
    throw InputError(folder.string() + ": made by an svg360 that did not keep its input and flags; run it again");
  if (manifest.value("lifter", std::string()) != "inflate")
    throw InputError(folder.string() + ": lifted by " + manifest.value("lifter", std::string("?")) +
                     "; depth, shape and sticker edits are for the built-in lift");
  std::vector<std::string> flags = ran.at("flags").get<std::vector<std::string>>();
  const std::string id = ResolvePartId(manifest, edit.part, folder);
  if (!edit.depth.empty()) {
    size_t used = 0;
    const bool one = LeadingNumber(edit.depth, used) == 1 && used == edit.depth.size();  // 1 drops the override
    SetPartFlag(flags, "--part-depth", id, one ? "" : edit.depth);
  }
  if (!edit.shape.empty()) SetPartFlag(flags, "--part-shape", id, edit.shape == "auto" ? "" : edit.shape);
  if (edit.flat >= 0) SetPartFlag(flags, "--part-flat", id, edit.flat ? "-" : "");
  RunOptions options = ParseRunFlagList(flags, global, options_path.string());
  options.output.force = true;
  AtomicOutputDir staging(folder, /*force=*/true);
  RunPipeline(source, staging.path(), options);
  const std::vector<PartEdit> appearance = RecordedEdits(manifest);
  if (!appearance.empty()) EditFamily(staging.path(), appearance);
  staging.Commit();
}

}  // namespace

Action AddEditCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::string folder, part, fill, rename, depth, shape;
    bool remove = false, flat = false, unflat = false;
    std::vector<std::string> edits;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("output", state->folder, "an output folder of svg360 run")->required();
  cmd.add_option("--part", state->part, "the part to edit: its id in manifest.json, or its name when no other part has it");
  cmd.add_option("--fill", state->fill, "with --part: new colour (CSS), shading layers follow");
  cmd.add_flag("--remove", state->remove, "with --part: remove the part from every view");
  cmd.add_option("--rename", state->rename, "with --part: new name (data-name, inkscape:label and <title> in every view, and the manifest)");
  cmd.add_option("--depth", state->depth, "with --part: lift again with that body's thickness x S (1 = as the lift made it)");
  cmd.add_option("--shape", state->shape, "with --part: lift again with that part's shape: inflate|revolve|extrude|round, auto = the lift's");
  cmd.add_flag("--flat", state->flat, "with --part: lift again with the part as a sticker on the part under it");
  cmd.add_flag("--unflat", state->unflat, "with --part: lift again with the part no longer a sticker (--flat undone)");
  cmd.add_option("--edit", state->edits, "several edits: ID:fill=COLOR, ID:remove or ID:rename=NAME (repeatable)");
  return [state, &global]() {
    const bool lift = !state->depth.empty() || !state->shape.empty() || state->flat || state->unflat;
    std::vector<PartEdit> edits;
    if (!state->part.empty()) {
      const int actions = !state->fill.empty() + state->remove + !state->rename.empty() + lift;
      if (actions == 0) throw InputError("--part " + state->part + ": say what to do (--fill, --remove, --rename, --depth, --shape or --flat)");
      if (!state->fill.empty()) edits.push_back(ParsePartEdit(state->part + ":fill=" + state->fill));
      if (!state->rename.empty()) edits.push_back(ParsePartEdit(state->part + ":rename=" + state->rename));
      if (state->remove) edits.push_back(ParsePartEdit(state->part + ":remove"));
    } else if (!state->fill.empty() || state->remove || !state->rename.empty() || lift) {
      throw InputError("--fill, --remove, --rename, --depth, --shape and --flat need --part ID");
    }
    if (state->flat && state->unflat) throw InputError("--flat and --unflat: choose one");
    for (const std::string& e : state->edits) edits.push_back(ParsePartEdit(e));
    if (edits.empty() && !lift) throw InputError("edit: nothing to do (use --part ID --fill COLOR, or --edit)");
    if (lift) {
      LiftFamilyAgain(state->folder, {state->part, state->depth, state->shape, state->flat ? 1 : state->unflat ? 0 : -1}, global);
      std::cout << "lifted " << state->folder << " again (" << state->part << ")\n";
    }
    if (edits.empty()) return 0;
    const EditSummary s = EditFamily(state->folder, edits);
    std::cout << "edited " << s.views_changed << " views (" << s.paths_changed << " paths recoloured)\n";
    return 0;
  };
}

}  // namespace svg360::cli
