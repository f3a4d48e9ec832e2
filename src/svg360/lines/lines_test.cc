#include <gtest/gtest.h>

#include "svg360/lines/lines.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

TEST(Lines, Placeholder) { SUCCEED(); }

}  // namespace
}  // namespace svg360
