// `svg360 corpus CLONE -o DIR`: the lift's corpus from a local clone of quaternius-showcase
// (eval/corpus.h; docs/corpus.md).
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>
#include <map>

#include "svg360/eval/corpus.h"
#include "svg360/exe/commands.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/progress.h"

namespace svg360::cli {

namespace fs = std::filesystem;

namespace {

// Every `per_pack`-th eligible case of each pack, evenly spread (all when 0).
std::vector<size_t> ChosenCases(const std::vector<CorpusCase>& cases, const CorpusOptions& options) {
  std::map<std::string, std::vector<size_t>> by_pack;
  for (size_t i = 0; i < cases.size(); ++i) {
    const CorpusCase& c = cases[i];
    const bool wanted = options.packs.empty() || std::find(options.packs.begin(), options.packs.end(), c.pack) != options.packs.end();
    if (c.status == "ok" && wanted) by_pack[c.pack].push_back(i);
  }
  std::vector<size_t> chosen;
  for (const auto& [pack, list] : by_pack) {
    const size_t n = options.per_pack > 0 ? std::min(list.size(), size_t(options.per_pack)) : list.size();
    for (size_t k = 0; k < n; ++k) chosen.push_back(list[k * list.size() / n]);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace

Action AddCorpusCommand(CLI::App& cmd, const GlobalOptions&) {
  struct State {
    std::string clone, out, exclude = "../shared/data/gt3d/exclude-from-training.txt";
    CorpusOptions options;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("clone", state->clone, "a local clone of github trebeljahr/quaternius-showcase")->required();
  cmd.add_option("-o,--output", state->out, "where the cases go (DIR/cases.tsv and one folder per case)")->required();
  cmd.add_option("--exclude", state->exclude, "blob ids never used (evaluation models and variants)")->capture_default_str();
  cmd.add_option("--per-pack", state->options.per_pack, "eligible models written per pack, evenly spread (0 = all)")->capture_default_str();
  cmd.add_option("--packs", state->options.packs, "only these packs (repeatable)");
  cmd.add_option("--size", state->options.size, "view side in pixels")->capture_default_str();
  cmd.add_option("--drawing-yaws", state->options.drawing_yaws,
                 "the yaws each model is drawn from, one case each (0: ID; 30: ID__yaw+30, a three-quarter drawing)")
      ->delimiter(',')
      ->capture_default_str();
  cmd.add_flag("--list-only", state->options.list_only, "check every model (all four rules) and write cases.tsv, no case folders");
  return [state]() {
    state->options.Check();
    std::vector<CorpusCase> cases = ListCorpus(state->clone, ReadExclusionList(state->exclude));
    std::vector<bool> written(cases.size(), false);
    const std::vector<size_t> chosen = ChosenCases(cases, state->options);
    Progress progress(state->options.list_only ? "corpus: models checked" : "corpus: cases written", int(chosen.size()));
    for (size_t i : chosen) {
      try {
        cases[i].status = state->options.list_only ? CheckCorpusModel(cases[i], state->clone)
                                                   : WriteCorpusCase(cases[i], state->clone, state->out, state->options);
      } catch (const InputError& e) {
        std::string why = e.what();  // without the clone's own path (cases.tsv is committed)
        const std::string file = (fs::path(state->clone) / cases[i].source).string() + ": ";
        if (why.rfind(file, 0) == 0) why = why.substr(file.size());
        cases[i].status = "left out: unreadable (" + why + ")";
      }
      written[i] = !state->options.list_only && cases[i].status == "ok";
      progress.Tick();
    }
    fs::create_directories(state->out);
    std::string tsv = "# svg360 corpus of github trebeljahr/quaternius-showcase (CC0, Quaternius); docs/corpus.md\n"
                      "id\tsource\tblob\tpack\tcategory\tsplit\tstatus\twritten\n";
    int ok = 0, kept = 0;
    for (size_t i = 0; i < cases.size(); ++i) {
      const CorpusCase& c = cases[i];
      tsv += c.id + "\t" + c.source + "\t" + c.blob + "\t" + c.pack + "\t" + c.category + "\t" + c.split + "\t" + c.status + "\t" +
             (written[i] ? "yes" : "no") + "\n";
      ok += c.status == "ok";
      kept += written[i];
    }
    WriteFileAtomic(fs::path(state->out) / "cases.tsv", tsv);
    int checked_ok = 0;
    for (size_t i : chosen) checked_ok += cases[i].status == "ok";
    std::cout << "corpus: " << cases.size() << " files, " << ok << " pass the rules checked, " << chosen.size()
              << " models checked (" << checked_ok << " are cases), " << kept << " cases written to " << state->out << "\n";
    return 0;
  };
}

}  // namespace svg360::cli
