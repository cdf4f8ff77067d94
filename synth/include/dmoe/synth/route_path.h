// A drivable path: a chain of lanes (each the successor of the previous one)
// concatenated into one centre polyline with arc length s, plus a lateral
// offset profile d(s) (metres, positive = right of the path) that lane changes
// shape: the driven line is centre(s) + d(s) * right(s).
#pragma once

#include <vector>

#include "dmoe/synth/town.h"

namespace dmoe::synth {

class RoutePath {
 public:
  RoutePath() = default;
  // Throws Error(kSoftware) if a lane is not a successor of the previous one.
  RoutePath(const Town& town, std::vector<LaneKey> lanes, double spacing = 0.25);

  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  bool empty() const { return pts_.empty(); }
  Pose2 pose_at(double s) const;  // centre line, clamped
  double yaw_at(double s) const { return pose_at(s).yaw; }
  // Signed curvature (1/m, > 0 right) around s.
  double curvature_at(double s) const;

  const std::vector<LaneKey>& lanes() const { return lanes_; }
  int lane_index_at(double s) const;
  LaneKey lane_at(double s) const { return lanes_[static_cast<std::size_t>(lane_index_at(s))]; }
  double lane_begin(int i) const { return begin_[static_cast<std::size_t>(i)]; }
  double lane_end(int i) const { return begin_[static_cast<std::size_t>(i) + 1]; }
  // First lane index >= from whose lane satisfies pred, or -1.
  template <class Pred>
  int find_lane(int from, Pred pred) const {
    for (int i = std::max(0, from); i < static_cast<int>(lanes_.size()); ++i)
      if (pred(*lane_ptrs_[static_cast<std::size_t>(i)])) return i;
    return -1;
  }
  const Lane& lane_ref(int i) const { return *lane_ptrs_[static_cast<std::size_t>(i)]; }

  struct Projection {
    double s = 0.0;
    double d = 0.0;     // signed lateral offset, positive right
    double dist = 0.0;  // |d| to the polyline
  };
  // Nearest point of the polyline within [s_hint - window, s_hint + window].
  Projection project(const Vec2& p, double s_hint, double window) const;
  // Global search (slow; for initialisation).
  Projection project_global(const Vec2& p) const;

  const std::vector<Vec2>& points() const { return pts_; }
  const std::vector<double>& arc() const { return s_; }

 private:
  std::vector<LaneKey> lanes_;
  std::vector<const Lane*> lane_ptrs_;
  std::vector<double> begin_;  // s where each lane starts (+ total length at the end)
  std::vector<Vec2> pts_;
  std::vector<double> yaw_;
  std::vector<double> s_;
  double spacing_ = 0.25;
};

// Lateral offset profile: d0 then a sequence of smooth transitions.
class LateralProfile {
 public:
  explicit LateralProfile(double d0 = 0.0) : d0_(d0) {}
  double at(double s) const;
  // Transition from the value at s0 to d_to, ending at s1 (s1 > s0). Drops any
  // transitions that start after s0.
  void add(double s0, double s1, double d_to);
  double final_value() const { return tr_.empty() ? d0_ : tr_.back().d1; }
  // True while s lies inside a transition (from its start, inclusive).
  bool changing(double s) const;
  // End of the last transition (-inf when none).
  double last_end() const { return tr_.empty() ? -1e18 : tr_.back().s1; }
  // Direction of the transition active at s: -1 moving left, +1 right, 0 none.
  int direction_at(double s) const;

 private:
  struct Tr {
    double s0, s1, d0, d1;
  };
  double d0_;
  std::vector<Tr> tr_;
};

// The point on the driven line at s, and its heading.
Pose2 offset_pose(const RoutePath& path, const LateralProfile& prof, double s);

}  // namespace dmoe::synth
