// `dmoe eval bench2drive`: --json output, files written, exit codes, --help.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "dmoe/core/file_io.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

// Shell-quoted path (appends instead of "'" + s + "'": GCC 12 -Wrestrict false positive).
std::string q(const std::filesystem::path& p) {
  std::string s = p.string();
  s.insert(s.begin(), '\'');
  s.push_back('\'');
  return s;
}

TEST(EvalCli, JsonReportForUniadBase) {
  const auto r = test::run_dmoe("eval bench2drive " + q(testing::uniad_base()) + " --routes " +
                                q(testing::b2d220_xml()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["input"]["kind"], "merged");
  EXPECT_EQ(j["eval_num"], 218);
  EXPECT_NEAR(j["driving_score"].get<double>(), 45.8131641, 1e-6);
  EXPECT_NEAR(j["success_rate"].get<double>(), 36.0 / 220, 1e-15);
  EXPECT_NEAR(j["efficiency"]["value"].get<double>(), 129.21, 0.005);
  EXPECT_NEAR(j["abilities"]["Merging"]["rate"].get<double>(), 11.0 / 78, 1e-15);
  EXPECT_TRUE(j["abilities"]["Traffic_Signs"]["rate"].is_null());
  EXPECT_EQ(j["abilities"]["Traffic_Signs"]["status"], "needs junction table");
  EXPECT_EQ(j["official"]["ability"]["Traffic_Signs"], "needs junction table");
  EXPECT_EQ(j["official"]["ability"]["crashed"].size(), 2u);
  EXPECT_EQ(j["smoothness"]["status"], "not computed: needs --metric-info DIR");
  EXPECT_EQ(j["routes"].size(), 218u);
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_NE(j["warnings"][0].get<std::string>().find("218 records"), std::string::npos);
}

TEST(EvalCli, TableWithoutRoutesAndOutputFiles) {
  test::TempDir out;
  const auto r =
      test::run_dmoe("eval bench2drive " + q(testing::pdm_dir()) + " --routes " + q(testing::b2d220_xml()) +
                     " --out " + q(out.path()) + " --chart " + q(out / "abilities.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Driving Score             97.02"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("needs junction table"), std::string::npos);
  EXPECT_EQ(read_file(out / "merged.json"), read_file(testing::pdm_dir() / "merged.json"));
  const auto ab = nlohmann::json::parse(read_file(out / "merged_ability.json"));
  EXPECT_EQ(ab["Merging"].get<double>(), 0.8875);
  const std::string svg = read_file(out / "abilities.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("Merging"), std::string::npos);
  EXPECT_NE(svg.find("88.75%"), std::string::npos);
  EXPECT_NE(svg.find("needs junction table"), std::string::npos);
  const auto rep = nlohmann::json::parse(read_file(out / "dmoe_eval_report.json"));
  EXPECT_EQ(rep["eval_num"], 220);

  // Without --routes: DS/SR/efficiency only, abilities say what they need.
  const auto r2 = test::run_dmoe("eval bench2drive " + q(testing::pdm_dir() / "merged.json") + " --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto j2 = nlohmann::json::parse(r2.out);
  EXPECT_EQ(j2["abilities"]["status"], "not computed: needs --routes bench2drive220.xml");
  EXPECT_NEAR(j2["driving_score"].get<double>(), 97.01579642272726, 1e-12);
}

// Issue 15 #1: FIFOs as the results file or --routes used to hang; refused at once (66).
TEST(EvalCli, FifoInputsAreRefused) {
  test::TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "r.json").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir / "routes.xml").c_str(), 0600), 0);
  auto r =
      test::run_command("timeout 60 " + std::string(DMOE_BINARY) + " eval bench2drive " + q(dir / "r.json"));
  EXPECT_EQ(r.exit_code, 66) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  r = test::run_command("timeout 60 " + std::string(DMOE_BINARY) + " eval bench2drive " +
                        q(testing::uniad_base()) + " --routes " + q(dir / "routes.xml"));
  EXPECT_EQ(r.exit_code, 66) << r.err;
  EXPECT_NE(r.err.find("routes.xml"), std::string::npos) << r.err;
  r = test::run_command("timeout 60 " + std::string(DMOE_BINARY) + " inspect " + q(dir / "r.json"));
  EXPECT_EQ(r.exit_code, 66) << r.err;
}

TEST(EvalCli, ExitCodes) {
  test::TempDir dir;
  const std::string text = read_file(testing::uniad_base());
  testing::write_text(dir / "truncated.json", text.substr(0, 1000));
  auto r = test::run_dmoe("eval bench2drive " + q(dir / "truncated.json"));
  EXPECT_EQ(r.exit_code, 65) << r.err;
  EXPECT_NE(r.err.find("truncated.json"), std::string::npos) << r.err;
  r = test::run_dmoe("eval bench2drive " + q(dir / "absent.json"));
  EXPECT_EQ(r.exit_code, 66) << r.err;
  r = test::run_dmoe("eval bench2drive " + q(testing::uniad_base()) + " --junctions j.csv");
  EXPECT_EQ(r.exit_code, 64) << r.err;
  EXPECT_NE(r.err.find("--routes"), std::string::npos) << r.err;
  r = test::run_dmoe("eval bench2drive " + q(testing::uniad_base()) + " --routes " +
                     q(testing::b2d220_xml()) + " --ability-version 0.0.5");
  EXPECT_EQ(r.exit_code, 64) << r.err;
  r = test::run_dmoe("eval bench2drive " + q(testing::uniad_base()) + " --routes " + q(dir / "none.xml"));
  EXPECT_EQ(r.exit_code, 66) << r.err;
  testing::write_text(dir / "j.csv", "route_id,junction_completion\n2204,abc\n");
  r = test::run_dmoe("eval bench2drive " + q(testing::uniad_base()) + " --routes " +
                     q(testing::b2d220_xml()) + " --junctions " + q(dir / "j.csv"));
  EXPECT_EQ(r.exit_code, 65) << r.err;
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
}

TEST(EvalCli, HelpExplainsTheJunctionTable) {
  const auto r = test::run_dmoe("eval bench2drive --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("needs junction table"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--ability-version"), std::string::npos);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
}

}  // namespace
}  // namespace dmoe::eval
