#include "svg360/batch/batch.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <set>

#include "svg360/batch/report.h"
#include "svg360/util/error.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360::batch {
namespace {

using svg360::testing::TempDir;
using svg360::testing::WriteText;

TEST(Shard, IsTheFirstEightBytesOfSha256ModTheCount) {
  // printf 'animals/deer' | sha256sum -> adf4004185682caf...; 0xadf4004185682caf mod 7 = 5.
  EXPECT_EQ(Sha256Hex("animals/deer").substr(0, 16), "adf4004185682caf");
  EXPECT_EQ(ShardOf("animals/deer", 4), 3);
  EXPECT_EQ(ShardOf("animals/deer", 7), 5);
  EXPECT_EQ(ShardOf("animals/deer", 1), 0);
}

TEST(Shard, SplitsACatalogueIntoDisjointShardsThatCoverIt) {
  std::map<int, int> sizes;
  for (int i = 0; i < 4000; ++i) ++sizes[ShardOf("icons/emoji_u" + std::to_string(i), 8)];
  ASSERT_EQ(sizes.size(), 8u);
  for (const auto& [shard, size] : sizes) {
    EXPECT_GT(size, 400) << shard;  // 500 expected; a fair split, not one shard with everything
    EXPECT_LT(size, 600) << shard;
  }
}

TEST(Shard, ReadsEachEnginesEnvironment) {
  const ShardSpec slurm = ParseShard("auto", {{"SLURM_ARRAY_TASK_ID", "7"}, {"SLURM_ARRAY_TASK_MIN", "5"}, {"SLURM_ARRAY_TASK_COUNT", "4"}});
  EXPECT_EQ(slurm.index, 2);
  EXPECT_EQ(slurm.count, 4);
  EXPECT_EQ(slurm.source, "slurm");
  const ShardSpec k8s = ParseShard("auto/6", {{"JOB_COMPLETION_INDEX", "5"}});
  EXPECT_EQ(k8s.index, 5);
  EXPECT_EQ(k8s.count, 6);
  EXPECT_EQ(k8s.source, "kubernetes");
  const ShardSpec k8s_env = ParseShard("auto", {{"JOB_COMPLETION_INDEX", "0"}, {"SVG360_SHARD_COUNT", "3"}});
  EXPECT_EQ(k8s_env.count, 3);
  const ShardSpec parallel = ParseShard("auto/4", {{"PARALLEL_SEQ", "1"}});
  EXPECT_EQ(parallel.index, 0);
  EXPECT_EQ(parallel.source, "parallel");
  const ShardSpec explicit_shard = ParseShard("2/5", {});
  EXPECT_EQ(explicit_shard.index, 2);
  EXPECT_EQ(explicit_shard.count, 5);
  EXPECT_FALSE(ParseShard("none", {}).Sharded());
}

TEST(Shard, RefusesWhatItCannotUse) {
  EXPECT_THROW(ParseShard("auto", {}), InputError);                                  // no engine
  EXPECT_THROW(ParseShard("auto", {{"JOB_COMPLETION_INDEX", "1"}}), InputError);     // no count
  EXPECT_THROW(ParseShard("auto/2", {{"JOB_COMPLETION_INDEX", "2"}}), InputError);   // out of range
  EXPECT_THROW(ParseShard("3/3", {}), InputError);
  EXPECT_THROW(ParseShard("1/x", {}), InputError);
  EXPECT_THROW(ParseShard("7", {}), InputError);
}

TEST(Items, KeysAreRelativeToTheirRootAndCollisionsAreRefused) {
  const fs::path dir = TempDir("batch_items");
  for (const char* sub : {"set/animals", "set/.hidden", "other"}) fs::create_directories(dir / sub);
  WriteText(dir / "set" / "animals", "deer.svg", "<svg/>");
  WriteText(dir / "set", "car.SVG", "<svg/>");
  WriteText(dir / "set", "notes.txt", "x");
  WriteText(dir / "set" / ".hidden", "skip.svg", "<svg/>");
  WriteText(dir / "other", "car.svg", "<svg/>");
  WriteText(dir, "list.txt", "# icons\nother/car.svg\n\n  set/animals/deer.svg  \n");
  const std::vector<BatchItem> items = CollectBatchItems({(dir / "set").string()});
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].key, "animals/deer");
  EXPECT_EQ(items[1].key, "car");
  const std::vector<BatchItem> listed = CollectBatchItems({"@" + (dir / "list.txt").string()});
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].key, "other/car");
  EXPECT_EQ(listed[1].key, "set/animals/deer");
  // set/car.SVG and other/car.svg both want OUTDIR/car.
  EXPECT_THROW(CollectBatchItems({(dir / "set").string(), (dir / "other").string()}), InputError);
  EXPECT_THROW(CollectBatchItems({(dir / "missing").string()}), InputError);
  // A batch whose output lies inside its input never takes its own views as items.
  fs::create_directories(dir / "set" / "out" / "car" / "views");
  WriteText(dir / "set" / "out" / "car" / "views", "000.svg", "<svg/>");
  EXPECT_EQ(CollectBatchItems({(dir / "set").string()}, dir / "set" / "out").size(), 2u);
  EXPECT_EQ(CollectBatchItems({(dir / "set").string()}).size(), 3u);
  EXPECT_THROW(CollectBatchItems({(dir / "set" / "out").string()}, dir / "set" / "out"), InputError);
  EXPECT_THROW(CollectBatchItems({(dir / "set" / "notes.txt").string() + "x"}), InputError);
}

LedgerEntry Entry(const std::string& key, const std::string& status, const std::string& finished) {
  LedgerEntry e;
  e.key = key;
  e.status = status;
  e.exit_class = status == "ok" ? "ok" : "crash";
  e.finished = finished;
  e.seconds = 1.5;
  return e;
}

TEST(Ledger, ATornLastLineIsIgnoredAndRepairedBeforeTheNextAppend) {
  const fs::path dir = TempDir("batch_ledger");
  {
    LedgerWriter writer(LedgerPath(dir, 0, 1), false);
    writer.Append(Entry("a", "failed", "2026-12-17T00:00:00.000Z"));
    writer.Append(Entry("a", "ok", "2026-12-17T00:00:01.000Z"));
  }
  {  // kill -9 in the middle of a write
    std::ofstream out(dir / "batch.jsonl", std::ios::app);
    out << R"({"key":"b","status":"o)";
  }
  EXPECT_EQ(ReadLedgers(dir).size(), 2u);
  {
    LedgerWriter writer(LedgerPath(dir, 0, 1), false);
    writer.Append(Entry("b", "ok", "2026-12-17T00:00:02.000Z"));
  }
  const std::vector<LedgerEntry> entries = ReadLedgers(dir);
  ASSERT_EQ(entries.size(), 3u);
  const auto latest = LatestByKey(entries);
  EXPECT_EQ(latest.at("a").status, "ok");
  EXPECT_EQ(latest.at("b").status, "ok");
  // A bad line that is not the torn last one is a corrupt ledger: refused, not skipped.
  WriteText(dir, "batch.shard-0-of-2.jsonl", "not json\n");
  EXPECT_THROW(ReadLedgers(dir), InputError);
}

TEST(Ledger, ShardsWriteTheirOwnFilesAndTheReportMergesThem) {
  const fs::path dir = TempDir("batch_merge");
  EXPECT_EQ(LedgerPath(dir, 1, 3).filename(), "batch.shard-1-of-3.jsonl");
  {
    LedgerWriter a(LedgerPath(dir, 0, 2), false);
    a.Append(Entry("x", "ok", "2026-12-17T00:00:00.000Z"));
    a.Append(Entry("y", "failed", "2026-12-17T00:00:00.500Z"));
    LedgerWriter b(LedgerPath(dir, 1, 2), false);
    b.Append(Entry("z", "ok", "2026-12-17T00:00:01.000Z"));
  }
  const BatchReport report = MergeLedgers({dir});
  EXPECT_EQ(report.items.size(), 3u);
  EXPECT_EQ(report.ok, 2);
  EXPECT_EQ(report.failed, 1);
  EXPECT_EQ(report.done_twice, 0);
  EXPECT_DOUBLE_EQ(report.p50_seconds, 1.5);
  EXPECT_NE(report.ToText().find("failed y (crash)"), std::string::npos);
  WriteCatalogueHtml(report, dir / "index.html");
  std::ifstream in(dir / "index.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("href=\"x/index.html\""), std::string::npos);
  EXPECT_NE(html.find("src=\"z/turntable.svg\""), std::string::npos);
  EXPECT_EQ(html.find("src=\"y/turntable.svg\""), std::string::npos);  // a failed item has no card
}

TEST(Child, ReportsExitCodesSignalsStderrAndPeakMemory) {
  ChildProcess ok({"/bin/sh", "-c", "echo 'svg360: error: a.svg: bad' >&2; exit 2"}, {});
  while (!ok.Poll()) usleep(10000);
  EXPECT_EQ(ok.outcome().exit_code, 2);
  EXPECT_EQ(ok.outcome().signal, 0);
  EXPECT_GT(ok.outcome().peak_memory_bytes, 0);
  const LedgerEntry input = ClassifyOutcome(ok.outcome(), {}, "/nonexistent");
  EXPECT_EQ(input.status, "failed");
  EXPECT_EQ(input.exit_class, "input");
  EXPECT_EQ(input.message, "a.svg: bad");

  ChildProcess crash({"/bin/sh", "-c", "kill -SEGV $$"}, {});
  while (!crash.Poll()) usleep(10000);
  const LedgerEntry crashed = ClassifyOutcome(crash.outcome(), {}, "/nonexistent");
  EXPECT_EQ(crashed.exit_class, "crash");
  EXPECT_EQ(crashed.exit_code, 128 + 11);
  EXPECT_NE(crashed.message.find("SIGSEGV"), std::string::npos) << crashed.message;
}

TEST(Child, IsKilledWithItsWholeGroupAtTheTimeLimit) {
  const fs::path dir = TempDir("batch_child_timeout");
  const fs::path marker = dir / "grandchild-alive";
  // The child starts a grandchild in its group; both must be gone after the time limit.
  ChildProcess hang({"/bin/sh", "-c", "(sleep 3; touch " + marker.string() + ") & sleep 30"}, {0.3, 0});
  while (!hang.Poll()) usleep(10000);
  EXPECT_TRUE(hang.outcome().timed_out);
  EXPECT_LT(hang.outcome().seconds, 5.0);
  const LedgerEntry entry = ClassifyOutcome(hang.outcome(), {0.3, 0}, dir);
  EXPECT_EQ(entry.exit_class, "timeout");
  sleep(4);
  EXPECT_FALSE(fs::exists(marker));
}

TEST(Child, AnAddressSpaceLimitStopsAnAllocationThatIsTooBig) {
  // 256 MiB of address space: dd allocates a buffer of its block size up front, so 1 GiB must
  // fail and 16 MiB must not.
  ChildProcess big({"/bin/dd", "if=/dev/zero", "of=/dev/null", "bs=1G", "count=1"}, {10, int64_t{256} << 20});
  while (!big.Poll()) usleep(10000);
  EXPECT_NE(big.outcome().exit_code, 0);
  EXPECT_NE(big.outcome().stderr_tail.find("memory exhausted"), std::string::npos) << big.outcome().stderr_tail;
  ChildProcess small({"/bin/dd", "if=/dev/zero", "of=/dev/null", "bs=16M", "count=1"}, {10, int64_t{256} << 20});
  while (!small.Poll()) usleep(10000);
  EXPECT_EQ(small.outcome().exit_code, 0);
}

TEST(Leftovers, OnlyThisItemsTemporaryFoldersAreRemoved) {
  const fs::path dir = TempDir("batch_leftovers");
  fs::create_directories(dir / "animals" / ".deer.tmp-123");
  fs::create_directories(dir / "animals" / ".deer.tmp-123.old");
  fs::create_directories(dir / "animals" / ".deer.tmp-x");        // not ours: not a pid
  fs::create_directories(dir / "animals" / ".deer2.tmp-123");     // another item
  fs::create_directories(dir / "animals" / "deer");               // the family itself
  RemoveLeftovers(dir, "animals/deer");
  EXPECT_FALSE(fs::exists(dir / "animals" / ".deer.tmp-123"));
  EXPECT_FALSE(fs::exists(dir / "animals" / ".deer.tmp-123.old"));
  EXPECT_TRUE(fs::exists(dir / "animals" / ".deer.tmp-x"));
  EXPECT_TRUE(fs::exists(dir / "animals" / ".deer2.tmp-123"));
  EXPECT_TRUE(fs::exists(dir / "animals" / "deer"));
}

TEST(Options, JobsTimesThreadsNeverExceedTheCores) {
  BatchOptions o;
  o.program = "/bin/true";
  o.cores = 2;
  o.jobs = 2;
  EXPECT_EQ(o.ThreadsPerItem(), 1);
  o.jobs = 1;
  EXPECT_EQ(o.ThreadsPerItem(), 2);
  o.jobs = 3;
  EXPECT_THROW(o.Check(), InputError);
  o.jobs = 1;
  o.resume = o.force = true;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace svg360::batch
