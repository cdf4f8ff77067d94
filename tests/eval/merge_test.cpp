// merge_route_json.py reproduction and Python-exact JSON text (§6.2).
#include "dmoe/eval/merge.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/py_json.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

using testing::pdm_dir;

TEST(Merge, GlobTakesJsonFilesExceptMergedJson) {
  const auto files = checkpoint_files(pdm_dir());
  // merged.json is excluded by name; merged_ability.json is not (the official script would crash on it).
  ASSERT_EQ(files.size(), 5u);
  EXPECT_EQ(files[0].filename(), "eval_bench2drive220_0.json");
  EXPECT_EQ(files[4].filename(), "merged_ability.json");
}

TEST(Merge, PdmLiteShardsReproduceMergedJsonExactly) {
  const ResultSet set = load_results(pdm_dir());
  EXPECT_EQ(set.kind, InputKind::kFolder);
  ASSERT_EQ(set.files.size(), 4u);
  ASSERT_EQ(set.skipped_files.size(), 1u);  // merged_ability.json, with a warning
  EXPECT_NE(set.skipped_files[0].find("merged_ability.json"), std::string::npos);
  ASSERT_EQ(set.records.size(), 220u);

  const ResultSet ref = load_results(pdm_dir() / "merged.json");
  EXPECT_EQ(ref.kind, InputKind::kMergedFile);
  ASSERT_EQ(ref.records.size(), 220u);
  // Record for record, same order; every field equal (index dropped).
  for (std::size_t i = 0; i < 220; ++i) {
    EXPECT_EQ(set.records[i]->route_id, ref.records[i]->route_id) << i;
    std::string a, b;
    append_py_value(a, set.records[i]->raw, 0, "index");
    append_py_value(b, ref.records[i]->raw, 0);
    EXPECT_EQ(a, b) << set.records[i]->route_id;
  }
  // Order is the route_id string, descending: "…_4937…" before "…_11715…".
  EXPECT_EQ(set.records.front()->route_id, "RouteScenario_4937_rep0");

  const DrivingScore ds = compute_driving_score(set.records);
  const auto& stated = ref.files[0];
  EXPECT_NEAR(ds.driving_score, *stated.stated_driving_score(), 1e-12);
  EXPECT_NEAR(ds.success_rate, *stated.stated_success_rate(), 1e-12);
  EXPECT_NEAR(ds.driving_score, 97.01579642272726, 1e-12);  // §6.6
  EXPECT_EQ(ds.success_count, 203u);                        // 0.9227272727272727 * 220
  EXPECT_EQ(ds.eval_num, 220u);

  // The whole file, byte for byte (summing in merged order gives the published bits).
  const std::string text = merged_json(set, ds);
  EXPECT_EQ(text, read_file(pdm_dir() / "merged.json"));
}

TEST(Merge, ReserializesAMergedFileByteForByte) {
  const ResultSet set = load_results(testing::uniad_base());
  const std::string mine = merged_json(set, compute_driving_score(set.records));
  const std::string ref = read_file(testing::uniad_base());
  // Everything up to the DS line is identical (DS differs in the last bits:
  // the official sum ran in an unknown glob order).
  const std::size_t ds_at = ref.find("\"driving score\"");
  ASSERT_NE(ds_at, std::string::npos);
  EXPECT_EQ(mine.substr(0, ds_at), ref.substr(0, ds_at));
}

TEST(Merge, PythonFloatRepr) {
  auto repr = [](double d) {
    std::string s;
    append_py_float(s, d);
    return s;
  };
  EXPECT_EQ(repr(100.0), "100.0");
  EXPECT_EQ(repr(0.0), "0.0");
  EXPECT_EQ(repr(-0.0), "-0.0");
  EXPECT_EQ(repr(0.1), "0.1");
  EXPECT_EQ(repr(97.01579642272726), "97.01579642272726");
  EXPECT_EQ(repr(0.0001), "0.0001");
  EXPECT_EQ(repr(0.00001), "1e-05");
  EXPECT_EQ(repr(1.5e-7), "1.5e-07");
  EXPECT_EQ(repr(1e16), "1e+16");
  EXPECT_EQ(repr(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(repr(1.2345678901234568e+18), "1.2345678901234568e+18");
  EXPECT_EQ(repr(1e100), "1e+100");
  EXPECT_EQ(repr(std::numeric_limits<double>::quiet_NaN()), "NaN");
  EXPECT_EQ(repr(-std::numeric_limits<double>::infinity()), "-Infinity");

  // Cross-check against Debian's Python on awkward values.
  const std::vector<double> vals = {5e-324,
                                    2.2250738585072014e-308,
                                    1.7976931348623157e308,
                                    0.3,
                                    2.0 / 3,
                                    123456.789,
                                    1e15,
                                    9.999999999999999e15,
                                    1e-4,
                                    9.5e-5,
                                    4.35,
                                    1e22};
  std::string mine, args;
  for (double v : vals) {
    mine += repr(v) + "\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a ", v);
    args += buf;
  }
  const auto py =
      test::run_python("import sys\nfor a in sys.argv[1:]: print(repr(float.fromhex(a)))\n", args);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  EXPECT_EQ(mine, py.out);
}

TEST(Merge, PythonStringEscapes) {
  std::string s;
  append_py_string(s, "a\"b\\c\n\t\x01\x7f\xc3\xa9\xf0\x9f\x98\x80");
  EXPECT_EQ(s, "\"a\\\"b\\\\c\\n\\t\\u0001\\u007f\\u00e9\\ud83d\\ude00\"");
}

}  // namespace
}  // namespace dmoe::eval
