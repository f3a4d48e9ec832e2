// `svg360 serve`: the local web app (docs/serve.md).
#include <cstdlib>

#include "svg360/exe/commands.h"
#include "svg360/serve/serve.h"

namespace svg360::cli {

Action AddServeCommand(CLI::App& cmd, const GlobalOptions&) {
  auto options = std::make_shared<serve::ServeOptions>();
  auto size = std::make_shared<int>(512);
  cmd.add_option("--port", options->port, "TCP port (0 = any free one, printed on stdout)")->capture_default_str();
  cmd.add_option("--host", options->host, "address to listen on; beyond this machine it needs --token")->capture_default_str();
  cmd.add_option("--data", options->data, "the library: families, revisions and the ledger (kept across restarts)")->capture_default_str();
  cmd.add_option("--jobs", options->jobs, "runs and edits at once (child processes); more queue")->capture_default_str();
  cmd.add_option("--token", options->token, "every request must carry it (Bearer header, or the page's cookie: open /?token=T); "
                                            "default: $SVG360_TOKEN");
  cmd.add_option("--max-upload", options->max_upload, "largest request body in bytes (more: 413)")->capture_default_str();
  cmd.add_option("--item-timeout", options->item_timeout, "seconds a run or edit may take")->capture_default_str();
  cmd.add_option("--item-memory", options->item_memory, "address space of each child, bytes")->capture_default_str();
  cmd.add_option("--threads-per-job", options->threads_per_job, "--threads of each child (0 = all cores)")->capture_default_str();
  cmd.add_option("--size", *size, "view size of new families, pixels")->capture_default_str();
  cmd.add_option("--run-flag", options->run_flags, "more `svg360 run` flags for new families, e.g. --run-flag=--grid=coarse (repeatable)");
  return [options, size]() {
    if (options->token.empty())
      if (const char* token = std::getenv("SVG360_TOKEN")) options->token = token;
    options->run_flags.insert(options->run_flags.begin(), "--size=" + std::to_string(*size));
    return serve::Serve(*options);
  };
}

}  // namespace svg360::cli
