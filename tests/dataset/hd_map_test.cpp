// HD map loading from python-written TownXX_HD_map.npz files (bench2drive-format.md §4).
#include "dmoe/dataset/hd_map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "dmoe/core/error.h"
#include "hd_map_support.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Runs map-writing python (with the helpers of hd_map_support.h) with argv[1] = dir.
void write_maps(const test::TempDir& dir, const std::string& body) {
  const auto r =
      test::run_python(std::string(testmaps::kMapLib) + "\nout = sys.argv[1]\n" + body, dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// load_hd_map must fail with `code`, the file named, `field` and `needle` in the message.
void expect_load_error(const fs::path& p, ExitCode code, const std::string& field, const std::string& needle,
                       const MapLoadOptions& opt = {}) {
  try {
    load_hd_map(p, opt);
    ADD_FAILURE() << p << ": loaded, expected '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_EQ(e.file(), p.string()) << e.what();
    if (!field.empty()) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(HdMap, LoadsTheTypedStructure) {
  test::TempDir dir;
  write_maps(dir, "save(os.path.join(out, 'Town99_HD_map.npz'), town())\n");
  const HdMap map = load_hd_map(dir / "Town99_HD_map.npz");
  EXPECT_EQ(map.source, (dir / "Town99_HD_map.npz").string());
  ASSERT_EQ(map.roads.size(), 3u);
  EXPECT_EQ(map.roads[0].id, 1);
  EXPECT_EQ(map.roads[2].id, 5);
  const Lane* l = map.find_lane(1, -1);
  ASSERT_NE(l, nullptr);
  ASSERT_EQ(l->segments.size(), 3u);
  const LaneSegment& c = l->segments[0];
  EXPECT_EQ(c.type, LaneMarkingType::kCenter);
  EXPECT_EQ(c.color, LaneMarkingColor::kWhite);
  ASSERT_EQ(c.points.size(), 2001u);
  ASSERT_EQ(c.is_junction.size(), 2001u);
  EXPECT_DOUBLE_EQ(c.points[0].x, 0.0);
  EXPECT_DOUBLE_EQ(c.points[0].y, 1.75);
  EXPECT_DOUBLE_EQ(c.points[2000].x, 100.0);
  EXPECT_DOUBLE_EQ(c.points[10].yaw, 0.0);
  EXPECT_EQ(c.is_junction[0], 0);
  EXPECT_EQ(c.is_junction[2000], 1);
  EXPECT_EQ(c.topology, (std::vector<LaneKey>{{2, -1}, {5, -1}}));
  ASSERT_TRUE(c.topology_type.has_value());
  EXPECT_EQ(*c.topology_type, TopologyType::kEnterJunction);
  ASSERT_TRUE(c.left.has_value());
  EXPECT_EQ(*c.left, (LaneKey{1, 1}));
  EXPECT_FALSE(c.right.has_value());  // (None, None)
  const LaneSegment& broken = l->segments[1];
  EXPECT_EQ(broken.type, LaneMarkingType::kBroken);
  EXPECT_EQ(broken.points.size(), 2001u);
  EXPECT_TRUE(broken.is_junction.empty());
  EXPECT_FALSE(broken.topology_type.has_value());
  EXPECT_EQ(l->segments[2].type, LaneMarkingType::kSolid);
  EXPECT_EQ(l->segments[2].color, LaneMarkingColor::kYellow);
  const Lane* opposite = map.find_lane(1, 1);
  ASSERT_NE(opposite, nullptr);
  EXPECT_DOUBLE_EQ(opposite->segments[0].points[0].yaw, 180.0);
  EXPECT_EQ(map.find_lane(1, 7), nullptr);
  EXPECT_EQ(map.find_road(3), nullptr);
  // Trigger volumes under both spellings of the key.
  ASSERT_EQ(map.roads[0].trigger_volumes.size(), 1u);
  const TriggerVolume& stop = map.roads[0].trigger_volumes[0];
  EXPECT_EQ(stop.type, TriggerType::kStopSign);
  ASSERT_EQ(stop.points.size(), 5u);
  EXPECT_DOUBLE_EQ(stop.points[2][0], 99.0);
  EXPECT_DOUBLE_EQ(stop.parent_actor_location[1], 5.0);
  ASSERT_EQ(map.roads[1].trigger_volumes.size(), 1u);
  EXPECT_EQ(map.roads[1].trigger_volumes[0].type, TriggerType::kTrafficLight);
  EXPECT_DOUBLE_EQ(map.roads[1].trigger_volumes[0].points[1][1], 3.5);  // ints read as numbers

  const Json j = json_summary(map);
  EXPECT_EQ(j["kind"], "hd_map");
  EXPECT_EQ(j["roads"], 3);
  EXPECT_EQ(j["lanes"], 4);
  EXPECT_EQ(j["segments"], 6);
  EXPECT_EQ(j["center_segments"], 4);
  const std::size_t arc_pts = map.find_lane(5, -1)->segments[0].points.size();
  EXPECT_EQ(j["center_points"], 2001 + 2001 + 401 + arc_pts);
  EXPECT_EQ(j["points"], 2001 * 4 + 401 + arc_pts);
  EXPECT_EQ(j["segment_types"]["Center"], 4);
  EXPECT_EQ(j["segment_types"]["Broken"], 1);
  EXPECT_EQ(j["segment_types"]["Solid"], 1);
  EXPECT_EQ(j["colors"]["Yellow"], 1);
  EXPECT_EQ(j["topology_types"]["Junction"], 2);
  EXPECT_EQ(j["trigger_volumes"]["StopSign"], 1);
  EXPECT_EQ(j["trigger_volumes"]["TrafficLight"], 1);
  EXPECT_EQ(j["trigger_volumes"]["total"], 2);
  const std::size_t junction = 20 + 401 + arc_pts;  // x > 99 on road 1, all of roads 2 and 5
  EXPECT_EQ(j["junction_points"], junction);
  EXPECT_DOUBLE_EQ(
      j["junction_share"].get<double>(),
      static_cast<double>(junction) / static_cast<double>(j["center_points"].get<std::size_t>()));
  EXPECT_DOUBLE_EQ(j["bbox"]["min"][0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["bbox"]["max"][0].get<double>(), 120.0);
  EXPECT_DOUBLE_EQ(j["bbox"]["min"][1].get<double>(), -1.75);
  EXPECT_NEAR(j["bbox"]["max"][1].get<double>(), 11.75, 1e-9);
  EXPECT_EQ(j["duplicate_segments_removed"], 0);
}

TEST(HdMap, InMemoryAndStreamingDecodesGiveTheSameMap) {
  // Pickles up to MapLoadOptions::in_memory_max are inflated once (libdeflate)
  // and decoded in memory; larger ones are streamed twice. Force each path.
  test::TempDir dir;
  write_maps(dir, "save(os.path.join(out, 'Town99_HD_map.npz'), town())\n");
  MapLoadOptions streamed;
  streamed.in_memory_max = 0;
  const HdMap a = load_hd_map(dir / "Town99_HD_map.npz");
  const HdMap b = load_hd_map(dir / "Town99_HD_map.npz", streamed);
  ASSERT_EQ(a.roads.size(), b.roads.size());
  std::size_t segments = 0;
  for (std::size_t r = 0; r < a.roads.size(); ++r) {
    EXPECT_EQ(a.roads[r].id, b.roads[r].id);
    ASSERT_EQ(a.roads[r].lanes.size(), b.roads[r].lanes.size());
    EXPECT_EQ(a.roads[r].trigger_volumes.size(), b.roads[r].trigger_volumes.size());
    for (std::size_t l = 0; l < a.roads[r].lanes.size(); ++l) {
      const auto& sa = a.roads[r].lanes[l].segments;
      const auto& sb = b.roads[r].lanes[l].segments;
      ASSERT_EQ(sa.size(), sb.size());
      for (std::size_t k = 0; k < sa.size(); ++k, ++segments) EXPECT_TRUE(segments_identical(sa[k], sb[k]));
    }
  }
  EXPECT_GT(segments, 3u);
}

TEST(HdMap, DuplicatedLaneListsAreDeduped) {
  test::TempDir dir;
  write_maps(dir, R"PY(
d = town()
for road in d.values():
    for k in list(road):
        if isinstance(k, int):
            road[k] = road[k] + [dict(s) for s in road[k]]   # v0.0.3: every lane list twice
save(os.path.join(out, 'dup.npz'), d)
)PY");
  const HdMap map = load_hd_map(dir / "dup.npz");
  EXPECT_EQ(map.duplicate_segments_removed, 6u);
  EXPECT_EQ(map.find_lane(1, -1)->segments.size(), 3u);
  MapLoadOptions keep;
  keep.dedupe_segments = false;
  const HdMap raw = load_hd_map(dir / "dup.npz", keep);
  EXPECT_EQ(raw.duplicate_segments_removed, 0u);
  EXPECT_EQ(raw.find_lane(1, -1)->segments.size(), 6u);
  EXPECT_TRUE(segments_identical(raw.find_lane(1, -1)->segments[0], raw.find_lane(1, -1)->segments[3]));
  EXPECT_FALSE(segments_identical(raw.find_lane(1, -1)->segments[0], raw.find_lane(1, -1)->segments[1]));
}

TEST(HdMap, OptionalMarkingPointsAndNumpyVariants) {
  test::TempDir dir;
  write_maps(dir, R"PY(
import io, zipfile
save(os.path.join(out, 'm.npz'), town())
# numpy >= 2 writes numpy._core.multiarray; build such an npz by hand.
buf = io.BytesIO()
np.save(buf, np.array(list(town().items()), dtype=object), allow_pickle=True)
npy = buf.getvalue().replace(b'numpy.core.multiarray', b'numpy._core.multiarray')
with zipfile.ZipFile(os.path.join(out, 'core2.npz'), 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('arr.npy', npy)
# Fortran-ordered object array; an empty map; ints as coordinates (generic path).
np.savez_compressed(os.path.join(out, 'fortran.npz'),
                    arr=np.asfortranarray(np.array(list(town().items()), dtype=object)))
np.savez_compressed(os.path.join(out, 'empty.npz'), arr=np.array(list({}.items()), dtype=object))
d = {3: {2: [center([((0, 0, 0), (0, 0, 0), False), ((1, 0, 0), (0, 0, 0), True)])]}}
save(os.path.join(out, 'ints.npz'), d)
)PY");
  MapLoadOptions centres_only;
  centres_only.marking_points = false;
  const HdMap m = load_hd_map(dir / "m.npz", centres_only);
  EXPECT_EQ(m.find_lane(1, -1)->segments[1].points.size(), 0u);
  EXPECT_EQ(m.find_lane(1, -1)->segments[0].points.size(), 2001u);
  const HdMap core2 = load_hd_map(dir / "core2.npz");
  EXPECT_EQ(core2.find_lane(1, -1)->segments[0].points.size(), 2001u);
  const HdMap fortran = load_hd_map(dir / "fortran.npz");
  ASSERT_EQ(fortran.roads.size(), 3u);
  EXPECT_EQ(fortran.roads[1].id, 2);
  EXPECT_EQ(fortran.find_lane(2, -1)->segments[0].points.size(), 401u);
  const HdMap empty = load_hd_map(dir / "empty.npz");
  EXPECT_TRUE(empty.roads.empty());
  EXPECT_EQ(json_summary(empty)["bbox"], nullptr);
  const HdMap ints = load_hd_map(dir / "ints.npz");
  ASSERT_EQ(ints.find_lane(3, 2)->segments[0].points.size(), 2u);
  EXPECT_DOUBLE_EQ(ints.find_lane(3, 2)->segments[0].points[1].x, 1.0);
  EXPECT_EQ(ints.find_lane(3, 2)->segments[0].is_junction[1], 1);
}

TEST(HdMap, WrongStructureNamesFileAndField) {
  test::TempDir dir;
  write_maps(dir, R"PY(
def bad(name, d):
    save(os.path.join(out, name + '.npz'), d)
seg = lambda pts, **kw: center(pts, **kw)
good = line(0, 0, 1, 0)
pts = list(good); pts[5] = [list(pts[5][0]), list(pts[5][1]), pts[5][2]]
bad('point_list', {67: {-2: [seg(pts)]}})
bad('no_flag', {1: {-1: [seg(line(0, 0, 1, 0, flag=False))]}})
bad('type_int', {1: {-1: [dict(seg(good), Type=3)]}})
s = seg(good); del s['Points']
bad('no_points', {1: {-1: [s]}})
bad('left_half', {1: {-1: [seg(good, left=(1, None))]}})
bad('lane_dict', {1: {-1: {'Points': good}}})
bad('road_list', {1: [1, 2]})
bad('xyz2', {1: {-1: [seg(good[:3] + [((0.0, 1.0), (0.0, 0.0, 0.0), False)])]}})
bad('flag_int', {1: {-1: [seg([((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1)])]}})
bad('topo', {1: {-1: [seg(good, topology=[(1, 'x')])]}})
bad('trigger', {1: {'Trigger_Volumes': [{'Points': [[0, 0, 0], [1, 1]], 'Type': 'StopSign',
                                         'ParentActor_Location': [0, 0, 0]}]}})
bad('lane_key', {1: {1.5: []}})
np.savez_compressed(os.path.join(out, 'road_str.npz'), arr=np.array([['1', {}]], dtype=object))
np.savez_compressed(os.path.join(out, 'shape.npz'), arr=np.array([1, 2, 3], dtype=object))
np.savez_compressed(os.path.join(out, 'numeric.npz'), arr=np.zeros((2, 2)))
np.savez_compressed(os.path.join(out, 'other_member.npz'), x=np.array(list({1: {}}.items()), dtype=object))
)PY");
  const ExitCode D = ExitCode::kDataErr;
  expect_load_error(dir / "point_list.npz", D, "road 67 lane -2 segment 0: Points[5]",
                    "expected tuple, got list");
  expect_load_error(dir / "no_flag.npz", D, "road 1 lane -1 segment 0: Points[0]",
                    "expected ((x, y, z), (roll, pitch, yaw), is_junction)");
  expect_load_error(dir / "type_int.npz", D, "road 1 lane -1 segment 0: Type", "expected str, got int");
  expect_load_error(dir / "no_points.npz", D, "road 1 lane -1 segment 0", "missing key 'Points'");
  expect_load_error(dir / "left_half.npz", D, "road 1 lane -1 segment 0: Left[1]",
                    "expected int lane id, got NoneType");
  expect_load_error(dir / "lane_dict.npz", D, "road 1 lane -1", "expected list, got dict");
  expect_load_error(dir / "road_list.npz", D, "road 1", "expected dict, got list");
  expect_load_error(dir / "xyz2.npz", D, "road 1 lane -1 segment 0: Points[3][0]", "expected 3 numbers");
  expect_load_error(dir / "flag_int.npz", D, "road 1 lane -1 segment 0: Points[0][2]",
                    "expected bool is_junction");
  expect_load_error(dir / "topo.npz", D, "road 1 lane -1 segment 0: Topology[0][1]",
                    "expected int lane id, got str");
  expect_load_error(dir / "trigger.npz", D, "road 1 Trigger_Volumes[0]: Points[1]", "expected 3 numbers");
  expect_load_error(dir / "lane_key.npz", D, "road 1", "got a float");
  expect_load_error(dir / "road_str.npz", D, "arr[0][0]", "expected int road id, got str");
  expect_load_error(dir / "shape.npz", D, "arr.npy", "shape (N, 2)");
  expect_load_error(dir / "numeric.npz", D, "arr.npy", "expected an object array");
  expect_load_error(dir / "other_member.npz", D, "arr.npy", "no such member");
}

TEST(HdMap, BadFilesAreClearErrors) {
  test::TempDir dir;
  write_maps(dir, R"PY(
import zipfile
save(os.path.join(out, 'good.npz'), town())
class Evil:
    def __reduce__(self):
        return (os.system, ('echo pwned > ' + os.path.join(out, 'pwned'),))
np.savez_compressed(os.path.join(out, 'evil.npz'), arr=np.array([[1, {-1: [Evil()]}]], dtype=object))
with zipfile.ZipFile(os.path.join(out, 'bomb.npz'), 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('arr.npy', b'\0' * 200000000)
open(os.path.join(out, 'text.npz'), 'w').write('not a zip\n')
)PY");
  expect_load_error(dir / "missing.npz", ExitCode::kNoInput, "", "cannot open");
  const std::string good = slurp(dir / "good.npz");
  spit(dir / "truncated.npz", good.substr(0, good.size() / 2));
  expect_load_error(dir / "truncated.npz", ExitCode::kDataErr, "zip", "not a zip archive");
  // Keep the directory, drop the middle of the member data: CRC / inflate error.
  std::string holed = good;
  for (std::size_t i = 200; i < 400; ++i) holed[i] = 0;
  spit(dir / "holed.npz", holed);
  expect_load_error(dir / "holed.npz", ExitCode::kDataErr, "", "");
  expect_load_error(dir / "text.npz", ExitCode::kDataErr, "zip", "not a zip archive");
  MapLoadOptions small;
  small.zip.max_member_size = 1 << 20;
  expect_load_error(dir / "bomb.npz", ExitCode::kDataErr, "arr.npy", "above the limit", small);
  expect_load_error(dir / "bomb.npz", ExitCode::kDataErr, "arr.npy", "compression ratio");
  expect_load_error(dir / "evil.npz", ExitCode::kDataErr, "pickle", "forbidden global 'posix.system'");
  EXPECT_FALSE(fs::exists(dir / "pwned"));
}

}  // namespace
}  // namespace dmoe::dataset
