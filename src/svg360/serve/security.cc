#include "svg360/serve/security.h"

#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <cctype>

namespace svg360::serve {

namespace fs = std::filesystem;

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

bool TokenMatches(const std::string& given, const std::string& token) {
  if (token.empty()) return false;
  unsigned char a[SHA256_DIGEST_LENGTH], b[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(given.data()), given.size(), a);
  SHA256(reinterpret_cast<const unsigned char*>(token.data()), token.size(), b);
  return CRYPTO_memcmp(a, b, sizeof a) == 0;
}

std::string CookieValue(const std::string& header, const std::string& name) {
  size_t start = 0;
  while (start < header.size()) {
    size_t end = header.find(';', start);
    if (end == std::string::npos) end = header.size();
    size_t b = start;
    while (b < end && header[b] == ' ') ++b;
    const std::string pair = header.substr(b, end - b);
    if (pair.rfind(name + "=", 0) == 0) return pair.substr(name.size() + 1);
    start = end + 1;
  }
  return "";
}

bool IsSameOrigin(const std::string& origin, const std::string& host, const std::string& fetch_site) {
  if (!fetch_site.empty() && fetch_site != "same-origin" && fetch_site != "none") return false;
  return origin.empty() || (!host.empty() && origin == "http://" + host);
}

std::optional<fs::path> SafeFilePath(const fs::path& root, const std::string& relative) {
  if (relative.empty() || relative.front() == '/' || relative.size() > 1000) return std::nullopt;
  fs::path path = root;
  size_t start = 0;
  while (start <= relative.size()) {
    size_t end = relative.find('/', start);
    if (end == std::string::npos) end = relative.size();
    const std::string segment = relative.substr(start, end - start);
    if (segment.empty() || segment == "." || segment == "..") return std::nullopt;
    for (const char c : segment)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-' && c != '+') return std::nullopt;
    path /= segment;
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(path, ec);
    if (ec || fs::is_symlink(status) || !fs::exists(status)) return std::nullopt;
    start = end + 1;
  }
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return std::nullopt;
  return path;
}

}  // namespace svg360::serve
