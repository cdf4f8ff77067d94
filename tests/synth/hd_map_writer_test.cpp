// The HD map npz: byte-exact pickle against CPython for a small object array,
// and a whole town loaded back by numpy (allow_pickle=True) with its structure
// checked (bench2drive-format.md §4).
#include <gtest/gtest.h>

#include <fstream>

#include "dmoe/core/file_io.h"
#include "dmoe/synth/hd_map_writer.h"
#include "dmoe/synth/pickle_writer.h"
#include "dmoe/synth/town.h"
#include "test_support.h"

namespace dmoe::synth {
namespace {

std::string hex(std::string_view s) {
  static const char* d = "0123456789abcdef";
  std::string o;
  for (unsigned char c : s) {
    o.push_back(d[c >> 4]);
    o.push_back(d[c & 15]);
  }
  return o;
}

TEST(PickleWriter, MatchesCPythonProtocol3ForAnObjectArray) {
  // The same structure as the Python below: a 2x2 object array of (road_id, road_dict).
  PickleWriter pw;
  pw.begin_object_array(2, 2);
  pw.int_(7);
  pw.begin_dict();
  pw.int_(-1);
  pw.begin_list();
  pw.begin_dict();
  pw.str("Points");
  pw.begin_list();
  for (int i = 0; i < 1003; ++i) {  // crosses the 1000-item APPENDS batch
    pw.begin_tuple();
    pw.begin_tuple();
    pw.float_(i * 0.05);
    pw.float_(-2.5);
    pw.float_(0.0);
    pw.end_tuple();
    pw.begin_tuple();
    pw.float_(0.0);
    pw.float_(0.0);
    pw.float_(90.0);
    pw.end_tuple();
    pw.bool_(i % 2 == 0);
    pw.end_tuple();
  }
  pw.end_list();
  pw.str("Type");
  pw.str("Center");
  pw.str("Topology");
  pw.begin_list();
  pw.begin_tuple();
  pw.int_(300);
  pw.int_(-70000);
  pw.end_tuple();
  pw.end_list();
  pw.str("Left");
  pw.begin_tuple();
  pw.none();
  pw.none();
  pw.end_tuple();
  pw.end_dict();
  pw.end_list();
  pw.str("Trigger_Volumes");
  pw.begin_list();
  pw.begin_dict();
  pw.str("Points");
  pw.begin_list();
  pw.begin_list();
  pw.float_(1.5);
  pw.end_list();
  pw.end_list();
  pw.str("Type");
  pw.str("StopSign");
  pw.end_dict();
  pw.end_list();
  pw.end_dict();
  pw.int_(5000000000LL);
  pw.begin_dict();
  pw.end_dict();
  pw.end_object_array();
  const std::string mine = pw.finish();

  const std::string py = R"PY(
import pickle, sys
import numpy as np
pts = []
for i in range(1003):
    pts.append(((i * 0.05, -2.5, 0.0), tuple([0.0, 0.0, 90.0]), i % 2 == 0))  # no constant folding
seg = {'Points': pts, 'Type': 'Center', 'Topology': [(300, -70000)], 'Left': tuple([None, None])}
road = {-1: [seg], 'Trigger_Volumes': [{'Points': [[1.5]], 'Type': 'StopSign'}]}
arr = np.array([[7, road], [5000000000, {}]], dtype=object)
# np.array would turn the nested lists into objects as given; check the shape
assert arr.shape == (2, 2), arr.shape
sys.stdout.write(pickle.dumps(arr, protocol=3).hex())
)PY";
  auto r = test::run_python(py);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string got = hex(mine);
  std::size_t i = 0;
  while (i < got.size() && i < r.out.size() && got[i] == r.out[i]) ++i;
  EXPECT_EQ(got.size(), r.out.size());
  EXPECT_EQ(i, got.size()) << "first difference at byte " << i / 2 << ": mine ..."
                           << got.substr(i > 40 ? i - 40 : 0, 100) << " python ..."
                           << r.out.substr(i > 40 ? i - 40 : 0, 100);
}

TEST(HdMapWriter, NumpyLoadsATownWithTheBench2DriveStructure) {
  const Town town = build_town("Town03", 0.5);  // coarse sampling keeps the test fast
  test::TempDir dir;
  const auto path = write_hd_map(town, dir.path());
  EXPECT_EQ(path.filename(), "Town03_HD_map.npz");
  // Expected facts from the C++ side, checked by Python.
  int driving = 0, tvs = static_cast<int>(town.trigger_volumes.size());
  std::size_t roads = 0;
  for (const auto& rd : town.roads) {
    bool any = false;
    for (int id : rd.lane_ids)
      if (town.lane({rd.id, id}).type == LaneType::kDriving) {
        ++driving;
        any = true;
      }
    roads += any;
  }
  const Lane& probe = town.lane({town.urban.arm_road[0], -2});
  const std::string py = R"PY(
import sys, numpy as np
p, roads, driving, tvs, probe_road, probe_npts, parking_road = sys.argv[1], *map(int, sys.argv[2:])
import io, zipfile
z = zipfile.ZipFile(p)
assert z.namelist() == ['arr.npy'] and z.infolist()[0].compress_type == zipfile.ZIP_DEFLATED
member = z.read('arr.npy')
hdr = io.BytesIO()
np.lib.format.write_array_header_1_0(hdr, {'descr': '|O', 'fortran_order': False, 'shape': (roads, 2)})
assert member.startswith(hdr.getvalue()), (member[:128], hdr.getvalue())
raw = np.load(p, allow_pickle=True)
assert list(raw.keys()) == ['arr'], list(raw.keys())
arr = raw['arr']
assert arr.dtype == object and arr.shape == (roads, 2), (arr.dtype, arr.shape)
m = dict(arr)
nl = 0; ntv = 0; types = set()
for rid, rd in m.items():
    assert isinstance(rid, int)
    for k, v in rd.items():
        if k == 'Trigger_Volumes':
            for tv in v:
                assert tv['Type'] in ('StopSign', 'TrafficLight'), tv['Type']
                assert len(tv['ParentActor_Location']) == 3
                assert all(len(q) == 3 for q in tv['Points'])
                ntv += 1
            continue
        assert isinstance(k, int) and k != 0
        nl += 1
        kinds = [s['Type'] for s in v]
        assert kinds.count('Center') == 1, kinds
        for s in v:
            types.add(s['Type'])
            assert s['Color'] in ('White', 'Yellow')
            for t in s['Topology']:
                assert isinstance(t, tuple) and len(t) == 2 and t[0] in m, t
            if s['Type'] == 'Center':
                assert s['TopologyType'] in ('Normal', 'Junction')
                for side in ('Left', 'Right'):
                    assert isinstance(s[side], tuple) and len(s[side]) == 2
                pt = s['Points'][0]
                assert len(pt) == 3 and len(pt[0]) == 3 and len(pt[1]) == 3 and isinstance(pt[2], bool)
                assert pt[2] == (s['TopologyType'] == 'Junction')
            else:
                pt = s['Points'][0]
                assert len(pt) == 2 and len(pt[0]) == 3 and len(pt[1]) == 3
assert nl == driving, (nl, driving)
assert ntv == tvs, (ntv, tvs)
assert {'Center', 'Broken', 'Solid', 'SolidSolid'} <= types, types
c = [s for s in m[probe_road][-2] if s['Type'] == 'Center'][0]
assert len(c['Points']) == probe_npts, (len(c['Points']), probe_npts)
assert c['Right'] == (parking_road, -3), c['Right']   # the parking lane is a neighbour, not a lane
assert -3 not in m[probe_road]
print('ok')
)PY";
  auto r = test::run_python(py, path.string() + " " + std::to_string(roads) + " " + std::to_string(driving) +
                                    " " + std::to_string(tvs) + " " + std::to_string(probe.key.road) + " " +
                                    std::to_string(probe.pts.size()) + " " + std::to_string(probe.key.road));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(r.out, "ok\n");
}

TEST(HdMapWriter, DefaultSamplingIsFiveCentimetres) {
  const Town town = build_town("Town12");
  EXPECT_DOUBLE_EQ(town.step, 0.05);
  const Lane& l = town.lane({town.tjunction.west_road, -1});  // a straight 300 m road
  ASSERT_GT(l.pts.size(), 100u);
  for (std::size_t i = 1; i < l.pts.size(); ++i) ASSERT_NEAR((l.pts[i] - l.pts[i - 1]).norm(), 0.05, 1e-9);
  EXPECT_EQ(l.pts.size(), 6001u);
}

}  // namespace
}  // namespace dmoe::synth
