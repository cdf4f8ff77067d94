// The Bench2Drive HD map (`TownXX_HD_map.npz`, bench2drive-format.md §4):
// np.savez_compressed of an object array of shape (N_roads, 2) whose rows are
// (road_id, road_dict); road_dict maps OpenDRIVE lane ids (int) to lists of
// segment dicts, plus optionally 'Trigger_Volumes' (docs: 'TriggerVolumes')
// to a list of trigger-volume dicts. Read through the bounded ZipArchive and
// the safe pickle decoder (nothing is executed), validated field by field.
//
// Coordinates are exactly as on disk: CARLA/UE4 world frame (left-handed,
// metres, z up), rotations in degrees in the map's (roll, pitch, yaw) order
// (§2.1: anno uses [pitch, roll, yaw] — a different order).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/dataset/pickle.h"
#include "dmoe/dataset/zip_archive.h"

namespace dmoe::dataset {

// Segment `Type`: str(carla.LaneMarkingType) or 'Center' (§4).
enum class LaneMarkingType : std::uint8_t {
  kCenter, kBroken, kSolid, kSolidSolid, kSolidBroken, kBrokenSolid, kBrokenBroken, kBottsDots,
  kGrass, kCurb, kOther, kNone, kUnknown,
};
const char* lane_marking_type_name(LaneMarkingType t);  // the on-disk string ("NONE" for kNone)
LaneMarkingType lane_marking_type_from(std::string_view s);  // kUnknown for anything else

// `Color`: str(carla.LaneMarkingColor).
enum class LaneMarkingColor : std::uint8_t { kWhite, kYellow, kBlue, kGreen, kRed, kOther, kStandard, kUnknown };
LaneMarkingColor lane_marking_color_from(std::string_view s);

// Center-only `TopologyType` (§4: the count of is_junction changes).
enum class TopologyType : std::uint8_t {
  kJunction, kNormal, kEnterNormal, kEnterJunction, kPassNormal, kPassJunction,
  kStartJunctionMultiChange, kStartNormalMultiChange, kUnknown,
};
const char* topology_type_name(TopologyType t);
TopologyType topology_type_from(std::string_view s);

enum class TriggerType : std::uint8_t { kStopSign, kTrafficLight, kUnknown };
const char* trigger_type_name(TriggerType t);

struct LaneKey {
  std::int32_t road = 0;
  std::int32_t lane = 0;
  friend bool operator==(const LaneKey& a, const LaneKey& b) { return a.road == b.road && a.lane == b.lane; }
  friend bool operator!=(const LaneKey& a, const LaneKey& b) { return !(a == b); }
};

// One sampled point (every 0.05 m along the lane): position and rotation.
struct MapPoint {
  double x = 0, y = 0, z = 0;
  double roll = 0, pitch = 0, yaw = 0;  // degrees
};

struct LaneSegment {
  LaneMarkingType type = LaneMarkingType::kUnknown;
  std::string type_name;  // exactly as on disk
  LaneMarkingColor color = LaneMarkingColor::kUnknown;
  std::string color_name;
  std::vector<MapPoint> points;
  // Per point, for points stored as ((x,y,z),(r,p,y),is_junction) — always for
  // Center segments; empty when the points carry no flag.
  std::vector<std::uint8_t> is_junction;
  std::vector<LaneKey> topology;  // successors: driving lanes 0.05 m after the last point
  // Center only (absent on marking segments):
  std::optional<TopologyType> topology_type;
  std::string topology_type_name;
  std::optional<LaneKey> left, right;  // (None, None) on disk -> absent

  bool is_center() const { return type == LaneMarkingType::kCenter; }
};

struct Lane {
  std::int32_t id = 0;
  std::vector<LaneSegment> segments;
};

struct TriggerVolume {
  TriggerType type = TriggerType::kUnknown;
  std::string type_name;
  std::vector<std::array<double, 3>> points;  // polygon vertices, world frame
  std::array<double, 3> parent_actor_location{};  // the sign / light
};

struct Road {
  std::int32_t id = 0;
  std::vector<Lane> lanes;  // file order
  std::vector<TriggerVolume> trigger_volumes;
};

struct HdMap {
  std::string source;       // the file it was read from
  std::vector<Road> roads;  // file order
  std::size_t duplicate_segments_removed = 0;  // v0.0.3 duplicated lane lists (B2D issue #149)

  const Road* find_road(std::int32_t id) const;
  const Lane* find_lane(std::int32_t road, std::int32_t lane) const;
  const Lane* find_lane(const LaneKey& k) const { return find_lane(k.road, k.lane); }
};

struct MapLoadOptions {
  ZipLimits zip;
  PickleLimits pickle;
  std::string member = "arr.npy";  // np.savez_compressed(..., arr=...) (§4)
  // Drop a segment identical to an earlier one of the same lane (v0.0.3 maps
  // repeat their lane lists, B2D issue #149).
  bool dedupe_segments = true;
  // False keeps lane-marking segments but not their points (less memory when
  // only centre lines are needed).
  bool marking_points = true;
  // A pickle of at most this many bytes is inflated once into memory and
  // decoded there (fast); a larger one is streamed twice (little memory).
  std::uint64_t in_memory_max = kNpzInMemoryMax;
};

// Loads and validates a map. Errors: missing file -> Error(kNoInput, 66); not a
// zip, truncated, zip bomb, forbidden pickle content, wrong structure ->
// Error(kDataErr, 65) naming the file and the field path, e.g.
//   "Town01_HD_map.npz: road 67 lane -2 segment 0: Points[5]: expected tuple, got list".
HdMap load_hd_map(const std::filesystem::path& path, const MapLoadOptions& options = {});
// Builds the typed map from an already decoded pickle (the npz's arr.npy).
HdMap hd_map_from_pickle(PickleDoc& doc, const std::string& source, const MapLoadOptions& options = {});

// True when two segments hold the same type, colour, points, flags and links.
bool segments_identical(const LaneSegment& a, const LaneSegment& b);

// Summary for `dmoe inspect`: counts of roads/lanes/segments/points, segment
// type histogram, bounding box, junction share of centre points, trigger
// volumes by type.
Json json_summary(const HdMap& map);

}  // namespace dmoe::dataset
