#include "dmoe/dataset/hd_map.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <unordered_map>

#include "dmoe/core/error.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/dataset/npy.h"

namespace dmoe::dataset {
namespace {

struct NameMap {
  const char* name;
  LaneMarkingType type;
};
// bench2drive-format.md §4: str(carla.LaneMarkingType) values and 'Center'.
constexpr NameMap kMarkingNames[] = {
    {"Center", LaneMarkingType::kCenter},         {"Broken", LaneMarkingType::kBroken},
    {"Solid", LaneMarkingType::kSolid},           {"SolidSolid", LaneMarkingType::kSolidSolid},
    {"SolidBroken", LaneMarkingType::kSolidBroken}, {"BrokenSolid", LaneMarkingType::kBrokenSolid},
    {"BrokenBroken", LaneMarkingType::kBrokenBroken}, {"BottsDots", LaneMarkingType::kBottsDots},
    {"Grass", LaneMarkingType::kGrass},           {"Curb", LaneMarkingType::kCurb},
    {"Other", LaneMarkingType::kOther},           {"NONE", LaneMarkingType::kNone},
};

constexpr const char* kTopologyNames[] = {
    "Junction",   "Normal",       "EnterNormal", "EnterJunction", "PassNormal", "PassJunction",
    "StartJunctionMultiChange", "StartNormalMultiChange",
};

class Converter {
 public:
  Converter(PickleDoc& doc, const std::string& source, const MapLoadOptions& opt)
      : doc_(doc), source_(source), opt_(opt) {}

  HdMap run() {
    HdMap map;
    map.source = source_;
    const PyValue root = doc_.root();
    if (!root.is(PyType::kNdArray)) fail("arr", std::string("expected numpy.ndarray, got ") + py_type_name(root.type()));
    const NdArrayView a = doc_.ndarray(root);
    if (!a.is_object()) fail("arr", "expected an object array, got dtype '" + a.dtype + "'");
    std::size_t rows = 0;
    if (a.shape.size() == 1 && a.shape[0] == 0) {
      rows = 0;  // np.array(list({}.items()), dtype=object) of an empty map
    } else if (a.shape.size() == 2 && a.shape[1] == 2) {
      rows = static_cast<std::size_t>(a.shape[0]);
    } else {
      std::string s;
      for (auto d : a.shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
      fail("arr", "expected shape (N, 2) of (road_id, road_dict) rows, got (" + s + ")");
    }
    count_point_list_uses(a.data, rows);
    std::map<std::int32_t, std::size_t> seen;  // road id -> index in map.roads
    for (std::size_t r = 0; r < rows; ++r) {
      // numpy pickles object elements in logical (C) order even for Fortran arrays.
      const std::size_t i0 = 2 * r, i1 = 2 * r + 1;
      const PyValue id = doc_.at(a.data, i0), dict = doc_.at(a.data, i1);
      const std::string row = "arr[" + std::to_string(r) + "]";
      const std::int32_t road_id = to_i32(id, row + "[0]", "road id");
      Road road = convert_road(road_id, dict, "road " + std::to_string(road_id));
      // dict(arr) in Python keeps the last row of a repeated road id.
      auto it = seen.find(road_id);
      if (it != seen.end()) {
        map.roads[it->second] = std::move(road);
      } else {
        seen.emplace(road_id, map.roads.size());
        map.roads.push_back(std::move(road));
      }
    }
    map.duplicate_segments_removed = duplicates_;
    return map;
  }

 private:
  // A Points list may be reachable from several segments (v0.0.3 maps repeat
  // the same segment dicts, which pickle shares through the memo). Count the
  // uses first, so each list is freed only after its last conversion. Lenient:
  // the conversion itself reports malformed structure.
  void count_point_list_uses(PyValue rows_list, std::size_t rows) {
    if (!rows_list.is(PyType::kList) || doc_.size(rows_list) < 2 * rows) return;
    for (std::size_t r = 0; r < rows; ++r) {
      const PyValue road = doc_.at(rows_list, 2 * r + 1);
      if (!road.is(PyType::kDict)) continue;
      for (std::size_t i = 0; i < doc_.size(road); ++i) {
        const PyValue lane = doc_.value_at(road, i);
        if (!doc_.key_at(road, i).is(PyType::kInt) || !lane.is(PyType::kList)) continue;
        for (std::size_t k = 0; k < doc_.size(lane); ++k) {
          const PyValue seg = doc_.at(lane, k);
          if (!seg.is(PyType::kDict)) continue;
          if (const auto pts = doc_.get(seg, std::string_view("Points")); pts && pts->is(PyType::kList))
            ++uses_[doc_.identity(*pts)];
        }
      }
    }
  }
  void release_after_use(PyValue pts) {
    auto it = uses_.find(doc_.identity(pts));
    if (it == uses_.end() || --it->second == 0) doc_.release(pts);
  }

  [[noreturn]] void fail(const std::string& field, const std::string& msg) const {
    throw Error(ExitCode::kDataErr, source_, field, msg);
  }
  void expect(PyValue v, PyType t, const std::string& field) const {
    if (!v.is(t)) fail(field, std::string("expected ") + py_type_name(t) + ", got " + py_type_name(v.type()));
  }
  std::int32_t to_i32(PyValue v, const std::string& field, const char* what) const {
    if (!v.is(PyType::kInt)) fail(field, std::string("expected int ") + what + ", got " + py_type_name(v.type()));
    const std::int64_t x = doc_.as_int(v);
    if (x < std::numeric_limits<std::int32_t>::min() || x > std::numeric_limits<std::int32_t>::max())
      fail(field, std::string(what) + " " + std::to_string(x) + " is out of range");
    return static_cast<std::int32_t>(x);
  }
  double number(PyValue v, const std::string& field) const {
    if (!v.is(PyType::kFloat) && !v.is(PyType::kInt))
      fail(field, std::string("expected a number, got ") + py_type_name(v.type()));
    return doc_.as_number(v);
  }
  bool is_seq(PyValue v) const { return v.is(PyType::kTuple) || v.is(PyType::kList); }
  std::array<double, 3> triple(PyValue v, const std::string& field, bool tuple_only) const {
    if (tuple_only ? !v.is(PyType::kTuple) : !is_seq(v))
      fail(field, std::string("expected ") + (tuple_only ? "tuple" : "list") + " of 3 numbers, got " +
                      py_type_name(v.type()));
    if (doc_.size(v) != 3) fail(field, "expected 3 numbers, got " + std::to_string(doc_.size(v)) + " items");
    return {number(doc_.at(v, 0), field + "[0]"), number(doc_.at(v, 1), field + "[1]"),
            number(doc_.at(v, 2), field + "[2]")};
  }
  std::string str(PyValue v, const std::string& field) const {
    expect(v, PyType::kStr, field);
    return std::string(doc_.as_str(v));
  }
  std::optional<PyValue> get(PyValue dict, const char* key) const { return doc_.get(dict, std::string_view(key)); }

  Road convert_road(std::int32_t road_id, PyValue dict, const std::string& path) {
    expect(dict, PyType::kDict, path);
    Road road;
    road.id = road_id;
    const std::size_t n = doc_.size(dict);
    for (std::size_t i = 0; i < n; ++i) {
      const PyValue k = doc_.key_at(dict, i), v = doc_.value_at(dict, i);
      if (k.is(PyType::kInt)) {
        const std::int32_t lane_id = to_i32(k, path, "lane id");
        road.lanes.push_back(convert_lane(lane_id, v, path + " lane " + std::to_string(lane_id)));
      } else if (k.is(PyType::kStr)) {
        const std::string_view key = doc_.as_str(k);
        // bench2drive-format.md §4: 'Trigger_Volumes' in code, 'TriggerVolumes' in the docs.
        if (key == "Trigger_Volumes" || key == "TriggerVolumes") {
          const std::string tp = path + " " + std::string(key);
          expect(v, PyType::kList, tp);
          for (std::size_t t = 0; t < doc_.size(v); ++t)
            road.trigger_volumes.push_back(convert_trigger(doc_.at(v, t), tp + "[" + std::to_string(t) + "]"));
        }
        // Other string keys are not part of the format; ignored.
      } else {
        fail(path, std::string("expected an int lane id or 'Trigger_Volumes' key, got a ") + py_type_name(k.type()));
      }
    }
    return road;
  }

  static std::uint64_t segment_hash(const LaneSegment& s) {
    Fnv1a h;
    h.add(s.type_name);
    const std::size_t np = s.points.size();
    h.add_object(np);
    // Sampling a few points is enough for a hash; equality is checked in full.
    for (std::size_t i = 0; i < np; i += std::max<std::size_t>(1, np / 16)) h.add_object(s.points[i]);
    if (np) h.add_object(s.points.back());
    return h.value();
  }

  Lane convert_lane(std::int32_t lane_id, PyValue list, const std::string& path) {
    expect(list, PyType::kList, path);
    Lane lane;
    lane.id = lane_id;
    std::vector<std::uint64_t> hashes;
    const std::size_t n = doc_.size(list);
    for (std::size_t i = 0; i < n; ++i) {
      LaneSegment seg = convert_segment(doc_.at(list, i), path + " segment " + std::to_string(i));
      if (opt_.dedupe_segments) {
        const std::uint64_t h = segment_hash(seg);
        bool dup = false;
        for (std::size_t j = 0; j < lane.segments.size() && !dup; ++j)
          dup = hashes[j] == h && segments_identical(lane.segments[j], seg);
        if (dup) {
          ++duplicates_;
          continue;
        }
        hashes.push_back(h);
      }
      lane.segments.push_back(std::move(seg));
    }
    return lane;
  }

  std::optional<LaneKey> neighbour(PyValue v, const std::string& field) const {
    if (!is_seq(v) || doc_.size(v) != 2)
      fail(field, std::string("expected (road_id, lane_id) or (None, None), got ") + py_type_name(v.type()));
    const PyValue a = doc_.at(v, 0), b = doc_.at(v, 1);
    if (a.is_none() && b.is_none()) return std::nullopt;
    return LaneKey{to_i32(a, field + "[0]", "road id"), to_i32(b, field + "[1]", "lane id")};
  }

  void convert_points(PyValue pts, LaneSegment& seg, bool center, const std::string& path) {
    const std::string field = path + ": Points";
    expect(pts, PyType::kList, field);
    const bool keep = center || opt_.marking_points;
    const PointListView view = doc_.point_list(pts);
    if (view.data) {  // fast path: packed compact points
      const bool flagged = view.has_flag(0);
      for (std::size_t i = 0; i < view.size; ++i) {
        if (view.has_flag(i) != flagged || (center && !view.has_flag(i)))
          fail(field + "[" + std::to_string(i) + "]", center ? "expected ((x, y, z), (roll, pitch, yaw), is_junction)"
                                                              : "points mix 2- and 3-element tuples");
      }
      if (keep) {
        seg.points.resize(view.size);
        for (std::size_t i = 0; i < view.size; ++i) {
          const double* d = view.data + 6 * i;
          seg.points[i] = MapPoint{d[0], d[1], d[2], d[3], d[4], d[5]};
        }
        if (flagged) {
          seg.is_junction.resize(view.size);
          for (std::size_t i = 0; i < view.size; ++i) seg.is_junction[i] = view.flag(i) ? 1 : 0;
        }
      }
      release_after_use(pts);  // the map owns the points now
      return;
    }
    const std::size_t n = doc_.size(pts);
    int flagged = -1;
    if (keep) seg.points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string pf = field + "[" + std::to_string(i) + "]";
      const PyValue p = doc_.at(pts, i);
      if (!p.is(PyType::kTuple)) fail(pf, std::string("expected tuple, got ") + py_type_name(p.type()));
      const std::size_t k = doc_.size(p);
      if (k != 2 && k != 3) fail(pf, "expected a tuple of 2 or 3 items, got " + std::to_string(k));
      if (center && k != 3) fail(pf, "expected ((x, y, z), (roll, pitch, yaw), is_junction)");
      if (flagged == -1) flagged = k == 3;
      if ((k == 3) != (flagged == 1)) fail(pf, "points mix 2- and 3-element tuples");
      const auto xyz = triple(doc_.at(p, 0), pf + "[0]", true);
      const auto rpy = triple(doc_.at(p, 1), pf + "[1]", true);
      bool junction = false;
      if (k == 3) {
        const PyValue b = doc_.at(p, 2);
        if (!b.is(PyType::kBool)) fail(pf + "[2]", std::string("expected bool is_junction, got ") + py_type_name(b.type()));
        junction = doc_.as_bool(b);
      }
      if (keep) {
        seg.points.push_back(MapPoint{xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]});
        if (k == 3) seg.is_junction.push_back(junction ? 1 : 0);
      }
    }
    release_after_use(pts);
  }

  LaneSegment convert_segment(PyValue d, const std::string& path) {
    expect(d, PyType::kDict, path);
    LaneSegment seg;
    const auto type = get(d, "Type");
    if (!type) fail(path, "missing key 'Type'");
    seg.type_name = str(*type, path + ": Type");
    seg.type = lane_marking_type_from(seg.type_name);
    const bool center = seg.is_center();
    if (const auto c = get(d, "Color")) {
      seg.color_name = str(*c, path + ": Color");
      seg.color = lane_marking_color_from(seg.color_name);
    }
    const auto pts = get(d, "Points");
    if (!pts) fail(path, "missing key 'Points'");
    convert_points(*pts, seg, center, path);
    if (const auto t = get(d, "Topology")) {
      const std::string tf = path + ": Topology";
      if (!is_seq(*t)) fail(tf, std::string("expected list, got ") + py_type_name(t->type()));
      for (std::size_t i = 0; i < doc_.size(*t); ++i) {
        const std::string ef = tf + "[" + std::to_string(i) + "]";
        const PyValue e = doc_.at(*t, i);
        if (!is_seq(e) || doc_.size(e) != 2)
          fail(ef, std::string("expected (road_id, lane_id), got ") + py_type_name(e.type()));
        seg.topology.push_back({to_i32(doc_.at(e, 0), ef + "[0]", "road id"), to_i32(doc_.at(e, 1), ef + "[1]", "lane id")});
      }
    }
    if (const auto tt = get(d, "TopologyType")) {
      seg.topology_type_name = str(*tt, path + ": TopologyType");
      seg.topology_type = topology_type_from(seg.topology_type_name);
    }
    if (const auto l = get(d, "Left")) seg.left = neighbour(*l, path + ": Left");
    if (const auto r = get(d, "Right")) seg.right = neighbour(*r, path + ": Right");
    return seg;
  }

  TriggerVolume convert_trigger(PyValue d, const std::string& path) {
    expect(d, PyType::kDict, path);
    TriggerVolume tv;
    const auto type = get(d, "Type");
    if (!type) fail(path, "missing key 'Type'");
    tv.type_name = str(*type, path + ": Type");
    tv.type = tv.type_name == "StopSign"       ? TriggerType::kStopSign
              : tv.type_name == "TrafficLight" ? TriggerType::kTrafficLight
                                               : TriggerType::kUnknown;
    const auto pts = get(d, "Points");
    if (!pts) fail(path, "missing key 'Points'");
    const std::string pf = path + ": Points";
    if (!is_seq(*pts)) fail(pf, std::string("expected list, got ") + py_type_name(pts->type()));
    for (std::size_t i = 0; i < doc_.size(*pts); ++i)
      tv.points.push_back(triple(doc_.at(*pts, i), pf + "[" + std::to_string(i) + "]", false));
    const auto loc = get(d, "ParentActor_Location");
    if (!loc) fail(path, "missing key 'ParentActor_Location'");
    tv.parent_actor_location = triple(*loc, path + ": ParentActor_Location", false);
    return tv;
  }

  PickleDoc& doc_;
  const std::string& source_;
  const MapLoadOptions& opt_;
  std::size_t duplicates_ = 0;
  std::unordered_map<std::uint64_t, std::size_t> uses_;  // Points list identity -> remaining uses
};

}  // namespace

const char* lane_marking_type_name(LaneMarkingType t) {
  for (const auto& m : kMarkingNames)
    if (m.type == t) return m.name;
  return "Unknown";
}

LaneMarkingType lane_marking_type_from(std::string_view s) {
  for (const auto& m : kMarkingNames)
    if (s == m.name) return m.type;
  return LaneMarkingType::kUnknown;
}

LaneMarkingColor lane_marking_color_from(std::string_view s) {
  if (s == "White") return LaneMarkingColor::kWhite;
  if (s == "Yellow") return LaneMarkingColor::kYellow;
  if (s == "Blue") return LaneMarkingColor::kBlue;
  if (s == "Green") return LaneMarkingColor::kGreen;
  if (s == "Red") return LaneMarkingColor::kRed;
  if (s == "Other") return LaneMarkingColor::kOther;
  if (s == "Standard") return LaneMarkingColor::kStandard;
  return LaneMarkingColor::kUnknown;
}

const char* topology_type_name(TopologyType t) {
  const auto i = static_cast<std::size_t>(t);
  return i < std::size(kTopologyNames) ? kTopologyNames[i] : "Unknown";
}

TopologyType topology_type_from(std::string_view s) {
  for (std::size_t i = 0; i < std::size(kTopologyNames); ++i)
    if (s == kTopologyNames[i]) return static_cast<TopologyType>(i);
  return TopologyType::kUnknown;
}

const char* trigger_type_name(TriggerType t) {
  switch (t) {
    case TriggerType::kStopSign: return "StopSign";
    case TriggerType::kTrafficLight: return "TrafficLight";
    default: return "Unknown";
  }
}

const Road* HdMap::find_road(std::int32_t id) const {
  for (const auto& r : roads)
    if (r.id == id) return &r;
  return nullptr;
}

const Lane* HdMap::find_lane(std::int32_t road, std::int32_t lane) const {
  const Road* r = find_road(road);
  if (!r) return nullptr;
  for (const auto& l : r->lanes)
    if (l.id == lane) return &l;
  return nullptr;
}

bool segments_identical(const LaneSegment& a, const LaneSegment& b) {
  auto same_points = [](const std::vector<MapPoint>& p, const std::vector<MapPoint>& q) {
    return p.size() == q.size() && (p.empty() || std::memcmp(p.data(), q.data(), p.size() * sizeof(MapPoint)) == 0);
  };
  return a.type_name == b.type_name && a.color_name == b.color_name && a.topology_type_name == b.topology_type_name &&
         a.topology_type == b.topology_type && a.left == b.left && a.right == b.right && a.topology == b.topology &&
         a.is_junction == b.is_junction && same_points(a.points, b.points);
}

HdMap hd_map_from_pickle(PickleDoc& doc, const std::string& source, const MapLoadOptions& options) {
  return Converter(doc, source, options).run();
}

HdMap load_hd_map(const std::filesystem::path& path, const MapLoadOptions& options) {
  ZipArchive zip(path, options.zip);
  NpyHeader header;
  PickleDoc doc = read_npz_object_member(zip, options.member, options.pickle, &header, options.in_memory_max);
  const std::string field = printable_name(options.member);
  const bool ok_shape = (header.shape.size() == 2 && header.shape[1] == 2) ||
                        (header.shape.size() == 1 && header.shape[0] == 0);
  if (!ok_shape) throw Error(ExitCode::kDataErr, zip.path(), field, "expected an object array of shape (N, 2)");
  const NdArrayView a = doc.root().is(PyType::kNdArray) ? doc.ndarray(doc.root()) : NdArrayView{};
  if (doc.root().is(PyType::kNdArray)) {
    bool same = a.shape.size() == header.shape.size();
    for (std::size_t i = 0; same && i < a.shape.size(); ++i)
      same = static_cast<std::uint64_t>(a.shape[i]) == header.shape[i];
    if (!same) throw Error(ExitCode::kDataErr, zip.path(), field, "pickled array shape differs from the .npy header");
  }
  return hd_map_from_pickle(doc, zip.path(), options);
}

Json json_summary(const HdMap& map) {
  std::size_t lanes = 0, segments = 0, center_segments = 0, points = 0, center_points = 0, junction_points = 0;
  std::map<std::string, std::size_t> type_counts, color_counts, topo_counts;
  std::vector<std::string> type_order, color_order, topo_order;
  auto bump = [](std::map<std::string, std::size_t>& m, std::vector<std::string>& order, const std::string& k) {
    if (m[k]++ == 0) order.push_back(k);
  };
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  std::size_t stop_signs = 0, lights = 0, other_triggers = 0, with_left = 0, with_right = 0;
  for (const auto& road : map.roads) {
    lanes += road.lanes.size();
    for (const auto& lane : road.lanes) {
      for (const auto& s : lane.segments) {
        ++segments;
        bump(type_counts, type_order, s.type_name);
        bump(color_counts, color_order, s.color_name);
        points += s.points.size();
        for (const auto& p : s.points) {
          lo[0] = std::min(lo[0], p.x), lo[1] = std::min(lo[1], p.y), lo[2] = std::min(lo[2], p.z);
          hi[0] = std::max(hi[0], p.x), hi[1] = std::max(hi[1], p.y), hi[2] = std::max(hi[2], p.z);
        }
        if (s.is_center()) {
          ++center_segments;
          center_points += s.points.size();
          for (auto j : s.is_junction) junction_points += j;
          if (!s.topology_type_name.empty()) bump(topo_counts, topo_order, s.topology_type_name);
          with_left += s.left.has_value();
          with_right += s.right.has_value();
        }
      }
    }
    for (const auto& tv : road.trigger_volumes) {
      if (tv.type == TriggerType::kStopSign) ++stop_signs;
      else if (tv.type == TriggerType::kTrafficLight) ++lights;
      else ++other_triggers;
    }
  }
  Json j;
  j["kind"] = "hd_map";
  j["file"] = map.source;
  j["roads"] = map.roads.size();
  j["lanes"] = lanes;
  j["segments"] = segments;
  j["center_segments"] = center_segments;
  j["points"] = points;
  j["center_points"] = center_points;
  Json types = Json::object();
  for (const auto& k : type_order) types[k] = type_counts[k];
  j["segment_types"] = types;
  Json colors = Json::object();
  for (const auto& k : color_order) colors[k] = color_counts[k];
  j["colors"] = colors;
  Json topo = Json::object();
  for (const auto& k : topo_order) topo[k] = topo_counts[k];
  j["topology_types"] = topo;
  if (points > 0) {
    j["bbox"] = {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}};
  } else {
    j["bbox"] = nullptr;
  }
  j["junction_points"] = junction_points;
  if (center_points > 0) {
    j["junction_share"] = static_cast<double>(junction_points) / static_cast<double>(center_points);
  } else {
    j["junction_share"] = nullptr;
  }
  j["center_segments_with_left"] = with_left;
  j["center_segments_with_right"] = with_right;
  Json tv = Json::object();
  tv["total"] = stop_signs + lights + other_triggers;
  tv["StopSign"] = stop_signs;
  tv["TrafficLight"] = lights;
  if (other_triggers) tv["other"] = other_triggers;
  j["trigger_volumes"] = tv;
  j["duplicate_segments_removed"] = map.duplicate_segments_removed;
  return j;
}

}  // namespace dmoe::dataset
