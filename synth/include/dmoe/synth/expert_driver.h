// The expert ego driver: pure pursuit on the driven line (route centre +
// lateral profile) with a kinematic bicycle model, IDM speed keeping with the
// shared hazard logic (lights, stop signs, yield rules, merges, obstacles,
// walkers), and a decision layer for lane changes: planned route lane
// changes, overtaking stationary obstacles through a same-direction lane or
// the opposing lane (gap acceptance), yielding to an emergency vehicle
// approaching from behind, leaving a parking spot.
//
// The maneuver it is executing is exposed per step for the truth sidecar.
#pragma once

#include <string>
#include <vector>

#include "dmoe/synth/world.h"

namespace dmoe::synth {

struct PlannedLaneChange {
  double s_min = 0.0;     // earliest route s to start
  double s_latest = 1e9;  // slow down past this s while waiting for a gap
  int direction = -1;     // -1 left, +1 right
};

struct ExpertConfig {
  double cruise = 9.0;
  double lane_width = 3.5;
  bool overtake_same = false;      // pass stationary obstacles via a same-direction lane
  bool overtake_opposite = false;  // ... via the opposing lane
  bool yield_emergency = true;
  bool parking_exit = false;  // starts parked at the profile's initial offset
  std::vector<PlannedLaneChange> lane_changes;
};

struct Activity {
  std::string maneuver = "lane_follow";
  std::vector<int> actors;  // actor indices involved
  std::vector<int> lights;  // traffic-light indices (Town::lights) involved
  std::vector<int> signs;   // sign indices (Town::signs) involved
  bool opposite_lane = false;  // the maneuver occupies the opposing lane (two-way overtakes)
};

class ExpertDriver : public Agent {
 public:
  ExpertDriver(RoutePath path, LateralProfile prof, double s0, ExpertConfig cfg, DriveParams params);

  void plan(const World& w, double dt) override;
  void apply(World& w, double dt) override;
  const RoutePath* path() const override { return &path_; }
  double progress() const override { return s_; }

  const Activity& activity() const { return activity_; }
  const LateralProfile& profile() const { return prof_; }
  const ExpertConfig& config() const { return cfg_; }
  const Hazard& binding_hazard() const { return binding_; }
  double wheel_angle() const { return delta_; }
  bool should_brake() const;
  bool only_ap_brake() const;
  // Route-level lane changes actually started: (start s, end s, direction).
  struct ChangeRecord {
    double s0, s1;
    int direction;
  };
  const std::vector<ChangeRecord>& planned_changes_done() const { return changes_done_; }

 private:
  enum class Phase : std::uint8_t { kNone, kOut, kPass, kBack };
  enum class LaneRel : std::uint8_t { kNone, kSame, kOpposite };
  LaneRel lane_at_offset(const World& w, double s, double d) const;
  bool oncoming_clear(const World& w, double d, double pass_length) const;
  double change_length() const;
  void decide(const World& w, const std::vector<Hazard>& hz, double dt);
  void label(const World& w, double a_cmd);

  RoutePath path_;
  LateralProfile prof_;
  double s_;
  ExpertConfig cfg_;
  DriveParams params_;
  DriveMemory mem_;
  double v_ = 0.0;
  double a_cmd_ = 0.0;
  double delta_ = 0.0, delta_cmd_ = 0.0;
  double speed_cap_ = 1e9;
  Hazard binding_;
  Activity activity_;

  // Overtaking.
  Phase ot_phase_ = Phase::kNone;
  LaneRel ot_kind_ = LaneRel::kNone;
  double ot_home_ = 0.0, ot_clear_ = 0.0;
  std::vector<int> ot_obstacles_;
  // Emergency vehicle.
  int ev_actor_ = -1;
  int ev_side_ = 0;  // +1 ego moved right (EV passes on the left), -1 moved left
  bool ev_pull_aside_ = false;
  double ev_home_ = 0.0;
  bool ev_done_ = false;
  // Planned lane changes.
  std::size_t next_change_ = 0;
  int change_dir_ = 0;
  double change_end_ = -1.0;
  std::vector<ChangeRecord> changes_done_;
  // Parking exit.
  int park_phase_ = 0;  // 0 parked, 1 exiting, 2 done
  double park_time_ = 0.0;
  double time_ = 0.0;
};

}  // namespace dmoe::synth
