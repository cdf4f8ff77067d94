#include "dmoe/rules/rules_config.h"

#include <gtest/gtest.h>

#include <limits>
#include <regex>
#include <sstream>
#include <string>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using dmoe::rules::RulesConfig;

fs::path shipped() { return fs::path(DMOE_SOURCE_DIR) / "rules/config/rules_v1.yaml"; }

// Expects parse to fail with exit 78 naming `key`.
void expect_config_error(const std::string& yaml, const std::string& key, const std::string& what = "") {
  try {
    dmoe::rules::parse_rules_config(yaml, "test.yaml");
    FAIL() << "no error for key " << key;
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig);
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_EQ(e.field(), key) << e.what();
    if (!what.empty()) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

TEST(RulesConfig, ShippedFileEqualsBuiltInDefaults) {
  const RulesConfig file = dmoe::rules::load_rules_config(shipped());
  const RulesConfig def = RulesConfig::defaults();
  EXPECT_EQ(dmoe::rules::canonical_text(file), dmoe::rules::canonical_text(def));
  EXPECT_EQ(dmoe::rules::config_hash(file), dmoe::rules::config_hash(def));
  EXPECT_EQ(dmoe::rules::config_hash(def).size(), 64u);
  EXPECT_EQ(file.source, shipped().string());
}

TEST(RulesConfig, HashIgnoresCommentsOrderAndSpelling) {
  const std::string a = "schema_version: 1\ncamera:\n  lane:\n    lane_width: 3.5\n    max_distance: 2.5\n";
  const std::string b =
      "# a comment\ncamera:\n  lane: {max_distance: 2.50, lane_width: 35e-1}\nschema_version: 1\n";
  EXPECT_EQ(dmoe::rules::config_hash(dmoe::rules::parse_rules_config(a, "a")),
            dmoe::rules::config_hash(dmoe::rules::parse_rules_config(b, "b")));
  const std::string c = "schema_version: 1\ncamera:\n  lane:\n    max_distance: 2.6\n";
  EXPECT_NE(dmoe::rules::config_hash(dmoe::rules::parse_rules_config(a, "a")),
            dmoe::rules::config_hash(dmoe::rules::parse_rules_config(c, "c")));
}

TEST(RulesConfig, PriorityAndDisabledRules) {
  const auto c = dmoe::rules::parse_rules_config(
      "schema_version: 1\ncamera:\n  priority: [lane_change, junction_turn]\n", "t");
  EXPECT_EQ(c.rule_rank(dmoe::rules::RuleId::kLaneChange), 0);
  EXPECT_EQ(c.rule_rank(dmoe::rules::RuleId::kJunctionTurn), 1);
  EXPECT_FALSE(c.rule_enabled(dmoe::rules::RuleId::kEmergencyVehicle));
  const auto d = RulesConfig::defaults();
  EXPECT_EQ(d.rule_rank(dmoe::rules::RuleId::kEmergencyVehicle), 0);
  EXPECT_EQ(d.rule_rank(dmoe::rules::RuleId::kLaneChange), 3);
}

TEST(RulesConfig, MergeScenarioAliasesAreCanonicalized) {
  const auto c = dmoe::rules::parse_rules_config(
      "schema_version: 1\ncamera:\n  merge_cut_in:\n    scenarios: [LaneChange, MergeIntoSlowTraffic]\n",
      "t");
  EXPECT_EQ(c.camera.merge_cut_in.scenarios,
            (std::vector<std::string>{"MergerIntoSlowTraffic", "SequentialLaneChange"}));
}

TEST(RulesConfig, ErrorsNameTheFileAndTheKey) {
  expect_config_error("camera: {}\n", "schema_version", "required");
  expect_config_error("", "schema_version");
  expect_config_error("schema_version: 2\n", "schema_version", "unsupported");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    lane_wdith: 3\n", "camera.lane.lane_wdith",
                      "unknown key");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    lane_width: wide\n", "camera.lane.lane_width",
                      "number");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    lane_width: -1\n", "camera.lane.lane_width",
                      "> 0");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    lane_width: .nan\n",
                      "camera.lane.lane_width");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    opposite_angle: 45\n",
                      "camera.lane.opposite_angle");
  expect_config_error("schema_version: 1\ncamera:\n  priority: [lane_change, lane_change]\n",
                      "camera.priority[1]", "twice");
  expect_config_error("schema_version: 1\ncamera:\n  priority: [look_around]\n", "camera.priority[0]",
                      "unknown rule");
  expect_config_error("schema_version: 1\ncamera:\n  facing:\n    score: best\n", "camera.facing.score");
  expect_config_error("schema_version: 1\ncamera:\n  facing:\n    tie_order: [CAM_BACK]\n",
                      "camera.facing.tie_order", "all six");
  expect_config_error("schema_version: 1\ncamera:\n  junction_turn:\n    use_command_far: maybe\n",
                      "camera.junction_turn.use_command_far", "true or false");
  expect_config_error("schema_version: 1\ncamera:\n  smoothing:\n    min_run_frames: 0\n",
                      "camera.smoothing.min_run_frames");
  expect_config_error("schema_version: 1\ncamera:\n  smoothing:\n    hold_frames: 1.5\n",
                      "camera.smoothing.hold_frames", "integer");
  expect_config_error("schema_version: 1\ncamera:\n  merge_cut_in:\n    scenarios: [Nope]\n",
                      "camera.merge_cut_in.scenarios[0]", "unknown scenario");
  expect_config_error("schema_version: 1\ncamera:\n  lane: [1, 2]\n", "camera.lane", "mapping");
  expect_config_error(
      "schema_version: 1\nskills:\n  active_part:\n    triggers:\n      MERGING: [telepathy]\n",
      "skills.active_part.triggers.MERGING[0]", "unknown trigger");
  expect_config_error("schema_version: 1\nskills:\n  fallback:\n    drivemoe6: NORMAL\n",
                      "skills.fallback.drivemoe6");
  expect_config_error("schema_version: 1\nskills:\n  fallback:\n    b2d5: [Flying]\n",
                      "skills.fallback.b2d5[0]");
  expect_config_error("schema_version: 1\nextra: 1\n", "extra", "unknown key");
  expect_config_error("schema_version: 1\ncamera:\n  lane:\n    lane_width:\n", "camera.lane.lane_width",
                      "no value");
}

// The camera-rule thresholds that used to be constants in the code (issue 18).
TEST(RulesConfig, CameraGeometryKeysAreValidated) {
  const auto d = RulesConfig::defaults();
  EXPECT_EQ(d.camera.side_camera.front_min_yaw, 10.0);
  EXPECT_EQ(d.camera.side_camera.rear_max_yaw, 170.0);
  EXPECT_EQ(d.camera.lane.neighbour_max_offset, 1.5);
  EXPECT_EQ(d.camera.lane_change.prefilter_curve_slack, 0.27);
  EXPECT_EQ(d.camera.merge_cut_in.side_sample_distance, 10.0);
  const auto c = dmoe::rules::parse_rules_config(
      "schema_version: 1\ncamera:\n  side_camera: {front_min_yaw: 20, rear_max_yaw: 160}\n", "t");
  EXPECT_EQ(c.camera.side_camera.front_min_yaw, 20.0);
  EXPECT_EQ(c.camera.side_camera.rear_max_yaw, 160.0);

  const std::string v = "schema_version: 1\ncamera:\n";
  expect_config_error(v + "  side_camera:\n    front_min_yaw: 95\n", "camera.side_camera.front_min_yaw",
                      "[0, 90]");
  expect_config_error(v + "  side_camera:\n    rear_max_yaw: 80\n", "camera.side_camera.rear_max_yaw");
  expect_config_error(v + "  side_camera:\n    rear_max_yaw: .nan\n", "camera.side_camera.rear_max_yaw",
                      "finite");
  expect_config_error(v + "  side_camera:\n    front_yaw: 5\n", "camera.side_camera.front_yaw",
                      "unknown key");
  expect_config_error(v + "  lane:\n    neighbour_min_offset: -0.1\n", "camera.lane.neighbour_min_offset");
  expect_config_error(v + "  lane:\n    neighbour_max_offset: 0.9\n", "camera.lane.neighbour_max_offset");
  expect_config_error(v + "  lane:\n    neighbour_max_along: .inf\n", "camera.lane.neighbour_max_along",
                      "finite");
  expect_config_error(v + "  lane:\n    projection_slack: -1\n", "camera.lane.projection_slack");
  expect_config_error(v + "  lane:\n    projection_max_distance: 11\n",
                      "camera.lane.projection_max_distance");
  expect_config_error(v + "  lane:\n    projection_max_overshoot: -0.5\n",
                      "camera.lane.projection_max_overshoot");
  expect_config_error(v + "  lane_change:\n    prefilter_slack: -1\n", "camera.lane_change.prefilter_slack");
  expect_config_error(v + "  lane_change:\n    prefilter_curve_slack: 2\n",
                      "camera.lane_change.prefilter_curve_slack");
  expect_config_error(v + "  lane_change:\n    node_max_behind: -1\n", "camera.lane_change.node_max_behind");
  expect_config_error(v + "  merge_cut_in:\n    max_converge_angle: 181\n",
                      "camera.merge_cut_in.max_converge_angle");
  expect_config_error(v + "  merge_cut_in:\n    max_converge_angle: 2\n",
                      "camera.merge_cut_in.max_converge_angle", "min_converge_angle");
  expect_config_error(v + "  merge_cut_in:\n    side_sample_distance: -5\n",
                      "camera.merge_cut_in.side_sample_distance");
}

// validate() itself refuses NaN and infinities set in code (the YAML reader already refuses them in text).
TEST(RulesConfig, ValidateRefusesNonFiniteValues) {
  auto expect_refused = [](void (*set)(RulesConfig&), const std::string& key) {
    RulesConfig c = RulesConfig::defaults();
    set(c);
    try {
      dmoe::rules::validate(c);
      FAIL() << "no error for " << key;
    } catch (const dmoe::Error& e) {
      EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig);
      EXPECT_EQ(e.field(), key) << e.what();
    }
  };
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  expect_refused([](RulesConfig& c) { c.camera.side_camera.front_min_yaw = kNan; },
                 "camera.side_camera.front_min_yaw");
  expect_refused([](RulesConfig& c) { c.camera.lane.projection_slack = kNan; },
                 "camera.lane.projection_slack");
  expect_refused([](RulesConfig& c) { c.camera.lane.projection_max_overshoot = kInf; },
                 "camera.lane.projection_max_overshoot");
  expect_refused([](RulesConfig& c) { c.camera.lane_change.node_max_behind = kInf; },
                 "camera.lane_change.node_max_behind");
  expect_refused([](RulesConfig& c) { c.camera.merge_cut_in.max_converge_angle = kNan; },
                 "camera.merge_cut_in.max_converge_angle");
  expect_refused([](RulesConfig& c) { c.camera.emergency_vehicle.max_distance = kInf; },
                 "camera.emergency_vehicle.max_distance");
  expect_refused([](RulesConfig& c) { c.camera.lane_change.return_clear_ahead = kInf; },
                 "camera.lane_change.return_clear_ahead");
}

TEST(RulesConfig, BadYamlSyntaxNamesTheLine) {
  try {
    dmoe::rules::parse_rules_config("schema_version: 1\ncamera: [\n", "broken.yaml");
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig);
    EXPECT_EQ(e.file(), "broken.yaml");
    EXPECT_NE(e.field().find("line"), std::string::npos);
  }
}

TEST(RulesConfig, MissingFileIsNoInput) {
  try {
    dmoe::rules::load_rules_config("/nonexistent/rules.yaml");
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kNoInput);
  }
}

TEST(RulesConfig, CanonicalJsonHasEveryDocumentedKey) {
  const auto j = dmoe::rules::to_json(RulesConfig::defaults());
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_EQ(j["camera"]["lane"]["lane_width"], 3.5);
  EXPECT_EQ(j["camera"]["junction_turn"]["extend_distance"], 8.0);
  EXPECT_EQ(j["camera"]["lane_change"]["obstacle_distance"], 40.0);
  EXPECT_EQ(j["camera"]["merge_cut_in"]["max_distance"], 20.0);
  EXPECT_EQ(j["skills"]["fallback"]["drivemoe7"], "NORMAL");
  // Every leaf key of the shipped YAML appears in the canonical JSON (no undocumented or unhashed key).
  const auto r = dmoe::test::run_python(R"PY(
import sys, yaml, json
d = yaml.safe_load(open(sys.argv[1]))
def leaves(x, p=''):
    if isinstance(x, dict):
        for k, v in x.items(): yield from leaves(v, p + '.' + str(k) if p else str(k))
    else: yield p
print('\n'.join(sorted(leaves(d))))
)PY",
                                        shipped().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string key;
  int n = 0;
  while (std::getline(in, key)) {
    nlohmann::ordered_json::json_pointer ptr("/" + std::regex_replace(key, std::regex("\\."), "/"));
    EXPECT_TRUE(j.contains(ptr)) << key;
    ++n;
  }
  EXPECT_GT(n, 50);
}

// python3-yaml reads the shipped file on its own: its keys are exactly the
// canonical JSON's (every hashed value is documented there, every documented
// key is hashed) and each value equals the built-in default.
TEST(RulesConfig, ShippedYamlAndCanonicalJsonAgreeKeyByKey) {
  dmoe::test::TempDir tmp;
  const fs::path json = tmp / "canonical.json";
  dmoe::write_file_atomic(json, dmoe::rules::canonical_text(RulesConfig::defaults()));
  const auto r = dmoe::test::run_python(R"PY(
import sys, yaml, json
y = yaml.safe_load(open(sys.argv[1]))
j = json.load(open(sys.argv[2]))
def leaves(x, p=''):
    if isinstance(x, dict):
        for k, v in x.items(): yield from leaves(v, p + '.' + str(k) if p else str(k))
    else: yield p, x
ly, lj = dict(leaves(y)), dict(leaves(j))
for k in sorted(set(ly) - set(lj)): print('not hashed:', k)
for k in sorted(set(lj) - set(ly)): print('not in the yaml:', k)
for k in sorted(set(ly) & set(lj)):
    a, b = ly[k], lj[k]
    if k == 'camera.merge_cut_in.scenarios': a = sorted(a)  # canonical order
    number = isinstance(a, (int, float)) and not isinstance(a, bool)
    if not (float(a) == float(b) if number else a == b): print('differs:', k, a, b)
print('checked', len(ly))
)PY",
                                        shipped().string() + " " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Nothing but the count: no key missing on either side, no value differing.
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.out, m, std::regex("checked ([0-9]+)\n"))) << r.out;
  EXPECT_GT(std::stoi(m[1]), 70);
}

}  // namespace
