// Route XML files and weather presets (bench2drive-format.md §5.1, §5.3, §1.2).
#include "dmoe/dataset/route_file.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/weather_presets.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

std::filesystem::path data(const std::string& name) {
  return test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/leaderboard/data/" + name);
}

const RouteFile& b2d220() {
  static const RouteFile f = RouteFile::load(data("bench2drive220.xml"));
  return f;
}
const WeatherPresets& presets() {
  static const WeatherPresets p = WeatherPresets::load(data("weather.xml"));
  return p;
}

// Runs `fn`, expects Error(code) naming `file` and a field containing `field`.
template <class Fn>
void expect_error(Fn&& fn, ExitCode code, const std::string& file, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "no error; expected field " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_NE(e.field().find(field), std::string::npos)
        << "field '" << e.field() << "' lacks '" << field << "'";
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos);
  }
}

// ------------------------------------------------------------ bench2drive220

TEST(RouteFile, Bench2Drive220Counts) {
  const RouteFile& f = b2d220();
  ASSERT_EQ(f.size(), 220u);
  const Json s = json_summary(f);
  EXPECT_EQ(s["kind"], "route_file");
  EXPECT_EQ(s["routes"], 220);
  EXPECT_EQ(s["scenarios"], 220);
  EXPECT_EQ(s["waypoints"], 9112);
  EXPECT_EQ(s["routes_without_weathers"], 0);
  EXPECT_EQ(s["routes_with_road_id"], 185);
  EXPECT_EQ(s["types"].size(), 44u);
  for (const auto& [type, n] : s["types"].items()) EXPECT_EQ(n, 5) << type;
  const Json towns = {{"Town01", 4}, {"Town02", 4},   {"Town03", 11}, {"Town04", 12},
                      {"Town05", 9}, {"Town06", 6},   {"Town07", 5},  {"Town10HD", 4},
                      {"Town11", 7}, {"Town12", 104}, {"Town13", 47}, {"Town15", 7}};
  EXPECT_EQ(s["towns"], towns);
  const Json abilities = {
      {"Overtaking", 45}, {"Merging", 80}, {"Emergency_Brake", 60}, {"Give_Way", 10}, {"Traffic_Signs", 95}};
  EXPECT_EQ(s["abilities"], abilities);
  EXPECT_TRUE(s["unknown_types"].empty());
  for (const Route& r : f.routes()) {
    EXPECT_EQ(r.scenarios.size(), 1u) << r.id;
    EXPECT_EQ(r.weathers.size(), 2u) << r.id;
  }
}

TEST(RouteFile, Route24816IsAccidentInTown03) {
  const Route* r = b2d220().find("24816");
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->town, "Town03");
  EXPECT_EQ(r->road_id, "67");
  EXPECT_EQ(b2d220().scenario_type("24816"), "Accident");
  ASSERT_EQ(r->waypoints.size(), 64u);
  EXPECT_DOUBLE_EQ(r->waypoints[0][0], 143.9);
  EXPECT_DOUBLE_EQ(r->waypoints[0][1], 193.2);
  EXPECT_DOUBLE_EQ(r->waypoints[0][2], 2.3);
  const RouteScenario& s = r->scenarios.at(0);
  EXPECT_EQ(s.name, "Accident_1");
  EXPECT_EQ(s.type, "Accident");
  EXPECT_DOUBLE_EQ(s.trigger_point.x, 130.9);
  EXPECT_DOUBLE_EQ(s.trigger_point.y, 193.2);
  EXPECT_DOUBLE_EQ(s.trigger_point.z, 2.0);
  EXPECT_DOUBLE_EQ(s.trigger_point.yaw, 179.9);
  EXPECT_EQ(s.parameters.size(), 3u);
  EXPECT_EQ(s.parameters.at("distance").at("value"), "44");
  EXPECT_EQ(s.parameters.at("direction").at("value"), "right");
  EXPECT_EQ(s.parameters.at("speed").at("value"), "55");
  ASSERT_EQ(r->weathers.size(), 2u);
  EXPECT_EQ(r->weathers[0].route_percentage, 0);
  EXPECT_EQ(r->weathers[1].route_percentage, 100);
  EXPECT_EQ(r->weathers[0].attributes.at("sun_altitude_angle"), "-90.0");
  EXPECT_EQ(r->weathers[0].attributes.count("route_percentage"), 0u);
  EXPECT_EQ(presets().match(r->weathers[0].attributes), 25);  // the clip is ..._Weather25
}

TEST(RouteFile, LookupsOfUnknownIds) {
  EXPECT_EQ(b2d220().find("999999"), nullptr);
  EXPECT_FALSE(b2d220().scenario_type("999999").has_value());
  EXPECT_EQ(b2d220().find(""), nullptr);
}

TEST(RouteFile, MultiAttributeParameters) {
  std::size_t flows = 0;
  for (const Route& r : b2d220().routes())
    for (const RouteScenario& s : r.scenarios)
      if (const auto it = s.parameters.find("source_dist_interval"); it != s.parameters.end()) {
        EXPECT_TRUE(it->second.count("from") && it->second.count("to")) << r.id;
        ++flows;
      }
  EXPECT_EQ(flows, 65u);
}

TEST(RouteFile, Dev10) {
  const RouteFile f = RouteFile::load(data("drivetransformer_bench2drive_dev10.xml"));
  std::vector<std::string> ids;
  std::size_t road = 0;
  for (const Route& r : f.routes()) {
    ids.push_back(r.id);
    road += r.road_id ? 1 : 0;
    const Route* in220 = b2d220().find(r.id);
    ASSERT_NE(in220, nullptr) << r.id;
    EXPECT_EQ(in220->town, r.town);
    EXPECT_EQ(b2d220().scenario_type(r.id), f.scenario_type(r.id));
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"3514", "3255", "26405", "25381", "25378", "25424", "2091",
                                           "27494", "17569", "28198"}));
  EXPECT_EQ(road, 8u);
  EXPECT_EQ(f.find("3514")->road_id, "892");
}

TEST(RouteFile, Val004HasUnevenTypesAndRoutesWithoutWeathers) {
  const RouteFile f = RouteFile::load(data("bench2drive_0.0.4_val.xml"));
  EXPECT_EQ(f.size(), 220u);
  const Json s = json_summary(f);
  EXPECT_EQ(s["types"].size(), 42u);
  EXPECT_EQ(s["types"]["ConstructionObstacle"], 12);
  EXPECT_EQ(s["types"]["NonSignalizedJunctionRightTurn"], 1);
  EXPECT_FALSE(s["types"].contains("HighwayExit"));
  EXPECT_FALSE(s["types"].contains("InterurbanAdvancedActorFlow"));
  EXPECT_EQ(s["routes_without_weathers"], 4);
  std::vector<std::string> no_weather, overlap;
  for (const Route& r : f.routes()) {
    if (!r.has_weathers) {
      no_weather.push_back(r.id);
      EXPECT_TRUE(r.weathers.empty());
    }
    if (b2d220().find(r.id)) overlap.push_back(r.id);
  }
  EXPECT_EQ(no_weather, (std::vector<std::string>{"4", "12", "24", "28"}));
  std::sort(overlap.begin(), overlap.end());
  EXPECT_EQ(overlap, (std::vector<std::string>{"26990", "4183"}));
  // Histogram counts add up.
  int total = 0;
  for (const auto& [k, v] : s["types"].items()) total += v.get<int>();
  EXPECT_EQ(total, 220);
}

// ------------------------------------------------------------ bad route XML

constexpr const char* kGoodRoute = R"(<routes><route id="1" town="Town01">
  <waypoints><position x="1" y="2" z="3"/></waypoints>
  <scenarios><scenario name="A_1" type="Accident"><trigger_point x="1" y="2" z="3" yaw="4"/></scenario></scenarios>
  <weathers><weather route_percentage="0" cloudiness="5.0"/></weathers>
</route></routes>)";

std::string with(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(RouteFileBadInput, GoodMinimalFileParses) {
  const RouteFile f = RouteFile::parse(kGoodRoute, "mini.xml");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f.routes()[0].weathers.at(0).attributes.at("cloudiness"), "5.0");
  EXPECT_FALSE(f.routes()[0].road_id.has_value());
}

TEST(RouteFileBadInput, MalformedXml) {
  expect_error([] { RouteFile::parse("<routes><route id=\"1\" town=\"T\">", "bad.xml"); }, ExitCode::kDataErr,
               "bad.xml", "xml");
  expect_error([] { RouteFile::parse("", "empty.xml"); }, ExitCode::kDataErr, "empty.xml", "xml");
  expect_error([] { RouteFile::parse("<weathers/>", "root.xml"); }, ExitCode::kDataErr, "root.xml", "xml");
  try {
    RouteFile::parse("<routes>\n<route id=\"1\" town=\"T\">\n</routes>", "bad.xml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("line"), std::string::npos) << e.message();
  }
}

TEST(RouteFileBadInput, MissingAndInvalidAttributes) {
  const std::string g = kGoodRoute;
  const auto parse = [](const std::string& xml) { return [xml] { RouteFile::parse(xml, "r.xml"); }; };
  expect_error(parse(with(g, "id=\"1\" ", "")), ExitCode::kDataErr, "r.xml", "route[0]@id");
  expect_error(parse(with(g, "id=\"1\"", "id=\"\"")), ExitCode::kDataErr, "r.xml", "route[0]@id");
  expect_error(parse(with(g, " town=\"Town01\"", "")), ExitCode::kDataErr, "r.xml", "route[id=1]@town");
  expect_error(parse(with(g, "x=\"1\" y=\"2\" z=\"3\"/></waypoints>", "x=\"1\" y=\"2\"/></waypoints>")),
               ExitCode::kDataErr, "r.xml", "route[id=1]/waypoints/position[0]@z");
  expect_error(
      parse(with(g, "x=\"1\" y=\"2\" z=\"3\"/></waypoints>", "x=\"one\" y=\"2\" z=\"3\"/></waypoints>")),
      ExitCode::kDataErr, "r.xml", "position[0]@x");
  expect_error(parse(with(g, "<position x=\"1\" y=\"2\" z=\"3\"/>", "")), ExitCode::kDataErr, "r.xml",
               "route[id=1]/waypoints");
  expect_error(parse(with(g, "<waypoints><position x=\"1\" y=\"2\" z=\"3\"/></waypoints>", "")),
               ExitCode::kDataErr, "r.xml", "route[id=1]/waypoints");
  expect_error(parse(with(g, " yaw=\"4\"", "")), ExitCode::kDataErr, "r.xml",
               "route[id=1]/scenarios/scenario[name=A_1]/trigger_point@yaw");
  expect_error(parse(with(g, "yaw=\"4\"", "yaw=\"nan\"")), ExitCode::kDataErr, "r.xml", "trigger_point@yaw");
  expect_error(parse(with(g, "<trigger_point x=\"1\" y=\"2\" z=\"3\" yaw=\"4\"/>", "")), ExitCode::kDataErr,
               "r.xml", "scenario[name=A_1]/trigger_point");
  expect_error(parse(with(g, " type=\"Accident\"", "")), ExitCode::kDataErr, "r.xml", "scenario@type");
  expect_error(parse(with(g, "name=\"A_1\" ", "")), ExitCode::kDataErr, "r.xml", "scenario@name");
  expect_error(parse(with(g, "route_percentage=\"0\" ", "")), ExitCode::kDataErr, "r.xml",
               "weathers/weather[0]@route_percentage");
  expect_error(parse(with(g, "cloudiness=\"5.0\"", "cloudiness=\"cloudy\"")), ExitCode::kDataErr, "r.xml",
               "weather[0]@cloudiness");
  expect_error(parse(with(g, "</route></routes>", "</route><oops/></routes>")), ExitCode::kDataErr, "r.xml",
               "routes/oops");
  expect_error(parse(with(g, "</route></routes>",
                          "</route><route id=\"1\" town=\"T\"><waypoints><position x=\"1\" y=\"2\" z=\"3\"/>"
                          "</waypoints></route></routes>")),
               ExitCode::kDataErr, "r.xml", "route[id=1]@id");
}

TEST(RouteFileBadInput, MissingFileIsNoInput) {
  const std::string p = (test::TempDir() / "absent.xml").string();
  try {
    RouteFile::load(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_NE(std::string(e.what()).find("absent.xml"), std::string::npos);
  }
  expect_error([&] { WeatherPresets::load(p); }, ExitCode::kNoInput, p, "");
}

// ----------------------------------------------------------- weather presets

TEST(WeatherPresets, TwentyThreePresetsWithTheOfficialIds) {
  const WeatherPresets& p = presets();
  std::vector<int> ids;
  for (const WeatherPreset& w : p.presets()) ids.push_back(w.id);
  EXPECT_EQ(ids, (std::vector<int>{0,  1,  2,  3,  5,  6,  7,  8,  9,  10, 11, 12,
                                   13, 14, 15, 18, 19, 20, 21, 22, 23, 25, 26}));
  const WeatherPreset* w25 = p.find(25);
  ASSERT_NE(w25, nullptr);
  EXPECT_EQ(w25->weathers.size(), 2u);
  EXPECT_EQ(w25->attributes.size(), 8u);                   // route_percentage excluded
  EXPECT_EQ(w25->attributes.front().first, "cloudiness");  // document order
  EXPECT_EQ(w25->value("precipitation_deposits"), 90.0);
  EXPECT_EQ(w25->value("sun_altitude_angle"), -90.0);
  EXPECT_FALSE(w25->value("fog_distance").has_value());
  EXPECT_EQ(p.find(4), nullptr);
  const Json s = json_summary(p);
  EXPECT_EQ(s["presets"], 23);
  EXPECT_EQ(s["ids"].size(), 23u);
}

TEST(WeatherPresets, RealAnnoFrameWeatherIsPreset25) {
  std::string text = read_file(test::real_frame_json());
  // Python writes bare NaN (bench2drive-format.md §2); nlohmann needs strict JSON.
  for (std::size_t pos; (pos = text.find(": NaN")) != std::string::npos;) text.replace(pos, 5, ": null");
  const auto j = nlohmann::json::parse(text);
  std::map<std::string, double, std::less<>> weather;
  for (const auto& [k, v] : j.at("weather").items()) weather[k] = v.get<double>();
  EXPECT_EQ(weather.size(), 10u);
  EXPECT_EQ(presets().match(weather), 25);
  // Changing one compared value breaks the match; an extra key does not matter.
  weather["fog_density"] = 99.0;
  EXPECT_NE(presets().match(weather), 25);
}

TEST(WeatherPresets, MatchIsLikeGetWeatherId) {
  XmlAttributes a(presets().find(0)->weathers[0].attributes);
  EXPECT_EQ(presets().match(a), 0);
  a["cloudiness"] = "5";  // str(float32(5)) == "5.0"
  EXPECT_EQ(presets().match(a), 0);
  a["cloudiness"] = "5.000001";
  EXPECT_FALSE(presets().match(a).has_value());
  a["cloudiness"] = "5.0";
  a.erase("wetness");
  EXPECT_FALSE(presets().match(a).has_value());
  EXPECT_FALSE(presets().match(XmlAttributes{}).has_value());
}

// Cross-check against a Python port of get_weather_id over every route of the three files.
TEST(WeatherPresets, EveryRouteMatchesLikePython) {
  const std::string script = R"(
import sys, xml.etree.ElementTree as ET
cases = [(c.get('weather_id'), c[0].items()) for c in ET.parse(sys.argv[1]).getroot().findall('case')]
import struct
f32 = lambda s: struct.unpack('f', struct.pack('f', float(s)))[0]
for path in sys.argv[2:]:
    for r in ET.parse(path).getroot().findall('route'):
        w = r.find('weathers')
        wid = 'none'
        if w is not None:
            attrs = w[0].attrib
            for i, items in cases:
                if all(k == 'route_percentage' or (k in attrs and str(f32(attrs[k])) == v) for k, v in items):
                    wid = i; break
        print(r.get('id'), wid)
)";
  std::string args = "'" + data("weather.xml").string() + "'";
  const std::vector<std::string> files = {"bench2drive220.xml", "drivetransformer_bench2drive_dev10.xml",
                                          "bench2drive_0.0.4_val.xml"};
  for (const auto& f : files) args += " '" + data(f).string() + "'";
  const auto py = test::run_python(script, args);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  std::stringstream want(py.out);
  std::size_t n = 0, matched = 0;
  for (const auto& f : files) {
    const RouteFile rf = f == "bench2drive220.xml" ? b2d220() : RouteFile::load(data(f));
    for (const Route& r : rf.routes()) {
      std::string id, wid;
      want >> id >> wid;
      ASSERT_EQ(id, r.id);
      std::string got = "none";
      if (r.has_weathers) {
        const auto m = presets().match(r.weathers.at(0).attributes);
        got = m ? std::to_string(*m) : "none";
      }
      EXPECT_EQ(got, wid) << f << " route " << r.id;
      ++n;
      matched += got != "none" ? 1 : 0;
    }
  }
  EXPECT_EQ(n, 450u);
  EXPECT_EQ(matched, 301u);  // all 220 + 10 Dev10 routes, 71 of the 0.0.4 val routes
}

TEST(WeatherPresetsBadInput, Errors) {
  const auto parse = [](const std::string& xml) { return [xml] { WeatherPresets::parse(xml, "w.xml"); }; };
  const std::string ok =
      "<weathers><case weather_id=\"1\"><weather route_percentage=\"0\" "
      "cloudiness=\"5.0\"/></case></weathers>";
  EXPECT_EQ(WeatherPresets::parse(ok, "w.xml").presets().size(), 1u);
  expect_error(parse("<weathers><case"), ExitCode::kDataErr, "w.xml", "xml");
  expect_error(parse("<routes/>"), ExitCode::kDataErr, "w.xml", "xml");
  expect_error(parse(with(ok, " weather_id=\"1\"", "")), ExitCode::kDataErr, "w.xml", "case[0]@weather_id");
  expect_error(parse(with(ok, "weather_id=\"1\"", "weather_id=\"one\"")), ExitCode::kDataErr, "w.xml",
               "case[0]@weather_id");
  expect_error(parse(with(ok, "</weathers>",
                          "<case weather_id=\"1\"><weather route_percentage=\"0\"/></case></weathers>")),
               ExitCode::kDataErr, "w.xml", "case[1]@weather_id");
  expect_error(parse("<weathers><case weather_id=\"3\"/></weathers>"), ExitCode::kDataErr, "w.xml",
               "case[weather_id=3]/weather");
  expect_error(parse(with(ok, "cloudiness=\"5.0\"", "cloudiness=\"x\"")), ExitCode::kDataErr, "w.xml",
               "case[weather_id=1]/weather[0]@cloudiness");
  expect_error(parse(with(ok, "route_percentage=\"0\" ", "")), ExitCode::kDataErr, "w.xml",
               "weather[0]@route_percentage");
  expect_error(parse("<weathers><kase weather_id=\"1\"/></weathers>"), ExitCode::kDataErr, "w.xml",
               "weathers/kase");
}

}  // namespace
}  // namespace dmoe::dataset
