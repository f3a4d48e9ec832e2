// `svg360 edit OUT`: one edit reaches every view of a family through the shared part ids.
#include <iostream>

#include "svg360/edit/edit.h"
#include "svg360/exe/commands.h"
#include "svg360/util/error.h"

namespace svg360::cli {

Action AddEditCommand(CLI::App& cmd, const GlobalOptions&) {
  struct State {
    std::string folder, part, fill, rename;
    bool remove = false;
    std::vector<std::string> edits;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("output", state->folder, "an output folder of svg360 run")->required();
  cmd.add_option("--part", state->part, "the part to edit: its id in manifest.json, or its name when no other part has it");
  cmd.add_option("--fill", state->fill, "with --part: new colour (CSS), shading layers follow");
  cmd.add_flag("--remove", state->remove, "with --part: remove the part from every view");
  cmd.add_option("--rename", state->rename, "with --part: new name (data-name, inkscape:label and <title> in every view, and the manifest)");
  cmd.add_option("--edit", state->edits, "several edits: ID:fill=COLOR, ID:remove or ID:rename=NAME (repeatable)");
  return [state]() {
    std::vector<PartEdit> edits;
    if (!state->part.empty()) {
      const int actions = !state->fill.empty() + state->remove + !state->rename.empty();
      if (actions == 0) throw InputError("--part " + state->part + ": say what to do (--fill, --remove or --rename)");
      if (!state->fill.empty()) edits.push_back(ParsePartEdit(state->part + ":fill=" + state->fill));
      if (!state->rename.empty()) edits.push_back(ParsePartEdit(state->part + ":rename=" + state->rename));
      if (state->remove) edits.push_back(ParsePartEdit(state->part + ":remove"));
    } else if (!state->fill.empty() || state->remove || !state->rename.empty()) {
      throw InputError("--fill, --remove and --rename need --part ID");
    }
    for (const std::string& e : state->edits) edits.push_back(ParsePartEdit(e));
    if (edits.empty()) throw InputError("edit: nothing to do (use --part ID --fill COLOR, or --edit)");
    const EditSummary s = EditFamily(state->folder, edits);
    std::cout << "edited " << s.views_changed << " views (" << s.paths_changed << " paths recoloured)\n";
    return 0;
  };
}

}  // namespace svg360::cli
