#include "svg360/pipeline/options.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "svg360/eval/novel_views.h"

namespace svg360 {
namespace {

// Every stage's name table: names unique, each value listed once, and each name parses back to
// its value (what options.json, the manifest and the command line rely on).
template <class Enum, size_t N>
void ExpectTableRoundTrips(const EnumNames<Enum, N>& table) {
  std::set<std::string> names;
  std::set<int> values;
  for (const EnumName<Enum>& entry : table) {
    EXPECT_TRUE(names.insert(std::string(entry.name)).second) << entry.name;
    EXPECT_TRUE(values.insert(static_cast<int>(entry.value)).second) << entry.name;
    EXPECT_EQ(ToString(entry.value), entry.name);
    EXPECT_EQ(ValueNamed(table, entry.name, "test"), entry.value);
  }
  // The enums number their values 0..N-1, so a table of N distinct values lists them all.
  EXPECT_EQ(*values.rbegin(), int(N) - 1);
}

TEST(Options, EveryEnumNameTableRoundTrips) {
  ExpectTableRoundTrips(kShadingNames);
  ExpectTableRoundTrips(kSplatFilterNames);
  ExpectTableRoundTrips(kFrameModeNames);
  ExpectTableRoundTrips(kShapePriorNames);
  ExpectTableRoundTrips(kBackModeNames);
  ExpectTableRoundTrips(kDepthModelNames);
  ExpectTableRoundTrips(kPlyAxesNames);
  ExpectTableRoundTrips(kSegmentationModeNames);
  ExpectTableRoundTrips(kMemoryReadNames);
  ExpectTableRoundTrips(kPartModeNames);
  ExpectTableRoundTrips(kDrawingStyleNames);
  ExpectTableRoundTrips(kLineRoleNames);
  ExpectTableRoundTrips(kViewBucketNames);
}

TEST(Options, DefaultsPassTheirChecksAndSerialize) {
  const RunOptions options;
  EXPECT_NO_THROW(options.Check());
  const nlohmann::json j = options.ToJson();
  EXPECT_EQ(j["segment"]["mode"], "labels");
  EXPECT_EQ(j["lift"]["shape"], "auto");
  EXPECT_EQ(j["frame"], "canvas");
}

}  // namespace
}  // namespace svg360
