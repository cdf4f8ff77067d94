// The drivemoe7 active-part detectors that are not camera rules
// (skills.active_part): hazard_ahead and traffic_control.
#include <cmath>
#include <string>

#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::BoundingBox;
using dataset::BoxClass;

bool hazard_ahead(const State& s) {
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

bool traffic_control(const State& s) {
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

}  // namespace dmoe::rules::detail
