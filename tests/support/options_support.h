// Helpers for the tests of options structs: a validate() refuses a value with
// Error(kUsage = 64) naming the option, and a CLI shows the struct's default.
#pragma once

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <initializer_list>
#include <string>

#include "dmoe/core/error.h"

namespace dmoe::test {

// Runs `f`; expects Error(kUsage) whose field is `option`.
template <class F>
void expect_usage_error(F&& f, const std::string& option) {
  try {
    f();
    ADD_FAILURE() << "no error for " << option;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage) << e.what();
    EXPECT_EQ(e.field(), option) << e.what();
  }
}

// `good` passes validate(); after `edit(good)` it fails naming `option`.
template <class Options, class Edit>
void expect_refused(Options good, Edit edit, const std::string& option) {
  EXPECT_NO_THROW(good.validate());
  edit(good);
  expect_usage_error([&] { good.validate(); }, option);
}

// The default string --help shows for `option` of the subcommand path `cmds`.
inline std::string cli_default(void (*register_cli)(CLI::App&), std::initializer_list<const char*> cmds,
                               const std::string& option) {
  CLI::App root;
  register_cli(root);
  CLI::App* app = &root;
  for (const char* c : cmds) app = app->get_subcommand(c);
  return app->get_option(option)->get_default_str();
}

}  // namespace dmoe::test
