// Where this process sits in a distributed job, read the way torchrun and
// Slurm describe it (training-reference.md §5):
//   torchrun: RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT;
//   Slurm (srun): SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID, SLURM_NTASKS_PER_NODE,
//     SLURM_JOB_NODELIST (MASTER_ADDR defaults to its first host), SLURM_JOB_ID
//     (MASTER_PORT defaults to 15000 + its last four digits, as Lightning does);
//   neither: a single process (rank 0 of 1).
// torchrun's variables win when both are present (torchrun inside an allocation).
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace dmoe::train {

struct LaunchEnv {
  std::string launcher = "single";  // single | torchrun | slurm
  int rank = 0, world_size = 1;
  int local_rank = 0, local_world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  bool is_main() const { return rank == 0; }
};

using EnvLookup = std::function<std::optional<std::string>(const char*)>;
// The process environment (getenv).
std::optional<std::string> process_env(const char* name);
// Error(kUsage, "environment", VAR) for a malformed or inconsistent value
// (non-integer, rank outside 0..world-1, port outside 1..65535).
LaunchEnv read_launch_env(const EnvLookup& env = process_env);
// The first host of a Slurm hostlist: "gnode[10,20-25],x" -> "gnode10".
std::string first_slurm_host(const std::string& nodelist);

}  // namespace dmoe::train
