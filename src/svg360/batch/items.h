// What a catalogue run works on: the items named by `svg360 batch` inputs, each with a stable key
// that decides its output folder and its shard.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace svg360::batch {

struct BatchItem {
  std::filesystem::path input;  // the SVG file as found
  // Its path relative to the root it was found under, '/'-separated, without ".svg": a folder
  // input's files are keyed relative to that folder, a file (named or listed) by its relative
  // path as written when that stays below the working folder, else by its file name.
  std::string key;
};

// The items of `inputs`: SVG files, folders (searched recursively for *.svg, hidden entries
// skipped) and @list.txt files (one path a line; blank lines and lines starting with '#' skipped;
// relative lines are relative to the list's folder). Sorted by key. A folder search never enters
// `outdir` (the batch's own output: its views are SVGs too). Throws InputError for a missing
// path, for two inputs that map to the same key (they would share an output folder) and when no
// SVG is found.
std::vector<BatchItem> CollectBatchItems(const std::vector<std::string>& inputs,
                                         const std::filesystem::path& outdir = {});

// Which shard of a catalogue this run works on: items whose ShardOf(key, count) is `index`.
struct ShardSpec {
  int index = 0;
  int count = 1;
  std::string source = "none";  // where it came from: none | explicit | slurm | kubernetes | parallel | env
  bool Sharded() const { return count > 1; }
  void Check() const;
};

// The stable shard of a key: the first 8 bytes of SHA-256 of its UTF-8 bytes, big-endian, mod
// `count`. Independent of listing order, machine and build.
int ShardOf(const std::string& key, int count);

// Parses --shard: "I/N" (0 <= I < N), or "auto" / "auto/N", which read the engine's environment:
//   Slurm job arrays: SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT;
//   Kubernetes Indexed Jobs: JOB_COMPLETION_INDEX, the count from "auto/N" or SVG360_SHARD_COUNT;
//   GNU parallel: PARALLEL_SEQ - 1 (it counts from 1), the count from "auto/N" or SVG360_SHARD_COUNT;
//   explicit: SVG360_SHARD_INDEX and SVG360_SHARD_COUNT.
// `env` is the environment to read (tests pass their own). Throws InputError naming what is
// missing or out of range.
ShardSpec ParseShard(const std::string& spec, const std::map<std::string, std::string>& env);
// The process environment as a map, for ParseShard.
std::map<std::string, std::string> ProcessEnvironment();

// Lowercase hex SHA-256 of bytes (OpenSSL).
std::string Sha256Hex(const std::string& bytes);

}  // namespace svg360::batch
