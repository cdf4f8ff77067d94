// Background agents: vehicles that follow a route on rails (IDM speed control
// with the shared driving logic, scripted lateral moves) and walkers that
// follow a polyline once a trigger fires.
#pragma once

#include <functional>

#include "dmoe/synth/world.h"

namespace dmoe::synth {

class VehicleAgent : public Agent {
 public:
  VehicleAgent(RoutePath path, double s0, double v0, DriveParams params, LateralProfile prof = LateralProfile());

  void plan(const World& w, double dt) override;
  void apply(World& w, double dt) override;
  const RoutePath* path() const override { return &path_; }
  double progress() const override { return s_; }
  bool merges_aggressively() const override { return params_.aggressive_merge; }

  LateralProfile& profile() { return prof_; }
  const LateralProfile& profile() const { return prof_; }
  DriveParams& params() { return params_; }
  double speed() const { return v_; }
  // While held the vehicle stays (or brakes to a stop) where it is.
  bool hold = false;
  // Forced speed (ignores the IDM) while >= 0: scripted actors.
  double forced_speed = -1.0;
  bool despawn_at_end = true;

 private:
  RoutePath path_;
  LateralProfile prof_;
  double s_, v_;
  DriveParams params_;
  DriveMemory mem_;
  double a_cmd_ = 0.0;
};

class WalkerAgent : public Agent {
 public:
  WalkerAgent(std::vector<Vec2> waypoints, double speed, std::function<bool(const World&)> start,
              bool despawn_at_end = false);
  void plan(const World& w, double dt) override;
  void apply(World& w, double dt) override;
  bool started() const { return started_; }

 private:
  std::vector<Vec2> wp_;
  double speed_;
  std::function<bool(const World&)> start_;
  bool despawn_;
  bool started_ = false;
  std::size_t next_ = 1;
};

}  // namespace dmoe::synth
