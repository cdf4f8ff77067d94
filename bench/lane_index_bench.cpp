// Nearest-lane queries per second on a synthetic large map: the kd-tree
// LaneIndex against the brute-force linear scan over every centre-line edge,
// in the same run. Map: a 20 x 20 grid of 250 m blocks (5 km x 5 km), one
// two-way road per block side, centre lines sampled every 0.05 m like
// Bench2Drive maps (bench2drive-format.md §4) -> about 8.4 M centre points.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "dmoe/dataset/lane_index.h"

namespace {

using namespace dmoe::dataset;

constexpr int kBlocks = 20;
constexpr double kBlock = 250.0;
constexpr double kStep = 0.05;       // §4: 0.05 m sampling
constexpr double kHalfLane = 1.75;
constexpr double kJunction = 10.0;   // junction zone at each end of a block side

LaneSegment centre(double x0, double y0, double x1, double y1) {
  LaneSegment s;
  s.type = LaneMarkingType::kCenter;
  s.type_name = "Center";
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = static_cast<int>(std::lround(len / kStep));
  const double yaw = std::atan2(y1 - y0, x1 - x0) * 180.0 / 3.14159265358979323846;
  s.points.reserve(n + 1);
  s.is_junction.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    s.points.push_back({x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.0, 0.0, 0.0, yaw});
    const double d = t * len;
    s.is_junction.push_back(d < kJunction || d > len - kJunction);
  }
  return s;
}

const HdMap& big_map() {
  static const HdMap map = [] {
    HdMap m;
    int id = 0;
    for (int line = 0; line <= kBlocks; ++line) {
      for (int b = 0; b < kBlocks; ++b) {
        const double c = line * kBlock, a0 = b * kBlock, a1 = (b + 1) * kBlock;
        for (int dir = 0; dir < 2; ++dir) {  // 0: along x, 1: along y
          Road road;
          road.id = id++;
          Lane fwd, back;
          fwd.id = -1;
          back.id = 1;
          if (dir == 0) {
            fwd.segments.push_back(centre(a0, c + kHalfLane, a1, c + kHalfLane));
            back.segments.push_back(centre(a1, c - kHalfLane, a0, c - kHalfLane));
          } else {
            fwd.segments.push_back(centre(c - kHalfLane, a0, c - kHalfLane, a1));
            back.segments.push_back(centre(c + kHalfLane, a1, c + kHalfLane, a0));
          }
          fwd.segments[0].left = LaneKey{road.id, 1};
          back.segments[0].left = LaneKey{road.id, -1};
          road.lanes.push_back(std::move(fwd));
          road.lanes.push_back(std::move(back));
          m.roads.push_back(std::move(road));
        }
      }
    }
    return m;
  }();
  return map;
}

const LaneIndex& big_index() {
  static const LaneIndex idx(big_map());
  return idx;
}

// Queries near the roads (a random centre point + up to 6 m of noise).
const std::vector<LaneQuery>& queries() {
  static const std::vector<LaneQuery> qs = [] {
    std::mt19937 rng(99);
    const HdMap& m = big_map();
    std::uniform_real_distribution<double> noise(-6.0, 6.0), heading(-180.0, 180.0);
    std::vector<LaneQuery> out;
    for (int i = 0; i < 4096; ++i) {
      const Road& r = m.roads[rng() % m.roads.size()];
      const LaneSegment& s = r.lanes[rng() % 2].segments[0];
      const MapPoint& p = s.points[rng() % s.points.size()];
      LaneQuery q;
      q.x = p.x + noise(rng);
      q.y = p.y + noise(rng);
      q.max_distance = 10.0;
      q.heading_deg = heading(rng);
      out.push_back(q);
    }
    return out;
  }();
  return qs;
}

void BM_BuildIndex(benchmark::State& state) {
  const HdMap& m = big_map();
  for (auto _ : state) {
    LaneIndex idx(m);
    benchmark::DoNotOptimize(idx.chunk_count());
  }
  state.counters["centre_points"] = static_cast<double>(big_index().vertex_count());
  state.counters["kd_entries"] = static_cast<double>(big_index().chunk_count());
}
BENCHMARK(BM_BuildIndex)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_NearestKdTree(benchmark::State& state) {
  const LaneIndex& idx = big_index();
  const auto& qs = queries();
  std::size_t i = 0;
  for (auto _ : state) {
    LaneQuery q = qs[i++ % qs.size()];
    q.heading_deg.reset();
    benchmark::DoNotOptimize(idx.nearest(q));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_NearestKdTree);

void BM_NearestBruteForce(benchmark::State& state) {
  const LaneIndex& idx = big_index();
  const auto& qs = queries();
  std::size_t i = 0;
  for (auto _ : state) {
    LaneQuery q = qs[i++ % qs.size()];
    q.heading_deg.reset();
    benchmark::DoNotOptimize(idx.nearest_brute_force(q));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_NearestBruteForce)->Unit(benchmark::kMillisecond);

void BM_NearestWithHeadingKdTree(benchmark::State& state) {
  const LaneIndex& idx = big_index();
  const auto& qs = queries();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(idx.nearest(qs[i++ % qs.size()]));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_NearestWithHeadingKdTree);

void BM_PointsWithin2m(benchmark::State& state) {
  const LaneIndex& idx = big_index();
  const auto& qs = queries();
  std::size_t i = 0;
  for (auto _ : state) {
    const LaneQuery& q = qs[i++ % qs.size()];
    benchmark::DoNotOptimize(idx.points_within(q.x, q.y, 2.0));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_PointsWithin2m);

}  // namespace

BENCHMARK_MAIN();
