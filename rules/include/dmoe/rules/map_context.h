// An HD map prepared for the rules: the map, its lane index, and the lane
// graph resolved to centre segments (successors from `Topology`, predecessors
// by inverting it), with walks along a lane to the next junction ahead or the
// last one behind (bench2drive-format.md §4: every centre point carries an
// is_junction flag).
#pragma once

#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "dmoe/dataset/hd_map.h"
#include "dmoe/dataset/lane_index.h"

namespace dmoe::rules {

// Where a walk along the lane found the junction.
struct JunctionSearch {
  bool in_junction = false;                             // the start point itself is a junction point
  std::optional<double> ahead;                          // arc length to the first junction point ahead
  std::optional<double> behind;                         // arc length back to the last junction point behind
  const dataset::LaneSegment* ahead_segment = nullptr;  // segment holding that point
  const dataset::LaneSegment* behind_segment = nullptr;
  dataset::MapPoint ahead_point, behind_point;
};

// The closest point of a lane polyline to a query point, found by walking it.
struct LaneProjection {
  double distance = 0;     // query to the polyline, m
  double lateral = 0;      // + right of the lane's driving direction
  double along = 0;        // arc length from the walk's start point (negative behind), m
  double overshoot = 0;    // how far the query lies beyond the walked stretch's ends (0 inside), m
  double heading_deg = 0;  // lane direction at the projection
};

class MapContext {
 public:
  // Takes the map (centre lines are all the rules need; marking points may be
  // dropped at load time) and builds the index and the lane graph.
  explicit MapContext(dataset::HdMap map, const dataset::LaneIndexOptions& options = {});
  ~MapContext();
  MapContext(const MapContext&) = delete;
  MapContext& operator=(const MapContext&) = delete;

  const dataset::HdMap& map() const { return *map_; }
  const dataset::LaneIndex& index() const { return *index_; }
  const std::string& source() const { return map_->source; }

  // Centre segments that follow / precede a centre segment (first point within
  // 1 m of its last point, or the nearest one of the linked lane within 5 m).
  const std::vector<const dataset::LaneSegment*>& successors(const dataset::LaneSegment* s) const;
  const std::vector<const dataset::LaneSegment*>& predecessors(const dataset::LaneSegment* s) const;
  dataset::LaneKey key_of(const dataset::LaneSegment* s) const;

  // Walks from a point of a segment (edge index and position on it, as in
  // LaneHit) forward up to max_ahead and backward up to max_behind metres,
  // following the first successor / predecessor at segment ends.
  JunctionSearch find_junction(const dataset::LaneSegment* seg, std::uint32_t edge, double t,
                               double max_ahead, double max_behind) const;

  // Projects (qx, qy) onto the lane through `seg` (following the first
  // successor / predecessor) within max_behind .. max_ahead metres of arc from
  // point `edge`. nullopt when that stretch is empty.
  std::optional<LaneProjection> project_along(const dataset::LaneSegment* seg, std::uint32_t edge, double qx,
                                              double qy, double max_behind, double max_ahead) const;

 private:
  std::unique_ptr<dataset::HdMap> map_;
  std::unique_ptr<dataset::LaneIndex> index_;
  struct Links {
    dataset::LaneKey key;
    std::vector<const dataset::LaneSegment*> next, prev;
  };
  std::unordered_map<const dataset::LaneSegment*, Links> links_;
  std::vector<const dataset::LaneSegment*> empty_;
};

}  // namespace dmoe::rules
