// Smoothness / Comfortness (bench2drive-format.md §6.5): Savitzky–Golay "interp"
// and numpy.unwrap against numpy, and a synthetic metric_info.json folder end
// to end against an independent numpy implementation.
#include "dmoe/eval/smoothness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "dmoe/core/error.h"
#include "dmoe/eval/merge.h"
#include "dmoe/eval/report.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

namespace fs = std::filesystem;
using testing::write_text;

// Independent reference: every output from np.polyfit (a least-squares solve
// via lstsq) on its own window -- centred abscissae -h..h for the interior,
// 0..w-1 for the two edge fits -- evaluated with np.polyval / np.polyder.
constexpr const char* kNumpySavgol = R"PY(
import json, sys
import numpy as np

def sg(x, w, deriv, delta):
    x = np.asarray(x, dtype=float)
    n = len(x)
    h = w // 2
    out = np.empty(n)
    for i in range(h, n - h):
        c = np.polyfit(np.arange(-h, h + 1), x[i - h:i + h + 1], 2)
        out[i] = np.polyval(np.polyder(c) if deriv else c, 0.0)
    t = np.arange(w, dtype=float)
    c = np.polyfit(t, x[:w], 2)
    out[:h] = np.polyval(np.polyder(c) if deriv else c, t[:h])
    c = np.polyfit(t, x[n - w:], 2)
    out[n - (w - h):] = np.polyval(np.polyder(c) if deriv else c, t[h:])
    return out / delta if deriv else out
)PY";

double lcg(std::uint64_t& s) {
  s = s * 6364136223846793005ull + 1442695040888963407ull;
  return static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
}

TEST(Smoothness, SavitzkyGolayMatchesNumpyPolyfit) {
  struct Case {
    std::vector<double> x;
    int w, deriv;
  };
  std::vector<Case> cases;
  std::uint64_t seed = 42;
  for (int n : {3, 4, 5, 6, 7, 8, 9, 13, 20, 37}) {
    std::vector<double> x(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      x[static_cast<std::size_t>(i)] = 3 * std::sin(0.4 * i) + 0.8 * lcg(seed) + 0.02 * i * i;
    std::vector<int> windows = {std::min(7, n)};
    if (n >= 5 && n != 5) windows.push_back(5);
    if (n > 3) windows.push_back(3);
    for (int w : windows)
      for (int d : {0, 1}) cases.push_back({x, w, d});
  }
  nlohmann::json in = nlohmann::json::array();
  for (const Case& c : cases) in.push_back({{"x", c.x}, {"w", c.w}, {"d", c.deriv}});
  test::TempDir dir;
  write_text(dir / "cases.json", in.dump());
  const std::string script = std::string(kNumpySavgol) +
                             "cases = json.load(open(sys.argv[1]))\n"
                             "print(json.dumps([list(sg(c['x'], c['w'], c['d'], 0.1)) for c in cases]))\n";
  const auto py = test::run_python(script, "'" + (dir / "cases.json").string() + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const auto ref = nlohmann::json::parse(py.out);
  ASSERT_EQ(ref.size(), cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::vector<double> mine = savgol_interp(c.x, c.w, c.deriv, 0.1);
    ASSERT_EQ(mine.size(), ref[k].size());
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const double r = ref[k][i].get<double>();
      EXPECT_NEAR(mine[i], r, 1e-9 * (1 + std::fabs(r)))
          << "n=" << c.x.size() << " w=" << c.w << " d=" << c.deriv << " i=" << i;
    }
  }
}

TEST(Smoothness, SavitzkyGolayKnownValuesAndErrors) {
  // A quadratic is reproduced exactly, its derivative is exact (per delta).
  std::vector<double> q;
  for (int i = 0; i < 12; ++i) q.push_back(1 + 2 * i + 0.5 * i * i);
  const auto s = savgol_interp(q, 7, 0, 0.1);
  const auto d = savgol_interp(q, 7, 1, 0.1);
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(s[static_cast<std::size_t>(i)], q[static_cast<std::size_t>(i)], 1e-12);
    EXPECT_NEAR(d[static_cast<std::size_t>(i)], (2 + 1.0 * i) / 0.1, 1e-10);
  }
  // Window 7 interior = (-2, 3, 6, 7, 6, 3, -2) / 21 (the classic SG table).
  std::vector<double> impulse(15, 0.0);
  impulse[7] = 21;
  const auto imp = savgol_interp(impulse, 7, 0, 1.0);
  EXPECT_NEAR(imp[4], -2, 1e-12);
  EXPECT_NEAR(imp[5], 3, 1e-12);
  EXPECT_NEAR(imp[7], 7, 1e-12);
  std::vector<double> two = {1, 2};
  EXPECT_THROW(savgol_interp(two, 2, 0, 0.1), std::invalid_argument);  // window <= polyorder
  std::vector<double> ten(10, 1.0);
  EXPECT_THROW(savgol_interp(ten, 11, 0, 0.1), std::invalid_argument);  // window > n
  EXPECT_THROW(savgol_interp(ten, 4, 0, 0.1), std::invalid_argument);   // even window inside a longer series
}

TEST(Smoothness, UnwrapMatchesNumpy) {
  const std::vector<double> w = {
      0.0, 0.5, 6.2, 6.0, -1.0, 30.0, 30.5, -40.25, 3.14159, -3.2, 9.42477796076938, 0.0};
  const auto mine = unwrap_phase(w);
  nlohmann::json in = w;
  const auto py = test::run_python(
      "import json, sys\nimport numpy as "
      "np\nprint(json.dumps(list(np.unwrap(np.array(json.loads(sys.argv[1]))))))\n",
      "'" + in.dump() + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const auto ref = nlohmann::json::parse(py.out);
  ASSERT_EQ(ref.size(), w.size());
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(mine[i], ref[i].get<double>(), 1e-12) << i;
  EXPECT_NEAR(mine[2], 6.2 - 2 * std::numbers::pi,
              1e-12);  // a 5.7 "deg/s" jump is unwrapped as if it were radians
}

// Synthetic metric_info.json routes, designed so that each score is known:
struct SynthRoute {
  std::string name;
  double expected;
};

nlohmann::ordered_json frame(double ax, double ay, double wz, double fx = 1, double fy = 0, double rx = 0,
                             double ry = 1) {
  nlohmann::ordered_json f;
  f["acceleration"] = {ax, ay, 0.0};
  f["angular_velocity"] = {0.0, 0.0, wz};
  f["forward_vector"] = {fx, fy, 0.0};
  f["right_vector"] = {rx, ry, 0.0};
  f["location"] = {0.0, 0.0, 0.0};
  f["rotation"] = {0.0, 0.0, 0.0};
  return f;
}

std::vector<SynthRoute> write_synthetic(const fs::path& dir) {
  std::map<std::string, std::vector<nlohmann::ordered_json>> routes;
  for (int k = 0; k < 100; ++k) routes["R1_smooth"].push_back(frame(0.5 + 0.1 * std::sin(0.1 * k), 0.2, 0.1));
  for (int k = 0; k < 45; ++k)  // chunk 2 has a 6 m/s² lateral spike; frames 40..44 are dropped
    routes["R2_spike"].push_back(frame(0.5, (k >= 25 && k <= 35) ? 6.0 : (k >= 40 ? 50.0 : 0.2), 0.0));
  for (int k = 0; k < 10; ++k) routes["R3_short"].push_back(frame(0.3, -0.2, 0.05));
  for (int k = 0; k < 30; ++k)
    routes["R4_degrees"].push_back(frame(0.3, 0.1, 30.0));  // 30 deg/s "> 0.95 rad/s"
  for (int k = 0; k < 40; ++k)  // chunk 1: 0 -> 6.2 jump unwrapped to -0.083; chunk 2: 6.2 throughout
    routes["R5_unwrap"].push_back(frame(0.5, 0.2, k < 5 ? 0.0 : 6.2));
  for (int k = 0; k < 10;
       ++k)  // |a| rises 0.5 m/s² per frame: "jerk" 5.0 with dt 0.1 (10.0 with the true 0.05)
    routes["R6_dt"].push_back(frame(0.0, 0.2 + 0.5 * k, 0.0));
  for (int k = 0; k < 25; ++k)
    routes["R7_nan"].push_back(frame(k == 3 ? std::numeric_limits<double>::quiet_NaN() : 0.4, 0.1, 0.0));
  for (int k = 0; k < 60; ++k)  // rotated heading: forward (0.6, 0.8); braking -3 m/s² along it, then -5
    routes["R8_heading"].push_back(
        frame(-0.6 * (k < 40 ? 3.0 : 5.0), -0.8 * (k < 40 ? 3.0 : 5.0), 0.0, 0.6, 0.8, -0.8, 0.6));
  for (const auto& [name, frames] : routes) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < frames.size(); ++i) j[std::to_string(i)] = frames[i];
    std::string text = j.dump(4);
    // nlohmann writes NaN as null; the agents' Python json.dump writes NaN.
    for (std::size_t at; (at = text.find("null")) != std::string::npos;) text.replace(at, 4, "NaN");
    write_text(dir / name / "metric_info.json", text);
  }
  return {{"R1_smooth", 1.0}, {"R2_spike", 0.5}, {"R3_short", 1.0}, {"R4_degrees", 0.0},
          {"R5_unwrap", 0.5}, {"R6_dt", 1.0},    {"R7_nan", 0.0},   {"R8_heading", 2.0 / 3}};
}

constexpr const char* kNumpyComfort = R"PY(
def comfortable(fr):
    m = len(fr)
    w = min(7, m)
    acc = np.array([f['acceleration'] for f in fr], dtype=float)[:, :2]
    fwd = np.array([f['forward_vector'] for f in fr], dtype=float)[:, :2]
    right = np.array([f['right_vector'] for f in fr], dtype=float)[:, :2]
    lon = (acc * fwd).sum(axis=1)
    lat = (acc * right).sum(axis=1)
    mag = np.linalg.norm(acc, axis=1)
    om = np.unwrap(np.array([f['angular_velocity'][2] for f in fr], dtype=float))
    yaw = sg(om, w, 0, 0.1)
    lon_s, lat_s, mag_s = sg(lon, w, 0, 0.1), sg(lat, w, 0, 0.1), sg(mag, w, 0, 0.1)
    jerk, lon_jerk = sg(mag_s, w, 1, 0.1), sg(lon_s, w, 1, 0.1)
    ok = ((lon_s > -4.05) & (lon_s < 2.40) & (lat_s > -4.89) & (lat_s < 4.89) & (np.abs(jerk) < 8.37)
          & (np.abs(lon_jerk) < 4.13) & (np.abs(yaw) < 1.93) & (np.abs(yaw) < 0.95))
    return bool(np.all(ok))

def route(path):
    d = json.load(open(path))
    fr = [d[k] for k in d]
    n = len(fr)
    if n <= 20:
        return 1.0 if comfortable(fr) else 0.0
    k = n // 20
    return sum(comfortable(fr[i * 20:(i + 1) * 20]) for i in range(k)) / k

print(json.dumps([route(p) for p in sys.argv[1:]]))
)PY";

TEST(Smoothness, SyntheticMetricInfoFolderEndToEnd) {
  test::TempDir dir;
  const fs::path metric = dir / "save_path";
  const std::vector<SynthRoute> routes = write_synthetic(metric);
  // Records whose save_name points at the folders; route ids from the XML.
  const char* ids[] = {"1711", "2283", "3457", "23910", "26394", "11755", "24206", "2534"};
  std::vector<testing::RecordSpec> specs;
  for (std::size_t i = 0; i < routes.size(); ++i) {
    testing::RecordSpec s;
    s.route = ids[i];
    s.save_name = routes[i].name;
    specs.push_back(s);
  }
  write_text(dir / "merged.json", testing::merged_json_text(specs));
  EvalOptions o;
  o.input = dir / "merged.json";
  o.metric_info = metric;
  const EvalReport r = evaluate(o);
  ASSERT_TRUE(r.smoothness);
  ASSERT_TRUE(r.smoothness->value) << r.smoothness->error;

  // Independent numpy implementation over the same files, in the same (merged) order.
  std::string args;
  double expected_sum = 0;
  std::map<std::string, double> expected;
  for (const auto& sr : routes) expected[sr.name] = sr.expected;
  std::vector<std::string> order;
  for (const RouteRecord* rec : r.results.records) {
    order.emplace_back(rec->save_name);
    args += "'" + (metric / std::string(rec->save_name) / "metric_info.json").string() + "' ";
    expected_sum += expected[std::string(rec->save_name)];
  }
  const auto py = test::run_python(std::string(kNumpySavgol) + kNumpyComfort, args);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const auto ref = nlohmann::json::parse(py.out);
  ASSERT_EQ(ref.size(), order.size());
  ASSERT_EQ(r.smoothness->route_scores.size(), order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_DOUBLE_EQ(r.smoothness->route_scores[i], ref[i].get<double>()) << order[i];
    EXPECT_DOUBLE_EQ(r.smoothness->route_scores[i], expected[order[i]]) << order[i];
  }
  EXPECT_DOUBLE_EQ(*r.smoothness->value, expected_sum / 8);
  EXPECT_EQ(r.smoothness->frames, 100u + 45 + 10 + 30 + 40 + 10 + 25 + 60);
  // And in the official ability shape with routes: "Driving Smoothness" present.
  o.routes = testing::b2d220_xml();
  const EvalReport r2 = evaluate(o);
  const auto ab = nlohmann::json::parse(ability_json(r2));
  EXPECT_DOUBLE_EQ(ab["Driving Smoothness"].get<double>(), expected_sum / 8);
}

TEST(Smoothness, MissingFilesAndTooShortRoutesGiveNoNumber) {
  test::TempDir dir;
  testing::RecordSpec a, b;
  a.route = "1711";
  a.save_name = "present";
  b.route = "2283";
  b.save_name = "absent";
  write_text(dir / "merged.json", testing::merged_json_text({a, b}));
  nlohmann::ordered_json two = {{"0", frame(0, 0, 0)}, {"1", frame(0, 0, 0)}};
  write_text(dir / "m" / "present" / "metric_info.json", two.dump());
  EvalOptions o;
  o.input = dir / "merged.json";
  o.metric_info = dir / "m";
  EvalReport r = evaluate(o);
  ASSERT_TRUE(r.smoothness);
  EXPECT_FALSE(r.smoothness->value);
  ASSERT_EQ(r.smoothness->missing.size(), 1u);
  EXPECT_NE(r.smoothness->missing[0].find("absent"), std::string::npos);

  write_text(dir / "m" / "absent" / "metric_info.json", two.dump());
  r = evaluate(o);
  EXPECT_FALSE(r.smoothness->value);  // 2 frames: window <= polyorder (SciPy ValueError)
  EXPECT_NE(r.smoothness->error.find("2 frames"), std::string::npos) << r.smoothness->error;

  nlohmann::ordered_json ok = nlohmann::ordered_json::object();
  for (int k = 0; k < 25; ++k) ok[std::to_string(k)] = frame(0.1, 0.1, 0.0);
  write_text(dir / "m" / "present" / "metric_info.json", ok.dump());
  write_text(dir / "m" / "absent" / "metric_info.json", ok.dump());
  r = evaluate(o);
  ASSERT_TRUE(r.smoothness->value) << r.smoothness->error;
  EXPECT_EQ(*r.smoothness->value, 1.0);
  write_text(dir / "m" / "absent" / "metric_info.json", "{\"0\": {\"acceleration\": [1]}}");
  EXPECT_THROW(evaluate(o), dmoe::Error);
}

}  // namespace
}  // namespace dmoe::eval
