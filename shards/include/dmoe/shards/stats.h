// Normalization statistics (drivemoe-implementation.md §4, DM get_statistics.py):
// percentile 1 and 99 per feature family over every value of the train split's
// samples, numpy.percentile's default (linear) interpolation; normalization
// z' = 2 (z - p1) / (p99 - p1) - 1, inverse z = (z' + 1)(p99 - p1)/2 + p1.
//
// Families and the values they pool, per sample:
//   speed             state[:, 0]        (5)
//   acceleration      state[:, 1:4]      (15, the 3 axes share one range)
//   angular_velocity  state[:, 4:7]      (15)
//   theta             state[:, 7]        (5)
//   fur_x, fur_y      traj[:, 0], [:, 1] (H each)
//   command_far_x/_y  state[:, 8], [:, 9] (5 each)
// stats.json holds {"b2d_statistics": {family: [p1, p99]}} in DM's own
// b2d_statistics.json layout, plus counts, min, max and mean per family.
//
// The percentiles are exact and memory-bounded: each train shard's values go
// to a float32 side file; a two-pass radix select over those files finds the
// order statistics (no full sort, 4 MB of counters per family).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::shards {

enum class Feature : std::uint8_t {
  kSpeed,
  kAcceleration,
  kAngularVelocity,
  kTheta,
  kFurX,
  kFurY,
  kCommandFarX,
  kCommandFarY
};
inline constexpr std::size_t kFeatureCount = 8;
// DM b2d_statistics.json keys.
const char* feature_name(Feature f);

// Per-shard value collector.
class FeatureValues {
 public:
  // Adds one sample's values from its state [5][10] and traj [H][2].
  void add_sample(std::span<const float> state, std::span<const float> traj);
  const std::vector<float>& values(Feature f) const { return v_[static_cast<std::size_t>(f)]; }
  std::size_t samples() const { return samples_; }
  // Side file: "DMOEVAL1", u32 family count, then per family u64 count + float32 values (LE).
  std::string serialize() const;

 private:
  std::array<std::vector<float>, kFeatureCount> v_;
  std::size_t samples_ = 0;
};

struct FeatureSummary {
  std::uint64_t count = 0;
  double p1 = 0, p99 = 0, min = 0, max = 0, mean = 0;
};

// Exact percentiles over the union of the side files. Error(kDataErr) for a bad file.
std::array<FeatureSummary, kFeatureCount> summarize_values(const std::vector<std::filesystem::path>& files);

// numpy.percentile(x, q) (linear) of an already sorted array; for tests and small inputs.
double percentile_sorted(std::span<const float> sorted, double q);

Json stats_json(const std::array<FeatureSummary, kFeatureCount>& s, int horizon, std::uint64_t samples);

// Loaded stats.json (or DM's b2d_statistics.json) for normalization.
struct NormStats {
  std::array<double, kFeatureCount> p1{}, p99{};
  int horizon = 0;  // 0 when the file does not say (DM's own file)

  // Error(kNoInput) missing, Error(kDataErr, file, family) when a family is missing or p99 <= p1.
  static NormStats load(const std::filesystem::path& file);
  float normalize(Feature f, float z) const {
    const auto i = static_cast<std::size_t>(f);
    return static_cast<float>(2.0 * (z - p1[i]) / (p99[i] - p1[i]) - 1.0);
  }
  float denormalize(Feature f, float z) const {
    const auto i = static_cast<std::size_t>(f);
    return static_cast<float>((z + 1.0) * (p99[i] - p1[i]) / 2.0 + p1[i]);
  }
  // In place: state [5][10], nav [2], traj [H][2].
  void normalize_state(std::span<float> state) const;
  void normalize_nav(std::span<float> nav) const;
  void normalize_traj(std::span<float> traj) const;
};

}  // namespace dmoe::shards
