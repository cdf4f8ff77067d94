// Git-style dispatch of `dmoe NAME ...` to the executable dmoe-NAME next to
// dmoe (app/dispatch.h): arguments, exit code, the root --log-level, errors,
// the --help listing. The fake subcommands live in a temp folder beside a
// copy of dmoe (the dispatcher looks next to /proc/self/exe).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.h"

namespace dmoe::test {
namespace {
namespace fs = std::filesystem;

class Dispatch : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::copy_file(DMOE_BINARY, tmp_ / "dmoe");
    write_script("dmoe-xyz",
                 "#!/bin/sh\n"
                 "printf 'argc=%s' \"$#\"; for a in \"$@\"; do printf ' [%s]' \"$a\"; done; echo\n"
                 "echo \"level=$DMOE_LOG_LEVEL\" >&2\n"
                 "exit 7\n",
                 0755);
  }
  void write_script(const std::string& name, const std::string& text, mode_t mode) {
    std::ofstream(tmp_ / name) << text;
    ASSERT_EQ(::chmod((tmp_ / name).c_str(), mode), 0);
  }
  CommandResult dmoe(const std::string& args) {
    std::ostringstream line;  // not `"literal" + string`: GCC 12's false -Wrestrict (bug 105651)
    line << (tmp_ / "dmoe").string() << ' ' << args;
    return run_command(line.str());
  }
  TempDir tmp_;
};

TEST_F(Dispatch, RunsTheSiblingWithTheRemainingArgumentsAndItsExitCode) {
  const auto r = dmoe("xyz a 'b c' --flag=1 -- -x");
  EXPECT_EQ(r.exit_code, 7) << r.err;
  EXPECT_EQ(r.out, "argc=5 [a] [b c] [--flag=1] [--] [-x]\n");
  EXPECT_EQ(r.err, "level=\n");
  // A root option before the name reaches it as an environment variable.
  const auto l = dmoe("--log-level warn xyz");
  EXPECT_EQ(l.exit_code, 7);
  EXPECT_EQ(l.out, "argc=0\n");
  EXPECT_EQ(l.err, "level=warn\n");
  EXPECT_EQ(dmoe("--log-level=error xyz").err, "level=error\n");
}

TEST_F(Dispatch, NestedModelEvaluatorsRunTheirExecutable) {
  // `dmoe eval open-loop ARGS` runs dmoe-eval-open-loop ARGS (LibTorch stays out of dmoe).
  write_script("dmoe-eval-open-loop", "#!/bin/sh\nprintf 'open %s' \"$*\"; echo\nexit 5\n", 0755);
  const auto r = dmoe("eval open-loop ck --shards s");
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_EQ(r.out, "open ck --shards s\n");
  // Missing executable: a part of the toolkit not installed here (69), named.
  const auto absent = dmoe("eval closed-loop expert");
  EXPECT_EQ(absent.exit_code, 69) << absent.err;
  EXPECT_NE(absent.err.find("dmoe-eval-closed-loop"), std::string::npos) << absent.err;
  // The built-in eval subcommands are untouched, and eval's help lists the two.
  const auto help = dmoe("eval --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("bench2drive"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("open-loop"), std::string::npos) << help.out;
  EXPECT_EQ(dmoe("eval bench2drive --no-such-option").exit_code, 64);
}

TEST_F(Dispatch, ListedInHelp) {
  write_script("dmoe-notexec", "#!/bin/sh\n", 0644);
  const auto r = dmoe("--help");
  EXPECT_EQ(r.exit_code, 0);
  const auto at = r.out.find("Subcommands in executables dmoe-NAME");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" xyz", at), std::string::npos);
  EXPECT_EQ(r.out.find("notexec", at), std::string::npos);  // not executable: not listed
  EXPECT_NE(r.out.find("inspect"), std::string::npos);      // the built-ins as before
}

TEST_F(Dispatch, ClearErrorsWhenAbsent) {
  const auto unknown = dmoe("frobnicate --x");
  EXPECT_EQ(unknown.exit_code, 64);
  EXPECT_NE(unknown.err.find("'frobnicate' is not a dmoe subcommand"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find((tmp_ / "dmoe-frobnicate").string()), std::string::npos) << unknown.err;
  // A part of the toolkit that is not installed next to this dmoe.
  for (const std::string name : {"train", "synth"}) {
    const auto r = dmoe(name + " --help");
    EXPECT_EQ(r.exit_code, 69) << name;
    EXPECT_NE(r.err.find("not installed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string("dmoe-").append(name)), std::string::npos) << r.err;
  }
  write_script("dmoe-notexec", "#!/bin/sh\n", 0644);
  const auto denied = dmoe("notexec");
  EXPECT_EQ(denied.exit_code, 69);
  EXPECT_NE(denied.err.find("Permission denied"), std::string::npos) << denied.err;
  // Never a path: CLI11's usage error, nothing run.
  write_script("dmoe-..", "#!/bin/sh\nexit 3\n", 0755);
  EXPECT_EQ(dmoe("../dmoe-xyz").exit_code, 64);
  EXPECT_EQ(dmoe("Xyz").exit_code, 64);
}

TEST(DispatchBuilt, OwnSubcommandsRunFromTheBuildFolder) {
  const auto help = run_dmoe("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* name : {" audit", " dataset", " synth", " train"})
    EXPECT_NE(help.out.find(name), std::string::npos) << name;
  // dmoe-synth answers as `dmoe synth` did: the same usage line and exit codes.
  const auto synth = run_dmoe("synth --help");
  EXPECT_EQ(synth.exit_code, 0) << synth.err;
  EXPECT_NE(synth.out.find("dmoe synth"), std::string::npos) << synth.out;
  EXPECT_NE(synth.out.find("--preset"), std::string::npos) << synth.out;
  const auto bad = run_dmoe("--log-level warn dataset build --no-such-option");
  EXPECT_EQ(bad.exit_code, 64) << bad.err;
  const auto level = run_dmoe("--log-level nonsense audit --help");
  EXPECT_EQ(level.exit_code, 64) << level.err;
}

}  // namespace
}  // namespace dmoe::test
