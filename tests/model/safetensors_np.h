// Runs tests/model/py/safetensors_np.py (safetensors with numpy + json +
// struct only) with Debian's python3; see the script for its commands.
#pragma once

#include <string>

#include "test_support.h"

namespace dmoe::test {

inline CommandResult run_safetensors_np(const std::string& args) {
  const std::string script = std::string(DMOE_SOURCE_DIR) + "/tests/model/py/safetensors_np.py";
  return run_command(std::string(DMOE_PYTHON) + " '" + script + "' " + args);
}

}  // namespace dmoe::test
