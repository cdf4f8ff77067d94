// Official split and clip-list JSON files (bench2drive-format.md §1.1, §1.2).
#include "dmoe/dataset/split_file.h"

#include <gtest/gtest.h>

#include <set>

#include "dmoe/core/error.h"
#include "dmoe/dataset/scenario_types.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

std::filesystem::path split_path() {
  return test::fixture(
      "bench2drive/Thinklab-SJTU_Bench2DriveZoo/data/splits/bench2drive_base_train_val_split.json");
}
std::filesystem::path docs(const std::string& name) {
  return test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/docs/" + name);
}
constexpr const char* kTruncated = "VehicleTurningRoutePedestrian_Town15_Route523_Weathe.tar.gz";

template <class Fn>
void expect_error(Fn&& fn, ExitCode code, const std::string& file, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "no error; expected field " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(SplitFile, OfficialBaseSplitHas50ValClips) {
  const SplitFile f = SplitFile::load(split_path());
  ASSERT_EQ(f.splits().size(), 1u);
  const Split* val = f.find("val");
  ASSERT_NE(val, nullptr);
  EXPECT_EQ(f.find("train"), nullptr);
  ASSERT_EQ(val->clips.size(), 50u);
  for (const SplitEntry& e : val->clips) {
    EXPECT_EQ(e.raw.rfind("v1/", 0), 0u) << e.raw;
    EXPECT_EQ("v1/" + e.name.to_string(), e.raw);
    EXPECT_TRUE(canonical_scenario_type(e.name.scenario).has_value()) << e.raw;
  }
  EXPECT_EQ(val->clips[0].name.to_string(), "ParkingCrossingPedestrian_Town13_Route545_Weather25");
  EXPECT_EQ(f.split_of("TJunction_Town06_Route306_Weather20"), "val");
  EXPECT_EQ(f.split_of("v1/TJunction_Town06_Route306_Weather20"), "val");
  EXPECT_EQ(f.split_of("Accident_Town03_Route156_Weather0"), "");
  EXPECT_TRUE(f.notes().empty());

  const Json s = json_summary(f);
  EXPECT_EQ(s["kind"], "split_file");
  EXPECT_EQ(s["splits"], (Json{{"val", 50}}));
  EXPECT_EQ(s["scenarios"]["T_Junction"], 2);  // clip name TJunction, canonicalized
  EXPECT_EQ(s["scenarios"].size(), 43u);
  EXPECT_TRUE(s["unknown_scenarios"].empty());
}

TEST(ClipList, Base1000StrictFailsOnTheTruncatedName) {
  const std::string p = docs("bench2drive_base_1000.json").string();
  expect_error([&] { ClipList::load(p); }, ExitCode::kDataErr, p, kTruncated);
}

TEST(ClipList, Base1000Tolerant) {
  const ClipList l = ClipList::load(docs("bench2drive_base_1000.json"), ParseMode::kTolerant);
  ASSERT_EQ(l.size(), 1000u);
  ASSERT_EQ(l.notes().size(), 1u);
  EXPECT_EQ(l.notes()[0].rfind(kTruncated, 0), 0u) << l.notes()[0];
  int strict_ok = 0;
  std::set<std::string> scenarios;
  for (const ClipListEntry& e : l.entries()) {
    strict_ok += try_parse_clip_name(e.key).has_value() ? 1 : 0;
    scenarios.insert(e.name.scenario);
    EXPECT_EQ(e.sha256.size(), 64u);
    EXPECT_GT(e.size, 0u);
  }
  EXPECT_EQ(strict_ok, 999);
  EXPECT_EQ(scenarios.size(), 43u);
  for (const std::string& s : scenarios) EXPECT_TRUE(canonical_scenario_type(s).has_value()) << s;
  EXPECT_FALSE(scenarios.count("VanillaNonSignalizedTurn"));
  EXPECT_FALSE(scenarios.count("NoScenario"));

  const ClipListEntry* first = l.find("AccidentTwoWays_Town12_Route1102_Weather10");
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first, &l.entries()[0]);  // document order kept
  EXPECT_EQ(first->sha256, "f3e06c3086d75dfa1f3741cfb8f56861c0e1303404ea2cb0cf7e38b07930865f");
  EXPECT_EQ(first->size, 431879587u);
  const ClipListEntry* trunc = l.find(kTruncated);
  ASSERT_NE(trunc, nullptr);
  EXPECT_FALSE(trunc->name.weather_id.has_value());

  const Json s = json_summary(l);
  EXPECT_EQ(s["kind"], "clip_list");
  EXPECT_EQ(s["clips"], 1000);
  EXPECT_EQ(s["total_size_bytes"], 334866895691ull);
  EXPECT_EQ(s["scenarios"].size(), 43u);
  EXPECT_TRUE(s["unknown_scenarios"].empty());
  EXPECT_EQ(s["weathers"]["unknown"], 1);
  EXPECT_EQ(s["towns"]["Town12"], 429);
  EXPECT_EQ(s["notes"].size(), 1u);
}

TEST(ClipList, Mini10) {
  const ClipList l = ClipList::load(docs("bench2drive_mini_10.json"));
  ASSERT_EQ(l.size(), 10u);
  EXPECT_TRUE(l.notes().empty());
  EXPECT_EQ(l.entries()[0].key, "AccidentTwoWays_Town12_Route1444_Weather0.tar.gz");
  EXPECT_EQ(json_summary(l)["total_size_bytes"], 2812733742ull);
  EXPECT_EQ(json_summary(l)["towns"].size(), 10u);
}

TEST(ClipList, ValIsInsideBaseAndTheRestIsTrain) {
  const ClipList base = ClipList::load(docs("bench2drive_base_1000.json"), ParseMode::kTolerant);
  const SplitFile split = SplitFile::load(split_path());
  for (const SplitEntry& e : split.find("val")->clips) EXPECT_NE(base.find(e.raw), nullptr) << e.raw;
  const auto train = clips_outside(base, split);
  EXPECT_EQ(train.size(), 950u);
  for (const std::string& t : train) EXPECT_EQ(split.split_of(t), "");
}

// ------------------------------------------------------------------ bad input

TEST(SplitFileBadInput, Errors) {
  const auto parse = [](std::string text, ParseMode mode = ParseMode::kStrict) {
    return [text, mode] { SplitFile::parse(text, "s.json", mode); };
  };
  expect_error(parse("{\"val\": [\"v1/A_Town01_Route1_Weather1\""), ExitCode::kDataErr, "s.json", "json");
  expect_error(parse("[]"), ExitCode::kDataErr, "s.json", "(root)");
  expect_error(parse("{\"val\": \"v1/A_Town01_Route1_Weather1\"}"), ExitCode::kDataErr, "s.json", "val");
  expect_error(parse("{\"val\": [\"v1/A_Town01_Route1_Weather1\", 7]}"), ExitCode::kDataErr, "s.json",
               "val[1]");
  expect_error(parse("{\"val\": [\"v1/nonsense\"]}"), ExitCode::kDataErr, "s.json", "val[0]");
  expect_error(parse("{\"val\": [\"v1/A_Town01_Route1_Weathe\"]}"), ExitCode::kDataErr, "s.json", "val[0]");
  expect_error(
      parse("{\"val\": [\"A_Town01_Route1_Weather1\"], \"train\": [\"v1/A_Town01_Route1_Weather1\"]}"),
      ExitCode::kDataErr, "s.json", "train[0]");
  // Tolerant mode: the same defects become notes.
  const SplitFile t = SplitFile::parse(
      "{\"val\": [\"v1/A_Town01_Route1_Weathe\", \"A_Town01_Route2_Weather1\", "
      "\"A_Town01_Route2_Weather1\"]}",
      "s.json", ParseMode::kTolerant);
  EXPECT_EQ(t.find("val")->clips.size(), 3u);
  EXPECT_EQ(t.notes().size(), 2u);
  const std::string missing = (test::TempDir() / "none.json").string();
  try {
    SplitFile::load(missing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_NE(std::string(e.what()).find("none.json"), std::string::npos);
  }
}

TEST(ClipListBadInput, Errors) {
  const std::string sha = "\"" + std::string(64, 'a') + "\"";
  const auto entry = [&](const std::string& body) {
    return "{\"A_Town01_Route1_Weather1.tar.gz\": " + body + "}";
  };
  const auto parse = [](std::string text) { return [text] { ClipList::parse(text, "l.json"); }; };
  const std::string key = "A_Town01_Route1_Weather1.tar.gz";
  EXPECT_EQ(ClipList::parse(entry("{\"sha256\": " + sha + ", \"size\": 5}"), "l.json").size(), 1u);
  expect_error(parse("{"), ExitCode::kDataErr, "l.json", "json");
  expect_error(parse("\"x\""), ExitCode::kDataErr, "l.json", "(root)");
  expect_error(parse(entry("[1, 2]")), ExitCode::kDataErr, "l.json", key);
  expect_error(parse(entry("{\"size\": 5}")), ExitCode::kDataErr, "l.json", key + ".sha256");
  expect_error(parse(entry("{\"sha256\": 5, \"size\": 5}")), ExitCode::kDataErr, "l.json", key + ".sha256");
  expect_error(parse(entry("{\"sha256\": \"abc\", \"size\": 5}")), ExitCode::kDataErr, "l.json",
               key + ".sha256");
  expect_error(parse(entry("{\"sha256\": \"" + std::string(64, 'g') + "\", \"size\": 5}")),
               ExitCode::kDataErr, "l.json", key + ".sha256");
  expect_error(parse(entry("{\"sha256\": " + sha + "}")), ExitCode::kDataErr, "l.json", key + ".size");
  expect_error(parse(entry("{\"sha256\": " + sha + ", \"size\": -5}")), ExitCode::kDataErr, "l.json",
               key + ".size");
  expect_error(parse(entry("{\"sha256\": " + sha + ", \"size\": 5.5}")), ExitCode::kDataErr, "l.json",
               key + ".size");
  expect_error(parse(entry("{\"sha256\": " + sha + ", \"size\": \"5\"}")), ExitCode::kDataErr, "l.json",
               key + ".size");
  expect_error(parse("{\"bad_name.tar.gz\": {\"sha256\": " + sha + ", \"size\": 1}}"), ExitCode::kDataErr,
               "l.json", "bad_name.tar.gz");
  // The same clip under two keys (with and without .tar.gz).
  expect_error(parse("{\"A_Town01_Route1_Weather1\": {\"sha256\": " + sha + ", \"size\": 1}, " +
                     "\"A_Town01_Route1_Weather1.tar.gz\": {\"sha256\": " + sha + ", \"size\": 1}}"),
               ExitCode::kDataErr, "l.json", key);
  const std::string missing = (test::TempDir() / "none.json").string();
  expect_error([&] { ClipList::load(missing); }, ExitCode::kNoInput, missing, "");
}

}  // namespace
}  // namespace dmoe::dataset
