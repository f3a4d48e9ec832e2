#include "svg360/util/output_dir.h"

#include <gtest/gtest.h>

#include <fstream>

#include "svg360/util/error.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360 {
namespace {

TEST(AtomicOutputDir, NothingRemainsWithoutCommit) {
  const fs::path root = testing::TempDir("atomic1");
  fs::path temp;
  {
    AtomicOutputDir out(root / "out", false);
    temp = out.path();
    std::ofstream(out.path() / "half.txt") << "x";
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(root / "out"));
}

TEST(AtomicOutputDir, ExistingFolderNeedsForceAndIsReplacedWhole) {
  const fs::path root = testing::TempDir("atomic2");
  fs::create_directories(root / "out");
  std::ofstream(root / "out" / "old.txt") << "old";
  EXPECT_THROW(AtomicOutputDir(root / "out", false), InputError);
  {
    AtomicOutputDir out(root / "out", true);
    std::ofstream(out.path() / "new.txt") << "new";
    // Before commit the old folder is intact.
    EXPECT_TRUE(fs::exists(root / "out" / "old.txt"));
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(root / "out" / "new.txt"));
  EXPECT_FALSE(fs::exists(root / "out" / "old.txt"));
}

TEST(ReadFileLimited, RefusesLargeAndMissingFiles) {
  const fs::path root = testing::TempDir("readlimited");
  const auto path = testing::WriteText(root, "a.txt", std::string(100, 'a'));
  EXPECT_EQ(ReadFileLimited(path, 100).size(), 100u);
  EXPECT_THROW(ReadFileLimited(path, 99), InputError);
  EXPECT_THROW(ReadFileLimited(root / "missing", 99), InputError);
}

}  // namespace
}  // namespace svg360
