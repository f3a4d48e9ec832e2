#include "svg360/serve/serve.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <sys/socket.h>

#include <csignal>
#include <iostream>
#include <thread>

#include "svg360/batch/child.h"
#include "svg360/serve/downloads.h"
#include "svg360/serve/jobs.h"
#include "svg360/serve/security.h"
#include "svg360/serve/store.h"
#include "svg360/svg/document.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/progress.h"

namespace svg360::serve {

extern const char* const kPageHtml;
extern const char* const kPageScript;

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

void ServeOptions::Check() const {
  CheckOption(port >= 0 && port <= 65535, "--port", "must be 0 (any free port) to 65535");
  CheckOption(jobs >= 1 && jobs <= 64, "--jobs", "must be 1 to 64");
  CheckOption(max_upload > 0, "--max-upload", "must be positive");
  CheckOption(item_timeout > 0, "--item-timeout", "must be positive");
  CheckOption(threads_per_job >= 0, "--threads-per-job", "must be 0 (all cores) or more");
  if (!IsLoopbackHost(host) && token.empty())
    throw InputError("--host " + host + ": serving beyond this machine needs --token (or SVG360_TOKEN)");
}

namespace {

constexpr const char* kFamilyId = "([0-9a-f]{16})";
// The page: its own script and styles only, the API on the same origin, no framing.
constexpr const char* kPagePolicy =
    "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "connect-src 'self'; form-action 'none'; frame-ancestors 'none'; base-uri 'none'";
// A family's files (an upload's own SVG among them): shown, never run.
constexpr const char* kFilePolicy = "default-src 'none'; img-src data:; style-src 'unsafe-inline'; sandbox";

void SendJson(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void SendError(Response& res, int status, const std::string& message) { SendJson(res, status, {{"error", message}}); }

std::string ContentType(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".zip") return "application/zip";
  return "application/octet-stream";
}

class App {
 public:
  App(const ServeOptions& options, JobSettings settings)
      : options_(options), store_(options.data), runner_(store_, events_, std::move(settings)) {
    server_.new_task_queue = [] { return new httplib::ThreadPool(48); };
    server_.set_payload_max_length(size_t(options.max_upload));
    server_.set_tcp_nodelay(true);  // a response's header and body go out without waiting for an ACK
    server_.set_socket_options([this](int sock) {
      httplib::default_socket_options(sock);
      listen_socket_ = sock;  // the last socket made is the one that bound
    });
    server_.set_pre_routing_handler([this](const Request& req, Response& res) { return Guard(req, res); });
    server_.set_error_handler([](const Request&, Response& res) {
      if (res.body.empty()) SendError(res, res.status, res.status == 413 ? "request body over --max-upload" : "HTTP " + std::to_string(res.status));
    });
    server_.set_exception_handler([](const Request&, Response& res, std::exception_ptr e) {
      std::string what = "internal error";
      try {
        std::rethrow_exception(e);
      } catch (const std::exception& x) {
        what = x.what();
      } catch (...) {
      }
      spdlog::error("serve: {}", what);
      SendError(res, 500, what);
    });
    AddPageRoutes();
    AddFamilyRoutes();
    AddFileRoutes();
  }

  int Run();

 private:
  static constexpr int kListenBacklog = 256;
  int listen_socket_ = -1;
  httplib::Server::HandlerResponse Guard(const Request& req, Response& res);
  void AddPageRoutes();
  void AddFamilyRoutes();
  void AddFileRoutes();
  void Upload(const Request& req, Response& res);
  void Edit(const Request& req, Response& res);
  void Events(const Request& req, Response& res);
  fs::path CurrentFolder(const Request& req, Response& res, FamilyRecord& record);

  const ServeOptions& options_;
  FamilyStore store_;
  EventHub events_;
  JobRunner runner_;
  httplib::Server server_;
};

// Every request: the token when one is set (else the Host must name this machine, against DNS
// rebinding), and state changes only from the page's own origin.
httplib::Server::HandlerResponse App::Guard(const Request& req, Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  const std::string host = req.get_header_value("Host");
  if (!options_.token.empty()) {
    if (req.path == "/" && req.has_param("token") && TokenMatches(req.get_param_value("token"), options_.token)) {
      res.set_header("Set-Cookie", "svg360_token=" + options_.token + "; HttpOnly; SameSite=Strict; Path=/");
      res.set_redirect("/", 303);
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string auth = req.get_header_value("Authorization");
    const std::string given = auth.rfind("Bearer ", 0) == 0 ? auth.substr(7) : CookieValue(req.get_header_value("Cookie"), "svg360_token");
    if (!TokenMatches(given, options_.token)) {
      SendError(res, 401, "this server needs its token (Authorization: Bearer TOKEN, or open /?token=TOKEN once)");
      return httplib::Server::HandlerResponse::Handled;
    }
  } else {
    const std::string name = host.empty() || host.front() == '[' ? host.substr(0, host.find(']') + 1) : host.substr(0, host.find(':'));
    if (!IsLoopbackHost(name)) {
      SendError(res, 403, "Host '" + host + "' is not this machine (serve beyond it with --host and --token)");
      return httplib::Server::HandlerResponse::Handled;
    }
  }
  if (req.method != "GET" && req.method != "HEAD" &&
      !IsSameOrigin(req.get_header_value("Origin"), host, req.get_header_value("Sec-Fetch-Site"))) {
    SendError(res, 403, "state changes come from this server's own page");
    return httplib::Server::HandlerResponse::Handled;
  }
  return httplib::Server::HandlerResponse::Unhandled;
}

void App::AddPageRoutes() {
  server_.Get("/", [](const Request&, Response& res) {
    res.set_header("Content-Security-Policy", kPagePolicy);
    res.set_content(kPageHtml, "text/html; charset=utf-8");
  });
  server_.Get("/app.js", [](const Request&, Response& res) { res.set_content(kPageScript, "text/javascript; charset=utf-8"); });
  server_.Get("/api/health", [this](const Request&, Response& res) {
    SendJson(res, 200, {{"ok", true}, {"queued", runner_.queued()}, {"families", store_.List().size()}});
  });
  server_.Get("/api/events", [this](const Request& req, Response& res) { Events(req, res); });
}

void App::AddFamilyRoutes() {
  server_.Get("/api/families", [this](const Request&, Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const FamilyRecord& r : store_.List()) list.push_back(FamilyJson(store_, r, false));
    SendJson(res, 200, {{"families", list}});
  });
  server_.Post("/api/families", [this](const Request& req, Response& res) { Upload(req, res); });
  server_.Get(std::string("/api/families/") + kFamilyId, [this](const Request& req, Response& res) {
    const auto record = store_.Find(req.matches[1]);
    if (!record) return SendError(res, 404, "no family with id " + std::string(req.matches[1]));
    SendJson(res, 200, FamilyJson(store_, *record, true));
  });
  server_.Delete(std::string("/api/families/") + kFamilyId, [this](const Request& req, Response& res) {
    if (!store_.Delete(req.matches[1])) return SendError(res, 404, "no family with id " + std::string(req.matches[1]));
    events_.Publish({{"id", req.matches[1]}, {"deleted", true}});
    SendJson(res, 200, {{"id", req.matches[1]}, {"deleted", true}});
  });
  server_.Post(std::string("/api/families/") + kFamilyId + "/edits", [this](const Request& req, Response& res) { Edit(req, res); });
  server_.Post(std::string("/api/families/") + kFamilyId + "/undo", [this](const Request& req, Response& res) {
    const std::string id = req.matches[1];
    if (!store_.Find(id)) return SendError(res, 404, "no family with id " + id);
    if (!store_.Undo(id)) return SendError(res, 409, "nothing to undo (no earlier revision, or a job is pending)");
    const FamilyRecord record = *store_.Find(id);
    events_.Publish(FamilyJson(store_, record, false));
    SendJson(res, 200, FamilyJson(store_, record, false));
  });
}

void App::Upload(const Request& req, Response& res) {
  std::string body, name;
  if (req.is_multipart_form_data()) {
    if (!req.has_file("file")) return SendError(res, 400, "multipart upload without a field named 'file'");
    const httplib::MultipartFormData file = req.get_file_value("file");
    body = file.content;
    name = file.filename;
  } else {
    const std::string type = req.get_header_value("Content-Type");
    if (type.rfind("image/svg+xml", 0) != 0)
      return SendError(res, 400, "send the SVG as the body with Content-Type: image/svg+xml, or as multipart field 'file'");
    body = req.body;
    name = req.has_param("name") ? req.get_param_value("name") : req.get_header_value("X-Filename");
  }
  name = SanitizeUploadName(name);
  try {
    ParseSvg(body, name, LoadOptions{});  // what svg360 refuses is refused here, with its message
  } catch (const InputError& e) {
    return SendError(res, 400, e.what());
  }
  const FamilyRecord record = store_.Create(name, body);
  const int revision = store_.Queue(record.id, nullptr);
  events_.Publish(FamilyJson(store_, *store_.Find(record.id), false));  // "queued", before a worker can start it
  runner_.Submit({record.id, revision, nullptr});
  SendJson(res, 202, {{"id", record.id}, {"name", name}, {"revision", revision}});
}

void App::Edit(const Request& req, Response& res) {
  const std::string id = req.matches[1];
  const auto record = store_.Find(id);
  if (!record) return SendError(res, 404, "no family with id " + id);
  if (record->revision() == 0) return SendError(res, 409, "the family has no views yet to edit");
  const nlohmann::json edit = nlohmann::json::parse(req.body, nullptr, false);
  const nlohmann::json current = FamilyJson(store_, *record, true);
  try {
    CheckEdit(edit, current.at("manifest"));
  } catch (const InputError& e) {
    return SendError(res, 400, e.what());
  }
  const int revision = store_.Queue(id, edit);
  events_.Publish(FamilyJson(store_, *store_.Find(id), false));  // "queued", before a worker can start it
  runner_.Submit({id, revision, edit});
  SendJson(res, 202, {{"id", id}, {"revision", revision}});
}

// Server-sent events: one `family` event per change (the family's JSON), a comment every 15 s.
void App::Events(const Request&, Response& res) {
  res.set_header("Cache-Control", "no-cache");
  auto after = std::make_shared<int64_t>(events_.Last());
  res.set_chunked_content_provider("text/event-stream", [this, after](size_t, httplib::DataSink& sink) {
    if (events_.closed()) return false;
    const std::vector<std::string> news = events_.Next(*after, std::chrono::seconds(15));
    std::string out = news.empty() ? ": keep-alive\n\n" : "";
    for (const std::string& n : news) out += "event: family\ndata: " + n + "\n\n";
    return sink.write(out.data(), out.size()) && !events_.closed();
  });
}

// The folder of the revision a request reads: ?revision=N when the family has it, else the current.
fs::path App::CurrentFolder(const Request& req, Response& res, FamilyRecord& record) {
  const auto found = store_.Find(req.matches[1]);
  if (!found) return SendError(res, 404, "no family with id " + std::string(req.matches[1])), fs::path();
  record = *found;
  int revision = record.revision();
  if (req.has_param("revision")) {
    const std::string wanted = req.get_param_value("revision");
    revision = -1;
    for (int r : record.revisions)
      if (std::to_string(r) == wanted) revision = r;
  }
  if (revision <= 0) return SendError(res, 404, "no such revision (yet)"), fs::path();
  return store_.RevisionFolder(record.id, revision);
}

void App::AddFileRoutes() {
  server_.Get(std::string("/api/families/") + kFamilyId + "/files/(.+)", [this](const Request& req, Response& res) {
    FamilyRecord record;
    const fs::path folder = CurrentFolder(req, res, record);
    if (folder.empty()) return;
    const auto file = SafeFilePath(folder, req.matches[2]);
    if (!file) return SendError(res, 404, "no file '" + std::string(req.matches[2]) + "' in this family");
    res.set_header("Content-Security-Policy", kFilePolicy);
    res.set_header("Cache-Control", req.has_param("revision") ? "private, max-age=86400" : "no-cache");
    res.set_content(ReadFileLimited(*file, size_t{256} << 20), ContentType(*file));
  });
  server_.Get(std::string("/api/families/") + kFamilyId + "/download/(family\\.zip|sprites\\.png|sprites\\.json|model\\.glb)",
              [this](const Request& req, Response& res) {
                FamilyRecord record;
                const fs::path folder = CurrentFolder(req, res, record);
                if (folder.empty()) return;
                const std::string what = req.matches[2];
                const std::string stem = fs::path(record.name).stem().string();
                const Download d = MakeDownload(what, folder, stem, options_.data / "tmp", options_.executable);
                if (!d.error.empty()) return SendError(res, 500, d.error);
                res.set_header("Content-Disposition", "attachment; filename=\"" + stem + "-" + what + "\"");
                res.set_content(d.bytes, ContentType(what));
              });
}

int App::Run() {
  int port = options_.port;
  if (port == 0) port = server_.bind_to_any_port(options_.host);
  const bool bound = options_.port == 0 ? port > 0 : server_.bind_to_port(options_.host, options_.port);
  if (!bound) throw InputError("--host " + options_.host + " --port " + std::to_string(options_.port) + ": cannot listen there (in use?)");
  // Debian's libcpp-httplib listens with a backlog of 5, compiled in: a burst of uploads (a page
  // dropping many files, the test's 50) overflows it, and with SYN cookies the kernel then resets
  // connections whose handshake it dropped. listen() again on the bound socket sets a deeper one.
  if (listen_socket_ >= 0 && ::listen(listen_socket_, kListenBacklog) != 0) spdlog::warn("serve: cannot deepen the listen backlog");
  std::thread listener([this] { server_.listen_after_bind(); });
  std::cout << "svg360 serve: http://" << (options_.host.find(':') != std::string::npos ? "[" + options_.host + "]" : options_.host)
            << ":" << port << "/ (data " << store_.data().string() << ", " << options_.jobs << " jobs)" << std::endl;
  while (ReceivedSignal() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  spdlog::info("serve: stopping (signal {})", ReceivedSignal());
  events_.Close();
  server_.stop();
  listener.join();
  return 0;
}

}  // namespace

int Serve(const ServeOptions& options) {
  options.Check();
  JobSettings settings;
  settings.executable = options.executable.empty() ? batch::SelfExecutable() : options.executable;
  settings.run_flags = options.run_flags;
  settings.jobs = options.jobs;
  settings.threads_per_job = options.threads_per_job;
  settings.limits.timeout_seconds = options.item_timeout;
  settings.limits.memory_bytes = options.item_memory;
  std::signal(SIGPIPE, SIG_IGN);
  ServeOptions resolved = options;
  resolved.executable = settings.executable;
  App app(resolved, settings);
  return app.Run();
}

}  // namespace svg360::serve
