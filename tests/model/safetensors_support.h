// Shared by the safetensors / weights tests: the numpy helper and the check
// of a refusal.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "dmoe/core/error.h"
#include "test_support.h"

namespace dmoe::test {

// Runs tests/model/py/safetensors_np.py (safetensors with numpy + json +
// struct only) with Debian's python3; see the script for its commands.
inline CommandResult run_safetensors_np(const std::string& args) {
  const std::string script = std::string(DMOE_SOURCE_DIR) + "/tests/model/py/safetensors_np.py";
  return run_command(std::string(DMOE_PYTHON) + " '" + script + "' " + args);
}

// Runs `f`; expects Error(kDataErr) whose field is `field` and whose message
// holds every one of `parts`; also its file when `file` is not empty.
template <class F>
void expect_data_error(F&& f, const std::string& field, std::initializer_list<std::string> parts,
                       const std::string& file = "") {
  try {
    f();
    ADD_FAILURE() << "no error for " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    if (!file.empty()) {
      EXPECT_EQ(e.file(), file) << e.what();
    }
    for (const auto& p : parts)
      EXPECT_NE(e.message().find(p), std::string::npos) << p << " not in: " << e.what();
  }
}

}  // namespace dmoe::test
