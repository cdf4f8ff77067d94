// Rule "emergency_vehicle" (paper rule 4): the camera facing the nearest
// approaching emergency vehicle (camera.emergency_vehicle).
#include <cmath>

#include "camera_rule_state.h"
#include "dmoe/dataset/scenario_types.h"

namespace dmoe::rules::detail {

using dataset::BoundingBox;
using dataset::BoxClass;
using dataset::Vec2;

RuleOutcome rule_emergency(State& s, Evidence& ev) {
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

}  // namespace dmoe::rules::detail
