// What keeps `svg360 serve` safe to run (issue 38 §3): which hosts count as this machine, the
// token compared in constant time, same-origin requests, and request paths that can only name
// files inside a family's folder.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace svg360::serve {

// 127.0.0.1 (any 127.x), ::1 and localhost: binding there needs no token.
bool IsLoopbackHost(const std::string& host);

// `given` equals `token`, in time that depends on neither (both are hashed first).
bool TokenMatches(const std::string& given, const std::string& token);

// The value of cookie `name` in a Cookie header ("" when absent).
std::string CookieValue(const std::string& header, const std::string& name);

// A request from the page itself: no Origin header or one equal to http://HOST (the Host header),
// and Sec-Fetch-Site absent, same-origin or none.
bool IsSameOrigin(const std::string& origin, const std::string& host, const std::string& fetch_site);

// The file `relative` names under `root`, or nothing when it could lead elsewhere: empty, absolute,
// a backslash, a segment that is empty, "." or ".." or has a character outside [A-Za-z0-9._+-],
// or a symbolic link on the way, or not a regular file. `relative` is the decoded request path.
std::optional<std::filesystem::path> SafeFilePath(const std::filesystem::path& root, const std::string& relative);

}  // namespace svg360::serve
