#include "dmoe/dataset/clip_name.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

TEST(ClipName, ParsesTheFourParts) {
  const ClipName n = parse_clip_name("AccidentTwoWays_Town12_Route1102_Weather10");
  EXPECT_EQ(n.scenario, "AccidentTwoWays");
  EXPECT_EQ(n.town, "Town12");
  EXPECT_EQ(n.route_id, "1102");
  EXPECT_EQ(n.weather_id, 10);
  EXPECT_TRUE(n.notes.empty());
  EXPECT_FALSE(n.truncated());
  EXPECT_EQ(n.to_string(), "AccidentTwoWays_Town12_Route1102_Weather10");
}

TEST(ClipName, HdTownsAndZeroWeather) {
  const ClipName n = parse_clip_name("ControlLoss_Town10HD_Route24340_Weather0");
  EXPECT_EQ(n.town, "Town10HD");
  EXPECT_EQ(n.weather_id, 0);
  EXPECT_EQ(n.to_string(), "ControlLoss_Town10HD_Route24340_Weather0");
}

TEST(ClipName, ToleratesArchiveSuffixAndFolderPrefix) {
  for (const char* text :
       {"Accident_Town03_Route24816_Weather25.tar.gz", "v1/Accident_Town03_Route24816_Weather25",
        "/data/bench2drive/v1/Accident_Town03_Route24816_Weather25/",
        "v1/Accident_Town03_Route24816_Weather25.tar.gz"}) {
    const ClipName n = parse_clip_name(text);
    EXPECT_EQ(n.to_string(), "Accident_Town03_Route24816_Weather25") << text;
    EXPECT_EQ(n.route_id, "24816");
    EXPECT_EQ(n.weather_id, 25);
  }
  EXPECT_EQ(clip_name_stem("v1/X_Town01_Route1_Weather1.tar.gz"), "X_Town01_Route1_Weather1");
}

TEST(ClipName, FormatBuildsTheName) {
  EXPECT_EQ(format_clip_name("TJunction", "Town06", "306", 20), "TJunction_Town06_Route306_Weather20");
}

TEST(ClipName, TruncatedOfficialNameIsStrictError) {
  try {
    parse_clip_name("VehicleTurningRoutePedestrian_Town15_Route523_Weathe.tar.gz", ParseMode::kStrict,
                    "bench2drive_base_1000.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.file(), "bench2drive_base_1000.json");
    EXPECT_EQ(e.field(), "clip name");
    EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.message();
  }
}

TEST(ClipName, TruncatedOfficialNameParsesTolerantlyWithANote) {
  const ClipName n =
      parse_clip_name("VehicleTurningRoutePedestrian_Town15_Route523_Weathe.tar.gz", ParseMode::kTolerant);
  EXPECT_EQ(n.scenario, "VehicleTurningRoutePedestrian");
  EXPECT_EQ(n.town, "Town15");
  EXPECT_EQ(n.route_id, "523");
  EXPECT_FALSE(n.weather_id.has_value());
  EXPECT_TRUE(n.truncated());
  ASSERT_EQ(n.notes.size(), 1u);
  EXPECT_NE(n.notes[0].find("weather"), std::string::npos);
  EXPECT_EQ(n.to_string(), "VehicleTurningRoutePedestrian_Town15_Route523_Weathe");
  // Every prefix of "_Weather" is tolerated, nothing else.
  EXPECT_FALSE(parse_clip_name("A_Town01_Route1_W", ParseMode::kTolerant).weather_id.has_value());
  EXPECT_FALSE(parse_clip_name("A_Town01_Route1_Weather", ParseMode::kTolerant).weather_id.has_value());
  EXPECT_THROW(parse_clip_name("A_Town01_Route1_Wx", ParseMode::kTolerant), Error);
  EXPECT_THROW(parse_clip_name("A_Town01_Route1", ParseMode::kTolerant), Error);
  // Tolerant mode changes nothing for good names.
  EXPECT_TRUE(parse_clip_name("A_Town01_Route1_Weather3", ParseMode::kTolerant).notes.empty());
}

TEST(ClipName, RejectsMalformedNames) {
  for (const char* bad : {"", "Accident", "Accident_Town03", "Accident_Town03_Route_Weather1",
                          "Acc-ident_Town03_Route1_Weather1", "Accident_Town03_Route1_Weather1x",
                          "Accident_TownXX_Route1_Weather1", "Accident_Town03HDX_Route1_Weather1",
                          "Accident_Town03_Route1_Weather", "Accident_Town03_Route1_Weather-1",
                          "Accident_Town03_Route1_Weather99999999999", "_Town03_Route1_Weather1",
                          "Accident__Town03_Route1_Weather1", "Accident_town03_Route1_Weather1",
                          "Accident_Town03_Route1_Weather1_extra", "Accident_Town03_Route1_Weather1.zip"}) {
    try {
      parse_clip_name(bad, ParseMode::kStrict, "list.json");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr) << bad;
      EXPECT_EQ(e.file(), "list.json");
      EXPECT_EQ(e.field(), "clip name");
      EXPECT_NE(e.message().find(std::string("'") + bad), std::string::npos) << e.message();
    }
    EXPECT_FALSE(try_parse_clip_name(bad).has_value()) << bad;
  }
}

TEST(ClipName, SourceDefaultsToTheText) {
  try {
    parse_clip_name("nonsense");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "nonsense");
  }
}

TEST(ClipName, AllOfficialBaseNamesButOneParseStrictlyAndRoundTrip) {
  const auto path = test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/docs/bench2drive_base_1000.json");
  const auto j = nlohmann::json::parse(read_file(path));
  int strict = 0, tolerant = 0;
  for (const auto& [key, v] : j.items()) {
    const std::string bare = key.substr(0, key.size() - 7);  // ".tar.gz"
    if (const auto n = try_parse_clip_name(key)) {
      ++strict;
      EXPECT_EQ(n->to_string(), bare);
    } else {
      const ClipName t = parse_clip_name(key, ParseMode::kTolerant);
      ++tolerant;
      EXPECT_EQ(t.to_string(), bare);
      EXPECT_EQ(bare, "VehicleTurningRoutePedestrian_Town15_Route523_Weathe");
    }
  }
  EXPECT_EQ(strict, 999);
  EXPECT_EQ(tolerant, 1);
}

}  // namespace
}  // namespace dmoe::dataset
