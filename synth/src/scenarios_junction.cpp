// Junction scenarios on the urban 4-way signalised junction and the T
// junction with a stop sign: unprotected left turns (yield to oncoming
// traffic), right turns, stopping at a red light and at a stop sign.
#include "scenarios_internal.h"

namespace dmoe::synth::scenarios {
namespace {

DriveParams cruise(double v) {
  DriveParams p;
  p.cruise = v;
  return p;
}

// SignalizedJunctionLeftTurn / RightTurn and VanillaSignalizedTurnEncounterRedLight.
class SignalizedTurn : public Scenario {
 public:
  enum class Kind { kLeft, kRight, kRedLight };
  explicit SignalizedTurn(Kind k) : kind_(k) {}

  std::vector<std::string> intended() const override {
    switch (kind_) {
      case Kind::kLeft: return {"turn_left_in_junction"};
      case Kind::kRight: return {"turn_right_in_junction"};
      case Kind::kRedLight: return {"stop_at_light"};
    }
    return {};
  }

  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const UrbanSite& u = b.town.urban;
    const int a = r.range_modulo(0, 3);
    const bool left = kind_ == Kind::kLeft || (kind_ == Kind::kRedLight && r.chance(0.4));
    const LaneKey in = inbound(u, a, left ? 1 : 2);
    const LaneKey conn = u.conn[a][left ? 2 : 3];
    const LaneKey out = left ? outbound(u, a + 1, 1) : outbound(u, a + 3, 2);
    const std::vector<LaneKey> route = {in, conn, out};
    const double len = b.town.lane(in).length();
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.0, 9.5);
    cfg.lane_width = u.lane_width;
    const double to_line = kind_ == Kind::kRedLight ? r.uniform(28.0, 38.0) : r.uniform(38.0, 52.0);
    b.spawn_ego(route, len - to_line, r.uniform(6.0, 8.0), cfg);
    const int light = u.light[a];
    if (kind_ == Kind::kRedLight) {
      b.green_from(light, r.uniform(6.5, 8.0), 12.0);
    } else {
      b.green_from(light, -3.0, 16.0);
    }
    const int opp = a + 2;
    std::set<LaneKey> quiet = {in, inbound(u, a, left ? 2 : 1)};
    if (left) {
      quiet.insert(inbound(u, opp, 1));
      quiet.insert(inbound(u, opp, 2));
    }
    if (kind_ == Kind::kRedLight) {
      quiet.insert(inbound(u, a + 1, 2));
      quiet.insert(inbound(u, a + 3, 2));
    }
    urban_background(b, quiet, 0.8);
    b.clear_box(b.lane_pose(in, len - to_line), 15.0, to_line + 5.0, 0.5 * u.lane_width);
    if (kind_ == Kind::kLeft) {
      // Oncoming through traffic the ego has to let pass before turning.
      std::vector<int> oncoming;
      for (int k = 1; k <= 2; ++k) {
        const LaneKey oin = inbound(u, opp, k);
        const double olen = b.town.lane(oin).length();
        const std::vector<LaneKey> oroute = {oin, u.conn[((opp % 4) + 4) % 4][k - 1], outbound(u, a, k)};
        const double d1 = r.uniform(18.0, 32.0) + (k - 1) * r.uniform(12.0, 22.0);
        oncoming.push_back(b.spawn_vehicle(b.random_vehicle(), oroute, olen - d1, 8.0, cruise(r.uniform(8.0, 9.0))));
      }
      roles.push_back({"oncoming", oncoming});
    } else if (kind_ == Kind::kRight) {
      // A car ahead turning the same way.
      const int lead = b.spawn_vehicle(b.random_vehicle(false), route, len - to_line + r.uniform(14.0, 20.0), 7.0,
                                       cruise(8.0));
      roles.push_back({"leader", {lead}});
    } else {
      // Cross traffic passes in front while the ego waits.
      std::vector<int> cross;
      for (int side : {1, 3}) {
        const LaneKey cin = inbound(u, a + side, 2);
        const double clen = b.town.lane(cin).length();
        const int ca = ((a + side) % 4 + 4) % 4;
        cross.push_back(b.spawn_vehicle(b.random_vehicle(), {cin, u.conn[ca][1], outbound(u, ca + 2, 2)},
                                        clen - r.uniform(10.0, 25.0), 8.0, cruise(9.0)));
      }
      roles.push_back({"cross_traffic", cross});
    }
  }

 private:
  Kind kind_;
};

// NonSignalizedJunctionLeftTurn and VanillaNonSignalizedTurnEncounterStopsign on the T junction.
class TJunctionTurn : public Scenario {
 public:
  explicit TJunctionTurn(bool stop_sign) : stop_sign_(stop_sign) {}

  std::vector<std::string> intended() const override {
    return {stop_sign_ ? "stop_at_sign" : "turn_left_in_junction"};
  }

  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const TSite& t = b.town.tjunction;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.0, 9.5);
    cfg.lane_width = t.lane_width;
    std::set<LaneKey> quiet;
    std::vector<int> traffic;
    if (!stop_sign_) {
      // From the east arm, left into the stem; oncoming from the west goes straight.
      const LaneKey in{t.east_road, 1};
      const double len = b.town.lane(in).length();
      const double to_j = r.uniform(38.0, 52.0);
      b.spawn_ego({in, t.e_to_stem, {t.stem_road, -1}}, len - to_j, r.uniform(6.0, 8.0), cfg);
      const LaneKey win{t.west_road, 1};
      const double wlen = b.town.lane(win).length();
      double d = r.uniform(15.0, 28.0);
      for (int k = 0; k < 2; ++k) {
        traffic.push_back(
            b.spawn_vehicle(b.random_vehicle(), {win, t.w_to_e, {t.east_road, -1}}, wlen - d, 8.5, cruise(r.uniform(8.5, 9.5))));
        d += r.uniform(16.0, 26.0);
      }
      quiet = {in, win};
    } else {
      const LaneKey in{t.stem_road, 1};
      const double len = b.town.lane(in).length();
      const bool left = r.chance(0.5);
      const double to_j = r.uniform(32.0, 42.0);
      if (left)
        b.spawn_ego({in, t.stem_to_w, {t.west_road, -1}}, len - to_j, r.uniform(6.0, 8.0), cfg);
      else
        b.spawn_ego({in, t.stem_to_e, {t.east_road, -1}}, len - to_j, r.uniform(6.0, 8.0), cfg);
      // Through traffic on the main road.
      const LaneKey win{t.west_road, 1}, ein{t.east_road, 1};
      traffic.push_back(b.spawn_vehicle(b.random_vehicle(), {win, t.w_to_e, {t.east_road, -1}},
                                        b.town.lane(win).length() - r.uniform(45.0, 70.0), 9.0, cruise(9.0)));
      traffic.push_back(b.spawn_vehicle(b.random_vehicle(), {ein, t.e_to_w, {t.west_road, -1}},
                                        b.town.lane(ein).length() - r.uniform(60.0, 90.0), 9.0, cruise(9.0)));
      quiet = {in, win, ein};
    }
    roles.push_back({"crossing_traffic", traffic});
    tjunction_background(b, quiet, 0.7);
  }

 private:
  bool stop_sign_;
};

}  // namespace

std::unique_ptr<Scenario> signalized_left_turn() { return std::make_unique<SignalizedTurn>(SignalizedTurn::Kind::kLeft); }
std::unique_ptr<Scenario> signalized_right_turn() {
  return std::make_unique<SignalizedTurn>(SignalizedTurn::Kind::kRight);
}
std::unique_ptr<Scenario> red_light_turn() { return std::make_unique<SignalizedTurn>(SignalizedTurn::Kind::kRedLight); }
std::unique_ptr<Scenario> non_signalized_left_turn() { return std::make_unique<TJunctionTurn>(false); }
std::unique_ptr<Scenario> stop_sign_turn() { return std::make_unique<TJunctionTurn>(true); }

}  // namespace dmoe::synth::scenarios
