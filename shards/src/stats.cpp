#include "dmoe/shards/stats.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/shards/clip_samples.h"

namespace dmoe::shards {
namespace {
constexpr char kMagic[8] = {'D', 'M', 'O', 'E', 'V', 'A', 'L', '1'};
constexpr std::array<const char*, kFeatureCount> kNames = {
    "speed", "acceleration", "angular_velocity", "theta", "fur_x", "fur_y", "command_far_x", "command_far_y"};

// Order-preserving map float -> uint32 (negative values flipped).
inline std::uint32_t key_of(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  return (b & 0x80000000u) ? ~b : (b | 0x80000000u);
}
inline float float_of(std::uint32_t k) {
  const std::uint32_t b = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}

// Streams the side files: calls fn(family, values, n) per chunk.
template <class Fn>
void for_each_chunk(const std::vector<std::filesystem::path>& files, Fn&& fn) {
  std::string data;
  for (const auto& p : files) {
    read_file_into(p, data);
    const std::string src = p.string();
    if (data.size() < 12 || std::memcmp(data.data(), kMagic, 8) != 0)
      throw_data_error(src, "", "not a values file");
    std::uint32_t families;
    std::memcpy(&families, data.data() + 8, 4);
    if (families != kFeatureCount) throw_data_error(src, "", "unexpected family count");
    std::size_t pos = 12;
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      std::uint64_t n;
      if (pos + 8 > data.size()) throw_data_error(src, kNames[f], "truncated");
      std::memcpy(&n, data.data() + pos, 8);
      pos += 8;
      if (n > (data.size() - pos) / 4) throw_data_error(src, kNames[f], "truncated");
      fn(f, data.data() + pos, static_cast<std::size_t>(n));
      pos += static_cast<std::size_t>(n) * 4;
    }
  }
}
}  // namespace

const char* feature_name(Feature f) { return kNames[static_cast<std::size_t>(f)]; }

void FeatureValues::add_sample(std::span<const float> state, std::span<const float> traj) {
  auto& v = v_;
  for (int k = 0; k < kHistoryFrames; ++k) {
    const float* t = state.data() + k * kStateDim;
    v[0].push_back(t[0]);
    for (int a = 0; a < 3; ++a) v[1].push_back(t[1 + a]);
    for (int a = 0; a < 3; ++a) v[2].push_back(t[4 + a]);
    v[3].push_back(t[7]);
    v[6].push_back(t[8]);
    v[7].push_back(t[9]);
  }
  for (std::size_t h = 0; h + 1 < traj.size(); h += 2) {
    v[4].push_back(traj[h]);
    v[5].push_back(traj[h + 1]);
  }
  ++samples_;
}

std::string FeatureValues::serialize() const {
  std::string out(kMagic, 8);
  const std::uint32_t families = kFeatureCount;
  out.append(reinterpret_cast<const char*>(&families), 4);
  for (const auto& v : v_) {
    const std::uint64_t n = v.size();
    out.append(reinterpret_cast<const char*>(&n), 8);
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * 4);
  }
  return out;
}

double percentile_sorted(std::span<const float> x, double q) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = q / 100.0 * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  const double t = pos - static_cast<double>(lo);
  const double a = x[lo], b = x[hi];
  // numpy's _lerp: a + (b - a) t, computed from the upper end when t >= 0.5.
  return t >= 0.5 ? b - (b - a) * (1.0 - t) : a + (b - a) * t;
}

std::array<FeatureSummary, kFeatureCount> summarize_values(const std::vector<std::filesystem::path>& files) {
  std::array<FeatureSummary, kFeatureCount> out{};
  // Pass 1: counts, sums, min/max and a histogram of the top 16 key bits.
  std::vector<std::vector<std::uint64_t>> hist(kFeatureCount, std::vector<std::uint64_t>(65536, 0));
  std::array<double, kFeatureCount> sum{};
  std::array<float, kFeatureCount> mn, mx;
  mn.fill(std::numeric_limits<float>::infinity());
  mx.fill(-std::numeric_limits<float>::infinity());
  for_each_chunk(files, [&](std::size_t f, const char* p, std::size_t n) {
    auto& h = hist[f];
    for (std::size_t i = 0; i < n; ++i) {
      float v;
      std::memcpy(&v, p + 4 * i, 4);
      ++h[key_of(v) >> 16];
      sum[f] += v;
      mn[f] = std::min(mn[f], v);
      mx[f] = std::max(mx[f], v);
    }
    out[f].count += n;
  });
  // The order statistics each percentile needs: ranks floor(pos) and floor(pos)+1.
  struct Want {
    std::uint64_t rank;
    std::uint32_t bucket = 0;
    std::uint64_t below = 0;  // values in lower buckets
    float value = 0;
  };
  std::array<std::array<Want, 4>, kFeatureCount> want{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const std::uint64_t n = out[f].count;
    if (n == 0) continue;
    const double qs[2] = {1.0, 99.0};
    for (int qi = 0; qi < 2; ++qi) {
      const double pos = qs[qi] / 100.0 * static_cast<double>(n - 1);
      const auto lo = static_cast<std::uint64_t>(std::floor(pos));
      want[f][static_cast<std::size_t>(2 * qi)].rank = lo;
      want[f][static_cast<std::size_t>(2 * qi + 1)].rank = std::min(lo + 1, n - 1);
    }
    for (Want& w : want[f]) {
      std::uint64_t acc = 0;
      for (std::uint32_t b = 0; b < 65536; ++b) {
        if (acc + hist[f][b] > w.rank) {
          w.bucket = b;
          w.below = acc;
          break;
        }
        acc += hist[f][b];
      }
    }
  }
  // Pass 2: histograms of the low 16 bits inside the wanted buckets.
  std::vector<std::vector<std::vector<std::uint64_t>>> low(kFeatureCount);
  for (std::size_t f = 0; f < kFeatureCount; ++f)
    low[f].assign(4, std::vector<std::uint64_t>(out[f].count ? 65536 : 0, 0));
  for_each_chunk(files, [&](std::size_t f, const char* p, std::size_t n) {
    if (out[f].count == 0) return;
    for (std::size_t i = 0; i < n; ++i) {
      float v;
      std::memcpy(&v, p + 4 * i, 4);
      const std::uint32_t k = key_of(v);
      for (std::size_t w = 0; w < 4; ++w)
        if ((k >> 16) == want[f][w].bucket) ++low[f][w][k & 0xffff];
    }
  });
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    FeatureSummary& s = out[f];
    if (s.count == 0) {
      s.p1 = s.p99 = s.min = s.max = s.mean = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    for (std::size_t w = 0; w < 4; ++w) {
      Want& x = want[f][w];
      std::uint64_t acc = x.below;
      for (std::uint32_t b = 0; b < 65536; ++b) {
        if (acc + low[f][w][b] > x.rank) {
          x.value = float_of((x.bucket << 16) | b);
          break;
        }
        acc += low[f][w][b];
      }
    }
    const double qs[2] = {1.0, 99.0};
    double res[2];
    for (int qi = 0; qi < 2; ++qi) {
      const double pos = qs[qi] / 100.0 * static_cast<double>(s.count - 1);
      const double t = pos - std::floor(pos);
      const double a = want[f][static_cast<std::size_t>(2 * qi)].value;
      const double b = want[f][static_cast<std::size_t>(2 * qi + 1)].value;
      res[qi] = t >= 0.5 ? b - (b - a) * (1.0 - t) : a + (b - a) * t;
    }
    s.p1 = res[0];
    s.p99 = res[1];
    s.min = mn[f];
    s.max = mx[f];
    s.mean = sum[f] / static_cast<double>(s.count);
  }
  return out;
}

Json stats_json(const std::array<FeatureSummary, kFeatureCount>& s, int horizon, std::uint64_t samples) {
  auto num = [](double v) -> Json { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json j;
  j["format"] = "dmoe-stats-v1";
  j["split"] = "train";
  j["horizon"] = horizon;
  j["samples"] = samples;
  j["percentiles"] = {1, 99};
  j["interpolation"] = "linear (numpy.percentile default)";
  j["normalization"] = "z' = 2 (z - p1) / (p99 - p1) - 1";
  Json dm = Json::object();
  Json fam = Json::object();
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    dm[kNames[f]] = {num(s[f].p1), num(s[f].p99)};
    fam[kNames[f]] = {{"count", s[f].count},  {"p1", num(s[f].p1)},   {"p99", num(s[f].p99)},
                      {"min", num(s[f].min)}, {"max", num(s[f].max)}, {"mean", num(s[f].mean)}};
  }
  j["b2d_statistics"] = dm;
  j["families"] = fam;
  return j;
}

NormStats NormStats::load(const std::filesystem::path& file) {
  const std::string src = file.string();
  json::Document doc = json::Document::parse(read_file(file, std::uint64_t{16} << 20), src);
  json::Value root = doc.root();
  if (!root.is_object()) throw_data_error(src, "", "expected a JSON object");
  NormStats n;
  json::Value table = root;
  if (const json::Value dm = root.find("b2d_statistics"); dm.valid()) table = dm;
  if (const json::Value h = root.find("horizon"); h.is_integer()) n.horizon = static_cast<int>(h.as_int64());
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const json::Value v = table.find(kNames[f]);
    if (!v.is_array() || v.size() != 2 || !v.at(0).is_number() || !v.at(1).is_number())
      throw_data_error(src, kNames[f], "expected [p1, p99] numbers");
    n.p1[f] = v.at(0).as_double();
    n.p99[f] = v.at(1).as_double();
    if (!(n.p99[f] > n.p1[f])) throw_data_error(src, kNames[f], "p99 must be above p1");
  }
  return n;
}

void NormStats::normalize_state(std::span<float> state) const {
  for (std::size_t k = 0; k + kStateDim <= state.size(); k += kStateDim) {
    float* t = state.data() + k;
    t[0] = normalize(Feature::kSpeed, t[0]);
    for (int a = 1; a < 4; ++a) t[a] = normalize(Feature::kAcceleration, t[a]);
    for (int a = 4; a < 7; ++a) t[a] = normalize(Feature::kAngularVelocity, t[a]);
    t[7] = normalize(Feature::kTheta, t[7]);
    t[8] = normalize(Feature::kCommandFarX, t[8]);
    t[9] = normalize(Feature::kCommandFarY, t[9]);
  }
}
void NormStats::normalize_nav(std::span<float> nav) const {
  if (nav.size() >= 2) {
    nav[0] = normalize(Feature::kCommandFarX, nav[0]);
    nav[1] = normalize(Feature::kCommandFarY, nav[1]);
  }
}
void NormStats::normalize_traj(std::span<float> traj) const {
  for (std::size_t h = 0; h + 1 < traj.size(); h += 2) {
    traj[h] = normalize(Feature::kFurX, traj[h]);
    traj[h + 1] = normalize(Feature::kFurY, traj[h + 1]);
  }
}

}  // namespace dmoe::shards
