// Bad input: clear errors naming the file and the field, or recorded warnings;
// never a wrong number silently.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/eval/merge.h"
#include "dmoe/eval/report.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

namespace fs = std::filesystem;
using testing::RecordSpec;
using testing::write_text;

template <class Fn>
Error expect_error(Fn&& fn, ExitCode code) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error(ExitCode::kOk, "", "", "");
}

bool has_warning(const Warnings& w, const std::string& a, const std::string& b = "") {
  for (const auto& x : w)
    if (x.find(a) != std::string::npos && x.find(b) != std::string::npos) return true;
  return false;
}

TEST(BadInput, TruncatedCheckpointNamesFileAndPosition) {
  test::TempDir dir;
  const std::string full = read_file(testing::pdm_dir() / "eval_bench2drive220_0.json");
  write_text(dir / "eval_0.json", full.substr(0, full.size() / 2));
  const Error e = expect_error([&] { load_results(dir.path()); }, ExitCode::kDataErr);
  EXPECT_EQ(e.file(), (dir / "eval_0.json").string());
  EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
}

TEST(BadInput, NanScoreIsAnError) {
  std::string text = read_file(testing::uniad_base());
  const std::size_t at = text.find("\"score_composed\": ");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find_first_of(",\n}", at + 18);
  text.replace(at + 18, end - (at + 18), "NaN");
  const Error e = expect_error([&] { ResultFile::parse(text, "nan.json"); }, ExitCode::kDataErr);
  EXPECT_EQ(e.file(), "nan.json");
  EXPECT_EQ(e.field(), "_checkpoint.records[0].scores.score_composed");
  EXPECT_NE(e.message().find("not a finite number"), std::string::npos);

  std::string inf = read_file(testing::uniad_base());
  const std::size_t at2 = inf.find("\"score_route\": ");
  inf.replace(at2 + 15, inf.find_first_of(",\n}", at2 + 15) - (at2 + 15), "Infinity");
  const Error e2 = expect_error([&] { ResultFile::parse(inf, "inf.json"); }, ExitCode::kDataErr);
  EXPECT_EQ(e2.field(), "_checkpoint.records[0].scores.score_route");
}

TEST(BadInput, DuplicatedRouteIsAnError) {
  test::TempDir dir;
  const std::string shard = read_file(testing::pdm_dir() / "eval_bench2drive220_1.json");
  write_text(dir / "eval_a.json", shard);
  write_text(dir / "eval_b.json", shard);  // a stale copy of the same split
  const Error e = expect_error([&] { load_results(dir.path()); }, ExitCode::kDataErr);
  EXPECT_EQ(e.file(), (dir / "eval_b.json").string());
  EXPECT_NE(e.message().find("counted twice"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("eval_a.json"), std::string::npos) << e.what();
}

TEST(BadInput, RepetitionsOfARouteAreAWarning) {
  std::vector<RecordSpec> s(2);
  s[0].route = "1711";
  s[1].route = "1711";
  std::string text = testing::merged_json_text(s);
  const std::size_t second = text.rfind("RouteScenario_1711_rep0\"");
  text.replace(second, 23, "RouteScenario_1711_rep1");
  test::TempDir dir;
  write_text(dir / "m.json", text);
  const ResultSet set = load_results(dir / "m.json");
  EXPECT_EQ(set.records.size(), 2u);
  EXPECT_TRUE(has_warning(set.warnings, "route 1711 has 2 records"));
}

TEST(BadInput, UnknownRouteIdIsRecordedInTheJsonReport) {
  std::vector<RecordSpec> s(2);
  s[0].route = "1711";
  s[1].route = "99999";
  test::TempDir dir;
  write_text(dir / "m.json", testing::merged_json_text(s));
  EvalOptions o;
  o.input = dir / "m.json";
  o.routes = testing::b2d220_xml();
  const EvalReport r = evaluate(o);
  // DS still counts it over 220, as merge_route_json.py does -- with a warning.
  EXPECT_DOUBLE_EQ(r.driving.driving_score, 200.0 / 220);
  const auto j = report_json(r);
  bool found = false;
  for (const auto& w : j["warnings"])
    found |= w.get<std::string>().find("route id 99999 is not in") != std::string::npos;
  EXPECT_TRUE(found) << j["warnings"].dump();
}

TEST(BadInput, MalformedRecordsNameTheField) {
  const std::string ok = testing::merged_json_text({testing::spec("1711")});
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = ok;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    return t;
  };
  Error e =
      expect_error([&] { ResultFile::parse(with("\"RouteScenario_1711_rep0\"", "\"Route1711\""), "r.json"); },
                   ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "_checkpoint.records[0].route_id");
  e = expect_error([&] { ResultFile::parse(with("\"status\"", "\"state\""), "r.json"); }, ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "_checkpoint.records[0].status");
  e = expect_error([&] { ResultFile::parse(with("\"red_light\": []", "\"red_light\": {}"), "r.json"); },
                   ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "_checkpoint.records[0].infractions.red_light");
  e = expect_error([&] { ResultFile::parse("{\"records\": []}", "r.json"); }, ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "_checkpoint");
  e = expect_error([&] { ResultFile::parse("[1, 2]", "r.json"); }, ExitCode::kDataErr);
  // A missing list is read as empty, with a warning.
  const ResultFile f = ResultFile::parse(with("\"vehicle_blocked\": [],", ""), "r.json");
  EXPECT_TRUE(has_warning(f.warnings(), "missing list(s) vehicle_blocked"));
}

TEST(BadInput, InconsistentPenaltyIsAWarning) {
  RecordSpec s = testing::spec("1711");
  s.lists["collisions_vehicle"] = {
      "Agent collided against object with type=vehicle.audi.tt and id=1 at (x=0)"};
  s.score_penalty = 1.0;  // should be 0.6
  test::TempDir dir;
  write_text(dir / "m.json", testing::merged_json_text({s}));
  EvalOptions o;
  o.input = dir / "m.json";
  const EvalReport r = evaluate(o);
  EXPECT_TRUE(has_warning(r.warnings, "score_penalty 1", "give 0.600000"));
  EXPECT_FALSE(r.routes[0].penalty.penalty_ok);
}

TEST(BadInput, EfficiencyWithoutAPercentIsNotComputed) {
  RecordSpec s = testing::spec("1711");
  s.lists["min_speed_infractions"] = {"Average speed is fast"};
  test::TempDir dir;
  write_text(dir / "m.json", testing::merged_json_text({s}));
  EvalOptions o;
  o.input = dir / "m.json";
  const EvalReport r = evaluate(o);
  EXPECT_FALSE(r.efficiency.value);
  EXPECT_NE(r.efficiency.error.find("without a percentage"), std::string::npos);
  EXPECT_TRUE(has_warning(r.warnings, "efficiency not computed"));
}

TEST(BadInput, MissingInputAndEmptyFolder) {
  expect_error([] { load_results("/nonexistent/results"); }, ExitCode::kNoInput);
  test::TempDir dir;
  write_text(dir / "merged.json", "{}");  // excluded by name, nothing else
  const Error e = expect_error([&] { load_results(dir.path()); }, ExitCode::kNoInput);
  EXPECT_NE(e.message().find("no checkpoint files"), std::string::npos);
}

TEST(BadInput, JunctionsWithoutRoutesIsAUsageError) {
  EvalOptions o;
  o.input = testing::uniad_base();
  o.junctions = "j.csv";
  expect_error([&] { evaluate(o); }, ExitCode::kUsage);
}

}  // namespace
}  // namespace dmoe::eval
