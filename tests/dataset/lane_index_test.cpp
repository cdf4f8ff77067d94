// LaneIndex on a python-written map and on random C++ maps, against
// independent brute-force scans.
#include "dmoe/dataset/lane_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "dmoe/core/error.h"
#include "hd_map_support.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- an independent brute force over the HdMap (not the index's own scan)
struct Brute {
  double dist = INFINITY;
  double second = INFINITY;  // best distance on any other segment
  LaneKey lane;
  std::size_t seg = 0;
  bool found = false;
};

double wrap180(double a) {
  while (a > 180) a -= 360;
  while (a <= -180) a += 360;
  return a;
}

// Distance from (qx, qy) to a centre segment (projection onto every edge),
// optionally only over edges whose heading is within tol of `heading`.
double segment_distance(const LaneSegment& s, double qx, double qy, std::optional<double> heading = {},
                        double tol = 45) {
  double best = INFINITY;
  const auto& P = s.points;
  for (std::size_t i = 0; i + 1 < P.size() || (P.size() == 1 && i == 0); ++i) {
    double px = P[i].x, py = P[i].y, h = P[i].yaw;
    if (i + 1 < P.size()) {
      const double dx = P[i + 1].x - P[i].x, dy = P[i + 1].y - P[i].y, l2 = dx * dx + dy * dy;
      const double t = l2 > 0 ? std::clamp(((qx - P[i].x) * dx + (qy - P[i].y) * dy) / l2, 0.0, 1.0) : 0.0;
      px = P[i].x + t * dx;
      py = P[i].y + t * dy;
      if (std::hypot(dx, dy) > 1e-12) h = std::atan2(dy, dx) * 180 / kPi;
    }
    if (heading && std::fabs(wrap180(h - *heading)) > tol) continue;
    best = std::min(best, std::hypot(qx - px, qy - py));
  }
  return best;
}

Brute brute_nearest(const HdMap& map, double qx, double qy, double max_d, std::optional<double> heading = {},
                    double tol = 45) {
  Brute b;
  for (const auto& road : map.roads)
    for (const auto& lane : road.lanes)
      for (std::size_t si = 0; si < lane.segments.size(); ++si) {
        const LaneSegment& s = lane.segments[si];
        if (!s.is_center() || s.points.empty()) continue;
        const double best = segment_distance(s, qx, qy, heading, tol);
        if (best > max_d) continue;
        if (best < b.dist) {
          b.second = b.dist;
          b.dist = best;
          b.lane = {road.id, lane.id};
          b.seg = si;
          b.found = true;
        } else {
          b.second = std::min(b.second, best);
        }
      }
  return b;
}

// Index answer == brute force: same distance; same lane when the minimum is unique.
void expect_same(const std::optional<LaneHit>& h, const Brute& b, double qx, double qy) {
  ASSERT_EQ(h.has_value(), b.found) << qx << ", " << qy;
  if (!h) return;
  EXPECT_NEAR(h->distance, b.dist, 1e-9) << qx << ", " << qy;
  if (b.second > b.dist + 1e-7) {
    EXPECT_EQ(h->lane, b.lane) << qx << ", " << qy;
    EXPECT_EQ(h->segment, b.seg) << qx << ", " << qy;
  }
}

class LaneIndexTown : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const auto r = test::run_python(std::string(testmaps::kMapLib) + R"PY(
out = sys.argv[1]
save(os.path.join(out, 'town.npz'), town())
d = town()
for road in d.values():
    for k in list(road):
        if isinstance(k, int):
            road[k] = road[k] + [dict(s) for s in road[k]]
save(os.path.join(out, 'dup.npz'), d)
)PY",
                                    dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    map_ = new HdMap(load_hd_map(dir_->path() / "town.npz"));
  }
  static void TearDownTestSuite() {
    delete map_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static HdMap* map_;
};
test::TempDir* LaneIndexTown::dir_ = nullptr;
HdMap* LaneIndexTown::map_ = nullptr;

TEST_F(LaneIndexTown, NearestLaneNeighboursSuccessorsAndHeading) {
  const LaneIndex idx(*map_);
  EXPECT_EQ(idx.segment_count(), 4u);
  EXPECT_GT(idx.chunk_count(), 400u);
  EXPECT_LE(idx.chunk_radius(), 0.5);

  const auto a = idx.nearest(50.0, 2.0);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->lane, (LaneKey{1, -1}));
  EXPECT_EQ(a->segment, 0u);
  EXPECT_NEAR(a->distance, 0.25, 1e-9);
  EXPECT_NEAR(a->lateral_offset, 0.25, 1e-9);  // +y is the right of a lane heading +x (CARLA, left-handed)
  EXPECT_NEAR(a->longitudinal_offset, 0.0, 1e-9);
  EXPECT_NEAR(a->heading_deg, 0.0, 1e-9);
  EXPECT_NEAR(a->x, 50.0, 1e-9);
  EXPECT_NEAR(a->y, 1.75, 1e-9);
  EXPECT_EQ(a->point_index, 1000u);
  EXPECT_FALSE(a->is_junction);
  ASSERT_TRUE(a->left.has_value());
  EXPECT_EQ(*a->left, (LaneKey{1, 1}));
  EXPECT_FALSE(a->right.has_value());
  EXPECT_EQ(a->successors, (std::vector<LaneKey>{{2, -1}, {5, -1}}));
  EXPECT_EQ(a->topology_type, TopologyType::kEnterJunction);

  // The other carriageway runs the opposite way.
  const auto b = idx.nearest(50.0, -2.0);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->lane, (LaneKey{1, 1}));
  EXPECT_NEAR(std::fabs(b->heading_deg), 180.0, 1e-9);
  EXPECT_NEAR(b->lateral_offset, 0.25, 1e-9);  // -y is the right of a lane heading -x
  EXPECT_EQ(*b->left, (LaneKey{1, -1}));
  EXPECT_EQ(b->successors, (std::vector<LaneKey>{{9, 1}}));
  EXPECT_TRUE(LaneIndex::opposite_direction(*a, *b));
  EXPECT_FALSE(LaneIndex::same_direction(a->heading_deg, b->heading_deg));
  EXPECT_TRUE(LaneIndex::same_direction(a->heading_deg, 30.0));
  EXPECT_NEAR(LaneIndex::heading_difference_deg(179.0, -179.0), 2.0, 1e-12);
  EXPECT_NEAR(LaneIndex::wrap_deg(540.0), 180.0, 1e-12);

  // Junction flags.
  const auto j = idx.nearest(110.0, 1.8);
  ASSERT_TRUE(j.has_value());
  EXPECT_EQ(j->lane, (LaneKey{2, -1}));
  EXPECT_TRUE(j->is_junction);
  EXPECT_EQ(j->topology_type, TopologyType::kJunction);
  const auto entering = idx.nearest(99.5, 1.7);
  ASSERT_TRUE(entering.has_value());
  EXPECT_EQ(entering->lane, (LaneKey{1, -1}));
  EXPECT_TRUE(entering->is_junction);
  EXPECT_FALSE(idx.nearest(98.0, 1.7)->is_junction);

  // The right turn: heading follows the arc.
  const double s45 = std::sqrt(0.5);
  const auto turn = idx.nearest(100 + 10 * s45 - 0.3, 11.75 - 10 * s45 + 0.3);
  ASSERT_TRUE(turn.has_value());
  EXPECT_EQ(turn->lane, (LaneKey{5, -1}));
  EXPECT_NEAR(turn->heading_deg, 45.0, 0.5);
  EXPECT_TRUE(turn->is_junction);
  EXPECT_GT(turn->lateral_offset, 0);  // towards the centre of a right turn = right of the lane

  // Beyond the start of the lane: longitudinal offset, no lateral one.
  const auto before = idx.nearest(-1.0, 1.75);
  ASSERT_TRUE(before.has_value());
  EXPECT_NEAR(before->distance, 1.0, 1e-9);
  EXPECT_NEAR(before->longitudinal_offset, -1.0, 1e-9);
  EXPECT_NEAR(before->lateral_offset, 0.0, 1e-9);
  EXPECT_EQ(before->point_index, 0u);

  EXPECT_FALSE(idx.nearest(50.0, 30.0, 5.0).has_value());
  EXPECT_FALSE(idx.nearest(NAN, 0.0).has_value());
}

TEST_F(LaneIndexTown, HeadingFilter) {
  const LaneIndex idx(*map_);
  LaneQuery q;
  q.x = 50;
  q.y = 0.2;  // 1.55 m from lane -1, 1.95 m from lane 1
  EXPECT_EQ(idx.nearest(q)->lane, (LaneKey{1, -1}));
  q.heading_deg = 178.0;  // driving -x: prefer lane 1
  auto h = idx.nearest(q);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->lane, (LaneKey{1, 1}));
  EXPECT_TRUE(h->heading_matched);
  ASSERT_TRUE(h->heading_error_deg.has_value());
  EXPECT_NEAR(std::fabs(*h->heading_error_deg), 2.0, 1e-9);
  q.heading_deg = 90.0;  // nothing runs +y here: falls back to the nearest lane
  h = idx.nearest(q);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->lane, (LaneKey{1, -1}));
  EXPECT_FALSE(h->heading_matched);
  q.strict_heading = true;
  EXPECT_FALSE(idx.nearest(q).has_value());
  q.max_distance = 80;  // the right turn (x > 107) runs within 45 deg of +y
  h = idx.nearest(q);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->lane, (LaneKey{5, -1}));
  // z window: the map is at z = 0.
  LaneQuery zq;
  zq.x = 50;
  zq.y = 2;
  zq.z = 10.0;
  EXPECT_FALSE(idx.nearest(zq).has_value());
  zq.z = 1.0;
  EXPECT_TRUE(idx.nearest(zq).has_value());
}

TEST_F(LaneIndexTown, RadiusQueries) {
  const LaneIndex idx(*map_);
  const auto pts = idx.points_within(50.0, 1.75, 0.12);
  ASSERT_EQ(pts.size(), 5u);  // x = 49.9 .. 50.1 every 0.05 m
  EXPECT_EQ(pts[0].point_index, 1000u);
  EXPECT_NEAR(pts[0].distance, 0.0, 1e-9);
  for (const auto& p : pts) EXPECT_EQ(p.lane, (LaneKey{1, -1}));
  EXPECT_TRUE(std::is_sorted(pts.begin(), pts.end(),
                             [](const LanePointHit& x, const LanePointHit& y) { return x.distance < y.distance; }));
  const auto lanes = idx.lanes_within(100.0, 0.0, 3.0);
  std::set<std::pair<int, int>> got;
  for (const auto& l : lanes) got.insert({l.lane.road, l.lane.lane});
  EXPECT_EQ(got, (std::set<std::pair<int, int>>{{1, -1}, {1, 1}, {2, -1}, {5, -1}}));
  for (const auto& l : lanes) EXPECT_NEAR(l.distance, 1.75, 1e-9);
  EXPECT_TRUE(idx.points_within(50, 30, 2).empty());
}

TEST_F(LaneIndexTown, RandomQueriesMatchBruteForce) {
  const LaneIndex idx(*map_);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-10, 130), uy(-10, 25), uh(-180, 180);
  for (int i = 0; i < 3000; ++i) {
    const double x = ux(rng), y = uy(rng);
    LaneQuery q;
    q.x = x;
    q.y = y;
    q.max_distance = 8.0;
    const auto h = idx.nearest(q);
    expect_same(h, brute_nearest(*map_, x, y, 8.0), x, y);
    // The index's own linear scan is bit-identical.
    const auto s = idx.nearest_brute_force(q);
    ASSERT_EQ(h.has_value(), s.has_value());
    if (h) {
      EXPECT_EQ(h->distance, s->distance);
      EXPECT_EQ(h->lane, s->lane);
      EXPECT_EQ(h->edge, s->edge);
    }
    // With a strict heading filter.
    q.heading_deg = uh(rng);
    q.strict_heading = true;
    expect_same(idx.nearest(q), brute_nearest(*map_, x, y, 8.0, q.heading_deg, 45.0), x, y);
  }
}

TEST_F(LaneIndexTown, DuplicatedLaneListsAreHandled) {
  MapLoadOptions raw;
  raw.dedupe_segments = false;
  const HdMap dup = load_hd_map(dir_->path() / "dup.npz", raw);
  const LaneIndex idx(dup);
  EXPECT_EQ(idx.skipped_duplicates(), 4u);
  EXPECT_EQ(idx.segment_count(), 4u);
  const LaneIndex clean(*map_);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-10, 130), uy(-10, 25);
  for (int i = 0; i < 500; ++i) {
    const double x = ux(rng), y = uy(rng);
    const auto a = idx.nearest(x, y, 8.0), b = clean.nearest(x, y, 8.0);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_EQ(a->distance, b->distance);
      EXPECT_EQ(a->lane, b->lane);
    }
  }
  EXPECT_EQ(idx.points_within(50, 1.75, 0.12).size(), 5u);  // not 10
}

// ---- random maps built in C++: uneven spacing, long edges, repeated and lone points

HdMap random_map(std::mt19937& rng) {
  HdMap map;
  std::uniform_real_distribution<double> u01(0, 1);
  for (int r = 0; r < 12; ++r) {
    Road road;
    road.id = r;
    for (int l = -2; l <= 2; ++l) {
      if (l == 0) continue;
      Lane lane;
      lane.id = l;
      const int nseg = 1 + static_cast<int>(rng() % 2);
      for (int s = 0; s < nseg; ++s) {
        LaneSegment seg;
        seg.type = LaneMarkingType::kCenter;
        seg.type_name = "Center";
        double x = u01(rng) * 200 - 100, y = u01(rng) * 200 - 100, h = u01(rng) * 2 * kPi;
        const int n = rng() % 10 == 0 ? 1 : 2 + static_cast<int>(rng() % 300);
        for (int i = 0; i < n; ++i) {
          seg.points.push_back({x, y, u01(rng), 0, 0, h * 180 / kPi});
          seg.is_junction.push_back(static_cast<std::uint8_t>(rng() % 2));
          const double step = rng() % 20 == 0 ? 0.0 : (rng() % 15 == 0 ? 1 + 4 * u01(rng) : 0.01 + 0.2 * u01(rng));
          h += (u01(rng) - 0.5) * 0.2;
          x += step * std::cos(h);
          y += step * std::sin(h);
        }
        seg.left = LaneKey{r, -l};
        seg.topology = {LaneKey{(r + 1) % 12, l}};
        lane.segments.push_back(std::move(seg));
      }
      // A marking segment that must be ignored.
      LaneSegment mk;
      mk.type = LaneMarkingType::kSolid;
      mk.type_name = "Solid";
      mk.points.push_back({0, 0, 0, 0, 0, 0});
      lane.segments.push_back(mk);
      road.lanes.push_back(std::move(lane));
    }
    map.roads.push_back(std::move(road));
  }
  return map;
}

TEST(LaneIndexRandom, NearestAndRadiusMatchBruteForce) {
  std::mt19937 rng(2024);
  for (int m = 0; m < 3; ++m) {
    const HdMap map = random_map(rng);
    for (double chunk : {0.5, 2.0}) {
      LaneIndexOptions opt;
      opt.chunk_length = chunk;
      const LaneIndex idx(map, opt);
      EXPECT_LE(idx.chunk_radius(), chunk);
      std::uniform_real_distribution<double> uq(-130, 130), ur(0, 6);
      for (int i = 0; i < 1500; ++i) {
        const double x = uq(rng), y = uq(rng);
        expect_same(idx.nearest(x, y, 25.0), brute_nearest(map, x, y, 25.0), x, y);
        if (i % 5 != 0) continue;
        const double r = ur(rng);
        // points_within == every centre vertex within r.
        std::vector<std::tuple<int, int, std::size_t, std::size_t>> want, got;
        for (const auto& road : map.roads)
          for (const auto& lane : road.lanes)
            for (std::size_t si = 0; si < lane.segments.size(); ++si) {
              const auto& s = lane.segments[si];
              if (!s.is_center()) continue;
              for (std::size_t p = 0; p < s.points.size(); ++p)
                if (std::hypot(s.points[p].x - x, s.points[p].y - y) <= r) want.emplace_back(road.id, lane.id, si, p);
            }
        for (const auto& p : idx.points_within(x, y, r)) {
          got.emplace_back(p.lane.road, p.lane.lane, p.segment, p.point_index);
          const auto& s = map.find_lane(p.lane)->segments[p.segment];
          EXPECT_EQ(p.is_junction, s.is_junction[p.point_index] != 0);
        }
        std::sort(want.begin(), want.end());
        std::sort(got.begin(), got.end());
        EXPECT_EQ(got, want) << x << ", " << y << " r=" << r;
        // lanes_within == the segments whose brute-force distance is within r.
        std::size_t within = 0;
        for (const auto& road : map.roads)
          for (const auto& lane : road.lanes)
            for (const auto& seg : lane.segments)
              if (seg.is_center() && segment_distance(seg, x, y) <= r) ++within;
        EXPECT_EQ(idx.lanes_within(x, y, r).size(), within);
      }
    }
  }
}

TEST(LaneIndexRandom, EmptyMapAndBadOptions) {
  const HdMap empty;
  const LaneIndex idx(empty);
  EXPECT_FALSE(idx.nearest(0, 0).has_value());
  EXPECT_TRUE(idx.points_within(0, 0, 10).empty());
  EXPECT_TRUE(idx.lanes_within(0, 0, 10).empty());
  LaneIndexOptions bad;
  bad.chunk_length = 0;
  EXPECT_THROW(LaneIndex(empty, bad), Error);
  // A centre segment with NaN coordinates is left out, the others still work.
  HdMap m;
  Road road;
  road.id = 1;
  Lane lane;
  lane.id = -1;
  LaneSegment good, nan_seg;
  good.type = nan_seg.type = LaneMarkingType::kCenter;
  good.points = {{0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0}};
  nan_seg.points = {{NAN, 0, 0, 0, 0, 0}, {2, 2, 0, 0, 0, 0}};
  lane.segments = {nan_seg, good};
  road.lanes.push_back(lane);
  m.roads.push_back(road);
  const LaneIndex with_nan(m);
  EXPECT_EQ(with_nan.skipped_invalid(), 1u);
  ASSERT_TRUE(with_nan.nearest(0.5, 0.5).has_value());
  EXPECT_EQ(with_nan.nearest(0.5, 0.5)->segment, 1u);
  EXPECT_NEAR(with_nan.nearest(0.5, 0.5)->distance, 0.5, 1e-12);
}

}  // namespace
}  // namespace dmoe::dataset
