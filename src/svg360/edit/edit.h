// Edit a whole view family at once through its shared part ids: recolour, remove or rename a
// part in every view SVG and in the manifest, atomically (all files or none).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace svg360 {

struct PartEdit {
  enum class Action { kFill, kRemove, kRename };
  std::string part;  // part id (manifest.json "parts"[].id), or a name only one part has
  Action action = Action::kFill;
  std::string value;  // kFill: a CSS colour; kRename: the new name
};

// Parses "ID:fill=COLOR", "ID:remove" or "ID:rename=NAME". Throws InputError.
PartEdit ParsePartEdit(const std::string& text);

struct EditSummary {
  int views_changed = 0;
  int paths_changed = 0;
};

// The part a user named in a family's manifest: its id, else its name (manifest.json
// "parts"[].name) when one part alone has it. InputError naming `folder` otherwise.
std::string ResolvePartId(const nlohmann::json& manifest, const std::string& wanted, const std::filesystem::path& folder);

// An edit as manifest.json's "edits" records it: {"part", "fill"|"rename": VALUE} or
// {"part", "remove": true}.
nlohmann::json EditToJson(const PartEdit& edit);
// The edits a family's manifest records, in the order they were applied (EditFamily appends
// them), so a family lifted again (svg360 edit --depth) gets its colours, names and removals back.
std::vector<PartEdit> RecordedEdits(const nlohmann::json& manifest);

// Applies `edits` in order to the family in `folder` (an output of `svg360 run`). Unknown part
// ids or names, names several parts share, bad colours and a folder without manifest.json are InputErrors and change nothing. The
// new files are written beside the folder and swapped in only when all of them are ready.
EditSummary EditFamily(const std::filesystem::path& folder, const std::vector<PartEdit>& edits);

}  // namespace svg360
