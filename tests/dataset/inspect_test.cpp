// `dmoe inspect` end to end through the binary: kinds, JSON on stdout, exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "hd_map_support.h"
#include "test_support.h"

namespace dmoe::test {
namespace {

using nlohmann::json;

json inspect_ok(const std::string& path) {
  auto r = run_dmoe("inspect --compact '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out);
}

TEST(Inspect, RealFrameAndItsGzippedCopy) {
  json plain = inspect_ok(real_frame_json().string());
  TempDir tmp;
  const auto gz = tmp / "00093.json.gz";
  write_file_atomic(gz, gzip_compress(read_file(real_frame_json()), 9));
  json zipped = inspect_ok(gz.string());
  // Everything but the source path agrees.
  plain.erase("path");
  zipped.erase("path");
  plain.erase("source");
  zipped.erase("source");
  EXPECT_EQ(plain, zipped);
  EXPECT_NE(plain.dump().find("ego"), std::string::npos);
}

TEST(Inspect, RouteWeatherSplitAndClipList) {
  const std::string b2d = "bench2drive/Thinklab-SJTU_Bench2Drive/";
  json routes = inspect_ok(fixture(b2d + "leaderboard/data/bench2drive220.xml").string());
  EXPECT_EQ(routes.at("routes"), 220);
  json weather = inspect_ok(fixture(b2d + "leaderboard/data/weather.xml").string());
  EXPECT_NE(weather.dump().find("25"), std::string::npos);
  json split = inspect_ok(
      fixture("bench2drive/Thinklab-SJTU_Bench2DriveZoo/data/splits/bench2drive_base_train_val_split.json").string());
  EXPECT_NE(split.dump().find("50"), std::string::npos);
  json list = inspect_ok(fixture(b2d + "docs/bench2drive_base_1000.json").string());
  EXPECT_NE(list.dump().find("1000"), std::string::npos);
}

TEST(Inspect, ClipFolder) {
  TempDir tmp;
  const auto clip = tmp / "Accident_Town03_Route24816_Weather25";
  const std::string text = read_file(real_frame_json());
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%05d.json.gz", i);
    write_file_atomic(clip / "anno" / name, gzip_compress(text, 6));
  }
  json j = inspect_ok(clip.string());
  EXPECT_NE(j.dump().find("Accident"), std::string::npos);
  EXPECT_NE(j.dump().find("Town03"), std::string::npos);
  // The parent is a data root holding one clip.
  json root = inspect_ok(tmp.path().string());
  EXPECT_EQ(root.at("kind"), "data_root");
  EXPECT_EQ(root.at("clips"), 1);
}

TEST(Inspect, HdMapWrittenByNumpy) {
  TempDir tmp;
  const auto npz = tmp / "Town01_HD_map.npz";
  std::string script = dataset::testmaps::kMapLib;
  script.append("\nsave(sys.argv[1], town())\n");
  std::string args = "'";
  args.append(npz.string()).append("'");
  auto py = run_python(script, args);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  json j = inspect_ok(npz.string());
  EXPECT_NE(j.dump().find("road"), std::string::npos);
  EXPECT_NE(j.dump().find("StopSign"), std::string::npos);
  // A zip that is not a map: refused with 65 and the file named.
  const auto bad = tmp / "Town02_HD_map.npz";
  write_file_atomic(bad, "PK\x03\x04 this is not a zip");
  auto r = run_dmoe("inspect '" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("Town02_HD_map.npz"), std::string::npos);
}

TEST(Inspect, MissingPathIsExit66AndBadDataIs65) {
  auto missing = run_dmoe("inspect /nonexistent/path/00001.json.gz");
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_NE(missing.err.find("/nonexistent/path/00001.json.gz"), std::string::npos);

  TempDir tmp;
  const auto bad = tmp / "00001.json.gz";
  std::string gz = gzip_compress(read_file(real_frame_json()), 6);
  gz.resize(gz.size() / 2);  // truncated gzip
  write_file_atomic(bad, gz);
  auto r = run_dmoe("inspect '" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("00001.json.gz"), std::string::npos);

  const auto weird = tmp / "notes.txt";
  write_file_atomic(weird, "hello");
  EXPECT_EQ(run_dmoe("inspect '" + weird.string() + "'").exit_code, 65);
  EXPECT_EQ(run_dmoe("inspect").exit_code, 64);  // PATH is required
}

TEST(Inspect, VersionAndHelp) {
  auto v = run_dmoe("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("dmoe "), std::string::npos);
  auto h = run_dmoe("inspect --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("Examples"), std::string::npos);
}

}  // namespace
}  // namespace dmoe::test
