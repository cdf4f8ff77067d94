// Procedural towns: three sites per town (a 4-way signalised junction with
// 2+2-lane arms and a parking lane, a T junction with a stop sign on 1+1-lane
// roads, a one-way 3-lane highway with an on-ramp merge and an exit ramp),
// placed far apart (> 300 m) so actors saved within 100 m of the ego never mix
// sites. Town names pick the parameters (lane widths, arm curvature, the
// town's rotation and offset) from a hash, so a town is the same for every seed.
#include <algorithm>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/core/random.h"
#include "dmoe/synth/town.h"
#include "synth_math.h"

namespace dmoe::synth {
namespace {

struct Prim {
  double length;
  double curvature;  // 1/m, > 0 turns right (yaw increases)
};

struct RefLine {
  std::vector<Vec2> p;
  std::vector<double> h;
};

Pose2 advance(const Pose2& a, const Prim& pr, double t) {
  Pose2 out;
  if (std::abs(pr.curvature) < 1e-12) {
    out.p = a.p + t * heading_vec(a.yaw);
    out.yaw = a.yaw;
  } else {
    const double k = pr.curvature;
    out.yaw = a.yaw + k * t;
    out.p = a.p + Vec2{(std::sin(out.yaw) - std::sin(a.yaw)) / k, (std::cos(a.yaw) - std::cos(out.yaw)) / k};
  }
  return out;
}

double total_length(const std::vector<Prim>& prims) {
  double l = 0;
  for (const auto& p : prims) l += p.length;
  return l;
}

Pose2 end_pose(const Pose2& start, const std::vector<Prim>& prims) {
  Pose2 cur = start;
  for (const auto& p : prims) cur = advance(cur, p, p.length);
  return cur;
}

// Samples at u = 0, ds, 2ds, ... and at the end.
RefLine sample_prims(const Pose2& start, const std::vector<Prim>& prims, double ds) {
  RefLine out;
  const double len = total_length(prims);
  const long n = static_cast<long>(std::floor(len / ds + 1e-9));
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n) + 2);
  for (long i = 0; i <= n; ++i) us.push_back(static_cast<double>(i) * ds);
  if (len - static_cast<double>(n) * ds > 1e-6) us.push_back(len);
  out.p.reserve(us.size());
  out.h.reserve(us.size());
  std::size_t pi = 0;
  Pose2 prim_start = start;
  double prim_u0 = 0.0;
  for (double u : us) {
    while (pi + 1 < prims.size() && u > prim_u0 + prims[pi].length + 1e-9) {
      prim_start = advance(prim_start, prims[pi], prims[pi].length);
      prim_u0 += prims[pi].length;
      ++pi;
    }
    const Pose2 q = advance(prim_start, prims[pi], u - prim_u0);
    out.p.push_back(q.p);
    out.h.push_back(q.yaw);
  }
  return out;
}

// Cubic Bezier between two poses, resampled by arc length at ds.
RefLine sample_bezier(const Pose2& a, const Pose2& b, double ds, double k = 0.39) {
  const double chord = (b.p - a.p).norm();
  const double c = k * chord;
  const Vec2 p0 = a.p, p1 = a.p + c * heading_vec(a.yaw), p2 = b.p - c * heading_vec(b.yaw), p3 = b.p;
  const int dense = std::max(400, static_cast<int>(chord / 0.01));
  std::vector<Vec2> q(static_cast<std::size_t>(dense) + 1);
  std::vector<double> cum(q.size(), 0.0);
  for (int i = 0; i <= dense; ++i) {
    const double t = static_cast<double>(i) / dense, m = 1.0 - t;
    q[static_cast<std::size_t>(i)] = m * m * m * p0 + 3 * m * m * t * p1 + 3 * m * t * t * p2 + t * t * t * p3;
    if (i > 0)
      cum[static_cast<std::size_t>(i)] =
          cum[static_cast<std::size_t>(i - 1)] + (q[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i - 1)]).norm();
  }
  const double len = cum.back();
  RefLine out;
  const long n = static_cast<long>(std::floor(len / ds + 1e-9));
  std::vector<double> us;
  for (long i = 0; i <= n; ++i) us.push_back(static_cast<double>(i) * ds);
  if (len - static_cast<double>(n) * ds > 1e-6) us.push_back(len);
  std::size_t j = 0;
  for (double u : us) {
    while (j + 1 < cum.size() - 1 && cum[j + 1] < u) ++j;
    const double seg = cum[j + 1] - cum[j];
    const double f = seg > 0 ? std::clamp((u - cum[j]) / seg, 0.0, 1.0) : 0.0;
    const double t = (static_cast<double>(j) + f) / dense, m = 1.0 - t;
    out.p.push_back(q[j] + f * (q[j + 1] - q[j]));
    const Vec2 d = 3 * m * m * (p1 - p0) + 6 * m * t * (p2 - p1) + 3 * t * t * (p3 - p2);
    out.h.push_back(d.squaredNorm() > 1e-18 ? std::atan2(d.y(), d.x()) : a.yaw);
  }
  out.p.front() = a.p;
  out.p.back() = b.p;
  out.h.front() = a.yaw;
  out.h.back() = b.yaw;
  // Unwrap headings so consecutive samples never jump by 2*pi.
  for (std::size_t i = 1; i < out.h.size(); ++i) out.h[i] = out.h[i - 1] + wrap_pi(out.h[i] - out.h[i - 1]);
  return out;
}

// Site-local -> world: rotation by phi, then translation.
struct Frame {
  double phi = 0.0;
  Vec2 origin = Vec2::Zero();
  Vec2 apply(const Vec2& p) const {
    const double c = std::cos(phi), s = std::sin(phi);
    return origin + Vec2{c * p.x() - s * p.y(), s * p.x() + c * p.y()};
  }
  Pose2 apply(const Pose2& q) const { return {apply(q.p), q.yaw + phi}; }
};

struct LaneSpec {
  int id;
  double width;
  LaneType type = LaneType::kDriving;
};

class Builder {
 public:
  Builder(Town& town, double step) : t_(town), step_(step) {}

  // A road whose reference line starts at `start`; right lanes (negative ids)
  // drive along it, left lanes against it. `median_half` separates the two
  // sides from the reference line.
  int add_road(const Pose2& start, const std::vector<Prim>& prims, const std::vector<LaneSpec>& specs,
               double speed, bool sidewalks, double median_half = 0.0) {
    const int id = next_road_++;
    const RefLine ref = sample_prims(start, prims, step_);
    Road road;
    road.id = id;
    std::vector<LaneSpec> right, left;
    for (const auto& sp : specs) (sp.id < 0 ? right : left).push_back(sp);
    auto by_abs = [](const LaneSpec& a, const LaneSpec& b) { return std::abs(a.id) < std::abs(b.id); };
    std::sort(right.begin(), right.end(), by_abs);
    std::sort(left.begin(), left.end(), by_abs);
    const bool two_way = !right.empty() && !left.empty();

    auto make_side = [&](const std::vector<LaneSpec>& side, double sign) {
      double off = median_half;
      for (std::size_t k = 0; k < side.size(); ++k) {
        const LaneSpec& sp = side[k];
        const double centre = sign * (off + sp.width / 2.0);
        off += sp.width;
        Lane lane;
        lane.key = {id, sp.id};
        lane.type = sp.type;
        lane.width = sp.width;
        lane.speed_limit = speed;
        const std::size_t n = ref.p.size();
        lane.pts.resize(n);
        lane.yaw.resize(n);
        lane.s.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const std::size_t src = sign > 0 ? i : n - 1 - i;
          lane.pts[i] = ref.p[src] + centre * right_vec(ref.h[src]);
          lane.yaw[i] = sign > 0 ? ref.h[src] : ref.h[src] + kPi;
          lane.s[i] = i == 0 ? 0.0 : lane.s[i - 1] + (lane.pts[i] - lane.pts[i - 1]).norm();
        }
        // Neighbours (w.r.t. the driving direction) and markings.
        const bool inner_exists = k > 0;
        const bool outer_exists = k + 1 < side.size();
        if (inner_exists) {
          lane.left = LaneKey{id, side[k - 1].id};
        } else if (two_way) {
          lane.left = LaneKey{id, sign > 0 ? left.front().id : right.front().id};
        }
        if (outer_exists) lane.right = LaneKey{id, side[k + 1].id};
        const bool parking_edge_in = inner_exists && (side[k - 1].type != LaneType::kDriving || sp.type != LaneType::kDriving);
        if (!inner_exists) {
          lane.left_marking = two_way ? MarkingType::kSolidSolid : MarkingType::kSolid;
          lane.left_color = two_way ? MarkingColor::kYellow : MarkingColor::kWhite;
        } else {
          lane.left_marking = parking_edge_in ? MarkingType::kSolid : MarkingType::kBroken;
        }
        if (outer_exists) {
          const bool both_driving = side[k + 1].type == LaneType::kDriving && sp.type == LaneType::kDriving;
          lane.right_marking = both_driving ? MarkingType::kBroken : MarkingType::kSolid;
        } else {
          lane.right_marking = sp.type == LaneType::kParking ? MarkingType::kCurb : MarkingType::kSolid;
        }
        road.lane_ids.push_back(sp.id);
        t_.lanes.push_back(std::move(lane));
      }
      return off;
    };
    const double right_w = make_side(right, +1.0);
    const double left_w = make_side(left, -1.0);
    t_.roads.push_back(road);

    // Renderer ground: road quads every ~10 m, sidewalks beyond the edges.
    add_strips(ref, -left_w, right_w, SurfaceKind::kRoad);
    if (sidewalks) {
      add_strips(ref, right_w, right_w + 3.0, SurfaceKind::kSidewalk);
      add_strips(ref, -left_w - 3.0, -left_w, SurfaceKind::kSidewalk);
    }
    // Parking strips drawn on top of the road.
    double off = median_half;
    for (const auto& sp : right) {
      if (sp.type == LaneType::kParking) add_strips(ref, off, off + sp.width, SurfaceKind::kParking);
      off += sp.width;
    }
    return id;
  }

  // A one-lane connector road in a junction from the end of `from` to the start of `to`.
  LaneKey connect(LaneKey from, LaneKey to, int junction_id, Turn turn, ConnectorRole role, double speed,
                  bool ground_strip) {
    Lane& a = mutable_lane(from);
    const Lane& b = mutable_lane(to);
    const Pose2 pa{a.pts.back(), a.yaw.back()};
    const Pose2 pb{b.pts.front(), b.yaw.front()};
    const RefLine ref = sample_bezier(pa, pb, step_);
    const int id = next_road_++;
    Lane lane;
    lane.key = {id, -1};
    lane.width = a.width;
    lane.in_junction = true;
    lane.junction_id = junction_id;
    lane.turn = turn;
    lane.role = role;
    lane.speed_limit = speed;
    lane.pts = ref.p;
    lane.yaw = ref.h;
    lane.s.resize(ref.p.size());
    for (std::size_t i = 0; i < ref.p.size(); ++i)
      lane.s[i] = i == 0 ? 0.0 : lane.s[i - 1] + (ref.p[i] - ref.p[i - 1]).norm();
    lane.successors.push_back(to);
    lane.predecessors.push_back(from);
    const double w = lane.width;
    t_.lanes.push_back(std::move(lane));
    mutable_lane(from).successors.push_back({id, -1});
    mutable_lane(to).predecessors.push_back({id, -1});
    Road road;
    road.id = id;
    road.junction = true;
    road.junction_id = junction_id;
    road.lane_ids = {-1};
    t_.roads.push_back(road);
    if (ground_strip) add_strips(ref, -w / 2.0 - 0.3, w / 2.0 + 0.3, SurfaceKind::kJunction);
    return {id, -1};
  }

  Lane& mutable_lane(LaneKey k) {
    for (auto& l : t_.lanes)
      if (l.key == k) return l;
    throw Error(ExitCode::kSoftware, t_.name, "lane", "builder: missing lane");
  }

  void add_polygon(SurfaceKind kind, std::vector<Vec2> outline) {
    GroundPolygon g;
    g.kind = kind;
    g.outline = std::move(outline);
    t_.scene.ground.push_back(std::move(g));
  }

  // Lane-boundary markings of every plain road, every ~1 m.
  void add_road_markings() {
    const int stride = std::max(1, static_cast<int>(std::lround(1.0 / step_)));
    for (const auto& l : t_.lanes) {
      if (l.in_junction) continue;
      auto emit = [&](double side, MarkingType type, MarkingColor color) {
        if (type == MarkingType::kNone || type == MarkingType::kCurb) return;
        LaneMarking m;
        if (type == MarkingType::kSolidSolid) {
          m.style = MarkingStyle::kDoubleYellow;
          m.width = 0.35;
        } else if (type == MarkingType::kBroken) {
          m.style = MarkingStyle::kBrokenWhite;
        } else {
          m.style = color == MarkingColor::kYellow ? MarkingStyle::kSolidYellow : MarkingStyle::kSolidWhite;
        }
        const std::size_t n = l.pts.size();
        for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(stride)) {
          const Vec2 q = l.pts[i] + side * l.width / 2.0 * right_vec(l.yaw[i]);
          m.polyline.emplace_back(q.x(), q.y(), 0.0);
        }
        const Vec2 q = l.pts[n - 1] + side * l.width / 2.0 * right_vec(l.yaw[n - 1]);
        m.polyline.emplace_back(q.x(), q.y(), 0.0);
        t_.scene.markings.push_back(std::move(m));
      };
      emit(+1.0, l.right_marking, l.right_color);
      // Left boundary once: the outermost-left edge, or the centre line seen from lane -1.
      const bool left_is_opposite = l.left && ((l.left->lane > 0) != (l.key.lane > 0));
      if (!l.left || (left_is_opposite && l.key.lane == -1)) emit(-1.0, l.left_marking, l.left_color);
    }
  }

  void add_stop_line(const std::vector<LaneKey>& lanes) {
    LaneMarking m;
    m.style = MarkingStyle::kStopLine;
    m.width = 0.45;
    for (std::size_t k = 0; k < lanes.size(); ++k) {
      const Lane& l = mutable_lane(lanes[k]);
      const Vec2 c = l.pts.back() - 0.5 * heading_vec(l.yaw.back());
      const Vec2 r = right_vec(l.yaw.back());
      if (k == 0) {
        const Vec2 q = c - l.width / 2.0 * r;
        m.polyline.emplace_back(q.x(), q.y(), 0.0);
      }
      const Vec2 q = c + l.width / 2.0 * r;
      m.polyline.emplace_back(q.x(), q.y(), 0.0);
    }
    t_.scene.markings.push_back(std::move(m));
  }

  int next_junction() { return next_junction_++; }

 private:
  void add_strips(const RefLine& ref, double off_lo, double off_hi, SurfaceKind kind) {
    const std::size_t n = ref.p.size();
    if (n < 2) return;
    const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(10.0 / step_)));
    for (std::size_t i = 0; i + 1 < n; i += stride) {
      const std::size_t j = std::min(n - 1, i + stride);
      const Vec2 ri = right_vec(ref.h[i]), rj = right_vec(ref.h[j]);
      add_polygon(kind, {ref.p[i] + off_lo * ri, ref.p[j] + off_lo * rj, ref.p[j] + off_hi * rj,
                         ref.p[i] + off_hi * ri});
    }
  }

  Town& t_;
  double step_;
  int next_road_ = 1;
  int next_junction_ = 1;
};

struct TownParams {
  Frame town;           // whole-town rotation/offset
  double w_urban = 3.5;
  double w_t = 3.5;
  double w_hw = 3.6;
  double arm_kappa[4] = {0, 0, 0, 0};
  double east_kappa = 0, stem_kappa = 0;
};

TownParams params_for(const std::string& name) {
  Xoshiro256ss rng(fnv1a(name, kFnv1aShortBasis));
  TownParams p;
  p.town.phi = rng.uniform(0.0, 2.0 * kPi);
  p.town.origin = {rng.uniform(-400.0, 400.0), rng.uniform(-400.0, 400.0)};
  p.w_urban = 3.2 + 0.05 * rng.range_modulo(0, 10);
  p.w_t = 3.3 + 0.05 * rng.range_modulo(0, 8);
  p.w_hw = 3.5 + 0.05 * rng.range_modulo(0, 6);
  static const double kKappas[] = {0.0, 1.0 / 180.0, -1.0 / 180.0, 1.0 / 300.0, -1.0 / 300.0};
  for (double& k : p.arm_kappa) k = rng.pick_modulo(kKappas);
  p.east_kappa = rng.pick_modulo(kKappas);
  p.stem_kappa = rng.pick_modulo(kKappas);
  return p;
}

Frame compose(const Frame& town, Vec2 site_origin) {
  Frame f;
  f.phi = town.phi;
  f.origin = town.apply(site_origin);
  return f;
}

Vec3 v3(const Vec2& p, double z) { return {p.x(), p.y(), z}; }

// Rectangle corners (closed, 5 points) of half sizes (ex, ey) around c rotated by yaw.
std::vector<Vec3> rect_points(const Vec2& c, double ex, double ey, double yaw, double z) {
  const Vec2 f = heading_vec(yaw), r = right_vec(yaw);
  std::vector<Vec3> out;
  for (auto [sx, sy] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}}) out.push_back(v3(c + sx * ex * f + sy * ey * r, z));
  return out;
}

void build_urban(Builder& b, Town& t, const TownParams& tp, const Frame& f) {
  UrbanSite& u = t.urban;
  const double w = tp.w_urban;
  u.lane_width = w;
  u.junction_id = b.next_junction();
  const double hj = 2.0 * w + 6.0;  // stop line distance from the centre
  const double v_urban = 11.1;      // 40 km/h
  for (int k = 0; k < 4; ++k) {
    const double a = k * kPi / 2.0;
    const Pose2 start = f.apply(Pose2{hj * heading_vec(a), a});
    const std::vector<Prim> prims = {{50.0, 0.0}, {70.0, tp.arm_kappa[k]}, {110.0, 0.0}};
    std::vector<LaneSpec> specs = {{-1, w}, {-2, w}, {1, w}, {2, w}};
    if (k == u.parking_arm) specs.push_back({-3, 2.6, LaneType::kParking});
    u.arm_road[k] = b.add_road(start, prims, specs, v_urban, true);
  }
  for (int a = 0; a < 4; ++a) {
    const int opp = (a + 2) % 4, left = (a + 1) % 4, right = (a + 3) % 4;
    u.conn[a][0] = b.connect({u.arm_road[a], 1}, {u.arm_road[opp], -1}, u.junction_id, Turn::kStraight,
                             ConnectorRole::kNormal, v_urban, false);
    u.conn[a][1] = b.connect({u.arm_road[a], 2}, {u.arm_road[opp], -2}, u.junction_id, Turn::kStraight,
                             ConnectorRole::kNormal, v_urban, false);
    u.conn[a][2] = b.connect({u.arm_road[a], 1}, {u.arm_road[left], -1}, u.junction_id, Turn::kLeft,
                             ConnectorRole::kNormal, 7.0, false);
    u.conn[a][3] = b.connect({u.arm_road[a], 2}, {u.arm_road[right], -2}, u.junction_id, Turn::kRight,
                             ConnectorRole::kNormal, 6.0, false);
  }
  for (int a = 0; a < 4; ++a) b.mutable_lane(u.conn[a][2]).priority = 1;  // left turns yield
  b.add_polygon(SurfaceKind::kJunction, {f.apply(Vec2{hj, hj}), f.apply(Vec2{-hj, hj}), f.apply(Vec2{-hj, -hj}),
                                         f.apply(Vec2{hj, -hj})});
  // Sidewalk corners.
  for (int k = 0; k < 4; ++k) {
    const double sx = (k == 0 || k == 3) ? 1.0 : -1.0, sy = (k < 2) ? 1.0 : -1.0;
    const double e = 2.0 * w, o = e + 3.0;
    b.add_polygon(SurfaceKind::kSidewalk, {f.apply(Vec2{sx * e, sy * e}), f.apply(Vec2{sx * hj, sy * e}),
                                           f.apply(Vec2{sx * hj, sy * o}), f.apply(Vec2{sx * e, sy * o})});
  }
  // One light per approach, head over the far side of the junction; phase groups E-W / N-S.
  for (int a = 0; a < 4; ++a) {
    const Lane& l1 = b.mutable_lane({u.arm_road[a], 1});
    const Lane& l2 = b.mutable_lane({u.arm_road[a], 2});
    const double hin = l1.yaw.back();
    const Vec2 mid = 0.5 * (l1.pts.back() + l2.pts.back());
    TrafficLightSpec ls;
    ls.index = static_cast<int>(t.lights.size());
    ls.junction_id = u.junction_id;
    ls.group = a % 2;
    const Vec2 head = mid + (2.0 * hj + 1.5) * heading_vec(hin);
    ls.head = v3(head, 5.5);
    ls.yaw_deg = wrap_deg((hin + kPi) * kDegPerRad);
    ls.lanes = {l1.key, l2.key};
    const Vec2 tv = mid - 2.0 * heading_vec(hin);
    ls.trigger_location = v3(tv, 1.0);
    ls.trigger_extent = {1.5, w, 1.0};
    ls.trigger_yaw_deg = wrap_deg(hin * kDegPerRad);
    ls.own_lane = l1.key;
    u.light[a] = ls.index;
    MapTriggerVolume mtv;
    mtv.road_id = u.arm_road[a];
    mtv.type = "TrafficLight";
    mtv.parent_location = ls.head;
    for (const Lane* l : {&l1, &l2}) {
      const Vec2 e = l->pts.back(), r = right_vec(l->yaw.back()), back = e - 0.5 * heading_vec(l->yaw.back());
      for (const Vec2& q : {Vec2(e - 0.4 * l->width * r), Vec2(e + 0.4 * l->width * r),
                            Vec2(back + 0.4 * l->width * r), Vec2(back - 0.4 * l->width * r)})
        mtv.points.push_back(v3(q, 0.0));
    }
    t.trigger_volumes.push_back(std::move(mtv));
    t.lights.push_back(ls);
    b.mutable_lane(l1.key).light_id = ls.index;
    b.mutable_lane(l2.key).light_id = ls.index;
    b.add_stop_line({{u.arm_road[a], 1}, {u.arm_road[a], 2}});
  }
  // Speed-limit signs on the inbound side of every arm, 60 m before the junction.
  for (int a = 0; a < 4; ++a) {
    const Lane& l2 = b.mutable_lane({u.arm_road[a], 2});
    const Pose2 q = l2.pose_at(l2.length() - 60.0);
    SignSpec s;
    s.index = static_cast<int>(t.signs.size());
    s.type_id = "traffic.speed_limit.40";
    s.location = v3(q.p + (w / 2.0 + 1.5) * right_vec(q.yaw), 2.1);
    s.yaw_deg = wrap_deg(q.yaw * kDegPerRad - 90.0);
    s.extent = {0.34, 0.04, 0.34};
    const Lane& l1 = b.mutable_lane({u.arm_road[a], 1});
    s.trigger_location = v3(0.5 * (q.p + l1.pose_at(l1.length() - 60.0).p), 0.9);
    s.trigger_extent = {w, 0.32, 0.7};
    s.trigger_yaw_deg = wrap_deg(q.yaw * kDegPerRad + 90.0);
    s.own_lane = l2.key;
    t.signs.push_back(s);
  }
}

void build_tjunction(Builder& b, Town& t, const TownParams& tp, const Frame& f) {
  TSite& ts = t.tjunction;
  const double w = tp.w_t;
  ts.lane_width = w;
  ts.junction_id = b.next_junction();
  const double hj = w + 6.0;
  const double v = 11.1;
  const std::vector<LaneSpec> specs = {{-1, w}, {1, w}};
  ts.east_road = b.add_road(f.apply(Pose2{{hj, 0.0}, 0.0}), {{220.0, 0.0}, {80.0, tp.east_kappa}, {100.0, 0.0}},
                            specs, v, true);
  ts.west_road = b.add_road(f.apply(Pose2{{-hj, 0.0}, kPi}), {{300.0, 0.0}}, specs, v, true);
  ts.stem_road = b.add_road(f.apply(Pose2{{0.0, hj}, kPi / 2.0}), {{70.0, 0.0}, {60.0, tp.stem_kappa}, {80.0, 0.0}},
                            specs, v, true);
  const int j = ts.junction_id;
  ts.e_to_w = b.connect({ts.east_road, 1}, {ts.west_road, -1}, j, Turn::kStraight, ConnectorRole::kNormal, v, false);
  ts.w_to_e = b.connect({ts.west_road, 1}, {ts.east_road, -1}, j, Turn::kStraight, ConnectorRole::kNormal, v, false);
  ts.w_to_stem = b.connect({ts.west_road, 1}, {ts.stem_road, -1}, j, Turn::kRight, ConnectorRole::kNormal, 6.0, false);
  ts.e_to_stem = b.connect({ts.east_road, 1}, {ts.stem_road, -1}, j, Turn::kLeft, ConnectorRole::kNormal, 7.0, false);
  ts.stem_to_e = b.connect({ts.stem_road, 1}, {ts.east_road, -1}, j, Turn::kRight, ConnectorRole::kNormal, 6.0, false);
  ts.stem_to_w = b.connect({ts.stem_road, 1}, {ts.west_road, -1}, j, Turn::kLeft, ConnectorRole::kNormal, 7.0, false);
  b.mutable_lane(ts.e_to_stem).priority = 1;  // left turn off the main road yields to oncoming
  b.mutable_lane(ts.stem_to_e).priority = 2;  // the stem (stop sign) yields to everything
  b.mutable_lane(ts.stem_to_w).priority = 2;
  b.add_polygon(SurfaceKind::kJunction,
                {f.apply(Vec2{hj, -w}), f.apply(Vec2{hj, hj}), f.apply(Vec2{-hj, hj}), f.apply(Vec2{-hj, -w})});
  b.add_polygon(SurfaceKind::kSidewalk, {f.apply(Vec2{hj, -w}), f.apply(Vec2{-hj, -w}), f.apply(Vec2{-hj, -w - 3.0}),
                                         f.apply(Vec2{hj, -w - 3.0})});
  // Stop sign on the stem approach.
  const Lane& stem_in = b.mutable_lane({ts.stem_road, 1});
  const double hin = stem_in.yaw.back();
  const Vec2 end = stem_in.pts.back();
  SignSpec s;
  s.index = static_cast<int>(t.signs.size());
  s.type_id = "traffic.stop";
  s.stop = true;
  s.location = v3(end + (w / 2.0 + 1.2) * right_vec(hin) - 0.5 * heading_vec(hin), 1.9);
  s.yaw_deg = wrap_deg(hin * kDegPerRad + 180.0);
  s.extent = {0.05, 0.42, 0.42};
  s.trigger_location = v3(end - 2.0 * heading_vec(hin), 0.9);
  s.trigger_extent = {1.6, w / 2.0, 1.0};
  s.trigger_yaw_deg = wrap_deg(hin * kDegPerRad);
  s.lanes = {stem_in.key};
  s.own_lane = stem_in.key;
  ts.stop_sign = s.index;
  b.mutable_lane(stem_in.key).stop_sign_id = s.index;
  MapTriggerVolume mtv;
  mtv.road_id = ts.stem_road;
  mtv.type = "StopSign";
  mtv.parent_location = s.location;
  const double m = std::max(s.trigger_extent.x(), s.trigger_extent.y());  // §4: both half-extents = max(ext.x, ext.y)
  mtv.points = rect_points(end - 2.0 * heading_vec(hin), m, m, hin, 0.0);
  t.trigger_volumes.push_back(std::move(mtv));
  t.signs.push_back(s);
  t.scene.stop_signs.push_back({s.location, s.yaw_deg});
  b.add_stop_line({stem_in.key});
}

void build_highway(Builder& b, Town& t, const TownParams& tp, const Frame& f) {
  HighwaySite& h = t.highway;
  const double w = tp.w_hw;
  h.lane_width = w;
  const double v_hw = 22.2, v_ramp = 15.0;
  const std::vector<LaneSpec> three = {{-1, w}, {-2, w}, {-3, w}};
  const double lm = 100.0, l2 = 160.0, lx = 80.0;
  h.h1 = b.add_road(f.apply(Pose2{{-450.0, 0.0}, 0.0}), {{450.0, 0.0}}, three, v_hw, false);
  h.h2 = b.add_road(f.apply(Pose2{{lm, 0.0}, 0.0}), {{l2, 0.0}}, three, v_hw, false);
  const double x3 = lm + l2 + lx;
  h.h3 = b.add_road(f.apply(Pose2{{x3, 0.0}, 0.0}), {{320.0, 0.0}}, three, v_hw, false);
  // On-ramp: comes in from the right at -12 deg and straightens out 6 m right of lane -3.
  const double ramp_y = 2.5 * w + 6.0;
  const std::vector<Prim> ramp_prims = {{160.0, 0.0}, {70.0, (12.0 * kRadPerDeg) / 70.0}};
  const Pose2 rel_end = end_pose(Pose2{{0.0, 0.0}, -12.0 * kRadPerDeg}, ramp_prims);
  const Pose2 ramp_start{Vec2{0.0, ramp_y} - rel_end.p, -12.0 * kRadPerDeg};
  h.ramp_in = b.add_road(f.apply(ramp_start), ramp_prims, {{-1, w}}, v_ramp, false);
  // Exit ramp: leaves 7 m right of lane -3 heading +8 deg, then bends right.
  h.ramp_out = b.add_road(f.apply(Pose2{{x3, 2.5 * w + 7.0}, 8.0 * kRadPerDeg}),
                          {{30.0, 0.0}, {80.0, 1.0 / 200.0}, {130.0, 0.0}}, {{-1, w}}, v_ramp, false);
  h.merge_junction = b.next_junction();
  h.exit_junction = b.next_junction();
  for (int k = 0; k < 3; ++k) {
    h.merge_conn[k] = b.connect({h.h1, -(k + 1)}, {h.h2, -(k + 1)}, h.merge_junction, Turn::kStraight,
                                ConnectorRole::kNormal, v_hw, true);
  }
  h.ramp_conn = b.connect({h.ramp_in, -1}, {h.h2, -3}, h.merge_junction, Turn::kStraight, ConnectorRole::kMerge,
                          v_ramp, true);
  for (int k = 0; k < 3; ++k) {
    h.exit_through[k] = b.connect({h.h2, -(k + 1)}, {h.h3, -(k + 1)}, h.exit_junction, Turn::kStraight,
                                  ConnectorRole::kNormal, v_hw, true);
  }
  h.exit_conn = b.connect({h.h2, -3}, {h.ramp_out, -1}, h.exit_junction, Turn::kRight, ConnectorRole::kExit, v_ramp,
                          true);
  // Speed limit at the start of H1.
  const Lane& l3 = b.mutable_lane({h.h1, -3});
  const Pose2 q = l3.pose_at(80.0);
  SignSpec s;
  s.index = static_cast<int>(t.signs.size());
  s.type_id = "traffic.speed_limit.90";
  s.location = v3(q.p + (w / 2.0 + 2.0) * right_vec(q.yaw), 2.3);
  s.yaw_deg = wrap_deg(q.yaw * kDegPerRad - 90.0);
  s.extent = {0.34, 0.04, 0.34};
  s.trigger_location = v3(b.mutable_lane({h.h1, -2}).pose_at(80.0).p, 0.9);
  s.trigger_extent = {1.5 * w, 0.32, 0.7};
  s.trigger_yaw_deg = wrap_deg(q.yaw * kDegPerRad + 90.0);
  s.own_lane = l3.key;
  t.signs.push_back(s);
}

}  // namespace

const std::vector<std::string>& town_names() {
  // Town names of Bench2Drive (bench2drive-format.md §1.2).
  static const std::vector<std::string> kNames = {"Town01", "Town02", "Town03", "Town04",   "Town05", "Town06",
                                                  "Town07", "Town10HD", "Town11", "Town12", "Town13", "Town15"};
  return kNames;
}

Town build_town(const std::string& name, double step) {
  const auto& names = town_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw Error(ExitCode::kUsage, "", "town", "unknown town '" + name + "'");
  if (!(step > 0.0 && step <= 1.0)) throw Error(ExitCode::kUsage, "", "map-step", "must be in (0, 1] m");
  Town t;
  t.name = name;
  t.step = step;
  const TownParams tp = params_for(name);
  Builder b(t, step);
  build_urban(b, t, tp, compose(tp.town, {0.0, 0.0}));
  build_tjunction(b, t, tp, compose(tp.town, {1500.0, 0.0}));
  build_highway(b, t, tp, compose(tp.town, {300.0, 1100.0}));
  b.add_road_markings();
  t.finalize();
  return t;
}

}  // namespace dmoe::synth
