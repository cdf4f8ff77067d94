// The statistics of a label audit (ecosystem.md §3): class-balance figures,
// confusion matrices with raw agreement and Cohen's kappa, label segments
// along a clip, and a portable seeded shuffle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dmoe::audit {

// Normalized entropy H / ln(k) of a histogram with k = counts.size() classes
// (natural log; 1 = uniform, 0 = one class). 0 when k < 2 or it is empty.
double normalized_entropy(std::span<const std::uint64_t> counts);

// sklearn's compute_class_weight("balanced"): n / (k * count_c), k = the
// number of classes with count > 0 (np.unique(y)); nullopt for an empty class.
// carla_garage computes its class weights this way (ecosystem.md §3.2 item 3).
std::vector<std::optional<double>> balanced_class_weights(std::span<const std::uint64_t> counts);

// A k x k confusion matrix, rows = the audited labels, columns = the reference.
class Confusion {
 public:
  explicit Confusion(std::size_t k = 0) : k_(k), m_(k * k, 0) {}
  void add(std::size_t ours, std::size_t ref, std::uint64_t n = 1) { m_[ours * k_ + ref] += n; }
  std::size_t size() const { return k_; }
  std::uint64_t at(std::size_t ours, std::size_t ref) const { return m_[ours * k_ + ref]; }
  std::uint64_t total() const;
  std::uint64_t agree() const;  // the diagonal
  std::uint64_t row_sum(std::size_t r) const;
  std::uint64_t col_sum(std::size_t c) const;
  // agree / total; nullopt when empty.
  std::optional<double> raw_agreement() const;
  // Cohen's kappa (p_o - p_e) / (1 - p_e), p_e = sum_c row_c col_c / n^2
  // (sklearn cohen_kappa_score, unweighted). nullopt when empty or p_e = 1
  // (both sides use one and the same class: kappa is undefined, sklearn gives NaN).
  std::optional<double> kappa() const;

 private:
  std::size_t k_;
  std::vector<std::uint64_t> m_;
};

// A maximal run of equal values along a clip.
struct Segment {
  std::uint16_t code = 0;
  std::size_t first = 0;   // position of its first frame
  std::size_t length = 0;  // frames
};
std::vector<Segment> segments(std::span<const std::uint16_t> codes);

struct TemporalStats {
  std::size_t frames = 0;
  std::size_t transitions = 0;  // frames - 1 (0 for an empty clip)
  std::size_t flips = 0;        // positions where the label changes
  std::size_t segments = 0;
  // Segments of at most `short_frames` frames with a neighbour on both sides
  // ("isolated 1-2 frame segments", likely noise), and the frames in them.
  std::size_t isolated_segments = 0;
  std::size_t isolated_frames = 0;
  // Short segments that start or end at a clip border (the clip has > 1 segment).
  std::size_t border_short_segments = 0;
};
// `isolated` (optional) receives the isolated segments.
TemporalStats temporal_stats(std::span<const std::uint16_t> codes, std::size_t short_frames,
                             std::vector<Segment>* isolated = nullptr);

// Segment-length histogram buckets: 1, 2, 3-5, 6-10, 11-20, 21-50, 51-100, 101+.
inline constexpr std::size_t kSegmentBuckets = 8;
const char* segment_bucket_name(std::size_t b);
std::size_t segment_bucket(std::size_t length);

// Fisher-Yates over a SplitMix64 stream seeded by `seed`, modulo reduction
// (core/random.h: the same on every platform, unlike std::shuffle).
void seeded_shuffle(std::vector<std::size_t>& v, std::uint64_t seed);

}  // namespace dmoe::audit
