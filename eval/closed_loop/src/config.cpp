#include "dmoe/closed_loop/config.h"

#include <functional>
#include <variant>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/yaml_reader.h"

namespace dmoe::closed_loop {
namespace {

// One setting of a section: its key and where it lives. The same table reads
// the YAML, dumps the JSON and lists the allowed keys.
using Slot = std::variant<double*, int*, std::optional<double>*, std::vector<int>*, PidGains*>;
struct Field {
  const char* key;
  Slot slot;
};

std::vector<Field> drivemoe_fields(DriveMoeControllerConfig& c) {
  return {{"turn", &c.turn},
          {"speed", &c.speed},
          {"speed_wp_from", &c.speed_wp_from},
          {"speed_wp_to", &c.speed_wp_to},
          {"speed_factor", &c.speed_factor},
          {"brake_speed", &c.brake_speed},
          {"brake_ratio", &c.brake_ratio},
          {"clip_delta", &c.clip_delta},
          {"max_throttle", &c.max_throttle},
          {"aim_speed", &c.aim_speed},
          {"aim_slow", &c.aim_slow},
          {"aim_fast", &c.aim_fast},
          {"min_speed_steer", &c.min_speed_steer},
          {"turn_steer", &c.turn_steer},
          {"turn_speed", &c.turn_speed},
          {"straight_speed", &c.straight_speed},
          {"capped_throttle", &c.capped_throttle}};
}

std::vector<Field> tcp_fields(TcpControllerConfig& c) {
  return {{"turn", &c.turn},
          {"speed", &c.speed},
          {"brake_speed", &c.brake_speed},
          {"brake_ratio", &c.brake_ratio},
          {"clip_delta", &c.clip_delta},
          {"max_throttle", &c.max_throttle},
          {"speed_factor", &c.speed_factor},
          {"aim_dist", &c.aim_dist},
          {"angle_thresh", &c.angle_thresh},
          {"dist_thresh", &c.dist_thresh},
          {"min_brake", &c.min_brake},
          {"throttle_off_speed", &c.throttle_off_speed}};
}

std::vector<Field> timing_fields(TimingConfig& c) {
  return {{"world_hz", &c.world_hz},
          {"queue_length", &c.queue_length},
          {"warmup_ticks", &c.warmup_ticks},
          {"inference_every", &c.inference_every},
          {"proprio_indices", &c.proprio_indices},
          {"history_index", &c.history_index},
          {"jpeg_quality", &c.jpeg_quality}};
}

std::vector<Field> vehicle_fields(VehicleConfig& c) {
  return {{"wheelbase", &c.wheelbase},     {"max_wheel_angle_deg", &c.max_wheel_angle_deg},
          {"steer_rate", &c.steer_rate},   {"throttle_accel", &c.throttle_accel},
          {"brake_decel", &c.brake_decel}, {"drag", &c.drag},
          {"rolling", &c.rolling},         {"max_speed", &c.max_speed}};
}

std::vector<Field> criteria_fields(CriteriaConfig& c) {
  return {{"penalty_pedestrian", &c.penalty_pedestrian},
          {"penalty_vehicle", &c.penalty_vehicle},
          {"penalty_layout", &c.penalty_layout},
          {"penalty_red_light", &c.penalty_red_light},
          {"penalty_stop", &c.penalty_stop},
          {"collision_repeat_s", &c.collision_repeat_s},
          {"offroad_max", &c.offroad_max},
          {"blocked_speed", &c.blocked_speed},
          {"blocked_time", &c.blocked_time},
          {"min_timeout", &c.min_timeout},
          {"timeout_speed", &c.timeout_speed},
          {"max_ticks", &c.max_ticks},
          {"min_speed_checkpoints", &c.min_speed_checkpoints},
          {"traffic_radius", &c.traffic_radius},
          {"stop_speed", &c.stop_speed},
          {"stop_zone", &c.stop_zone},
          {"lane_margin", &c.lane_margin},
          {"completion_ratio", &c.completion_ratio},
          {"completion_distance", &c.completion_distance},
          {"route_max_length", &c.route_max_length},
          {"route_end_margin", &c.route_end_margin}};
}

std::vector<Field> render_fields(RenderConfig& c) {
  return {{"width", &c.width},
          {"height", &c.height},
          {"sheet_columns", &c.sheet_columns},
          {"sheet_max_frames", &c.sheet_max_frames},
          {"sheet_scale", &c.sheet_scale}};
}

struct Section {
  const char* name;
  std::vector<Field> fields;
};

std::vector<Section> sections(ClosedLoopConfig& c) {
  return {{"drivemoe_controller", drivemoe_fields(c.drivemoe)},
          {"tcp_controller", tcp_fields(c.tcp)},
          {"timing", timing_fields(c.timing)},
          {"vehicle", vehicle_fields(c.vehicle)},
          {"criteria", criteria_fields(c.criteria)},
          {"render", render_fields(c.render)}};
}

void read_field(yaml::Reader& r, const YAML::Node& sec, const std::string& path, const Field& f) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, PidGains>) {
          if (const YAML::Node g = r.map(sec, path, f.key, {"kp", "ki", "kd", "n"})) {
            const std::string gp = yaml::join(path, f.key);
            r.get(g, gp, "kp", p->kp);
            r.get(g, gp, "ki", p->ki);
            r.get(g, gp, "kd", p->kd);
            r.get(g, gp, "n", p->n);
          }
        } else if constexpr (std::is_same_v<T, std::vector<int>>) {
          if (const YAML::Node n = r.child(sec, path, f.key)) {
            std::vector<std::string> items = r.list(n, yaml::join(path, f.key));
            p->clear();
            for (std::size_t i = 0; i < items.size(); ++i)
              p->push_back(r.integer(n[i], yaml::join(path, f.key) + "[" + std::to_string(i) + "]"));
          }
        } else {
          r.get(sec, path, f.key, *p);
        }
      },
      f.slot);
}

Json field_json(const Field& f) {
  return std::visit(
      [](auto* p) -> Json {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, PidGains>) {
          Json g = Json::object();
          g["kp"] = p->kp;
          g["ki"] = p->ki;
          g["kd"] = p->kd;
          g["n"] = p->n;
          return g;
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
          return *p ? Json(**p) : Json(nullptr);
        } else {
          return Json(*p);
        }
      },
      f.slot);
}

void require(bool ok, const std::string& source, const std::string& key, const std::string& what) {
  if (!ok) yaml::fail(source, key, what);
}

void check_gains(const PidGains& g, const std::string& source, const std::string& key) {
  require(g.kp >= 0 && g.ki >= 0 && g.kd >= 0, source, key, "gains must be >= 0");
  require(g.n >= 1 && g.n <= 10000, source, key + ".n", "window must be in [1, 10000]");
}

void positive(double v, const std::string& source, const std::string& key) {
  require(v > 0, source, key, "must be > 0");
}

}  // namespace

void DriveMoeControllerConfig::validate(const std::string& s) const {
  check_gains(turn, s, "drivemoe_controller.turn");
  check_gains(speed, s, "drivemoe_controller.speed");
  require(speed_wp_from >= 0 && speed_wp_to > speed_wp_from, s, "drivemoe_controller.speed_wp_to",
          "needs 0 <= speed_wp_from < speed_wp_to");
  for (auto [k, v] : {std::pair{"speed_factor", speed_factor},
                      {"brake_ratio", brake_ratio},
                      {"clip_delta", clip_delta},
                      {"max_throttle", max_throttle},
                      {"aim_slow", aim_slow},
                      {"aim_fast", aim_fast},
                      {"turn_speed", turn_speed},
                      {"straight_speed", straight_speed}})
    positive(v, s, std::string("drivemoe_controller.") + k);
  require(max_throttle <= 1 && capped_throttle >= 0 && capped_throttle <= 1, s,
          "drivemoe_controller.max_throttle", "throttles must be in [0, 1]");
}

void TcpControllerConfig::validate(const std::string& s) const {
  check_gains(turn, s, "tcp_controller.turn");
  check_gains(speed, s, "tcp_controller.speed");
  for (auto [k, v] : {std::pair{"speed_factor", speed_factor},
                      {"brake_ratio", brake_ratio},
                      {"clip_delta", clip_delta},
                      {"max_throttle", max_throttle},
                      {"aim_dist", aim_dist}})
    positive(v, s, std::string("tcp_controller.") + k);
  require(max_throttle <= 1, s, "tcp_controller.max_throttle", "must be <= 1");
}

void TimingConfig::validate(const std::string& s) const {
  require(world_hz >= 1, s, "timing.world_hz", "must be >= 1");
  require(queue_length >= 1 && queue_length <= 1000, s, "timing.queue_length", "must be in [1, 1000]");
  require(warmup_ticks >= 0, s, "timing.warmup_ticks", "must be >= 0");
  require(inference_every >= 1, s, "timing.inference_every", "must be >= 1");
  for (int i : proprio_indices)
    require(i >= 0 && i < queue_length, s, "timing.proprio_indices", "indices must lie in the queue");
  require(history_index < 0 && -history_index <= queue_length, s, "timing.history_index",
          "must be a negative index into the queue");
  require(jpeg_quality >= 1 && jpeg_quality <= 100, s, "timing.jpeg_quality", "must be in [1, 100]");
}

void VehicleConfig::validate(const std::string& s) const {
  for (auto [k, v] : {std::pair{"wheelbase", wheelbase},
                      {"max_wheel_angle_deg", max_wheel_angle_deg},
                      {"steer_rate", steer_rate},
                      {"throttle_accel", throttle_accel},
                      {"brake_decel", brake_decel},
                      {"max_speed", max_speed}})
    positive(v, s, std::string("vehicle.") + k);
  require(drag >= 0 && rolling >= 0, s, "vehicle.drag", "resistances must be >= 0");
}

void CriteriaConfig::validate(const std::string& s) const {
  for (auto [k, v] : {std::pair{"penalty_pedestrian", penalty_pedestrian},
                      {"penalty_vehicle", penalty_vehicle},
                      {"penalty_layout", penalty_layout},
                      {"penalty_red_light", penalty_red_light},
                      {"penalty_stop", penalty_stop},
                      {"completion_ratio", completion_ratio}})
    require(v >= 0 && v <= 1, s, std::string("criteria.") + k, "must be in [0, 1]");
  for (auto [k, v] : {std::pair{"offroad_max", offroad_max},
                      {"blocked_time", blocked_time},
                      {"min_timeout", min_timeout},
                      {"timeout_speed", timeout_speed},
                      {"traffic_radius", traffic_radius},
                      {"stop_zone", stop_zone},
                      {"completion_distance", completion_distance},
                      {"route_max_length", route_max_length}})
    positive(v, s, std::string("criteria.") + k);
  require(max_ticks >= 1, s, "criteria.max_ticks", "must be >= 1");
  require(min_speed_checkpoints >= 1, s, "criteria.min_speed_checkpoints", "must be >= 1");
  require(route_end_margin >= 0 && collision_repeat_s >= 0 && lane_margin >= 0, s,
          "criteria.route_end_margin", "margins must be >= 0");
}

void RenderConfig::validate(const std::string& s) const {
  require(width >= 16 && width <= 4096 && height >= 16 && height <= 4096, s, "render.width",
          "resolution must be 16..4096 each side");
  require(sheet_columns >= 1 && sheet_max_frames >= 1, s, "render.sheet_columns", "must be >= 1");
  require(sheet_scale > 0 && sheet_scale <= 1, s, "render.sheet_scale", "must be in (0, 1]");
}

void ClosedLoopConfig::validate() const {
  require(version == 1, source, "version", "only version 1 is known");
  drivemoe.validate(source);
  tcp.validate(source);
  timing.validate(source);
  vehicle.validate(source);
  criteria.validate(source);
  render.validate(source);
}

ClosedLoopConfig parse_closed_loop_config(const std::string& text, const std::string& source) {
  ClosedLoopConfig c;
  c.source = source;
  const YAML::Node root = yaml::load(text, source);
  if (root && !root.IsNull()) {
    yaml::Reader r(source);
    auto secs = sections(c);
    r.expect_map(
        root, "",
        {"version", "drivemoe_controller", "tcp_controller", "timing", "vehicle", "criteria", "render"});
    r.get(root, "", "version", c.version);
    for (const Section& s : secs) {
      std::vector<std::string> keys;
      for (const Field& f : s.fields) keys.emplace_back(f.key);
      const YAML::Node sec = r.child(root, "", s.name);
      if (!sec) continue;
      if (!sec.IsMap()) yaml::fail(source, s.name, "must be a mapping" + yaml::where(sec));
      for (const auto& kv : sec) {
        const std::string k = kv.first.as<std::string>();
        bool known = false;
        for (const auto& key : keys) known |= key == k;
        if (!known) {
          std::string all;
          for (const auto& key : keys) all += (all.empty() ? "" : ", ") + key;
          yaml::fail(source, yaml::join(s.name, k),
                     "unknown key" + yaml::where(kv.first) + "; expected one of: " + all);
        }
      }
      for (const Field& f : s.fields) read_field(r, sec, s.name, f);
    }
  }
  c.validate();
  return c;
}

ClosedLoopConfig load_closed_loop_config(const std::filesystem::path& path) {
  return parse_closed_loop_config(read_file(path), path.string());
}

Json config_json(const ClosedLoopConfig& c) {
  ClosedLoopConfig copy = c;
  Json j = Json::object();
  j["version"] = c.version;
  for (const Section& s : sections(copy)) {
    Json sec = Json::object();
    for (const Field& f : s.fields) sec[f.key] = field_json(f);
    j[s.name] = std::move(sec);
  }
  return j;
}

}  // namespace dmoe::closed_loop
