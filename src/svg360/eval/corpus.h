// The lift's corpus (issue 36 §1): a local clone of github trebeljahr/quaternius-showcase (1,545
// CC0 .glb in 33 packs) turned into cases like ../shared/data/gt3d's, so the lift can be fitted
// and judged on the whole collection, pack by pack, instead of on 20 models.
//
// Rules, in order (each case's `status` names the one that left it out):
//   1. never a file whose git blob id is in the exclusion list (gt3d/exclude-from-training.txt:
//      the evaluation models and their variants), under whatever path;
//   2. objects, not kits: the packs of wall, floor and corridor modules (modular_dungeon_*,
//      modular_sci_fi, modular_medieval_buildings_pack) and of characters in T-pose
//      (modular_men, modular_women) are left out, as is any file whose name says it is a tile,
//      wall, floor, terrain, path, stairs, fence or road piece;
//   3. flat colours: a model with a textured material is left out;
//   4. something to see: a model whose input view covers under 1 % of the canvas is left out.
// Each case: the model normalised as gt3d's (bounding-box centre at the orbit centre, bounding
// sphere radius 1 spanning 2.1 units = `size` pixels), turned about its up axis so that the
// largest of its four horizontal side views faces the input camera; its true views at the 51
// default cameras through svg360's own mesh import and rasterizer (flat base colours); and its
// drawing: that input view traced region by region (one <path> per connected region of one
// material, potrace), painted far to near by median depth. With drawing yaws besides 0 (issue 36
// §1: many icons are drawn three-quarter) the same model also gives a case ID__yaw+30 whose
// drawing is its view from yaw 30 and whose 51 true views are taken about that drawing (view k
// at the grid's yaw + 30): the lift is judged on a three-quarter drawing as on a front one.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace svg360 {

struct CorpusOptions {
  int size = 512;                 // view side, pixels
  double ortho_units = 2.1;       // the view's side in normalised units (gt3d's)
  int per_pack = 0;               // eligible models per pack written (evenly spread); 0 = all
  std::vector<std::string> packs;  // only these packs; empty = all
  bool list_only = false;         // write cases.tsv (every file, its status under all four rules), no case folders
  std::vector<int> drawing_yaws = {0};  // degrees in [-90, 90], each a case of its own (0: ID, else ID__yaw+Y)
  void Check() const;
};

struct CorpusCase {
  std::string id;        // PACK__NAME (folder name)
  std::string source;    // path in the clone, e.g. public/glb/animals_pack/Alpaca.glb
  std::string blob;      // git blob id (SHA-1 of "blob SIZE\0" + bytes)
  std::string pack, category, split;  // split: train | validation (whole packs)
  std::string status;    // "ok" or why it was left out
};

// The category of a pack (animal, building, plant, furniture, item, vehicle, character, kit).
std::string PackCategory(const std::string& pack);
// Validation packs: never fitted on; one or more of each category (listed in docs/corpus.md).
bool IsValidationPack(const std::string& pack);

// The git blob id of a file's bytes.
std::string GitBlobId(const std::string& bytes);

// Every .glb under CLONE/public/glb with its blob id and the rules 1-2 applied (3-4 need the model).
std::vector<CorpusCase> ListCorpus(const std::filesystem::path& clone, const std::set<std::string>& excluded);

// Blob ids listed in an exclusion file (40 hex digits per line; '#' comments).
std::set<std::string> ReadExclusionList(const std::filesystem::path& file);

// Rules 3-4 on the model (read and four small renders, no case written): "ok" or why not.
std::string CheckCorpusModel(const CorpusCase& c, const std::filesystem::path& clone);

// The folder name of a model's case drawn from `drawing_yaw`: ID at 0, else ID__yaw+Y / ID__yaw-Y.
std::string TurnedCaseId(const std::string& id, int drawing_yaw);

// Writes OUT/ID/ (input.svg, views/NNN.png, gt.json, model.glb) for one case, and one folder per
// further drawing yaw, and returns its status (rules 3-4: "ok" or why not; nothing is left
// behind for a case left out). gt.json's "drawing_yaw" is the yaw the drawing was seen from.
std::string WriteCorpusCase(const CorpusCase& c, const std::filesystem::path& clone, const std::filesystem::path& out,
                            const CorpusOptions& options);

}  // namespace svg360
