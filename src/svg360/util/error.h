// Error kinds shared by all stages.
//
// InputError: something the user can fix (bad file, bad option). The command line turns it into
// one line on stderr and exit code 2. Everything else (std::exception) is an internal error,
// exit code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace svg360 {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Throws InputError("<what>: <message>") when `condition` is false. Used by every Options::Check().
void CheckOption(bool condition, const std::string& what, const std::string& message);

// Throws std::logic_error with context when an internal invariant is broken.
void CheckInvariant(bool condition, const std::string& message);

}  // namespace svg360
