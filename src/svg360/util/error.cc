#include "svg360/util/error.h"

namespace svg360 {

void CheckOption(bool condition, const std::string& what, const std::string& message) {
  if (!condition) throw InputError(what + ": " + message);
}

void CheckInvariant(bool condition, const std::string& message) {
  if (!condition) throw std::logic_error("internal invariant broken: " + message);
}

}  // namespace svg360
