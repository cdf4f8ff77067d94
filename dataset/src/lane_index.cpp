#include "dmoe/dataset/lane_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <unordered_map>

#include "dmoe/core/error.h"

namespace dmoe::dataset {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kBoundEps = 1e-9;  // slack on the pruning radius (ties must not be pruned)

struct CenterSeg {
  const LaneSegment* seg;
  LaneKey key;
  std::uint32_t seg_index;  // in its lane
};

// A kd-tree entry: `nedges` consecutive edges starting at `edge`, or one
// sub-edge [sub/nsub, (sub+1)/nsub] of a long edge (nedges == 1, nsub > 1), or
// a lone vertex (nedges == 0).
struct Chunk {
  std::uint32_t seg;
  std::uint32_t edge;
  std::uint32_t nedges;
  std::uint16_t sub;
  std::uint16_t nsub;
};

// The exact candidate for one edge.
struct Cand {
  double dist = std::numeric_limits<double>::infinity();
  std::uint32_t seg = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t edge = 0;
  double t = 0, px = 0, py = 0;
  bool valid() const { return seg != std::numeric_limits<std::uint32_t>::max(); }
};

// Smaller distance first; ties: lower segment ordinal, then lower edge.
bool better(const Cand& a, const Cand& b) {
  if (a.dist != b.dist) return a.dist < b.dist;
  if (a.seg != b.seg) return a.seg < b.seg;
  return a.edge < b.edge;
}

// sqrt(dx² + dy²): map coordinates are far from overflow, and std::hypot's
// extra care costs several times more on this hot path.
inline double dist2d(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

struct Filter {
  bool any() const { return heading || z; }
  bool heading = false;
  double heading_deg = 0, tolerance = 180;
  double hx = 1, hy = 0, cos_tol = -1;  // unit query heading, cos(tolerance)
  bool z = false;
  double z_value = 0, max_dz = 0;
};

}  // namespace

double LaneIndex::wrap_deg(double a) {
  double r = std::fmod(a, 360.0);
  if (r <= -180.0) r += 360.0;
  if (r > 180.0) r -= 360.0;
  return r;
}

double LaneIndex::heading_difference_deg(double a, double b) { return std::fabs(wrap_deg(a - b)); }

bool LaneIndex::same_direction(double a, double b, double tolerance_deg) {
  return heading_difference_deg(a, b) < tolerance_deg;
}

bool LaneIndex::opposite_direction(double a, double b, double tolerance_deg) {
  return heading_difference_deg(a, b) > 180.0 - tolerance_deg;
}

struct LaneIndex::Impl {
  struct Adaptor {
    const Impl* im;
    std::size_t kdtree_get_point_count() const { return im->chunks.size(); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return im->rep[2 * i + d]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 2,
                                                   std::uint32_t>;

  std::vector<CenterSeg> segs;
  std::vector<Chunk> chunks;
  std::vector<double> rep;  // x, y per chunk
  std::vector<float> crad;  // per chunk: max distance from rep to its geometry
  double radius = 0;        // R
  std::size_t vertices = 0, skipped = 0, invalid = 0;
  Adaptor adaptor{this};
  std::unique_ptr<Tree> tree;

  const MapPoint& pt(std::uint32_t s, std::uint32_t i) const { return segs[s].seg->points[i]; }

  // Heading of edge i of segment s (degrees); a zero-length edge (or a lone
  // point) uses the stored yaw of its first point.
  void edge_dir(std::uint32_t s, std::uint32_t i, double& hx, double& hy, double& heading) const {
    const auto& P = segs[s].seg->points;
    if (i + 1 < P.size()) {
      const double dx = P[i + 1].x - P[i].x, dy = P[i + 1].y - P[i].y;
      const double len = dist2d(dx, dy);
      if (len > 1e-12) {
        hx = dx / len;
        hy = dy / len;
        heading = std::atan2(dy, dx) * kRadToDeg;
        return;
      }
    }
    heading = LaneIndex::wrap_deg(P[i].yaw);
    hx = std::cos(heading / kRadToDeg);
    hy = std::sin(heading / kRadToDeg);
  }

  bool passes(const Filter& f, std::uint32_t s, std::uint32_t i, double t) const {
    if (f.heading && f.tolerance < 180.0) {
      // |heading difference| <= tolerance  <=>  cos(difference) >= cos(tolerance)
      const auto& P = segs[s].seg->points;
      double dx = 0, dy = 0, len = 0;
      if (i + 1 < P.size()) {
        dx = P[i + 1].x - P[i].x;
        dy = P[i + 1].y - P[i].y;
        len = dist2d(dx, dy);
      }
      if (len > 1e-12) {
        if (dx * f.hx + dy * f.hy < f.cos_tol * len) return false;
      } else if (LaneIndex::heading_difference_deg(P[i].yaw, f.heading_deg) > f.tolerance) {
        return false;
      }
    }
    if (f.z) {
      const auto& P = segs[s].seg->points;
      const double z = i + 1 < P.size() ? P[i].z + t * (P[i + 1].z - P[i].z) : P[i].z;
      if (std::fabs(z - f.z_value) > f.max_dz) return false;
    }
    return true;
  }

  // Exact evaluation of every edge of chunk c; keeps the best in `best`.
  void eval_chunk(const Chunk& c, double qx, double qy, const Filter& f, Cand& best) const {
    const auto& P = segs[c.seg].seg->points;
    if (c.nedges == 0) {
      Cand k;
      k.dist = dist2d(qx - P[c.edge].x, qy - P[c.edge].y);
      k.seg = c.seg;
      k.edge = c.edge;
      k.px = P[c.edge].x;
      k.py = P[c.edge].y;
      if (better(k, best) && (!f.any() || passes(f, c.seg, c.edge, 0))) best = k;
      return;
    }
    const double t0 = c.nsub > 1 ? static_cast<double>(c.sub) / c.nsub : 0.0;
    const double t1 = c.nsub > 1 ? static_cast<double>(c.sub + 1) / c.nsub : 1.0;
    for (std::uint32_t e = c.edge; e < c.edge + c.nedges; ++e) {
      const MapPoint& a = P[e];
      const MapPoint& b = P[e + 1];
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double l2 = dx * dx + dy * dy;
      double t = l2 > 0 ? ((qx - a.x) * dx + (qy - a.y) * dy) / l2 : 0.0;
      t = std::clamp(t, t0, t1);
      Cand k;
      k.px = a.x + t * dx;
      k.py = a.y + t * dy;
      k.dist = dist2d(qx - k.px, qy - k.py);
      k.seg = c.seg;
      k.edge = e;
      k.t = t;
      if (better(k, best) && (!f.any() || passes(f, c.seg, e, t))) best = k;
    }
  }

  // The vertices a chunk owns (each vertex belongs to exactly one chunk).
  template <class Fn>
  void owned_vertices(const Chunk& c, Fn&& fn) const {
    const std::uint32_t n = static_cast<std::uint32_t>(segs[c.seg].seg->points.size());
    if (c.nedges == 0) {
      fn(c.edge);
      return;
    }
    if (c.sub == 0)
      for (std::uint32_t v = c.edge; v < c.edge + c.nedges; ++v) fn(v);
    if (c.edge + c.nedges == n - 1 && c.sub + 1 >= c.nsub) fn(n - 1);
  }

  void add_chunk(std::uint32_t s, std::uint32_t edge, std::uint32_t nedges, std::uint16_t sub,
                 std::uint16_t nsub) {
    const auto& P = segs[s].seg->points;
    // Geometry of the chunk: its vertices, or a sub-edge's two ends.
    double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
    auto for_geometry = [&](auto&& fn) {
      if (nsub > 1) {
        const MapPoint& a = P[edge];
        const MapPoint& b = P[edge + 1];
        for (int k = 0; k < 2; ++k) {
          const double t = static_cast<double>(sub + k) / nsub;
          fn(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        }
      } else {
        for (std::uint32_t v = edge; v <= edge + nedges; ++v) fn(P[v].x, P[v].y);
      }
    };
    for_geometry([&](double x, double y) {
      lo_x = std::min(lo_x, x), lo_y = std::min(lo_y, y), hi_x = std::max(hi_x, x), hi_y = std::max(hi_y, y);
    });
    const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
    double r = 0;
    for_geometry([&](double x, double y) { r = std::max(r, dist2d(x - cx, y - cy)); });
    // Edges lie inside the convex hull of their ends, so r bounds every point of the chunk.
    radius = std::max(radius, r);
    // Rounded up so the float never understates the true radius.
    crad.push_back(std::nextafter(static_cast<float>(r), std::numeric_limits<float>::infinity()));
    chunks.push_back({s, edge, nedges, sub, nsub});
    rep.push_back(cx);
    rep.push_back(cy);
  }

  void build_chunks(std::uint32_t s, double chunk_length) {
    const auto& P = segs[s].seg->points;
    const std::uint32_t n = static_cast<std::uint32_t>(P.size());
    if (n == 1) {
      add_chunk(s, 0, 0, 0, 1);
      return;
    }
    std::uint32_t start = 0;
    double acc = 0;
    for (std::uint32_t e = 0; e + 1 < n; ++e) {
      const double len = std::hypot(P[e + 1].x - P[e].x, P[e + 1].y - P[e].y);
      if (len > chunk_length) {
        if (e > start) add_chunk(s, start, e - start, 0, 1);
        const double parts = std::ceil(len / chunk_length);
        const std::uint16_t nsub = static_cast<std::uint16_t>(std::min(parts, 65535.0));
        for (std::uint16_t k = 0; k < nsub; ++k) add_chunk(s, e, 1, k, nsub);
        start = e + 1;
        acc = 0;
        continue;
      }
      if (acc + len > chunk_length && e > start) {
        add_chunk(s, start, e - start, 0, 1);
        start = e;
        acc = 0;
      }
      acc += len;
    }
    if (n - 1 > start) add_chunk(s, start, n - 1 - start, 0, 1);
  }

  LaneHit make_hit(const Cand& c, const LaneQuery& q) const {
    const CenterSeg& cs = segs[c.seg];
    const LaneSegment& s = *cs.seg;
    LaneHit h;
    h.lane = cs.key;
    h.segment = cs.seg_index;
    h.segment_ordinal = c.seg;
    h.edge = c.edge;
    h.t = c.t;
    h.distance = c.dist;
    h.x = c.px;
    h.y = c.py;
    const std::uint32_t n = static_cast<std::uint32_t>(s.points.size());
    const bool has_next = c.edge + 1 < n;
    h.z = has_next ? s.points[c.edge].z + c.t * (s.points[c.edge + 1].z - s.points[c.edge].z)
                   : s.points[c.edge].z;
    h.point_index = (has_next && c.t > 0.5) ? c.edge + 1 : c.edge;
    h.is_junction = h.point_index < s.is_junction.size() && s.is_junction[h.point_index] != 0;
    edge_dir(c.seg, c.edge, h.dir_x, h.dir_y, h.heading_deg);
    const double rx = q.x - c.px, ry = q.y - c.py;
    h.lateral_offset = h.dir_x * ry - h.dir_y * rx;  // + right in CARLA's left-handed frame
    h.longitudinal_offset = h.dir_x * rx + h.dir_y * ry;
    h.left = s.left;
    h.right = s.right;
    h.successors = s.topology;
    h.topology_type = s.topology_type;
    if (q.heading_deg) h.heading_error_deg = LaneIndex::wrap_deg(*q.heading_deg - h.heading_deg);
    h.segment_ptr = &s;
    return h;
  }

  // nanoflann result set: evaluates chunks exactly and shrinks its radius to
  // best + R as it goes.
  struct NearestSet {
    using DistanceType = double;
    using IndexType = std::uint32_t;
    const Impl* im;
    double qx, qy, max_d;
    const Filter* f;
    Cand best;
    double bound() const { return std::min(best.dist, max_d) + im->radius + kBoundEps; }
    double worstDist() const { return bound() * bound(); }
    bool addPoint(double d2, std::uint32_t i) {
      // Cheap per-chunk lower bound before the exact evaluation.
      if (std::sqrt(d2) - im->crad[i] > std::min(best.dist, max_d) + kBoundEps) return true;
      Cand k = best;
      im->eval_chunk(im->chunks[i], qx, qy, *f, k);
      if (k.valid() && k.dist <= max_d) best = k;
      return true;
    }
    std::size_t size() const { return best.valid() ? 1 : 0; }
    bool full() const { return true; }
  };

  Cand search(double qx, double qy, double max_d, const Filter& f) const {
    if (!tree) return {};
    NearestSet rs{this, qx, qy, max_d, &f, Cand{}};
    const double query[2] = {qx, qy};
    tree->findNeighbors(rs, query, nanoflann::SearchParams());
    return rs.best;
  }

  Cand scan(double qx, double qy, double max_d, const Filter& f) const {
    Cand best;
    for (const Chunk& c : chunks) {
      Cand k = best;
      eval_chunk(c, qx, qy, f, k);
      if (k.valid() && k.dist <= max_d) best = k;
    }
    return best;
  }

  std::vector<std::uint32_t> chunks_within(double qx, double qy, double r) const {
    std::vector<std::uint32_t> out;
    if (!tree || !(r >= 0)) return out;
    const double rr = r + radius + kBoundEps;
    std::vector<std::pair<std::uint32_t, double>> found;
    const double query[2] = {qx, qy};
    tree->radiusSearch(query, rr * rr, found, nanoflann::SearchParams(32, 0, false));
    out.reserve(found.size());
    for (const auto& f : found) out.push_back(f.first);
    return out;
  }
};

LaneIndex::LaneIndex(const HdMap& map, const LaneIndexOptions& options)
    : map_(&map), impl_(std::make_unique<Impl>()) {
  if (!(options.chunk_length > 0))
    throw Error(ExitCode::kConfig, map.source, "lane index", "chunk_length must be positive");
  Impl& im = *impl_;
  for (const auto& road : map.roads) {
    for (const auto& lane : road.lanes) {
      const std::size_t lane_first = im.segs.size();
      for (std::size_t si = 0; si < lane.segments.size(); ++si) {
        const LaneSegment& s = lane.segments[si];
        if (!s.is_center() || s.points.empty()) continue;
        // Non-finite coordinates cannot be indexed (and never occur in real maps).
        if (!std::all_of(s.points.begin(), s.points.end(),
                         [](const MapPoint& p) { return std::isfinite(p.x) && std::isfinite(p.y); })) {
          ++im.invalid;
          continue;
        }
        if (options.dedupe) {
          bool dup = false;
          for (std::size_t j = lane_first; j < im.segs.size() && !dup; ++j)
            dup = segments_identical(*im.segs[j].seg, s);
          if (dup) {
            ++im.skipped;
            continue;
          }
        }
        if (s.points.size() >= std::numeric_limits<std::uint32_t>::max() ||
            im.segs.size() >= std::numeric_limits<std::uint32_t>::max() - 1)
          throw Error(ExitCode::kDataErr, map.source, "lane index", "map too large to index");
        im.segs.push_back({&s, LaneKey{road.id, lane.id}, static_cast<std::uint32_t>(si)});
        im.vertices += s.points.size();
      }
    }
  }
  for (std::uint32_t s = 0; s < im.segs.size(); ++s) im.build_chunks(s, options.chunk_length);
  if (!im.chunks.empty()) {
    // The constructor builds the tree.
    im.tree = std::make_unique<Impl::Tree>(2, im.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
}

LaneIndex::~LaneIndex() = default;
LaneIndex::LaneIndex(LaneIndex&&) noexcept = default;
LaneIndex& LaneIndex::operator=(LaneIndex&&) noexcept = default;

std::size_t LaneIndex::segment_count() const { return impl_->segs.size(); }
std::size_t LaneIndex::vertex_count() const { return impl_->vertices; }
std::size_t LaneIndex::chunk_count() const { return impl_->chunks.size(); }
std::size_t LaneIndex::skipped_duplicates() const { return impl_->skipped; }
std::size_t LaneIndex::skipped_invalid() const { return impl_->invalid; }
double LaneIndex::chunk_radius() const { return impl_->radius; }

namespace {
Filter make_filter(const LaneQuery& q, bool with_heading) {
  Filter f;
  if (with_heading && q.heading_deg) {
    f.heading = true;
    f.heading_deg = *q.heading_deg;
    f.tolerance = q.heading_tolerance_deg;
    f.hx = std::cos(f.heading_deg / kRadToDeg);
    f.hy = std::sin(f.heading_deg / kRadToDeg);
    f.cos_tol = std::cos(std::min(180.0, std::max(0.0, f.tolerance)) / kRadToDeg);
  }
  if (q.z) {
    f.z = true;
    f.z_value = *q.z;
    f.max_dz = q.max_dz;
  }
  return f;
}
}  // namespace

std::optional<LaneHit> LaneIndex::nearest(const LaneQuery& q) const {
  if (!(q.max_distance >= 0) || !std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
  Cand c = impl_->search(q.x, q.y, q.max_distance, make_filter(q, true));
  bool matched = true;
  if (!c.valid() && q.heading_deg && !q.strict_heading) {
    c = impl_->search(q.x, q.y, q.max_distance, make_filter(q, false));
    matched = false;
  }
  if (!c.valid()) return std::nullopt;
  LaneHit h = impl_->make_hit(c, q);
  h.heading_matched = matched;
  return h;
}

std::optional<LaneHit> LaneIndex::nearest(double x, double y, double max_distance) const {
  LaneQuery q;
  q.x = x;
  q.y = y;
  q.max_distance = max_distance;
  return nearest(q);
}

std::optional<LaneHit> LaneIndex::nearest_brute_force(const LaneQuery& q) const {
  if (!(q.max_distance >= 0) || !std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
  Cand c = impl_->scan(q.x, q.y, q.max_distance, make_filter(q, true));
  bool matched = true;
  if (!c.valid() && q.heading_deg && !q.strict_heading) {
    c = impl_->scan(q.x, q.y, q.max_distance, make_filter(q, false));
    matched = false;
  }
  if (!c.valid()) return std::nullopt;
  LaneHit h = impl_->make_hit(c, q);
  h.heading_matched = matched;
  return h;
}

std::vector<LanePointHit> LaneIndex::points_within(double x, double y, double r) const {
  std::vector<LanePointHit> out;
  if (!std::isfinite(x) || !std::isfinite(y)) return out;
  for (std::uint32_t ci : impl_->chunks_within(x, y, r)) {
    const Chunk& c = impl_->chunks[ci];
    const CenterSeg& cs = impl_->segs[c.seg];
    impl_->owned_vertices(c, [&](std::uint32_t v) {
      const MapPoint& p = cs.seg->points[v];
      const double d = dist2d(x - p.x, y - p.y);
      if (d <= r) {
        out.push_back({cs.key, cs.seg_index, c.seg, v, d,
                       v < cs.seg->is_junction.size() && cs.seg->is_junction[v] != 0});
      }
    });
  }
  std::sort(out.begin(), out.end(), [](const LanePointHit& a, const LanePointHit& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    if (a.segment_ordinal != b.segment_ordinal) return a.segment_ordinal < b.segment_ordinal;
    return a.point_index < b.point_index;
  });
  return out;
}

std::vector<LaneHit> LaneIndex::lanes_within(double x, double y, double r) const {
  std::vector<LaneHit> out;
  if (!std::isfinite(x) || !std::isfinite(y)) return out;
  // The best candidate per segment; a query sees a handful of segments, so a
  // flat list searched linearly beats a hash map here.
  std::vector<std::pair<std::uint32_t, Cand>> best;
  const Filter none;
  for (std::uint32_t ci : impl_->chunks_within(x, y, r)) {
    const Chunk& c = impl_->chunks[ci];
    auto it = std::find_if(best.begin(), best.end(), [&](const auto& kv) { return kv.first == c.seg; });
    if (it == best.end()) it = best.insert(best.end(), {c.seg, Cand{}});
    impl_->eval_chunk(c, x, y, none, it->second);
  }
  std::vector<Cand> cands;
  for (const auto& kv : best)
    if (kv.second.valid() && kv.second.dist <= r) cands.push_back(kv.second);
  std::sort(cands.begin(), cands.end(), better);
  LaneQuery q;
  q.x = x;
  q.y = y;
  for (const Cand& c : cands) out.push_back(impl_->make_hit(c, q));
  return out;
}

}  // namespace dmoe::dataset
