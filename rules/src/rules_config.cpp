#include "dmoe/rules/rules_config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/yaml_reader.h"
#include "dmoe/dataset/camera.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/rules/skill_schemes.h"

namespace dmoe::rules {
namespace {

using yaml::fail;
using yaml::Reader;

const char* facing_score_name(FacingScore s) { return s == FacingScore::kRatio ? "ratio" : "margin"; }

void parse_camera(Reader& r, const YAML::Node& root, RulesConfig& c) {
  const YAML::Node cam = r.map(root, "", "camera",
                               {"priority", "facing", "side_camera", "lane", "junction_turn", "lane_change",
                                "merge_cut_in", "emergency_vehicle", "smoothing"});
  if (!cam) return;
  CameraRulesOptions& o = c.camera;
  if (const YAML::Node p = r.child(cam, "camera", "priority")) {
    o.priority.clear();
    const auto names = r.list(p, "camera.priority");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto id = rule_from_name(names[i]);
      if (!id)
        fail(r.source(), "camera.priority[" + std::to_string(i) + "]",
             "unknown rule '" + names[i] +
                 "'; expected emergency_vehicle, junction_turn, merge_cut_in, lane_change");
      o.priority.push_back(*id);
    }
  }
  if (const YAML::Node f = r.map(cam, "camera", "facing", {"score", "tie_epsilon", "tie_order"})) {
    std::string score = facing_score_name(o.facing.score);
    r.get(f, "camera.facing", "score", score);
    if (score == "margin") {
      o.facing.score = FacingScore::kMargin;
    } else if (score == "ratio") {
      o.facing.score = FacingScore::kRatio;
    } else {
      fail(r.source(), "camera.facing.score", "expected margin or ratio, got '" + score + "'");
    }
    r.get(f, "camera.facing", "tie_epsilon", o.facing.tie_epsilon);
    r.get(f, "camera.facing", "tie_order", o.facing.tie_order);
  }
  if (const YAML::Node sc = r.map(cam, "camera", "side_camera", {"front_min_yaw", "rear_max_yaw"})) {
    r.get(sc, "camera.side_camera", "front_min_yaw", o.side_camera.front_min_yaw);
    r.get(sc, "camera.side_camera", "rear_max_yaw", o.side_camera.rear_max_yaw);
  }
  if (const YAML::Node l =
          r.map(cam, "camera", "lane",
                {"lane_width", "max_distance", "search_radius", "heading_tolerance", "opposite_angle",
                 "neighbour_min_offset", "neighbour_max_offset", "neighbour_max_along", "projection_slack",
                 "projection_max_distance", "projection_max_overshoot"})) {
    const std::string p = "camera.lane";
    r.get(l, p, "lane_width", o.lane.lane_width);
    r.get(l, p, "max_distance", o.lane.max_distance);
    r.get(l, p, "search_radius", o.lane.search_radius);
    r.get(l, p, "heading_tolerance", o.lane.heading_tolerance);
    r.get(l, p, "opposite_angle", o.lane.opposite_angle);
    r.get(l, p, "neighbour_min_offset", o.lane.neighbour_min_offset);
    r.get(l, p, "neighbour_max_offset", o.lane.neighbour_max_offset);
    r.get(l, p, "neighbour_max_along", o.lane.neighbour_max_along);
    r.get(l, p, "projection_slack", o.lane.projection_slack);
    r.get(l, p, "projection_max_distance", o.lane.projection_max_distance);
    r.get(l, p, "projection_max_overshoot", o.lane.projection_max_overshoot);
  }
  if (const YAML::Node j =
          r.map(cam, "camera", "junction_turn",
                {"extend_distance", "latch_in_junction", "use_command_far", "fire_without_map"})) {
    const std::string p = "camera.junction_turn";
    r.get(j, p, "extend_distance", o.junction_turn.extend_distance);
    r.get(j, p, "latch_in_junction", o.junction_turn.latch_in_junction);
    r.get(j, p, "use_command_far", o.junction_turn.use_command_far);
    r.get(j, p, "fire_without_map", o.junction_turn.fire_without_map);
  }
  if (const YAML::Node l = r.map(
          cam, "camera", "lane_change",
          {"use_command",         "command_min_heading",   "obstacle_distance",       "corridor_half_width",
           "prefilter_slack",     "prefilter_curve_slack", "obstacle_max_speed",      "slow_base_types",
           "slow_speed",          "prop_prefixes",         "queue_junction_distance", "queue_light_not_green",
           "target_lane_margin",  "node_max_behind",       "return_clear_behind",     "return_clear_ahead",
           "return_min_heading",  "return_min_rate",       "occupy_opposing",         "continue_while_moving",
           "continue_min_heading"})) {
    const std::string p = "camera.lane_change";
    LaneChangeOptions& x = o.lane_change;
    r.get(l, p, "use_command", x.use_command);
    r.get(l, p, "command_min_heading", x.command_min_heading);
    r.get(l, p, "obstacle_distance", x.obstacle_distance);
    r.get(l, p, "corridor_half_width", x.corridor_half_width);
    r.get(l, p, "prefilter_slack", x.prefilter_slack);
    r.get(l, p, "prefilter_curve_slack", x.prefilter_curve_slack);
    r.get(l, p, "obstacle_max_speed", x.obstacle_max_speed);
    r.get(l, p, "slow_base_types", x.slow_base_types);
    r.get(l, p, "slow_speed", x.slow_speed);
    r.get(l, p, "prop_prefixes", x.prop_prefixes);
    r.get(l, p, "queue_junction_distance", x.queue_junction_distance);
    r.get(l, p, "queue_light_not_green", x.queue_light_not_green);
    r.get(l, p, "target_lane_margin", x.target_lane_margin);
    r.get(l, p, "node_max_behind", x.node_max_behind);
    r.get(l, p, "return_clear_behind", x.return_clear_behind);
    r.get(l, p, "return_clear_ahead", x.return_clear_ahead);
    r.get(l, p, "return_min_heading", x.return_min_heading);
    r.get(l, p, "return_min_rate", x.return_min_rate);
    r.get(l, p, "occupy_opposing", x.occupy_opposing);
    r.get(l, p, "continue_while_moving", x.continue_while_moving);
    r.get(l, p, "continue_min_heading", x.continue_min_heading);
  }
  if (const YAML::Node m =
          r.map(cam, "camera", "merge_cut_in",
                {"scenarios", "junction_ahead", "junction_behind", "location_ahead", "search_radius",
                 "same_heading_tolerance", "max_lateral", "max_distance", "min_actor_speed",
                 "min_converge_angle", "max_converge_angle", "side_sample_distance"})) {
    const std::string p = "camera.merge_cut_in";
    MergeCutInOptions& x = o.merge_cut_in;
    r.get(m, p, "scenarios", x.scenarios);
    r.get(m, p, "junction_ahead", x.junction_ahead);
    r.get(m, p, "junction_behind", x.junction_behind);
    r.get(m, p, "location_ahead", x.location_ahead);
    r.get(m, p, "search_radius", x.search_radius);
    r.get(m, p, "same_heading_tolerance", x.same_heading_tolerance);
    r.get(m, p, "max_lateral", x.max_lateral);
    r.get(m, p, "max_distance", x.max_distance);
    r.get(m, p, "min_actor_speed", x.min_actor_speed);
    r.get(m, p, "min_converge_angle", x.min_converge_angle);
    r.get(m, p, "max_converge_angle", x.max_converge_angle);
    r.get(m, p, "side_sample_distance", x.side_sample_distance);
  }
  if (const YAML::Node e = r.map(
          cam, "camera", "emergency_vehicle",
          {"max_distance", "min_speed", "require_approaching", "min_closing_speed", "keep_while_beside"})) {
    const std::string p = "camera.emergency_vehicle";
    r.get(e, p, "max_distance", o.emergency_vehicle.max_distance);
    r.get(e, p, "min_speed", o.emergency_vehicle.min_speed);
    r.get(e, p, "require_approaching", o.emergency_vehicle.require_approaching);
    r.get(e, p, "min_closing_speed", o.emergency_vehicle.min_closing_speed);
    r.get(e, p, "keep_while_beside", o.emergency_vehicle.keep_while_beside);
  }
  if (const YAML::Node s =
          r.map(cam, "camera", "smoothing", {"hold_frames", "fill_gap_frames", "min_run_frames"})) {
    r.get(s, "camera.smoothing", "hold_frames", o.smoothing.hold_frames);
    r.get(s, "camera.smoothing", "fill_gap_frames", o.smoothing.fill_gap_frames);
    r.get(s, "camera.smoothing", "min_run_frames", o.smoothing.min_run_frames);
  }
}

void parse_skills(Reader& r, const YAML::Node& root, RulesConfig& c) {
  const YAML::Node sk = r.map(root, "", "skills", {"active_part", "fallback"});
  if (!sk) return;
  if (const YAML::Node a =
          r.map(sk, "skills", "active_part",
                {"pre_frames", "post_frames", "no_trigger", "hazard_distance", "hazard_corridor_half_width",
                 "hazard_crossing_angle", "traffic_control_distance", "triggers"})) {
    const std::string p = "skills.active_part";
    ActivePartOptions& x = c.skills.active_part;
    r.get(a, p, "pre_frames", x.pre_frames);
    r.get(a, p, "post_frames", x.post_frames);
    std::string nt = x.no_trigger_whole_clip ? "whole_clip" : "none";
    r.get(a, p, "no_trigger", nt);
    if (nt == "whole_clip") {
      x.no_trigger_whole_clip = true;
    } else if (nt == "none") {
      x.no_trigger_whole_clip = false;
    } else {
      fail(r.source(), p + ".no_trigger", "expected whole_clip or none, got '" + nt + "'");
    }
    r.get(a, p, "hazard_distance", x.hazard_distance);
    r.get(a, p, "hazard_corridor_half_width", x.hazard_corridor_half_width);
    r.get(a, p, "hazard_crossing_angle", x.hazard_crossing_angle);
    r.get(a, p, "traffic_control_distance", x.traffic_control_distance);
    if (const YAML::Node t = r.map(a, p, "triggers",
                                   {"MERGING", "PARKING_EXIT", "OVERTAKING", "EMERGENCY_BRAKE", "GIVEWAY",
                                    "TRAFFIC_SIGN", "NORMAL"})) {
      for (Skill s : kAllSkills) {
        const std::string key = p + ".triggers." + skill_name(s);
        const YAML::Node n = r.child(t, p + ".triggers", skill_name(s));
        if (!n) continue;
        auto& dst = x.triggers[static_cast<std::size_t>(s)];
        dst.clear();
        const auto names = r.list(n, key);
        for (std::size_t i = 0; i < names.size(); ++i) {
          const auto tr = trigger_from_name(names[i]);
          if (!tr)
            fail(r.source(), key + "[" + std::to_string(i) + "]",
                 "unknown trigger '" + names[i] +
                     "'; expected junction_turn, merge_cut_in, lane_change, emergency_vehicle, hazard_ahead, "
                     "traffic_control, junction, clip_start");
          dst.push_back(*tr);
        }
      }
    }
  }
  if (const YAML::Node f =
          r.map(sk, "skills", "fallback", {"b2d5", "drivemoe6", "drivemoe7", "scenario13", "scenario44"})) {
    const std::string p = "skills.fallback";
    r.get(f, p, "b2d5", c.skills.fallback.b2d5);
    r.get(f, p, "drivemoe6", c.skills.fallback.drivemoe6);
    r.get(f, p, "drivemoe7", c.skills.fallback.drivemoe7);
    r.get(f, p, "scenario13", c.skills.fallback.scenario13);
    r.get(f, p, "scenario44", c.skills.fallback.scenario44);
  }
}

// --- validation helpers ---
struct Check {
  const std::string& source;
  void positive(const std::string& key, double v) const {
    if (!(v > 0)) fail(source, key, "must be > 0, got " + fmt(v));
    finite(key, v);
  }
  void non_negative(const std::string& key, double v) const {
    if (!(v >= 0)) fail(source, key, "must be >= 0, got " + fmt(v));
    finite(key, v);
  }
  void finite(const std::string& key, double v) const {
    if (!std::isfinite(v)) fail(source, key, "must be finite, got " + fmt(v));
  }
  void range(const std::string& key, double v, double lo, double hi) const {
    if (!(v >= lo && v <= hi))
      fail(source, key, "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
  }
  void int_range(const std::string& key, int v, int lo, int hi) const {
    if (v < lo || v > hi)
      fail(source, key,
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
  static std::string fmt(double v) {
    char buf[32];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc() ? std::string(buf, p) : std::string("?");
  }
};

Json strings(const std::vector<std::string>& v) {
  Json a = Json::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}

}  // namespace

RulesConfig RulesConfig::defaults() {
  RulesConfig c;
  validate(c);
  return c;
}

bool RulesConfig::rule_enabled(RuleId r) const { return rule_rank(r) >= 0; }

int RulesConfig::rule_rank(RuleId r) const {
  for (std::size_t i = 0; i < camera.priority.size(); ++i)
    if (camera.priority[i] == r) return static_cast<int>(i);
  return -1;
}

RulesConfig parse_rules_config(std::string_view yaml_text, const std::string& source) {
  const YAML::Node root = yaml::load(yaml_text, source);
  Reader r(source);
  if (!root || root.IsNull())
    fail(source, "schema_version", "the config is empty; schema_version is required");
  r.expect_map(root, "", {"schema_version", "name", "camera", "skills"});
  RulesConfig c;
  c.source = source;
  if (!r.child(root, "", "schema_version")) fail(source, "schema_version", "is required");
  r.get(root, "", "schema_version", c.schema_version);
  if (c.schema_version != kRulesSchemaVersion)
    fail(source, "schema_version",
         "unsupported schema version " + std::to_string(c.schema_version) + "; this build reads version " +
             std::to_string(kRulesSchemaVersion));
  r.get(root, "", "name", c.name);
  parse_camera(r, root, c);
  parse_skills(r, root, c);
  validate(c);
  return c;
}

RulesConfig load_rules_config(const std::filesystem::path& path) {
  const std::string text = read_file(path, std::uint64_t{1} << 20);
  return parse_rules_config(text, path.string());
}

void validate(RulesConfig& c) {
  const std::string& src = c.source;
  const Check k{src};
  if (c.schema_version != kRulesSchemaVersion)
    fail(src, "schema_version", "must be " + std::to_string(kRulesSchemaVersion));
  if (c.name.empty()) fail(src, "name", "must not be empty");

  CameraRulesOptions& o = c.camera;
  {
    std::set<RuleId> seen;
    for (std::size_t i = 0; i < o.priority.size(); ++i)
      if (!seen.insert(o.priority[i]).second)
        fail(src, "camera.priority[" + std::to_string(i) + "]",
             std::string("rule '") + rule_name(o.priority[i]) + "' is listed twice");
    for (RuleId r : o.priority)
      if (r == RuleId::kNone) fail(src, "camera.priority", "'none' is not a rule");
  }
  k.non_negative("camera.facing.tie_epsilon", o.facing.tie_epsilon);
  {
    std::set<std::string> seen;
    for (std::size_t i = 0; i < o.facing.tie_order.size(); ++i) {
      const std::string& n = o.facing.tie_order[i];
      const std::string key = "camera.facing.tie_order[" + std::to_string(i) + "]";
      if (!dataset::camera_from_sensor(n)) fail(src, key, "not one of the six cameras: '" + n + "'");
      if (!seen.insert(n).second) fail(src, key, "'" + n + "' is listed twice");
    }
    if (seen.size() != dataset::kCameraCount)
      fail(src, "camera.facing.tie_order", "must list all six cameras");
  }
  k.range("camera.side_camera.front_min_yaw", o.side_camera.front_min_yaw, 0.0, 90.0);
  k.range("camera.side_camera.rear_max_yaw", o.side_camera.rear_max_yaw, 90.0, 180.0);
  k.positive("camera.lane.lane_width", o.lane.lane_width);
  k.positive("camera.lane.max_distance", o.lane.max_distance);
  k.positive("camera.lane.search_radius", o.lane.search_radius);
  k.range("camera.lane.heading_tolerance", o.lane.heading_tolerance, 0.0, 90.0);
  k.range("camera.lane.opposite_angle", o.lane.opposite_angle, 90.0, 180.0);
  if (o.lane.search_radius < o.lane.max_distance)
    fail(src, "camera.lane.search_radius", "must be >= camera.lane.max_distance");
  // In lane widths: a neighbour centre line lies about one lane width beside the ego.
  k.range("camera.lane.neighbour_min_offset", o.lane.neighbour_min_offset, 0.0, 1.0);
  k.range("camera.lane.neighbour_max_offset", o.lane.neighbour_max_offset, 1.0, 10.0);
  k.range("camera.lane.neighbour_max_along", o.lane.neighbour_max_along, 0.0, 10.0);
  k.range("camera.lane.projection_slack", o.lane.projection_slack, 0.0, 10.0);
  k.range("camera.lane.projection_max_distance", o.lane.projection_max_distance, 0.0, 10.0);
  k.range("camera.lane.projection_max_overshoot", o.lane.projection_max_overshoot, 0.0, 100.0);
  k.non_negative("camera.junction_turn.extend_distance", o.junction_turn.extend_distance);

  const LaneChangeOptions& l = o.lane_change;
  k.range("camera.lane_change.command_min_heading", l.command_min_heading, 0.0, 90.0);
  k.positive("camera.lane_change.obstacle_distance", l.obstacle_distance);
  k.positive("camera.lane_change.corridor_half_width", l.corridor_half_width);
  k.range("camera.lane_change.prefilter_slack", l.prefilter_slack, 0.0, 10.0);
  k.range("camera.lane_change.prefilter_curve_slack", l.prefilter_curve_slack, 0.0, 1.0);
  k.non_negative("camera.lane_change.obstacle_max_speed", l.obstacle_max_speed);
  k.non_negative("camera.lane_change.slow_speed", l.slow_speed);
  k.non_negative("camera.lane_change.queue_junction_distance", l.queue_junction_distance);
  k.non_negative("camera.lane_change.target_lane_margin", l.target_lane_margin);
  k.range("camera.lane_change.node_max_behind", l.node_max_behind, 0.0, 100.0);
  k.non_negative("camera.lane_change.return_clear_behind", l.return_clear_behind);
  k.non_negative("camera.lane_change.return_clear_ahead", l.return_clear_ahead);
  k.range("camera.lane_change.return_min_heading", l.return_min_heading, 0.0, 90.0);
  k.non_negative("camera.lane_change.return_min_rate", l.return_min_rate);
  k.range("camera.lane_change.continue_min_heading", l.continue_min_heading, 0.0, 90.0);
  for (std::size_t i = 0; i < l.prop_prefixes.size(); ++i)
    if (l.prop_prefixes[i].empty())
      fail(src, "camera.lane_change.prop_prefixes[" + std::to_string(i) + "]", "must not be empty");

  MergeCutInOptions& m = o.merge_cut_in;
  for (std::size_t i = 0; i < m.scenarios.size(); ++i) {
    const auto canon = dataset::canonical_scenario_type(m.scenarios[i]);
    if (!canon || *canon == dataset::kNoScenario)
      fail(src, "camera.merge_cut_in.scenarios[" + std::to_string(i) + "]",
           "unknown scenario type '" + m.scenarios[i] + "'");
    m.scenarios[i] = std::string(*canon);
  }
  std::sort(m.scenarios.begin(), m.scenarios.end());
  m.scenarios.erase(std::unique(m.scenarios.begin(), m.scenarios.end()), m.scenarios.end());
  k.non_negative("camera.merge_cut_in.junction_ahead", m.junction_ahead);
  k.non_negative("camera.merge_cut_in.junction_behind", m.junction_behind);
  k.positive("camera.merge_cut_in.location_ahead", m.location_ahead);
  k.positive("camera.merge_cut_in.search_radius", m.search_radius);
  k.range("camera.merge_cut_in.same_heading_tolerance", m.same_heading_tolerance, 0.0, 90.0);
  k.positive("camera.merge_cut_in.max_lateral", m.max_lateral);
  k.positive("camera.merge_cut_in.max_distance", m.max_distance);
  k.non_negative("camera.merge_cut_in.min_actor_speed", m.min_actor_speed);
  k.range("camera.merge_cut_in.min_converge_angle", m.min_converge_angle, 0.0, 90.0);
  k.range("camera.merge_cut_in.max_converge_angle", m.max_converge_angle, 0.0, 180.0);
  if (m.max_converge_angle < m.min_converge_angle)
    fail(src, "camera.merge_cut_in.max_converge_angle", "must be >= camera.merge_cut_in.min_converge_angle");
  k.range("camera.merge_cut_in.side_sample_distance", m.side_sample_distance, 0.0, 1000.0);
  if (m.max_lateral <= o.lane.lane_width / 2)
    fail(src, "camera.merge_cut_in.max_lateral", "must exceed half of camera.lane.lane_width");

  k.positive("camera.emergency_vehicle.max_distance", o.emergency_vehicle.max_distance);
  k.non_negative("camera.emergency_vehicle.min_speed", o.emergency_vehicle.min_speed);
  k.non_negative("camera.emergency_vehicle.min_closing_speed", o.emergency_vehicle.min_closing_speed);
  k.non_negative("camera.emergency_vehicle.keep_while_beside", o.emergency_vehicle.keep_while_beside);

  k.int_range("camera.smoothing.hold_frames", o.smoothing.hold_frames, 0, 1000);
  k.int_range("camera.smoothing.fill_gap_frames", o.smoothing.fill_gap_frames, 0, 1000);
  k.int_range("camera.smoothing.min_run_frames", o.smoothing.min_run_frames, 1, 1000);

  ActivePartOptions& a = c.skills.active_part;
  k.int_range("skills.active_part.pre_frames", a.pre_frames, 0, 100000);
  k.int_range("skills.active_part.post_frames", a.post_frames, 0, 100000);
  k.positive("skills.active_part.hazard_distance", a.hazard_distance);
  k.positive("skills.active_part.hazard_corridor_half_width", a.hazard_corridor_half_width);
  k.range("skills.active_part.hazard_crossing_angle", a.hazard_crossing_angle, 0.0, 180.0);
  k.positive("skills.active_part.traffic_control_distance", a.traffic_control_distance);
  for (Skill s : kAllSkills) {
    auto& t = a.triggers[static_cast<std::size_t>(s)];
    const std::string key = std::string("skills.active_part.triggers.") + skill_name(s);
    if (s == Skill::kNormal && !t.empty()) fail(src, key, "NORMAL has no active part; leave it out");
    std::set<Trigger> seen;
    for (Trigger x : t)
      if (!seen.insert(x).second)
        fail(src, key, std::string("trigger '") + trigger_name(x) + "' is listed twice");
  }

  SkillFallback& f = c.skills.fallback;
  for (std::size_t i = 0; i < f.b2d5.size(); ++i)
    if (!dataset::ability_from_name(f.b2d5[i]))
      fail(src, "skills.fallback.b2d5[" + std::to_string(i) + "]",
           "not an ability: '" + f.b2d5[i] +
               "' (Overtaking, Merging, Emergency_Brake, Give_Way, Traffic_Signs)");
  if (!scheme_class_id(SkillScheme::kDriveMoE6, f.drivemoe6))
    fail(src, "skills.fallback.drivemoe6", "not a drivemoe6 class: '" + f.drivemoe6 + "'");
  if (!scheme_class_id(SkillScheme::kDriveMoE7, f.drivemoe7))
    fail(src, "skills.fallback.drivemoe7", "not a drivemoe7 class: '" + f.drivemoe7 + "'");
  if (!scheme_class_id(SkillScheme::kScenario13, f.scenario13))
    fail(src, "skills.fallback.scenario13", "not a scenario13 class: '" + f.scenario13 + "'");
  if (f.scenario44.empty()) fail(src, "skills.fallback.scenario44", "must not be empty");
}

Json to_json(const RulesConfig& c) {
  const CameraRulesOptions& o = c.camera;
  Json j = Json::object();
  j["schema_version"] = c.schema_version;
  j["name"] = c.name;
  Json cam = Json::object();
  Json pr = Json::array();
  for (RuleId r : o.priority) pr.push_back(rule_name(r));
  cam["priority"] = pr;
  cam["facing"] = {{"score", facing_score_name(o.facing.score)},
                   {"tie_epsilon", o.facing.tie_epsilon},
                   {"tie_order", strings(o.facing.tie_order)}};
  cam["side_camera"] = {{"front_min_yaw", o.side_camera.front_min_yaw},
                        {"rear_max_yaw", o.side_camera.rear_max_yaw}};
  cam["lane"] = {{"lane_width", o.lane.lane_width},
                 {"max_distance", o.lane.max_distance},
                 {"search_radius", o.lane.search_radius},
                 {"heading_tolerance", o.lane.heading_tolerance},
                 {"opposite_angle", o.lane.opposite_angle},
                 {"neighbour_min_offset", o.lane.neighbour_min_offset},
                 {"neighbour_max_offset", o.lane.neighbour_max_offset},
                 {"neighbour_max_along", o.lane.neighbour_max_along},
                 {"projection_slack", o.lane.projection_slack},
                 {"projection_max_distance", o.lane.projection_max_distance},
                 {"projection_max_overshoot", o.lane.projection_max_overshoot}};
  cam["junction_turn"] = {{"extend_distance", o.junction_turn.extend_distance},
                          {"latch_in_junction", o.junction_turn.latch_in_junction},
                          {"use_command_far", o.junction_turn.use_command_far},
                          {"fire_without_map", o.junction_turn.fire_without_map}};
  const LaneChangeOptions& l = o.lane_change;
  cam["lane_change"] = {{"use_command", l.use_command},
                        {"command_min_heading", l.command_min_heading},
                        {"obstacle_distance", l.obstacle_distance},
                        {"corridor_half_width", l.corridor_half_width},
                        {"prefilter_slack", l.prefilter_slack},
                        {"prefilter_curve_slack", l.prefilter_curve_slack},
                        {"obstacle_max_speed", l.obstacle_max_speed},
                        {"slow_base_types", strings(l.slow_base_types)},
                        {"slow_speed", l.slow_speed},
                        {"prop_prefixes", strings(l.prop_prefixes)},
                        {"queue_junction_distance", l.queue_junction_distance},
                        {"queue_light_not_green", l.queue_light_not_green},
                        {"target_lane_margin", l.target_lane_margin},
                        {"node_max_behind", l.node_max_behind},
                        {"return_clear_behind", l.return_clear_behind},
                        {"return_clear_ahead", l.return_clear_ahead},
                        {"return_min_heading", l.return_min_heading},
                        {"return_min_rate", l.return_min_rate},
                        {"occupy_opposing", l.occupy_opposing},
                        {"continue_while_moving", l.continue_while_moving},
                        {"continue_min_heading", l.continue_min_heading}};
  const MergeCutInOptions& m = o.merge_cut_in;
  cam["merge_cut_in"] = {{"scenarios", strings(m.scenarios)},
                         {"junction_ahead", m.junction_ahead},
                         {"junction_behind", m.junction_behind},
                         {"location_ahead", m.location_ahead},
                         {"search_radius", m.search_radius},
                         {"same_heading_tolerance", m.same_heading_tolerance},
                         {"max_lateral", m.max_lateral},
                         {"max_distance", m.max_distance},
                         {"min_actor_speed", m.min_actor_speed},
                         {"min_converge_angle", m.min_converge_angle},
                         {"max_converge_angle", m.max_converge_angle},
                         {"side_sample_distance", m.side_sample_distance}};
  cam["emergency_vehicle"] = {{"max_distance", o.emergency_vehicle.max_distance},
                              {"min_speed", o.emergency_vehicle.min_speed},
                              {"require_approaching", o.emergency_vehicle.require_approaching},
                              {"min_closing_speed", o.emergency_vehicle.min_closing_speed},
                              {"keep_while_beside", o.emergency_vehicle.keep_while_beside}};
  cam["smoothing"] = {{"hold_frames", o.smoothing.hold_frames},
                      {"fill_gap_frames", o.smoothing.fill_gap_frames},
                      {"min_run_frames", o.smoothing.min_run_frames}};
  j["camera"] = cam;

  const ActivePartOptions& a = c.skills.active_part;
  Json trig = Json::object();
  for (Skill s : kAllSkills) {
    if (s == Skill::kNormal) continue;
    Json t = Json::array();
    for (Trigger x : a.triggers[static_cast<std::size_t>(s)]) t.push_back(trigger_name(x));
    trig[skill_name(s)] = t;
  }
  Json ap = {{"pre_frames", a.pre_frames},
             {"post_frames", a.post_frames},
             {"no_trigger", a.no_trigger_whole_clip ? "whole_clip" : "none"},
             {"hazard_distance", a.hazard_distance},
             {"hazard_corridor_half_width", a.hazard_corridor_half_width},
             {"hazard_crossing_angle", a.hazard_crossing_angle},
             {"traffic_control_distance", a.traffic_control_distance},
             {"triggers", trig}};
  const SkillFallback& f = c.skills.fallback;
  Json fb = {{"b2d5", strings(f.b2d5)},
             {"drivemoe6", f.drivemoe6},
             {"drivemoe7", f.drivemoe7},
             {"scenario13", f.scenario13},
             {"scenario44", f.scenario44}};
  j["skills"] = {{"active_part", ap}, {"fallback", fb}};
  return j;
}

std::string canonical_text(const RulesConfig& c) { return to_json(c).dump(); }

std::string config_hash(const RulesConfig& c) { return sha256_hex(canonical_text(c)); }

}  // namespace dmoe::rules
