#include "svg360/batch/items.h"

#include <openssl/evp.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "svg360/util/error.h"

extern char** environ;

namespace fs = std::filesystem;

namespace svg360::batch {

namespace {

bool IsSvg(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".svg";
}

std::string KeyOf(const fs::path& relative) {
  fs::path key = relative.lexically_normal();
  key.replace_extension();
  return key.generic_string();
}

// A file named on the command line or in a list: its path as written when it stays below the
// folder it is relative to, else its file name.
std::string KeyOfFile(const fs::path& written) {
  const fs::path normal = written.lexically_normal();
  const bool below = normal.is_relative() && !normal.empty() && *normal.begin() != "..";
  return KeyOf(below ? normal : normal.filename());
}

// The same folder, however it is spelled (symlinks and .. resolved); false when either is missing.
bool SameFolder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return !b.empty() && fs::equivalent(a, b, ec) && !ec;
}

void AddFolder(const fs::path& root, const fs::path& outdir, std::vector<BatchItem>& items) {
  std::error_code ec;
  fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw InputError(root.string() + ": cannot read folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw InputError(root.string() + ": cannot read folder: " + ec.message());
    const fs::path& p = it->path();
    const bool hidden = p.filename().string().starts_with(".");  // and our own temporary folders
    if (hidden || (it->is_directory() && SameFolder(p, outdir))) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && IsSvg(p)) items.push_back({p, KeyOf(fs::relative(p, root))});
  }
}

void AddList(const fs::path& list, std::vector<BatchItem>& items) {
  std::ifstream in(list);
  if (!in) throw InputError(list.string() + ": cannot open list");
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    const size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    const fs::path written = line.substr(start);
    const fs::path path = written.is_absolute() ? written : list.parent_path() / written;
    if (!fs::is_regular_file(path)) {
      throw InputError(list.string() + ":" + std::to_string(number) + ": " + path.string() + ": no such file");
    }
    items.push_back({path, KeyOfFile(written)});
  }
}

int ParseInt(const std::string& text, const std::string& what) {
  size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw InputError(what + ": expected a whole number, got '" + text + "'");
  return value;
}

std::string Get(const std::map<std::string, std::string>& env, const std::string& name) {
  const auto it = env.find(name);
  return it == env.end() ? std::string() : it->second;
}

}  // namespace

std::vector<BatchItem> CollectBatchItems(const std::vector<std::string>& inputs, const fs::path& outdir) {
  std::vector<BatchItem> items;
  for (const std::string& in : inputs) {
    if (in.starts_with("@")) {
      AddList(in.substr(1), items);
    } else if (fs::is_directory(in)) {
      if (SameFolder(in, outdir)) throw InputError(in + ": is the batch's output folder, not an input");
      AddFolder(in, outdir, items);
    } else if (fs::is_regular_file(in)) {
      items.push_back({in, KeyOfFile(in)});
    } else {
      throw InputError(in + ": no such file or folder");
    }
  }
  std::sort(items.begin(), items.end(), [](const BatchItem& a, const BatchItem& b) { return a.key < b.key; });
  for (size_t i = 1; i < items.size(); ++i) {
    if (items[i].key == items[i - 1].key) {
      throw InputError(items[i - 1].input.string() + " and " + items[i].input.string() +
                       " would share the output folder '" + items[i].key + "'");
    }
  }
  if (items.empty()) throw InputError("batch: no SVG files in the inputs given");
  return items;
}

void ShardSpec::Check() const {
  CheckOption(count >= 1, "--shard", "the shard count must be at least 1");
  CheckOption(index >= 0 && index < count, "--shard",
              "index " + std::to_string(index) + " is outside 0.." + std::to_string(count - 1));
}

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < size; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

int ShardOf(const std::string& key, int count) {
  CheckInvariant(count >= 1, "ShardOf: count < 1");
  const std::string hex = Sha256Hex(key);
  const uint64_t prefix = std::stoull(hex.substr(0, 16), nullptr, 16);
  return static_cast<int>(prefix % static_cast<uint64_t>(count));
}

ShardSpec ParseShard(const std::string& spec, const std::map<std::string, std::string>& env) {
  ShardSpec shard;
  if (spec.empty() || spec == "none") return shard;
  const size_t slash = spec.find('/');
  const std::string head = spec.substr(0, slash);
  const std::string tail = slash == std::string::npos ? "" : spec.substr(slash + 1);
  if (head != "auto") {
    if (slash == std::string::npos) throw InputError("--shard: expected I/N or auto, got '" + spec + "'");
    shard.index = ParseInt(head, "--shard index");
    shard.count = ParseInt(tail, "--shard count");
    shard.source = "explicit";
    shard.Check();
    return shard;
  }
  const int given_count = tail.empty() ? 0 : ParseInt(tail, "--shard count");
  const std::string env_count = Get(env, "SVG360_SHARD_COUNT");
  auto count_from_option_or_env = [&](const std::string& engine) {
    if (given_count > 0) return given_count;
    if (!env_count.empty()) return ParseInt(env_count, "SVG360_SHARD_COUNT");
    throw InputError("--shard auto: " + engine + " gives the index but not the count; use --shard auto/N or set SVG360_SHARD_COUNT");
  };
  if (!Get(env, "SLURM_ARRAY_TASK_ID").empty()) {
    const int id = ParseInt(Get(env, "SLURM_ARRAY_TASK_ID"), "SLURM_ARRAY_TASK_ID");
    const std::string min = Get(env, "SLURM_ARRAY_TASK_MIN");
    const std::string count = Get(env, "SLURM_ARRAY_TASK_COUNT");
    shard.index = id - (min.empty() ? 0 : ParseInt(min, "SLURM_ARRAY_TASK_MIN"));
    shard.count = given_count > 0 ? given_count
                  : !count.empty() ? ParseInt(count, "SLURM_ARRAY_TASK_COUNT")
                                   : count_from_option_or_env("Slurm");
    shard.source = "slurm";
  } else if (!Get(env, "JOB_COMPLETION_INDEX").empty()) {
    shard.index = ParseInt(Get(env, "JOB_COMPLETION_INDEX"), "JOB_COMPLETION_INDEX");
    shard.count = count_from_option_or_env("Kubernetes (JOB_COMPLETION_INDEX)");
    shard.source = "kubernetes";
  } else if (!Get(env, "PARALLEL_SEQ").empty()) {
    shard.index = ParseInt(Get(env, "PARALLEL_SEQ"), "PARALLEL_SEQ") - 1;
    shard.count = count_from_option_or_env("GNU parallel (PARALLEL_SEQ)");
    shard.source = "parallel";
  } else if (!Get(env, "SVG360_SHARD_INDEX").empty()) {
    shard.index = ParseInt(Get(env, "SVG360_SHARD_INDEX"), "SVG360_SHARD_INDEX");
    shard.count = count_from_option_or_env("SVG360_SHARD_INDEX");
    shard.source = "env";
  } else {
    throw InputError(
        "--shard auto: no shard in the environment (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, PARALLEL_SEQ or "
        "SVG360_SHARD_INDEX)");
  }
  shard.Check();
  return shard;
}

std::map<std::string, std::string> ProcessEnvironment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    const size_t eq = entry.find('=');
    if (eq != std::string::npos) env[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  return env;
}

}  // namespace svg360::batch
