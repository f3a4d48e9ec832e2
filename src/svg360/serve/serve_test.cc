#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "svg360/serve/jobs.h"
#include "svg360/serve/security.h"
#include "svg360/serve/store.h"
#include "svg360/util/error.h"

namespace svg360::serve {
namespace {

namespace fs = std::filesystem;

fs::path FreshFolder(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("svg360-serve-test-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ServeSecurity, RequestPathsStayInsideTheFamily) {
  const fs::path root = FreshFolder("paths");
  fs::create_directories(root / "views");
  std::ofstream(root / "views" / "000_yaw000_pitch+00.svg") << "<svg/>";
  std::ofstream(root / "manifest.json") << "{}";
  std::ofstream(root.parent_path() / "secret.txt") << "no";
  fs::create_symlink(root.parent_path() / "secret.txt", root / "link.json");
  fs::create_directory_symlink(root.parent_path(), root / "up");
  EXPECT_TRUE(SafeFilePath(root, "views/000_yaw000_pitch+00.svg"));
  EXPECT_TRUE(SafeFilePath(root, "manifest.json"));
  for (const char* bad : {"", "/etc/passwd", "../secret.txt", "views/../../secret.txt", "views/./x", "views//x", "views/",
                          "link.json", "up/secret.txt", "views", "..\\secret.txt", "%2e%2e/secret.txt", "nope.svg",
                          "views/000_yaw000_pitch+00.svg/", "manifest.json\n"})
    EXPECT_FALSE(SafeFilePath(root, bad)) << bad;
  fs::remove_all(root);
  fs::remove(root.parent_path() / "secret.txt");
}

TEST(ServeSecurity, TokensHostsAndOrigins) {
  EXPECT_TRUE(TokenMatches("s3cret-token", "s3cret-token"));
  EXPECT_FALSE(TokenMatches("s3cret-toke", "s3cret-token"));
  EXPECT_FALSE(TokenMatches("", ""));  // no token set: nothing matches it
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_TRUE(IsLoopbackHost("[::1]"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("evil.example"));
  EXPECT_EQ(CookieValue("a=1; svg360_token=abc; b=2", "svg360_token"), "abc");
  EXPECT_EQ(CookieValue("a=1", "svg360_token"), "");
  EXPECT_TRUE(IsSameOrigin("", "127.0.0.1:8360", ""));  // curl
  EXPECT_TRUE(IsSameOrigin("http://127.0.0.1:8360", "127.0.0.1:8360", "same-origin"));
  EXPECT_FALSE(IsSameOrigin("http://evil.example", "127.0.0.1:8360", "cross-site"));
  EXPECT_FALSE(IsSameOrigin("", "127.0.0.1:8360", "cross-site"));
  EXPECT_EQ(SanitizeUploadName("../../etc/passwd"), "passwd.svg");
  EXPECT_EQ(SanitizeUploadName("my drawing (2).svg"), "my_drawing__2_.svg");
  EXPECT_EQ(SanitizeUploadName(""), "drawing.svg");
  EXPECT_EQ(SanitizeUploadName(".."), "drawing.svg");
}

// The ledger is the library: a store opened again has every finished revision, marks what was
// queued or running failed with a reason, and removes the partial folders of killed children.
TEST(ServeStore, RestartKeepsFinishedFamiliesAndFailsUnfinishedOnes) {
  const fs::path data = FreshFolder("store");
  std::string done_id, open_id;
  {
    FamilyStore store(data);
    done_id = store.Create("cup.svg", "<svg/>").id;
    const int r1 = store.Queue(done_id, nullptr);
    store.Started(done_id, r1);
    fs::create_directories(store.RevisionFolder(done_id, r1));
    store.Finished(done_id, r1, 0.5);
    const int r2 = store.Queue(done_id, {{"part", "p001"}, {"depth", 2}});
    fs::create_directories(store.RevisionFolder(done_id, r2));  // a killed edit's partial output
    open_id = store.Create("fox.svg", "<svg/>").id;
    store.Queue(open_id, nullptr);
  }
  // A kill -9 mid-append leaves a torn last line.
  const int fd = open((data / "serve.jsonl").c_str(), O_WRONLY | O_APPEND);
  ASSERT_EQ(write(fd, "{\"event\":\"do", 12), 12);
  close(fd);
  FamilyStore again(data);
  const auto done = again.Find(done_id), open = again.Find(open_id);
  ASSERT_TRUE(done && open);
  EXPECT_EQ(done->revision(), 1);
  EXPECT_EQ(done->status, FamilyStatus::kFailed);  // its edit did not finish
  EXPECT_NE(done->message.find("server stopped"), std::string::npos);
  EXPECT_TRUE(fs::exists(again.RevisionFolder(done_id, 1)));
  EXPECT_FALSE(fs::exists(again.RevisionFolder(done_id, 2)));
  EXPECT_EQ(open->status, FamilyStatus::kFailed);
  EXPECT_EQ(open->revision(), 0);
  EXPECT_EQ(again.List().size(), 2u);
  EXPECT_TRUE(again.Delete(open_id));
  EXPECT_FALSE(fs::exists(again.FamilyFolder(open_id)));
  EXPECT_EQ(FamilyStore(data).List().size(), 1u);
  fs::remove_all(data);
}

TEST(ServeJobs, EditsAreCheckedAndBecomeEditArguments) {
  const nlohmann::json manifest = {{"parts", {{{"id", "p001"}, {"role", "body"}}, {{"id", "p002"}, {"role", "decal"}}}}};
  EXPECT_NO_THROW(CheckEdit({{"part", "p001"}, {"depth", 1.5}}, manifest));
  EXPECT_NO_THROW(CheckEdit({{"part", "p002"}, {"fill", "#3a7"}}, manifest));
  EXPECT_NO_THROW(CheckEdit({{"part", "p002"}, {"flat", false}}, manifest));
  EXPECT_THROW(CheckEdit({{"part", "p002"}, {"depth", 2}}, manifest), InputError);  // a sticker
  EXPECT_THROW(CheckEdit({{"part", "p009"}, {"depth", 2}}, manifest), InputError);
  EXPECT_THROW(CheckEdit({{"part", "p001"}, {"depth", 0}}, manifest), InputError);
  EXPECT_THROW(CheckEdit({{"part", "p001"}, {"shape", "blob"}}, manifest), InputError);
  EXPECT_THROW(CheckEdit({{"part", "p001"}, {"fill", "#3a7"}, {"remove", true}}, manifest), InputError);
  EXPECT_THROW(CheckEdit({{"part", "p001"}, {"fill", "transparent"}}, manifest), InputError);
  EXPECT_THROW(CheckEdit("p001", manifest), InputError);
  EXPECT_EQ(EditArguments({{"part", "p001"}, {"depth", 1.5}}), (std::vector<std::string>{"--part", "p001", "--depth", "1.5"}));
  EXPECT_EQ(EditArguments({{"part", "p001"}, {"flat", true}}), (std::vector<std::string>{"--part", "p001", "--flat"}));
  EXPECT_EQ(EditArguments({{"part", "p001"}, {"name", "wheel"}}), (std::vector<std::string>{"--part", "p001", "--rename", "wheel"}));
}

}  // namespace
}  // namespace svg360::serve
