// A spatial index over the HD map's lane centre lines (Center segments,
// bench2drive-format.md §4) for "which lane am I on" queries.
//
// Method: every centre polyline is cut into chunks of at most `chunk_length`
// metres of arc (long edges are split into sub-edges); a nanoflann kd-tree
// holds one representative point per chunk (its bounding-box centre), and
// R = the largest distance from a representative to its chunk's geometry.
// A query walks the tree with a custom result set whose search radius shrinks
// to (best exact distance so far + R), evaluating each candidate chunk exactly
// by projection onto its edges (a per-chunk radius skips hopeless chunks).
// Results are therefore those of a brute-force projection onto every edge:
// bit-identical to nearest_brute_force() (same arithmetic, same tie-break:
// smallest distance, then lowest segment ordinal, then lowest edge index), and
// equal to any independent scan up to floating rounding.
//
// Measured (bench/lane_index_bench.cpp, 8.4 M centre points, shared 2-core
// box): ~250 k nearest queries/s vs ~22/s for the linear scan; build 0.3 s.
//
// Conventions (CARLA world frame, left-handed, z up, §2.1): headings are yaw
// in degrees, atan2(dy, dx) of the polyline edge in the centre line's point
// order — which is the lane's driving direction (points come from
// waypoint.next()). The lateral offset is the signed perpendicular distance
// from the lane centre, POSITIVE TO THE RIGHT of the driving direction:
// lateral = dx_dir * (qy - py) - dy_dir * (qx - px); e.g. a lane heading +x
// (yaw 0) has +y on its right. Queries are 2D (x, y); z is reported, and an
// optional z window helps on overpasses.
//
// The index keeps a pointer to the HdMap: the map must outlive it and stay
// unchanged.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "dmoe/dataset/hd_map.h"

namespace dmoe::dataset {

struct LaneIndexOptions {
  double chunk_length = 0.5;  // metres of centre line per kd-tree entry
  // Skip a Center segment identical to an earlier one of the same lane (v0.0.3
  // duplicated lane lists, B2D issue #149) when the map was loaded without dedupe.
  bool dedupe = true;
};

struct LaneQuery {
  double x = 0, y = 0;
  double max_distance = 10.0;  // metres; nothing farther is returned
  // Prefer lanes whose heading is within ±heading_tolerance_deg of this one.
  std::optional<double> heading_deg;
  double heading_tolerance_deg = 45.0;
  // With a heading: true -> only matching lanes; false -> fall back to the
  // nearest lane of any heading when none matches within max_distance.
  bool strict_heading = false;
  // Only lane points whose z is within max_dz of this (e.g. ego z on bridges).
  std::optional<double> z;
  double max_dz = 3.0;
};

struct LaneHit {
  LaneKey lane;                // (road_id, lane_id)
  std::uint32_t segment = 0;   // index in the lane's segment list (HdMap order)
  std::uint32_t segment_ordinal = 0;  // index of the centre segment in the whole index
  std::uint32_t point_index = 0;      // the nearer end of the closest edge
  std::uint32_t edge = 0;             // closest edge: points [edge, edge + 1]
  double t = 0;                       // position on that edge, 0..1
  double distance = 0;                // metres, 2D
  double x = 0, y = 0, z = 0;         // closest point on the centre line
  bool is_junction = false;           // flag of point_index
  double heading_deg = 0;             // lane heading at the hit, (-180, 180]
  double dir_x = 1, dir_y = 0;        // unit driving direction at the hit
  double lateral_offset = 0;          // + right of the driving direction (see above)
  double longitudinal_offset = 0;     // along the direction; non-zero only beyond the ends
  std::optional<LaneKey> left, right;  // the segment's Left / Right
  std::vector<LaneKey> successors;     // the segment's Topology
  std::optional<TopologyType> topology_type;
  bool heading_matched = true;  // false when a heading filter fell back to any lane
  std::optional<double> heading_error_deg;  // query heading - lane heading, in (-180, 180]
  const LaneSegment* segment_ptr = nullptr;  // into the HdMap
};

// One centre-line vertex near a point.
struct LanePointHit {
  LaneKey lane;
  std::uint32_t segment = 0;
  std::uint32_t segment_ordinal = 0;
  std::uint32_t point_index = 0;
  double distance = 0;
  bool is_junction = false;
};

class LaneIndex {
 public:
  explicit LaneIndex(const HdMap& map, const LaneIndexOptions& options = {});
  ~LaneIndex();
  LaneIndex(LaneIndex&&) noexcept;
  LaneIndex& operator=(LaneIndex&&) noexcept;

  // The closest centre-line point (projection onto the polylines).
  std::optional<LaneHit> nearest(const LaneQuery& q) const;
  std::optional<LaneHit> nearest(double x, double y, double max_distance = 10.0) const;
  // Same answers by a linear scan over every edge (the benchmark baseline).
  std::optional<LaneHit> nearest_brute_force(const LaneQuery& q) const;

  // Every centre-line vertex within r of (x, y), sorted by distance (ties by
  // segment ordinal, point index).
  std::vector<LanePointHit> points_within(double x, double y, double r) const;
  // The closest point of every centre segment within r, sorted by distance.
  std::vector<LaneHit> lanes_within(double x, double y, double r) const;

  // Heading helpers (degrees): difference folded into [0, 180]; lanes run the
  // same way when it is below tolerance_deg, opposite when above
  // 180 - tolerance_deg.
  static double heading_difference_deg(double a, double b);
  static double wrap_deg(double a);  // into (-180, 180]
  static bool same_direction(double heading_a, double heading_b, double tolerance_deg = 90.0);
  static bool opposite_direction(double heading_a, double heading_b, double tolerance_deg = 90.0);
  static bool opposite_direction(const LaneHit& a, const LaneHit& b, double tolerance_deg = 90.0) {
    return opposite_direction(a.heading_deg, b.heading_deg, tolerance_deg);
  }

  std::size_t segment_count() const;   // centre segments indexed
  std::size_t vertex_count() const;    // centre-line points indexed
  std::size_t chunk_count() const;     // kd-tree entries
  std::size_t skipped_duplicates() const;
  std::size_t skipped_invalid() const;  // centre segments with non-finite x/y, not indexed
  double chunk_radius() const;         // R above, metres
  const HdMap& map() const { return *map_; }

 private:
  struct Impl;
  const HdMap* map_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dmoe::dataset
