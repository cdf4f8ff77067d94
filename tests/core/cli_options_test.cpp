// The options shared by every batch subcommand (core/cli.h) and the progress
// line's ETA format (core/progress.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"
#include "dmoe/core/progress.h"

namespace dmoe {
namespace {

cli::CommonOptions parse(std::vector<std::string> args) {
  CLI::App app("t");
  cli::CommonOptions o;
  cli::add_progress_options(app, o);
  cli::add_workers_option(app, o);
  cli::add_job_shard_options(app, o);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  return o;
}

TEST(CommonOptions, ProgressSpellings) {
  EXPECT_EQ(parse({}).progress, -1);
  EXPECT_EQ(parse({"--progress"}).progress, 1);
  EXPECT_EQ(parse({"--progress=always"}).progress, 1);
  EXPECT_EQ(parse({"--progress", "never"}).progress, 0);
  EXPECT_EQ(parse({"--progress=auto"}).progress, -1);
  EXPECT_EQ(parse({"--no-progress"}).progress, 0);
  EXPECT_THROW(parse({"--progress=sometimes"}), CLI::ParseError);
}

TEST(CommonOptions, WorkersAndShards) {
  const auto o = parse({"-j", "3", "--num-shards", "4", "--shard-index", "2"});
  EXPECT_EQ(o.workers, 3);
  EXPECT_EQ(o.num_shards, 4);
  EXPECT_EQ(o.shard_index, 2);
  EXPECT_THROW(parse({"--workers", "-1"}), CLI::ParseError);
}

TEST(CommonOptions, SlurmDefaultsOnlyWhenNotGiven) {
  ::setenv("SLURM_ARRAY_TASK_COUNT", "8", 1);
  ::setenv("SLURM_ARRAY_TASK_ID", "12", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "10", 1);
  const auto d = cli::resolve_job_shard(parse({}));
  EXPECT_EQ(d.num_shards, 8);
  EXPECT_EQ(d.shard_index, 2);  // relative to SLURM_ARRAY_TASK_MIN
  const auto given = cli::resolve_job_shard(parse({"--num-shards", "3", "--shard-index", "1"}));
  EXPECT_EQ(given.num_shards, 3);
  EXPECT_EQ(given.shard_index, 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "x8", 1);  // not a number: ignored
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  const auto bad = cli::resolve_job_shard(parse({}));
  EXPECT_EQ(bad.num_shards, 1);
  EXPECT_EQ(bad.shard_index, 0);
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
}

TEST(CommonOptions, Resolution) {
  EXPECT_EQ(cli::parse_resolution("400x225", "--resolution"), std::make_pair(400, 225));
  for (const char* bad : {"400", "400x", "x225", "400x225x", "0x10", "-4x3", "400X225", "4e2x225"}) {
    try {
      cli::parse_resolution(bad, "--resize");
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage) << bad;
      EXPECT_EQ(e.field(), "--resize");
    }
  }
}

TEST(Progress, EtaFormat) {
  EXPECT_EQ(Progress::format_eta(0), "0:00:00");
  EXPECT_EQ(Progress::format_eta(3725.4), "1:02:05");
  EXPECT_EQ(Progress::format_eta(-1), "?");
  EXPECT_EQ(Progress::format_eta(1e9), "?");
}

}  // namespace
}  // namespace dmoe
