#pragma once
// What `formation_sim batch` (batch_run.cpp) and `formation_sim merge` (batch_merge.cpp) share:
// the shard record of shard.yaml, a runs.csv's text, the aggregate as a terminal table, and the
// hard links that stage a folder's other entries beside its new set.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "batch.hpp"

namespace formation::sim {

/// What a shard folder records in shard.yaml.
struct ShardInfo {
  std::string batch, name, hash;
  long shard = 1, shards = 1, total_runs = 0, runs_per_point = 1, uavs = 0;
  std::vector<std::string> grid_keys, controllers;
  std::vector<long> run_ids;
};

/// The runs.csv text: the header line, then each row's line.
std::string runsCsv(const std::string& header, const std::vector<RunRow>& rows);

/// The aggregate as a terminal table (numbers to 4 significant digits).
void printAggregate(std::ostream& out, const std::string& aggregate);

/// A hard link `to` of the file `from` (a copy where the file system has none); a folder is
/// linked entry by entry (linkTree with `hidden`), a symbolic link copied as a link.
void linkPath(const std::filesystem::path& from, const std::filesystem::path& to, bool hidden);

/// Hard links of the entries of the folder `from` into `to` (created), folders recursively.
/// Left out: the entries in `skip`, those `to` has already, and those named with a leading '.'
/// (temporaries) unless `hidden`.
void linkTree(const std::filesystem::path& from, const std::filesystem::path& to,
              const std::vector<std::string>& skip = {}, bool hidden = false);

/// Stages in `staging`, as hard links, the entries of the batch or merge folder `dir` that are
/// not the set's (`names`): `.partial` (the records and run folders, without temporaries) and
/// the rest whole (a figures/ folder, the shard folders a merge reads). The folder so never
/// lacks them, at any instant of the swap (OutputSet would move them in after it).
void stageKept(const std::filesystem::path& dir, const std::filesystem::path& staging,
               const std::vector<std::string>& names);

}  // namespace formation::sim
