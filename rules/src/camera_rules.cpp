#include "dmoe/rules/camera_rules.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/dataset/lane_index.h"
#include "dmoe/dataset/scenario_types.h"

namespace dmoe::rules {
namespace {

using dataset::AnnoFrame;
using dataset::BoundingBox;
using dataset::BoxClass;
using dataset::Command;
using dataset::LaneHit;
using dataset::LaneIndex;
using dataset::Sensor;
using dataset::Vec2;
using dataset::Vec3;

constexpr double kRad = std::numbers::pi / 180.0;
// Obstacle prefilter: lateral room per metre ahead for a curving lane (tan 15 deg).
constexpr double kCurveSlack = 0.27;

double wrap_deg(double a) { return LaneIndex::wrap_deg(a); }
double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

// Numeric order of actor ids ("9" < "10"), then text: the tie-break among equidistant actors.
bool id_less(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return a.size() < b.size();
  return a < b;
}

// The six cameras in rig order (dmoe/dataset/camera.h).
std::string_view camera_name(std::size_t i) { return dataset::camera_sensor(dataset::kAllCameras[i]); }

// The six camera sensors of a frame, or the nominal rig when any is missing.
struct Cameras {
  std::array<const Sensor*, 6> s{};
  std::array<Sensor, 6> rig;  // filled on fallback
  bool fallback = false;

  explicit Cameras(const AnnoFrame& f) {
    for (std::size_t i = 0; i < 6; ++i) {
      const Sensor* p = f.find_sensor(camera_name(i));
      if (!p || p->kind != dataset::SensorKind::kCamera || !(p->fov > 0)) {
        fallback = true;
        break;
      }
      s[i] = p;
    }
    if (fallback) {
      const dataset::Mat4 ego_to_world =
          f.boxes.empty() ? dataset::Mat4::Identity()
                          : dataset::carla_transform(f.boxes.front().location, f.boxes.front().rotation);
      const auto& mounts = dataset::bench2drive_cameras();
      for (std::size_t i = 0; i < 6; ++i) {
        rig[i] = dataset::make_camera_sensor(mounts[i], ego_to_world);
        s[i] = &rig[i];
      }
    }
  }
};

FacingResult facing_among(const Cameras& cams, const Vec3& p, const FacingOptions& o) {
  FacingResult best;
  int best_rank = 1 << 20;
  bool have = false;
  for (std::size_t i = 0; i < 6; ++i) {
    const Sensor& s = *cams.s[i];
    const double b = dataset::bearing_deg(s, p);
    const double half = s.fov / 2.0;
    const double score = o.score == FacingScore::kMargin ? std::fabs(b) - half : std::fabs(b) / half;
    const auto it = std::find(o.tie_order.begin(), o.tie_order.end(), s.name);
    const int rank = static_cast<int>(it - o.tie_order.begin());
    if (!have || score < best.score - o.tie_epsilon ||
        (std::fabs(score - best.score) <= o.tie_epsilon && rank < best_rank)) {
      have = true;
      best.camera = camera_name(i);
      best.bearing = b;
      best.score = score;
      best_rank = rank;
    }
  }
  if (const auto cam = dataset::camera_from_sensor(best.camera)) best.label = labels::camera_label_of(*cam);
  return best;
}

std::optional<CameraLabel> side_among(const Cameras& cams, double ego_yaw, int side, bool rear) {
  std::optional<CameraLabel> out;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < 6; ++i) {
    const auto label = labels::camera_label_of(dataset::kAllCameras[i]);
    if (!label) continue;
    const double rel = wrap_deg(cams.s[i]->rotation.z() - ego_yaw);
    const double a = std::fabs(rel);
    if ((rel < 0 ? -1 : 1) != side) continue;
    const bool ok = rear ? (a > 90.0 && a < 170.0) : (a > 10.0 && a < 90.0);
    if (ok && a < best) {
      best = a;
      out = label;
    }
  }
  return out;
}

class Stopwatch {
 public:
  Stopwatch(bool on, double& acc) : on_(on), acc_(acc) {
    if (on_) t0_ = std::chrono::steady_clock::now();
  }
  ~Stopwatch() {
    if (on_) acc_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  bool on_;
  double& acc_;
  std::chrono::steady_clock::time_point t0_;
};

struct Actor {
  const BoundingBox* box;
  double x, y, d;  // ego frame (centre), distance
  double rel_yaw;  // actor yaw - ego yaw, deg in (-180, 180]
  double half_w;   // lateral half-extent of the footprint in the ego frame
};

struct Neighbour {
  bool exists = false;
  bool opposing = false;
  bool known = false;  // direction known (map or lane-id rule)
  std::optional<dataset::LaneKey> key;
};

}  // namespace

// Everything computed for one frame.
struct CameraRuleEngine::State {
  const RulesConfig& cfg;
  const MapContext* map;
  const AnnoFrame& f;
  Cameras cams;
  EngineTiming& timing;
  bool measure;

  Vec2 ego_p{0, 0};
  double ego_z = 0, ego_yaw = 0, ego_speed = 0;
  Vec2 fwd{1, 0}, right{0, 1};
  std::vector<Actor> actors;

  // Lane context.
  bool have_lane = false;
  LaneHit ego_hit;
  std::vector<LaneHit> hits;
  bool opposing = false;
  double ego_lat = 0;  // ego offset right of its lane centre (ego heading convention)
  Neighbour left, right_n;
  std::optional<JunctionSearch> junction;
  double junction_ahead_limit = -1, junction_behind_limit = -1;
  dataset::LaneKey box_lane{};

  State(const RulesConfig& c, const MapContext* m, const AnnoFrame& frame, EngineTiming& t, bool meas)
      : cfg(c), map(m), f(frame), cams(frame), timing(t), measure(meas) {}

  Vec2 to_ego(double wx, double wy) const {
    const Vec2 d(wx - ego_p.x(), wy - ego_p.y());
    return {d.dot(fwd), d.dot(right)};
  }

  const JunctionSearch* junction_search(double ahead, double behind) {
    if (!have_lane || !map) return nullptr;
    if (!junction || ahead > junction_ahead_limit || behind > junction_behind_limit) {
      Stopwatch sw(measure, timing.map_s);
      const double a = std::max(ahead, junction_ahead_limit), b = std::max(behind, junction_behind_limit);
      junction = map->find_junction(ego_hit.segment_ptr, ego_hit.edge, ego_hit.t, a, b);
      junction_ahead_limit = a;
      junction_behind_limit = b;
    }
    return &*junction;
  }
  // Junction ahead / behind within the given limits.
  std::optional<double> junction_ahead(double limit) {
    const JunctionSearch* j = junction_search(limit, 0);
    if (!j || !j->ahead || *j->ahead > limit) return std::nullopt;
    return j->ahead;
  }
  std::optional<double> junction_behind(double limit) {
    const JunctionSearch* j = junction_search(0, limit);
    if (!j || !j->behind || *j->behind > limit) return std::nullopt;
    return j->behind;
  }

  // Lateral offset of a world point from the ego lane centre (+ right of the
  // ego heading), using the lane geometry near the point when the map has it.
  // Lateral offset of a world point from the ego lane centre (+ right of the
  // ego heading), using the lane geometry near the point when the map has it;
  // `lane_heading` gets the lane direction there (ego heading convention).
  double lane_lateral(double wx, double wy, double* lane_heading = nullptr, bool* on_lane = nullptr) const {
    const Vec2 e = to_ego(wx, wy);
    if (lane_heading) *lane_heading = ego_yaw;
    if (on_lane) *on_lane = false;
    if (have_lane && map) {
      const double slack = 2.0 * cfg.camera.lane.lane_width;
      const double ahead = std::max(0.0, opposing ? -e.x() : e.x()) + slack;
      const double behind = std::max(0.0, opposing ? e.x() : -e.x()) + slack;
      const auto pr = map->project_along(ego_hit.segment_ptr, ego_hit.edge, wx, wy, behind, ahead);
      if (pr && pr->overshoot < 1.0 && pr->distance <= 2.0 * cfg.camera.lane.lane_width) {
        if (lane_heading) *lane_heading = opposing ? wrap_deg(pr->heading_deg + 180.0) : pr->heading_deg;
        if (on_lane) *on_lane = true;
        return opposing ? -pr->lateral : pr->lateral;
      }
    }
    return e.y() + ego_lat;
  }

  // The ego heading relative to its lane's driving direction (ego heading
  // convention: + towards the right), deg; 0 without a lane.
  double heading_to_lane() const {
    if (!have_lane) return 0.0;
    const double lane_h = opposing ? wrap_deg(ego_hit.heading_deg + 180.0) : ego_hit.heading_deg;
    return wrap_deg(ego_yaw - lane_h);
  }

  // Engine state carried across frames.
  CameraRuleEngine::MergeCache* merge_cache = nullptr;     // merge lanes per junction path lane
  CameraRuleEngine::PlacementCache* placements = nullptr;  // static obstacles' lane offsets
  int* latched_turn = nullptr;                             // junction_turn latch
  std::optional<double> prev_target_off;                   // lane_change (c): previous frame's node offset
  const CameraRuleEngine::LaneChangeMemory* lane_change_prev = nullptr;  // last frame's lane change
  CameraRuleEngine::LaneChangeMemory lane_change_now;                    // this frame's (for the next)
  double dt = 0.1;                                                       // seconds since that frame (10 Hz)
  std::optional<double> target_off;                                      // this frame's (for the next)
};

namespace {

void compute_ego(CameraRuleEngine::State& s) {
  const BoundingBox& ego = s.f.ego();
  s.ego_p = Vec2(ego.location.x(), ego.location.y());
  s.ego_z = ego.location.z();
  s.ego_yaw = wrap_deg(finite_or(ego.rotation.z(), 0.0));
  s.ego_speed = finite_or(s.f.speed, finite_or(ego.speed, 0.0));
  s.fwd = Vec2(std::cos(s.ego_yaw * kRad), std::sin(s.ego_yaw * kRad));
  s.right = Vec2(-s.fwd.y(), s.fwd.x());
  s.box_lane = {static_cast<std::int32_t>(ego.road_id), static_cast<std::int32_t>(ego.lane_id)};
  s.actors.clear();
  s.actors.reserve(s.f.boxes.size());
  for (std::size_t i = 1; i < s.f.boxes.size(); ++i) {
    const BoundingBox& b = s.f.boxes[i];
    if (b.cls == BoxClass::kEgoVehicle) continue;
    const Vec3& c = b.center;
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) continue;
    const Vec2 e = s.to_ego(c.x(), c.y());
    Actor a;
    a.box = &b;
    a.x = e.x();
    a.y = e.y();
    a.d = e.norm();
    a.rel_yaw = wrap_deg(finite_or(b.rotation.z(), 0.0) - s.ego_yaw);
    const double ry = a.rel_yaw * kRad;
    a.half_w = std::fabs(b.extent.y() * std::cos(ry)) + std::fabs(b.extent.x() * std::sin(ry));
    s.actors.push_back(a);
  }
}

void compute_lane(CameraRuleEngine::State& s) {
  if (!s.map) return;
  const LaneOptions& o = s.cfg.camera.lane;
  {
    Stopwatch sw(s.measure, s.timing.map_s);
    s.hits = s.map->index().lanes_within(s.ego_p.x(), s.ego_p.y(), o.search_radius);
  }
  // Heading-compatible lanes within max_distance: the box's own lane first, else the nearest.
  const LaneHit* pick = nullptr;
  for (const LaneHit& h : s.hits) {
    if (h.distance > o.max_distance) break;  // sorted by distance
    if (LaneIndex::heading_difference_deg(h.heading_deg, s.ego_yaw) > o.heading_tolerance) continue;
    if (!pick) pick = &h;
    if (h.lane == s.box_lane) {
      pick = &h;
      break;
    }
  }
  if (!pick && !s.hits.empty() && s.hits.front().distance <= o.max_distance) pick = &s.hits.front();
  if (!pick) return;
  s.have_lane = true;
  s.ego_hit = *pick;
  s.opposing = LaneIndex::heading_difference_deg(pick->heading_deg, s.ego_yaw) > o.opposite_angle;
  s.ego_lat = s.opposing ? -pick->lateral_offset : pick->lateral_offset;
  // Neighbours: a lane centre beside the ego at about one lane width, on each side.
  for (int side : {-1, 1}) {
    Neighbour& n = side < 0 ? s.left : s.right_n;
    double best = std::numeric_limits<double>::infinity();
    for (const LaneHit& h : s.hits) {
      if (h.segment_ptr == pick->segment_ptr) continue;
      const Vec2 e = s.to_ego(h.x, h.y);
      const double lat = e.y() + s.ego_lat;
      if (std::fabs(e.x()) > o.lane_width) continue;
      if (side * lat < 0.5 * o.lane_width || side * lat > 1.5 * o.lane_width) continue;
      const double err = std::fabs(side * lat - o.lane_width);
      if (err < best) {
        best = err;
        n.exists = true;
        n.known = true;
        n.key = h.lane;
        n.opposing = LaneIndex::heading_difference_deg(h.heading_deg, s.ego_yaw) > o.opposite_angle;
      }
    }
  }
}

// No map: neighbours from the ego's OpenDRIVE lane id (the left neighbour of
// lane ±1 across the reference line is the opposing lane).
void lane_from_ids(CameraRuleEngine::State& s) {
  const std::int64_t id = s.f.ego().lane_id;
  s.left = Neighbour{};
  s.right_n = Neighbour{};
  if (id == 0) return;
  s.left.known = s.right_n.known = true;
  s.left.exists = s.right_n.exists = true;  // unknown: assume a lane exists
  s.left.opposing = (id == 1 || id == -1);
  s.right_n.opposing = false;
}

bool is_turn(Command c) { return c == Command::kLeft || c == Command::kRight; }

RuleOutcome not_fired(RuleId r, const char* why) { return {r, false, CameraLabel::kNull, why}; }

// --- rule: emergency vehicle ---
RuleOutcome rule_emergency(CameraRuleEngine::State& s, Evidence& ev) {
  const EmergencyVehicleOptions& o = s.cfg.camera.emergency_vehicle;
  const Actor* best = nullptr;
  const char* why = "no_emergency_vehicle";
  int stage = 0;  // furthest stage reached by any candidate, for the reason
  auto note = [&](int st, const char* w) {
    if (st > stage) stage = st, why = w;
  };
  for (const Actor& a : s.actors) {
    const BoundingBox& b = *a.box;
    if (b.cls != BoxClass::kVehicle || !dataset::is_emergency_vehicle(b.type_id)) continue;
    note(1, "too_far");
    if (a.d > o.max_distance) continue;
    note(2, "too_slow");
    const double v = finite_or(b.speed, 0.0);
    if (v < o.min_speed) continue;
    note(3, "not_approaching");
    if (o.require_approaching) {
      const double ay = finite_or(b.rotation.z(), 0.0) * kRad;
      const Vec2 va(v * std::cos(ay), v * std::sin(ay));
      const Vec2 ve = s.fwd * s.ego_speed;
      const Vec2 rel(b.center.x() - s.ego_p.x(), b.center.y() - s.ego_p.y());
      const double closing = a.d > 1e-6 ? -rel.dot(va - ve) / rel.norm() : 0.0;
      if (closing < o.min_closing_speed && std::fabs(a.x) > o.keep_while_beside) continue;
    }
    note(4, "in_front_view");
    if (!best || a.d < best->d || (a.d == best->d && id_less(b.id, best->box->id))) best = &a;
  }
  if (!best) return not_fired(RuleId::kEmergencyVehicle, why);
  const FacingResult fr = facing_among(s.cams, best->box->center, s.cfg.camera.facing);
  ev.actor_id = best->box->id;
  ev.distance = best->d;
  ev.x = best->x;
  ev.y = best->y;
  ev.bearing = fr.bearing;
  ev.camera = "facing";
  if (!fr.label) return not_fired(RuleId::kEmergencyVehicle, "in_front_view");
  return {RuleId::kEmergencyVehicle, true, *fr.label, "approaching_emergency_vehicle"};
}

// --- rule: turning in a junction ---
RuleOutcome rule_turn(CameraRuleEngine::State& s, Evidence& ev) {
  const JunctionTurnOptions& o = s.cfg.camera.junction_turn;
  Command cmd = s.f.command_near;
  if (!is_turn(cmd) && o.use_command_far) cmd = s.f.command_far;
  const bool in_j = s.have_lane && s.ego_hit.is_junction;
  int& latch = *s.latched_turn;
  if (!in_j) latch = 0;
  const char* reason = "turn_in_junction";
  if (!is_turn(cmd)) {
    // The near route node leaves the turn before the ego does: inside the junction, keep the last turn.
    if (!(o.latch_in_junction && in_j && latch != 0))
      return not_fired(RuleId::kJunctionTurn, "no_turn_command");
    cmd = latch < 0 ? Command::kLeft : Command::kRight;
    reason = "turn_in_junction_latched";
  }
  const int side = cmd == Command::kLeft ? -1 : 1;
  if (in_j) latch = side;
  if (s.have_lane) {
    std::optional<double> d;
    if (s.ego_hit.is_junction) d = 0.0;
    if (!d) d = s.junction_ahead(o.extend_distance);
    if (!d) d = s.junction_behind(o.extend_distance);
    if (!d) return not_fired(RuleId::kJunctionTurn, "not_in_junction");
    ev.distance = *d;
  } else {
    if (!o.fire_without_map) return not_fired(RuleId::kJunctionTurn, s.map ? "no_ego_lane" : "no_map");
    reason = s.map ? "turn_command_no_ego_lane" : "turn_command_no_map";
  }
  const auto label = side_among(s.cams, s.ego_yaw, side, false);
  if (!label) return not_fired(RuleId::kJunctionTurn, "no_side_camera");
  ev.side = side;
  ev.camera = "front_side";
  const Vec2 exit = s.to_ego(s.f.x_command_far, s.f.y_command_far);
  ev.x = exit.x();
  ev.y = exit.y();
  return {RuleId::kJunctionTurn, true, *label, reason};
}

// --- rule: highway merging and cut-in ---
RuleOutcome rule_merge(CameraRuleEngine::State& s, bool merge_scenario, Evidence& ev) {
  if (!merge_scenario) return not_fired(RuleId::kMergeCutIn, "scenario_not_listed");
  const MergeCutInOptions& o = s.cfg.camera.merge_cut_in;
  const double w = s.cfg.camera.lane.lane_width;
  const char* why = "no_merge_location";

  auto place = [&](double wx, double wy, const char* reason) -> RuleOutcome {
    const Vec2 e = s.to_ego(wx, wy);
    const int side = e.y() < 0 ? -1 : 1;
    const bool rear = e.x() < 0;
    const auto label = side_among(s.cams, s.ego_yaw, side, rear);
    ev.merge_x = wx;
    ev.merge_y = wy;
    ev.x = e.x();
    ev.y = e.y();
    ev.distance = e.norm();
    ev.side = side;
    ev.camera = rear ? "rear_side" : "front_side";
    if (!label) return not_fired(RuleId::kMergeCutIn, "no_side_camera");
    return {RuleId::kMergeCutIn, true, *label, reason};
  };

  // 1. Map: a same-direction junction lane that shares a successor (merge) or a
  // predecessor (diverge) with the junction lane on the ego's path.
  if (s.have_lane && s.map) {
    const JunctionSearch* j = s.junction_search(o.junction_ahead, o.junction_behind);
    const dataset::LaneSegment* path = nullptr;
    if (j && j->in_junction) {
      path = s.ego_hit.segment_ptr;
    } else if (j && j->ahead && *j->ahead <= o.junction_ahead) {
      path = j->ahead_segment;
    } else if (j && j->behind && *j->behind <= o.junction_behind) {
      path = j->behind_segment;
    }
    if (!path) {
      why = "no_junction_near";
    } else {
      CameraRuleEngine::MergeLane ml;
      bool cached = false;
      if (s.merge_cache) {
        const auto it = s.merge_cache->find(path);
        if (it != s.merge_cache->end()) {
          cached = true;
          ml = it->second;
        }
      }
      if (!cached) {
        const auto& next = s.map->successors(path);
        const auto& prev = s.map->predecessors(path);
        // Candidate lanes around the start and the end of the path lane (a
        // function of the map only, so the result is cached per path lane).
        std::vector<LaneHit> near;
        {
          Stopwatch sw(s.measure, s.timing.map_s);
          const dataset::MapPoint& a0 = path->points.front();
          near = s.map->index().lanes_within(a0.x, a0.y, o.search_radius);
          for (LaneHit& h :
               s.map->index().lanes_within(path->points.back().x, path->points.back().y, o.search_radius)) {
            bool dup = false;
            for (const LaneHit& k : near) dup = dup || k.segment_ptr == h.segment_ptr;
            if (!dup) near.push_back(std::move(h));
          }
        }
        const auto& pp = path->points;
        double best_d = std::numeric_limits<double>::infinity();
        for (const LaneHit& h : near) {
          const dataset::LaneSegment* seg = h.segment_ptr;
          if (seg == path || seg == s.ego_hit.segment_ptr || seg->points.size() < 2) continue;
          bool merges = false, diverges = false;
          for (const auto* a : s.map->successors(seg))
            for (const auto* b : next) merges = merges || a == b;
          for (const auto* a : s.map->predecessors(seg))
            for (const auto* b : prev) diverges = diverges || a == b;
          if (!merges && !diverges) continue;
          // Same direction where they meet: compare headings near the meeting end.
          const auto& q = seg->points;
          const std::size_t qa = merges ? q.size() - 2 : 0, pa = merges ? pp.size() - 2 : 0;
          const double hq = std::atan2(q[qa + 1].y - q[qa].y, q[qa + 1].x - q[qa].x) / kRad;
          const double hp =
              pp.size() >= 2 ? std::atan2(pp[pa + 1].y - pp[pa].y, pp[pa + 1].x - pp[pa].x) / kRad : hq;
          if (LaneIndex::heading_difference_deg(hq, hp) > o.same_heading_tolerance) continue;
          const dataset::MapPoint& m = merges ? q.back() : q.front();
          const dataset::MapPoint& pm = merges ? pp.back() : pp.front();
          const double d = std::hypot(m.x - pm.x, m.y - pm.y);
          if (d >= best_d) continue;
          best_d = d;
          ml.lane = seg;
          ml.merges = merges;
          // Side: the joining lane relative to the path, about 10 m before (merge) /
          // after (diverge) the meeting point.
          auto walk = [](const std::vector<dataset::MapPoint>& v, bool from_end) {
            double acc = 0;
            std::size_t i = from_end ? v.size() - 1 : 0;
            while (acc < 10.0) {
              const std::size_t nx = from_end ? (i == 0 ? 0 : i - 1) : std::min(i + 1, v.size() - 1);
              if (nx == i) break;
              acc += std::hypot(v[nx].x - v[i].x, v[nx].y - v[i].y);
              i = nx;
            }
            return i;
          };
          const std::size_t iq = walk(q, merges), ip = walk(pp, merges);
          const std::size_t ip2 = std::min(ip + 1, pp.size() - 1),
                            ip1 = ip2 == ip ? (ip > 0 ? ip - 1 : ip) : ip;
          const double dx = pp[ip2].x - pp[ip1].x, dy = pp[ip2].y - pp[ip1].y;
          const double ex = q[iq].x - pp[ip].x, ey = q[iq].y - pp[ip].y;
          ml.side = (dx * ey - dy * ex) < 0 ? -1 : 1;
        }
        if (s.merge_cache) (*s.merge_cache)[path] = ml;
      }
      if (ml.lane) {
        const dataset::MapPoint& m = ml.merges ? ml.lane->points.back() : ml.lane->points.front();
        const Vec2 loc = s.to_ego(m.x, m.y);
        const bool rear = loc.x() < 0;
        // Too far only when the ego is not yet on the junction lane (on it, it is merging now).
        const bool on_path = path == s.ego_hit.segment_ptr;
        if (!on_path && (rear ? -loc.x() > o.junction_behind : loc.x() > o.location_ahead)) {
          why = "merge_location_too_far";
        } else {
          const auto label = side_among(s.cams, s.ego_yaw, ml.side, rear);
          ev.merge_x = m.x;
          ev.merge_y = m.y;
          ev.x = loc.x();
          ev.y = loc.y();
          ev.distance = loc.norm();
          ev.side = ml.side;
          ev.camera = rear ? "rear_side" : "front_side";
          ev.target_lane = s.map->key_of(ml.lane);
          if (!label) return not_fired(RuleId::kMergeCutIn, "no_side_camera");
          return {RuleId::kMergeCutIn, true, *label, ml.merges ? "merge_location" : "diverge_location"};
        }
      } else {
        why = "no_joining_lane";
      }
    }
  }
  // 2. A converging vehicle beside the ego.
  const Actor* best = nullptr;
  for (const Actor& a : s.actors) {
    const BoundingBox& b = *a.box;
    if (b.cls != BoxClass::kVehicle || b.is_static_vehicle()) continue;
    if (finite_or(b.speed, 0.0) < o.min_actor_speed) continue;
    if (std::fabs(a.x) > o.max_distance) continue;
    const double lat = a.y + s.ego_lat;
    if (std::fabs(lat) <= 0.5 * w || std::fabs(lat) > o.max_lateral) continue;
    // Converging: heading towards the ego's line (left of ego heading when on the right).
    const bool converging = lat > 0 ? a.rel_yaw <= -o.min_converge_angle : a.rel_yaw >= o.min_converge_angle;
    if (!converging || std::fabs(a.rel_yaw) > 90.0) continue;
    if (!best || a.d < best->d || (a.d == best->d && id_less(b.id, best->box->id))) best = &a;
  }
  if (!best) return not_fired(RuleId::kMergeCutIn, why);
  ev.actor_id = best->box->id;
  return place(best->box->center.x(), best->box->center.y(), "converging_vehicle");
}

// --- rule: lane change ---
bool obstacle_kind(const CameraRuleEngine::State& s, const BoundingBox& b, bool& dynamic) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  dynamic = false;
  if (b.cls == BoxClass::kTrafficSign) {
    for (const auto& p : o.prop_prefixes)
      if (b.type_id.compare(0, p.size(), p) == 0) return true;
    return false;
  }
  if (b.cls != BoxClass::kVehicle) return false;
  if (b.is_static_vehicle()) return true;
  const double v = finite_or(b.speed, 0.0);
  if (v < o.obstacle_max_speed) {
    dynamic = true;
    return true;
  }
  if (v < o.slow_speed)
    for (const auto& t : o.slow_base_types)
      if (b.base_type == t) return true;
  return false;
}

bool light_not_green(const CameraRuleEngine::State& s) {
  for (const BoundingBox& b : s.f.boxes)
    if (b.cls == BoxClass::kTrafficLight && b.affects_ego && b.light &&
        *b.light != dataset::TrafficLightState::kGreen)
      return true;
  return false;
}

// Obstacles whose footprint overlaps the corridor of the lane at lateral
// `centre` (relative to the ego lane centre) between x_min and x_max.
const Actor* find_obstacle(CameraRuleEngine::State& s, double centre, double x_min, double x_max,
                           bool queue_check, const char** why) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  const Actor* best = nullptr;
  for (const Actor& a : s.actors) {
    if (a.x < x_min || a.x > x_max) continue;
    bool dynamic = false;
    if (!obstacle_kind(s, *a.box, dynamic)) continue;
    // Cheap prefilter in the frame of the ego lane's direction (the ego itself
    // may head 10-15 degrees off it during a lane change), with room for the
    // lane to curve (kCurveSlack per metre ahead), then the lane geometry near
    // the obstacle.
    double approx = a.y + s.ego_lat - centre;
    if (s.have_lane) {
      const double r = s.heading_to_lane() * kRad;
      approx = a.x * std::sin(r) + a.y * std::cos(r) + s.ego_lat - centre;
    }
    if (std::fabs(approx) - a.half_w >
        o.corridor_half_width + s.cfg.camera.lane.lane_width + kCurveSlack * std::fabs(a.x))
      continue;
    double lat = approx, half_w = a.half_w;
    if (s.have_lane && s.map) {
      Stopwatch sw(s.measure, s.timing.map_s);
      double lane_h = s.ego_yaw, lane_lat = 0;
      const bool fixed = a.box->is_static_vehicle() || a.box->cls == BoxClass::kTrafficSign;
      CameraRuleEngine::Placement* pc = nullptr;
      if (fixed && s.placements) {
        pc = &(*s.placements)[a.box->id];
        if (pc->seg != s.ego_hit.segment_ptr || pc->opposing != s.opposing || pc->cx != a.box->center.x() ||
            pc->cy != a.box->center.y()) {
          bool on_lane = false;
          lane_lat = s.lane_lateral(a.box->center.x(), a.box->center.y(), &lane_h, &on_lane);
          // Cache only a lane-based placement (the ego-frame fallback changes as the ego moves).
          *pc = on_lane
                    ? CameraRuleEngine::Placement{a.box->center.x(), a.box->center.y(), s.ego_hit.segment_ptr,
                                                  s.opposing,        lane_lat,          lane_h}
                    : CameraRuleEngine::Placement{};
        } else {
          lane_lat = pc->lateral;
          lane_h = pc->heading;
        }
      } else {
        lane_lat = s.lane_lateral(a.box->center.x(), a.box->center.y(), &lane_h);
      }
      lat = lane_lat - centre;
      // The footprint across the lane at the obstacle (on a curve the ego heading differs).
      const double ry = (finite_or(a.box->rotation.z(), 0.0) - lane_h) * kRad;
      half_w = std::fabs(a.box->extent.y() * std::cos(ry)) + std::fabs(a.box->extent.x() * std::sin(ry));
    }
    if (std::fabs(lat) - half_w > o.corridor_half_width) continue;
    if (queue_check && dynamic) {
      if (o.queue_light_not_green && light_not_green(s)) {
        if (why) *why = "queue_at_light";
        continue;
      }
      if (s.have_lane) {
        const auto j = s.junction_ahead(a.x + o.queue_junction_distance);
        if (j && *j - a.x <= o.queue_junction_distance) {
          if (why) *why = "queue_at_junction";
          continue;
        }
      }
    }
    if (!best || a.x < best->x || (a.x == best->x && id_less(a.box->id, best->box->id))) best = &a;
  }
  return best;
}

RuleOutcome rule_lane_change(CameraRuleEngine::State& s, Evidence& ev) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  const double w = s.cfg.camera.lane.lane_width;
  int side = 0;
  const char* reason = nullptr;
  bool opposing = false;
  const char* dir = "unknown";
  auto neighbour = [&](int sd) -> const Neighbour& { return sd < 0 ? s.left : s.right_n; };
  auto set_dir = [&](int sd) {
    const Neighbour& n = neighbour(sd);
    if (n.known && n.exists) {
      opposing = n.opposing;
      dir = opposing ? "opposing" : "same";
      if (n.key) ev.target_lane = n.key;
    }
  };
  const char* why = "no_lane_change";

  // The near route node in the ego frame (on the lane centre of the route).
  const Vec2 node = s.to_ego(s.f.x_command_near, s.f.y_command_near);
  const double off = node.y();
  const bool node_ok = std::isfinite(off) && node.x() > -1.0;
  if (node_ok) s.target_off = off;
  // The ego's offset to the route node shrinking (no lane to measure the heading against).
  auto closing_on_node = [&]() {
    return node_ok && s.prev_target_off && s.dt > 0 &&
           (std::fabs(*s.prev_target_off) - std::fabs(off)) / s.dt >= o.return_min_rate;
  };
  // ... and still more than target_lane_margin away from it (a lane change in progress, no lane).
  auto approaching_node = [&]() { return closing_on_node() && std::fabs(off) > o.target_lane_margin; };

  // (a) the route's lane-change command.
  if (o.use_command &&
      (s.f.command_near == Command::kChangeLaneLeft || s.f.command_near == Command::kChangeLaneRight)) {
    const int cside = s.f.command_near == Command::kChangeLaneLeft ? -1 : 1;
    // Only once the ego steers that way (on a lane): a command the ego does
    // not follow yet (before it starts, or while it waits for a gap) is no
    // lane change, as for (c).
    if (s.have_lane && cside * s.heading_to_lane() < o.command_min_heading) {
      why = "lane_change_not_started";
    } else {
      side = cside;
      reason = "change_lane_command";
      set_dir(side);
      if (s.opposing) opposing = true, dir = "opposing";
    }
  }
  // (b) an obstacle ahead in the ego lane.
  if (!reason) {
    if (const Actor* ob = find_obstacle(s, 0.0, 0.0, o.obstacle_distance, true, &why)) {
      const bool l = s.left.exists, r = s.right_n.exists;
      side = (l || !r) ? -1 : 1;
      reason = "obstacle_ahead";
      set_dir(side);
      if (s.opposing) opposing = true, dir = "opposing";
      ev.actor_id = ob->box->id;
      ev.distance = ob->d;
      ev.x = ob->x;
      ev.y = ob->y;
    }
  }
  // (c) the ego not in the route's target lane: the near route node more than
  // half a lane plus a margin beside the ego.
  const Actor* block = nullptr;
  if (!reason && node_ok && std::fabs(off) > 0.5 * w + o.target_lane_margin) {
    const int tside = off < 0 ? -1 : 1;
    ev.x = node.x();
    ev.y = node.y();
    const double centre = off + s.ego_lat;  // the target lane centre, relative to the ego lane centre
    block = find_obstacle(s, centre, -o.return_clear_behind, o.return_clear_ahead, false, nullptr);
    // Moving towards the target lane: heading relative to the lane (map), or the
    // offset shrinking since the last frame (no map). An ego on no driving
    // lane of the map or beside its lane (e.g. a parking spot) counts as moving.
    bool moving = true;
    if (s.have_lane && std::fabs(s.ego_lat) <= 0.5 * w + o.target_lane_margin) {
      moving = tside * s.heading_to_lane() >= o.return_min_heading;
    } else if (!s.map && s.prev_target_off && s.dt > 0) {
      moving = closing_on_node();
    }
    if (!block && moving) {
      side = tside;
      reason = "not_in_target_lane";
      set_dir(side);
      if (s.opposing) opposing = true, dir = "opposing";
    } else if (s.opposing && o.occupy_opposing) {
      side = -tside;  // the side the ego moved to
      reason = "occupying_opposing_lane";
      opposing = true;
      dir = "opposing";
      if (block) {
        ev.actor_id = block->box->id;
        ev.distance = block->d;
      }
    } else {
      why = block ? "target_lane_blocked" : "not_moving_to_target_lane";
    }
  }
  // (d) a lane change in progress (hysteresis): the trigger that started it
  // ends before the ego has arrived (the obstacle leaves the ego lane as the
  // ego crosses the lane boundary, the command moves on, the route node comes
  // within the margin). Keep the last frame's lane change while the ego still
  // heads towards its side relative to the lane (no lane: while it closes on
  // the route node).
  const CameraRuleEngine::LaneChangeMemory* prev = s.lane_change_prev;
  if (!reason && o.continue_while_moving && prev && prev->fired && prev->side != 0) {
    const bool moving =
        s.have_lane ? prev->side * s.heading_to_lane() >= o.continue_min_heading : approaching_node();
    if (moving) {
      s.lane_change_now = *prev;
      ev.side = prev->side;
      ev.direction = prev->direction;
      ev.camera = prev->opposing ? "front_side" : "rear_side";
      ev.target_lane = prev->target_lane;
      ev.actor_id.clear();
      ev.distance.reset();
      return {RuleId::kLaneChange, true, prev->label, "lane_change_in_progress"};
    }
  }
  if (!reason) {
    if (block) {
      ev.actor_id = block->box->id;
      ev.distance = block->d;
    }
    return not_fired(RuleId::kLaneChange, why);
  }
  const auto label = side_among(s.cams, s.ego_yaw, side, !opposing);
  ev.side = side;
  ev.direction = dir;
  ev.camera = opposing ? "front_side" : "rear_side";
  if (!label) return not_fired(RuleId::kLaneChange, "no_side_camera");
  s.lane_change_now = {true, side, *label, opposing, dir, ev.target_lane};
  return {RuleId::kLaneChange, true, *label, reason};
}

// --- active-part detectors that are not camera rules ---
bool hazard_ahead(const CameraRuleEngine::State& s) {
  const ActivePartOptions& a = s.cfg.skills.active_part;
  for (const Actor& x : s.actors) {
    if (x.x <= 0 || x.x > a.hazard_distance || std::fabs(x.y) - x.half_w > a.hazard_corridor_half_width)
      continue;
    const BoundingBox& b = *x.box;
    if (b.cls == BoxClass::kWalker) return true;
    if (b.cls != BoxClass::kVehicle) continue;
    // A vehicle crossing or turning across the ego's path, or stopped in it.
    if (std::fabs(x.rel_yaw) >= a.hazard_crossing_angle) return true;
    if (finite_or(b.speed, 0.0) < s.cfg.camera.lane_change.obstacle_max_speed && !b.is_static_vehicle())
      return true;
  }
  return false;
}

bool traffic_control(const CameraRuleEngine::State& s) {
  const double lim = s.cfg.skills.active_part.traffic_control_distance;
  for (const Actor& x : s.actors) {
    const BoundingBox& b = *x.box;
    if (!b.affects_ego || x.d > lim) continue;
    if (b.cls == BoxClass::kTrafficLight) return true;
    if (b.cls == BoxClass::kTrafficSign &&
        (b.type_id.find("stop") != std::string::npos || b.type_id.find("yield") != std::string::npos))
      return true;
  }
  return false;
}

}  // namespace

CameraRuleEngine::CameraRuleEngine(const RulesConfig& config, const MapContext* map,
                                   std::string_view scenario, bool measure_time)
    : cfg_(config), map_(map), measure_(measure_time) {
  if (const auto c = dataset::canonical_scenario_type(scenario)) {
    const auto& list = cfg_.camera.merge_cut_in.scenarios;
    merge_scenario_ = std::find(list.begin(), list.end(), *c) != list.end();
  }
}

void CameraRuleEngine::add(const AnnoFrame& frame) {
  FrameResult r;
  r.frame = frame.index >= 0 ? frame.index : static_cast<int>(results_.size());
  if (frame.boxes.empty()) {
    r.reason = "no_ego_box";
    lane_change_prev_ = {};
    results_.push_back(std::move(r));
    return;
  }
  const auto t0 = measure_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  const double map_before = timing_.map_s;
  State s(cfg_, map_, frame, timing_, measure_);
  s.merge_cache = &merge_cache_;
  s.placements = &placement_cache_;
  s.latched_turn = &latched_turn_;
  s.prev_target_off = prev_target_off_;
  s.lane_change_prev = &lane_change_prev_;
  if (!results_.empty())
    s.dt = 0.1 * std::max(1, r.frame - prev_index_);  // 10 Hz (bench2drive-format.md §1.3)
  compute_ego(s);
  compute_lane(s);
  if (!s.have_lane) {
    lane_from_ids(s);
    // No map: opposing when the lane id changes sign on the same road.
    const std::int64_t road = frame.ego().road_id, lane = frame.ego().lane_id;
    const int sign = lane < 0 ? -1 : (lane > 0 ? 1 : 0);
    if (sign != 0) {
      if (have_own_ && road == own_road_ && sign != own_sign_) {
        s.opposing = true;
      } else {
        own_road_ = road;
        own_sign_ = sign;
        have_own_ = true;
      }
    }
  }
  r.map = s.have_lane;
  r.rig_fallback = s.cams.fallback;
  r.ego_lane = s.have_lane ? std::optional<dataset::LaneKey>(s.ego_hit.lane)
                           : std::optional<dataset::LaneKey>(s.box_lane);
  r.ego_opposing = s.opposing;

  // Every enabled rule, in priority order.
  std::array<Evidence, 4> evs;
  for (std::size_t i = 0; i < cfg_.camera.priority.size(); ++i) {
    const RuleId id = cfg_.camera.priority[i];
    RuleOutcome o;
    switch (id) {
      case RuleId::kEmergencyVehicle:
        o = rule_emergency(s, evs[i]);
        break;
      case RuleId::kJunctionTurn:
        o = rule_turn(s, evs[i]);
        break;
      case RuleId::kMergeCutIn:
        o = rule_merge(s, merge_scenario_, evs[i]);
        break;
      case RuleId::kLaneChange:
        o = rule_lane_change(s, evs[i]);
        break;
      case RuleId::kNone:
        break;
    }
    r.considered[r.considered_count++] = o;
    if (o.fired) {
      switch (id) {
        case RuleId::kEmergencyVehicle:
          r.triggers.set(static_cast<std::size_t>(Trigger::kEmergencyVehicle));
          break;
        case RuleId::kJunctionTurn:
          r.triggers.set(static_cast<std::size_t>(Trigger::kJunctionTurn));
          break;
        case RuleId::kMergeCutIn:
          r.triggers.set(static_cast<std::size_t>(Trigger::kMergeCutIn));
          break;
        case RuleId::kLaneChange:
          r.triggers.set(static_cast<std::size_t>(Trigger::kLaneChange));
          break;
        case RuleId::kNone:
          break;
      }
      if (r.rule == RuleId::kNone) {
        r.rule = id;
        r.raw = o.label;
        r.reason = o.reason;
        r.evidence = std::move(evs[i]);
      }
    }
  }
  r.label = r.raw;
  prev_target_off_ = s.target_off;
  lane_change_prev_ = s.lane_change_now;
  prev_index_ = r.frame;

  // Junction membership (for provenance and the junction trigger).
  bool junction = false;
  if (s.have_lane) {
    const double ext = cfg_.camera.junction_turn.extend_distance;
    junction = s.ego_hit.is_junction || s.junction_ahead(ext) || s.junction_behind(ext);
    r.in_junction = s.ego_hit.is_junction;
  } else {
    // No map: CARLA assigns LEFT/RIGHT/STRAIGHT only to route nodes at junctions.
    const Command c = frame.command_near;
    junction = c == Command::kLeft || c == Command::kRight || c == Command::kStraight;
  }
  if (junction) r.triggers.set(static_cast<std::size_t>(Trigger::kJunction));
  if (hazard_ahead(s)) r.triggers.set(static_cast<std::size_t>(Trigger::kHazardAhead));
  if (traffic_control(s)) r.triggers.set(static_cast<std::size_t>(Trigger::kTrafficControl));
  if (results_.empty()) r.triggers.set(static_cast<std::size_t>(Trigger::kClipStart));

  if (measure_) {
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timing_.rules_s += total - (timing_.map_s - map_before);
  }
  results_.push_back(std::move(r));
}

std::vector<FrameResult> CameraRuleEngine::finish() {
  apply_smoothing(results_, cfg_.camera.smoothing);
  std::vector<FrameResult> out;
  out.swap(results_);
  have_own_ = false;
  latched_turn_ = 0;
  prev_target_off_.reset();
  lane_change_prev_ = {};
  merge_cache_.clear();
  placement_cache_.clear();
  return out;
}

void apply_smoothing(std::vector<FrameResult>& rs, const SmoothingOptions& o) {
  const std::size_t n = rs.size();
  for (auto& r : rs) {
    r.label = r.raw;
    r.smoothing = "";
  }
  // 1. Hold: a label stays hold_frames after its rule stops firing.
  if (o.hold_frames > 0) {
    CameraLabel last = CameraLabel::kNull;
    int left = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (rs[i].raw != CameraLabel::kNull) {
        last = rs[i].raw;
        left = o.hold_frames;
      } else if (left > 0 && last != CameraLabel::kNull) {
        rs[i].label = last;
        rs[i].smoothing = "hold";
        --left;
      }
    }
  }
  // 2. Fill NULL gaps of at most fill_gap_frames between two runs of the same label.
  if (o.fill_gap_frames > 0) {
    std::size_t i = 0;
    while (i < n) {
      if (rs[i].label != CameraLabel::kNull) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && rs[j].label == CameraLabel::kNull) ++j;
      if (i > 0 && j < n && j - i <= static_cast<std::size_t>(o.fill_gap_frames) &&
          rs[i - 1].label == rs[j].label) {
        for (std::size_t k = i; k < j; ++k) {
          rs[k].label = rs[j].label;
          rs[k].smoothing = "fill_gap";
        }
      }
      i = j;
    }
  }
  // 3. Non-NULL runs shorter than min_run_frames become NULL.
  if (o.min_run_frames > 1) {
    std::size_t i = 0;
    while (i < n) {
      if (rs[i].label == CameraLabel::kNull) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && rs[j].label == rs[i].label) ++j;
      if (j - i < static_cast<std::size_t>(o.min_run_frames))
        for (std::size_t k = i; k < j; ++k) {
          rs[k].label = CameraLabel::kNull;
          rs[k].smoothing = "min_run";
        }
      i = j;
    }
  }
}

std::vector<FrameResult> label_frames(const RulesConfig& config, const MapContext* map,
                                      std::string_view scenario, const std::vector<AnnoFrame>& frames) {
  CameraRuleEngine e(config, map, scenario);
  for (const auto& f : frames) e.add(f);
  return e.finish();
}

FacingResult camera_facing(const AnnoFrame& frame, const Vec3& world_point, const FacingOptions& options) {
  const Cameras cams(frame);
  return facing_among(cams, world_point, options);
}

std::optional<CameraLabel> side_camera(const AnnoFrame& frame, int side, bool rear) {
  if (frame.boxes.empty()) return std::nullopt;
  const Cameras cams(frame);
  return side_among(cams, wrap_deg(finite_or(frame.ego().rotation.z(), 0.0)), side, rear);
}

}  // namespace dmoe::rules
