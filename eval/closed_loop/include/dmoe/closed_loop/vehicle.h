// The ego's kinematic vehicle in the synthetic world: CARLA-style controls
// (steer, throttle, brake) move the ego actor with a kinematic bicycle model
// (the one the synth expert integrates: synth/src/expert_driver.cpp), with
// the parameters of VehicleConfig. It replaces the ego's ExpertDriver in the
// World (World::replace_agent) and, like it, exposes the route path and the
// ego's progress along it so that the other actors' yield and merge rules
// see it as a route-following vehicle.
#pragma once

#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/pid.h"
#include "dmoe/synth/world.h"

namespace dmoe::closed_loop {

class KinematicEgo : public synth::Agent {
 public:
  KinematicEgo(const VehicleConfig& c, synth::RoutePath path, double s0);
  void set_control(const Control& c) { control_ = c; }
  const Control& control() const { return control_; }
  void plan(const synth::World&, double) override {}
  void apply(synth::World& w, double dt) override;
  const synth::RoutePath* path() const override { return &path_; }
  double progress() const override { return s_; }

 private:
  VehicleConfig c_;
  synth::RoutePath path_;
  double s_;
  double wheel_ = 0.0;  // rad
  Control control_ = Control::full_brake();
};

}  // namespace dmoe::closed_loop
