#include "dmoe/audit/label_stats.h"

#include <cmath>
#include <utility>

#include "dmoe/core/random.h"

namespace dmoe::audit {

double normalized_entropy(std::span<const std::uint64_t> counts) {
  if (counts.size() < 2) return 0.0;
  std::uint64_t n = 0;
  for (std::uint64_t c : counts) n += c;
  if (n == 0) return 0.0;
  double h = 0.0;
  for (std::uint64_t c : counts) {
    if (c == 0) continue;
    const double p = static_cast<double>(c) / static_cast<double>(n);
    h -= p * std::log(p);
  }
  return h / std::log(static_cast<double>(counts.size()));
}

std::vector<std::optional<double>> balanced_class_weights(std::span<const std::uint64_t> counts) {
  std::uint64_t n = 0;
  std::size_t k = 0;
  for (std::uint64_t c : counts) {
    n += c;
    k += c > 0 ? 1 : 0;
  }
  std::vector<std::optional<double>> w(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i)
    if (counts[i] > 0)
      w[i] = static_cast<double>(n) / (static_cast<double>(k) * static_cast<double>(counts[i]));
  return w;
}

std::uint64_t Confusion::total() const {
  std::uint64_t t = 0;
  for (std::uint64_t v : m_) t += v;
  return t;
}
std::uint64_t Confusion::agree() const {
  std::uint64_t t = 0;
  for (std::size_t i = 0; i < k_; ++i) t += at(i, i);
  return t;
}
std::uint64_t Confusion::row_sum(std::size_t r) const {
  std::uint64_t t = 0;
  for (std::size_t c = 0; c < k_; ++c) t += at(r, c);
  return t;
}
std::uint64_t Confusion::col_sum(std::size_t c) const {
  std::uint64_t t = 0;
  for (std::size_t r = 0; r < k_; ++r) t += at(r, c);
  return t;
}
std::optional<double> Confusion::raw_agreement() const {
  const std::uint64_t n = total();
  if (n == 0) return std::nullopt;
  return static_cast<double>(agree()) / static_cast<double>(n);
}
std::optional<double> Confusion::kappa() const {
  const std::uint64_t n = total();
  if (n == 0) return std::nullopt;
  const double nn = static_cast<double>(n);
  double pe = 0.0;
  for (std::size_t c = 0; c < k_; ++c)
    pe += (static_cast<double>(row_sum(c)) / nn) * (static_cast<double>(col_sum(c)) / nn);
  const double po = static_cast<double>(agree()) / nn;
  if (1.0 - pe < 1e-12) return std::nullopt;
  return (po - pe) / (1.0 - pe);
}

std::vector<Segment> segments(std::span<const std::uint16_t> codes) {
  std::vector<Segment> out;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (out.empty() || out.back().code != codes[i])
      out.push_back({codes[i], i, 1});
    else
      ++out.back().length;
  }
  return out;
}

TemporalStats temporal_stats(std::span<const std::uint16_t> codes, std::size_t short_frames,
                             std::vector<Segment>* isolated) {
  TemporalStats t;
  t.frames = codes.size();
  t.transitions = codes.empty() ? 0 : codes.size() - 1;
  const std::vector<Segment> segs = segments(codes);
  t.segments = segs.size();
  t.flips = segs.empty() ? 0 : segs.size() - 1;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    if (segs[s].length > short_frames || segs.size() < 2) continue;
    if (s == 0 || s + 1 == segs.size()) {
      ++t.border_short_segments;
      continue;
    }
    ++t.isolated_segments;
    t.isolated_frames += segs[s].length;
    if (isolated) isolated->push_back(segs[s]);
  }
  return t;
}

const char* segment_bucket_name(std::size_t b) {
  static const char* names[kSegmentBuckets] = {"1", "2", "3-5", "6-10", "11-20", "21-50", "51-100", "101+"};
  return b < kSegmentBuckets ? names[b] : "?";
}

std::size_t segment_bucket(std::size_t n) {
  if (n <= 1) return 0;
  if (n == 2) return 1;
  if (n <= 5) return 2;
  if (n <= 10) return 3;
  if (n <= 20) return 4;
  if (n <= 50) return 5;
  if (n <= 100) return 6;
  return 7;
}

void seeded_shuffle(std::vector<std::size_t>& v, std::uint64_t seed) { SplitMix64(seed).shuffle_modulo(v); }

}  // namespace dmoe::audit
