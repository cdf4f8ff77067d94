#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/train/launch_env.h"
#include "dmoe/train/schedule.h"

namespace {

using dmoe::train::CosineSchedule;

TEST(CosineSchedule, WarmsUpLinearlyThenFollowsTheCosineAndRestarts) {
  const CosineSchedule s{1.0, 0.0, 10, 110};
  EXPECT_DOUBLE_EQ(s.lr(0), 0.0);
  EXPECT_DOUBLE_EQ(s.lr(5), 0.5);
  EXPECT_DOUBLE_EQ(s.lr(10), 1.0);
  EXPECT_NEAR(s.lr(60), 0.5, 1e-12);  // half way down the cosine
  EXPECT_NEAR(s.lr(35), 0.5 * (1 + std::cos(M_PI * 0.25)), 1e-12);
  EXPECT_DOUBLE_EQ(s.lr(110), 0.0);  // the next cycle restarts the warmup
  // DriveMoE stage 1: 21,120 updates of a 45,000-step cycle end near 0.55x the maximum (§5.5).
  const CosineSchedule dm{5e-5, 1e-8, 200, 45000};
  EXPECT_NEAR(dm.lr(21119) / 5e-5, 0.55, 0.01);
}

TEST(CosineSchedule, ValidateNamesTheField) {
  for (auto [s, field] :
       {std::pair{CosineSchedule{NAN, 0, 1, 10}, "lr"}, std::pair{CosineSchedule{1, 2, 1, 10}, "min_lr"},
        std::pair{CosineSchedule{1, 0, 10, 10}, "warmup"}, std::pair{CosineSchedule{1, 0, 0, 0}, "cycle"}}) {
    try {
      s.validate();
      ADD_FAILURE() << field;
    } catch (const dmoe::Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

dmoe::train::EnvLookup env_of(std::map<std::string, std::string> m) {
  return [m](const char* k) -> std::optional<std::string> {
    auto it = m.find(k);
    if (it == m.end()) return std::nullopt;
    return it->second;
  };
}

TEST(LaunchEnv, ReadsTorchrunSlurmAndSingleProcess) {
  const auto single = dmoe::train::read_launch_env(env_of({}));
  EXPECT_EQ(single.launcher, "single");
  EXPECT_EQ(single.world_size, 1);
  const auto tr = dmoe::train::read_launch_env(env_of({{"RANK", "3"},
                                                       {"WORLD_SIZE", "4"},
                                                       {"LOCAL_RANK", "1"},
                                                       {"LOCAL_WORLD_SIZE", "2"},
                                                       {"MASTER_ADDR", "node7"},
                                                       {"MASTER_PORT", "29600"}}));
  EXPECT_EQ(tr.launcher, "torchrun");
  EXPECT_EQ(tr.rank, 3);
  EXPECT_EQ(tr.local_rank, 1);
  EXPECT_EQ(tr.master_addr, "node7");
  EXPECT_EQ(tr.master_port, 29600);
  const auto sl = dmoe::train::read_launch_env(env_of({{"SLURM_PROCID", "5"},
                                                       {"SLURM_NTASKS", "8"},
                                                       {"SLURM_LOCALID", "1"},
                                                       {"SLURM_NTASKS_PER_NODE", "4"},
                                                       {"SLURM_JOB_NODELIST", "gnode[10,20-25],x"},
                                                       {"SLURM_JOB_ID", "123456"}}));
  EXPECT_EQ(sl.launcher, "slurm");
  EXPECT_EQ(sl.rank, 5);
  EXPECT_EQ(sl.world_size, 8);
  EXPECT_EQ(sl.master_addr, "gnode10");
  EXPECT_EQ(sl.master_port, 15000 + 3456);
  EXPECT_EQ(dmoe::train::first_slurm_host("a-b1"), "a-b1");
  EXPECT_EQ(dmoe::train::first_slurm_host("n[003-009]"), "n003");
}

TEST(LaunchEnv, RefusesInconsistentValuesNamingTheVariable) {
  for (auto [m, var] :
       {std::pair{std::map<std::string, std::string>{{"RANK", "2"}, {"WORLD_SIZE", "2"}}, "RANK"},
        std::pair{std::map<std::string, std::string>{{"RANK", "x"}, {"WORLD_SIZE", "2"}}, "RANK"},
        std::pair{
            std::map<std::string, std::string>{{"RANK", "0"}, {"WORLD_SIZE", "1"}, {"MASTER_PORT", "70000"}},
            "MASTER_PORT"},
        std::pair{std::map<std::string, std::string>{{"SLURM_PROCID", "9"}, {"SLURM_NTASKS", "2"}},
                  "SLURM_PROCID"}}) {
    try {
      dmoe::train::read_launch_env(env_of(m));
      ADD_FAILURE() << var;
    } catch (const dmoe::Error& e) {
      EXPECT_EQ(e.code(), dmoe::ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(var), std::string::npos) << e.what();
    }
  }
}

}  // namespace
