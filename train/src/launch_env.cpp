#include "dmoe/train/launch_env.h"

#include <charconv>
#include <cstdlib>

#include "dmoe/core/error.h"

namespace dmoe::train {

std::optional<std::string> process_env(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr) return std::nullopt;
  return std::string(v);
}

std::string first_slurm_host(const std::string& nodelist) {
  std::string host;
  for (std::size_t i = 0; i < nodelist.size(); ++i) {
    const char c = nodelist[i];
    if (c == ',') break;
    if (c == '[') {
      // the first number of the range list: digits up to ',', '-' or ']'
      for (++i; i < nodelist.size() && nodelist[i] != ',' && nodelist[i] != '-' && nodelist[i] != ']'; ++i)
        host += nodelist[i];
      break;
    }
    host += c;
  }
  return host;
}

namespace {

int to_int(const EnvLookup& env, const char* name, int fallback) {
  const auto v = env(name);
  if (!v) return fallback;
  int out = 0;
  const char* b = v->data();
  const char* e = b + v->size();
  const auto [p, ec] = std::from_chars(b, e, out);
  if (ec != std::errc() || p != e || v->empty())
    throw Error(ExitCode::kUsage, "environment", name, "expected an integer, got '" + *v + "'");
  return out;
}

}  // namespace

LaunchEnv read_launch_env(const EnvLookup& env) {
  LaunchEnv le;
  if (env("RANK") || env("WORLD_SIZE")) {
    le.launcher = "torchrun";
    le.rank = to_int(env, "RANK", 0);
    le.world_size = to_int(env, "WORLD_SIZE", 1);
    le.local_rank = to_int(env, "LOCAL_RANK", le.rank);
    le.local_world_size = to_int(env, "LOCAL_WORLD_SIZE", le.world_size);
    if (auto a = env("MASTER_ADDR")) le.master_addr = *a;
    le.master_port = to_int(env, "MASTER_PORT", 29500);
  } else if (env("SLURM_PROCID") && env("SLURM_NTASKS")) {
    le.launcher = "slurm";
    le.rank = to_int(env, "SLURM_PROCID", 0);
    le.world_size = to_int(env, "SLURM_NTASKS", 1);
    le.local_rank = to_int(env, "SLURM_LOCALID", 0);
    le.local_world_size = to_int(env, "SLURM_NTASKS_PER_NODE", le.world_size);
    if (auto a = env("MASTER_ADDR")) {
      le.master_addr = *a;
    } else if (auto nl = env("SLURM_JOB_NODELIST") ? env("SLURM_JOB_NODELIST") : env("SLURM_NODELIST")) {
      le.master_addr = first_slurm_host(*nl);
    }
    if (env("MASTER_PORT")) {
      le.master_port = to_int(env, "MASTER_PORT", 29500);
    } else if (auto id = env("SLURM_JOB_ID"); id && !id->empty()) {
      const std::string tail = id->size() > 4 ? id->substr(id->size() - 4) : *id;
      int n = 0;
      const auto [p, ec] = std::from_chars(tail.data(), tail.data() + tail.size(), n);
      if (ec != std::errc() || p != tail.data() + tail.size())
        throw Error(ExitCode::kUsage, "environment", "SLURM_JOB_ID", "expected digits, got '" + *id + "'");
      le.master_port = 15000 + n;
    } else {
      le.master_port = 12910;
    }
  }
  if (le.world_size < 1) throw Error(ExitCode::kUsage, "environment", "WORLD_SIZE", "must be >= 1");
  if (le.rank < 0 || le.rank >= le.world_size)
    throw Error(ExitCode::kUsage, "environment", le.launcher == "slurm" ? "SLURM_PROCID" : "RANK",
                "must be in 0.." + std::to_string(le.world_size - 1) + ", got " + std::to_string(le.rank));
  if (le.local_rank < 0 || le.local_world_size < 1 || le.local_rank >= le.local_world_size)
    throw Error(ExitCode::kUsage, "environment", "LOCAL_RANK", "must be in 0..LOCAL_WORLD_SIZE-1");
  if (le.master_port < 1 || le.master_port > 65535)
    throw Error(ExitCode::kUsage, "environment", "MASTER_PORT", "must be in 1..65535");
  if (le.master_addr.empty()) throw Error(ExitCode::kUsage, "environment", "MASTER_ADDR", "is empty");
  return le;
}

}  // namespace dmoe::train
