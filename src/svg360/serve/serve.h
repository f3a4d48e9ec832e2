// `svg360 serve`: a local web app (issue 38). A designer drops SVG files on the page, each becomes
// a family made by a child `svg360 run`; its views turn in the page, and each part's shape,
// thickness, sticker state, colour, visibility and name is a control that makes a new revision
// through `svg360 edit` (undo goes back one). The page talks to the JSON API documented in
// docs/serve.md, which is also there for scripts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace svg360::serve {

struct ServeOptions {
  std::string host = "127.0.0.1";  // any other host needs a token
  int port = 8360;                 // 0: any free port (printed on stdout)
  std::filesystem::path data = "svg360-data";  // the library: families and the ledger
  int jobs = 2;                    // children at once; more uploads and edits queue
  // The token every request must carry (Authorization: Bearer, or the page's cookie, set by
  // opening /?token=T once); empty = none, which only a loopback host allows.
  std::string token;
  int64_t max_upload = int64_t{10} << 20;   // bytes of one request body; more is 413
  double item_timeout = 300;                // seconds per child
  int64_t item_memory = int64_t{4} << 30;   // address space per child (RLIMIT_AS)
  int threads_per_job = 0;                  // --threads of each child; 0 = all cores (one designer's
                                            // edit runs alone most of the time)
  std::string executable;                   // the svg360 the children run (default: this one)
  std::vector<std::string> run_flags;       // `svg360 run` flags of every new family
  void Check() const;
};

// Serves until SIGINT or SIGTERM (then stops the children and returns 0). Prints the address on
// stdout once it listens. InputError for bad options or a port it cannot bind.
int Serve(const ServeOptions& options);

}  // namespace svg360::serve
