// Highway scenarios: a vehicle cutting in (from the on-ramp on the right, or
// from the left lane), merging from the on-ramp into slow traffic, taking the
// exit (two lane changes to the right first), sequential lane changes, and
// yielding to an emergency vehicle approaching from behind.
#include <cmath>

#include "scenarios_internal.h"
#include "synth_math.h"

namespace dmoe::synth::scenarios {
namespace {

DriveParams cruise(double v) {
  DriveParams p;
  p.cruise = v;
  return p;
}

// The main-line route of lane -k from H1 to H3.
std::vector<LaneKey> main_route(const HighwaySite& h, int k) {
  return {{h.h1, -k}, h.merge_conn[k - 1], {h.h2, -k}, h.exit_through[k - 1], {h.h3, -k}};
}

class HighwayCutIn : public Scenario {
 public:
  std::vector<std::string> intended() const override {
    return {from_left_ ? "cut_in_from_left" : "cut_in_from_right"};
  }

  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const HighwaySite& h = b.town.highway;
    const double w = h.lane_width;
    from_left_ = r.chance(0.4);
    ExpertConfig cfg;
    cfg.cruise = r.uniform(14.0, 16.0);
    cfg.lane_width = w;
    cfg.yield_emergency = false;
    const double h1_len = b.town.lane({h.h1, -3}).length();
    if (!from_left_) {
      // The ego reaches the merge point (start of H2) after ~8 s; the ramp car gets there ~1.3 s earlier.
      const double s0 = h1_len - r.uniform(15.0, 30.0);
      const double v0 = cfg.cruise * 0.95;
      b.spawn_ego(main_route(h, 3), s0, v0, cfg);
      const double merge_len = b.town.lane(h.merge_conn[2]).length();
      const double d_ego = (h1_len - s0) + merge_len;
      const double v_cut = r.uniform(11.0, 13.0);
      const double d_cut = v_cut * (d_ego / cfg.cruise - r.uniform(1.1, 1.6));
      const std::vector<LaneKey> cut_route = {{h.ramp_in, -1}, h.ramp_conn, {h.h2, -3}, h.exit_through[2], {h.h3, -3}};
      const double ramp_len = b.town.lane({h.ramp_in, -1}).length() + b.town.lane(h.ramp_conn).length();
      DriveParams p = cruise(v_cut);
      p.aggressive_merge = true;
      cutter_ = b.spawn_vehicle(b.random_vehicle(false), cut_route, ramp_len - d_cut, v_cut, p);
      highway_background(b, {{h.h1, -3}}, 0.8);
      b.clear_box(b.lane_pose({h.h1, -3}, s0), 30.0, 60.0, 0.5 * w + 1.0);
    } else {
      const double s0 = r.uniform(120.0, 200.0);
      b.spawn_ego(main_route(h, 3), s0, cfg.cruise, cfg);
      highway_background(b, {{h.h1, -3}, {h.h1, -2}}, 0.8);
      b.clear_box(b.lane_pose({h.h1, -3}, s0), 40.0, 80.0, 1.5 * w + 1.0);
      const double v_cut = cfg.cruise + r.uniform(1.0, 2.0);
      cutter_ = b.spawn_vehicle(b.random_vehicle(false), main_route(h, 2), s0 + r.uniform(2.0, 6.0), v_cut, cruise(v_cut));
      const int cut = cutter_;
      const double t_cut = r.uniform(1.8, 2.6);
      const double len = r.uniform(18.0, 24.0);
      b.world.on_step([cut, t_cut, len, w, done = false](World& wd) mutable {
        if (done || wd.time() < t_cut) return;
        auto* ag = dynamic_cast<VehicleAgent*>(wd.agent_of(cut));
        if (!ag) return;
        ag->profile().add(ag->progress(), ag->progress() + len, w);
        done = true;
      });
    }
    roles.push_back({"cut_in_vehicle", {cutter_}});
  }

  std::optional<Activity> override_label(const World& w, const ExpertDriver& ego) const override {
    if (cutter_ < 0) return std::nullopt;
    const Actor& c = w.actor(cutter_);
    const Actor& e = w.ego();
    if (!c.alive) return std::nullopt;
    const auto* ag = dynamic_cast<const VehicleAgent*>(w.agent_of(cutter_));
    if (!ag) return std::nullopt;
    const Vec2 rel = c.pos - e.pos;
    const double along = rel.dot(heading_vec(e.yaw));
    const double side = rel.dot(right_vec(e.yaw));
    bool cutting;
    if (from_left_) {
      cutting = ag->profile().changing(ag->progress()) && along > -3.0 && along < 35.0;
    } else {
      const Lane& l = ag->path()->lane_ref(ag->path()->lane_index_at(ag->progress()));
      cutting = l.role == ConnectorRole::kMerge && along > -5.0 && along < 40.0 && side > 0.6;
    }
    if (!cutting) return std::nullopt;
    (void)ego;
    Activity a;
    a.maneuver = from_left_ ? "cut_in_from_left" : "cut_in_from_right";
    a.actors = {cutter_};
    return a;
  }

 private:
  bool from_left_ = false;
  int cutter_ = -1;
};

class MergerIntoSlowTraffic : public Scenario {
 public:
  std::vector<std::string> intended() const override { return {"merge_into_highway"}; }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const HighwaySite& h = b.town.highway;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(11.0, 12.5);
    cfg.lane_width = h.lane_width;
    const std::vector<LaneKey> route = {{h.ramp_in, -1}, h.ramp_conn, {h.h2, -3}, h.exit_through[2], {h.h3, -3}};
    const double ramp_len = b.town.lane({h.ramp_in, -1}).length();
    b.spawn_ego(route, ramp_len - r.uniform(10.0, 25.0), r.uniform(9.0, 11.0), cfg);
    highway_background(b, {{h.h1, -3}}, 0.7);
    // A slow queue on the right lane, spread around the merge point.
    const double h1_len = b.town.lane({h.h1, -3}).length();
    const double v_slow = r.uniform(3.5, 5.5);
    std::vector<int> slow;
    double s = h1_len - r.uniform(50.0, 60.0);
    for (int k = 0; k < 9; ++k) {
      slow.push_back(b.spawn_vehicle(b.random_vehicle(false), main_route(h, 3), s, v_slow, cruise(v_slow)));
      s += r.uniform(13.0, 17.0);
    }
    roles.push_back({"slow_traffic", slow});
  }
};

class HighwayExit : public Scenario {
 public:
  std::vector<std::string> intended() const override { return {"lane_change_right_same_direction", "exit_highway"}; }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const HighwaySite& h = b.town.highway;
    const double w = h.lane_width;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(12.5, 14.0);
    cfg.lane_width = w;
    const double s0 = r.uniform(2.0, 6.0);
    cfg.lane_changes = {{s0 + 6.0, s0 + 35.0, +1}, {s0 + 42.0, s0 + 75.0, +1}};
    const std::vector<LaneKey> route = {{h.h2, -3}, h.exit_conn, {h.ramp_out, -1}};
    b.spawn_ego(route, s0, cfg.cruise, cfg, LateralProfile(-2.0 * w));
    highway_background(b, {{h.h1, -3}}, 0.8);
    b.clear_box(b.lane_pose({h.h2, -1}, s0), 25.0, 30.0, 2.5 * w);
    // Traffic on the lanes to cross, with gaps.
    std::vector<int> others;
    const double h1_len = b.town.lane({h.h1, -2}).length() + b.town.lane(h.merge_conn[1]).length();
    others.push_back(b.spawn_vehicle(b.random_vehicle(false), main_route(h, 2), h1_len + s0 + r.uniform(28.0, 40.0),
                                     12.0, cruise(12.5)));
    others.push_back(b.spawn_vehicle(b.random_vehicle(false), main_route(h, 3), h1_len + s0 - r.uniform(30.0, 45.0),
                                     12.0, cruise(12.0)));
    roles.push_back({"lane_traffic", others});
  }
};

class SequentialLaneChange : public Scenario {
 public:
  std::vector<std::string> intended() const override {
    return {left_ ? "lane_change_left_same_direction" : "lane_change_right_same_direction"};
  }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const HighwaySite& h = b.town.highway;
    const double w = h.lane_width;
    left_ = r.chance(0.5);
    ExpertConfig cfg;
    cfg.cruise = r.uniform(12.0, 15.0);
    cfg.lane_width = w;
    const double s0 = r.uniform(40.0, 120.0);
    const int dir = left_ ? -1 : +1;
    cfg.lane_changes = {{s0 + 12.0, s0 + 90.0, dir}, {s0 + 70.0, s0 + 170.0, dir}};
    // Base route on the target lane, starting two lanes away.
    const int k = left_ ? 1 : 3;
    b.spawn_ego(main_route(h, k), s0, cfg.cruise, cfg, LateralProfile(left_ ? 2.0 * w : -2.0 * w));
    highway_background(b, {}, 0.8);
    b.clear_box(b.lane_pose({h.h1, -2}, s0), 25.0, 40.0, 2.5 * w);
  }

 private:
  bool left_ = true;
};

class YieldToEmergency : public Scenario {
 public:
  std::vector<std::string> intended() const override {
    return {side_right_ ? "yield_emergency_from_back_right" : "yield_emergency_from_back_left"};
  }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const HighwaySite& h = b.town.highway;
    const double w = h.lane_width;
    // Ego in lane -3 (rightmost): moves left, the EV passes on its right. Else it moves right.
    const int k = r.chance(0.4) ? 3 : r.range_modulo(1, 2);
    side_right_ = k == 3;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(11.0, 13.0);
    cfg.lane_width = w;
    const double s0 = r.uniform(110.0, 170.0);
    b.spawn_ego(main_route(h, k), s0, cfg.cruise, cfg);
    highway_background(b, {}, 0.6);
    b.clear_box(b.lane_pose({h.h1, -2}, s0), 80.0, 40.0, 2.5 * w);
    const Blueprint& evb = r.pick_modulo(emergency_vehicles());
    const double v_ev = r.uniform(19.0, 22.0);
    const int ev = b.spawn_vehicle(evb, main_route(h, k), s0 - r.uniform(40.0, 55.0), v_ev, cruise(v_ev + 1.0));
    roles.push_back({"emergency_vehicle", {ev}});
  }

 private:
  bool side_right_ = false;
};

}  // namespace

std::unique_ptr<Scenario> highway_cut_in() { return std::make_unique<HighwayCutIn>(); }
std::unique_ptr<Scenario> merger_into_slow_traffic() { return std::make_unique<MergerIntoSlowTraffic>(); }
std::unique_ptr<Scenario> highway_exit() { return std::make_unique<HighwayExit>(); }
std::unique_ptr<Scenario> lane_change() { return std::make_unique<SequentialLaneChange>(); }
std::unique_ptr<Scenario> yield_to_emergency_vehicle() { return std::make_unique<YieldToEmergency>(); }

}  // namespace dmoe::synth::scenarios
