// audit.json "temporal": flips and short segments along each clip.

#include <algorithm>
#include <array>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"

namespace dmoe::audit {

namespace {

struct Row {
  std::string clip;
  TemporalStats t;
  std::vector<Segment> iso;  // its isolated segments
};

// One head's temporal statistics over its readable files.
struct HeadTemporal {
  TemporalStats sum;
  std::size_t clips = 0, with_isolated = 0, with_flips = 0;
  std::array<std::uint64_t, kSegmentBuckets> hist{};
  std::vector<Row> rows;

  void add(const std::string& clip, const std::vector<std::uint16_t>& codes, std::size_t short_frames) {
    ++clips;
    Row row{clip, {}, {}};
    row.t = temporal_stats(codes, short_frames, &row.iso);
    for (const Segment& s : segments(codes)) ++hist[segment_bucket(s.length)];
    sum.frames += row.t.frames;
    sum.transitions += row.t.transitions;
    sum.flips += row.t.flips;
    sum.segments += row.t.segments;
    sum.isolated_segments += row.t.isolated_segments;
    sum.isolated_frames += row.t.isolated_frames;
    sum.border_short_segments += row.t.border_short_segments;
    with_isolated += row.t.isolated_segments ? 1 : 0;
    with_flips += row.t.flips ? 1 : 0;
    rows.push_back(std::move(row));
  }
};

// The clips with the most isolated segments, then flips (those with flips only).
Json worst_temporal(std::vector<Row>& rows, const HeadSpec& h, const AuditConfig& cfg) {
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    if (a.t.isolated_segments != b.t.isolated_segments) return a.t.isolated_segments > b.t.isolated_segments;
    return a.t.flips > b.t.flips;
  });
  Json worst = Json::array();
  for (const Row& r : rows) {
    if (worst.size() >= static_cast<std::size_t>(cfg.agreement.worst_clips)) break;
    if (r.t.flips == 0) break;
    Json iso = Json::array();
    for (const Segment& s : r.iso)
      iso.push_back({{"first", s.first}, {"length", s.length}, {"label", code_name(h, s.code)}});
    worst.push_back({{"clip", r.clip},
                     {"frames", r.t.frames},
                     {"flips", r.t.flips},
                     {"flip_rate", rate(r.t.flips, r.t.transitions)},
                     {"segments", r.t.segments},
                     {"isolated_segments", iso}});
  }
  return worst;
}

Json head_temporal_json(const HeadTemporal& ht, Json worst) {
  const TemporalStats& sum = ht.sum;
  Json hj;
  Json hist_j = Json::object();
  for (std::size_t b = 0; b < kSegmentBuckets; ++b) hist_j[segment_bucket_name(b)] = ht.hist[b];
  hj["clips"] = ht.clips;
  hj["frames"] = sum.frames;
  hj["transitions"] = sum.transitions;
  hj["flips"] = sum.flips;
  hj["flip_rate"] = rate(sum.flips, sum.transitions);
  hj["flips_per_clip"] = rate(sum.flips, ht.clips);
  hj["clips_with_flips"] = ht.with_flips;
  hj["segments"] = sum.segments;
  hj["mean_segment_length"] = rate(sum.frames, sum.segments);
  hj["segment_length_histogram"] = hist_j;
  hj["isolated_segments"] = sum.isolated_segments;
  hj["isolated_frames"] = sum.isolated_frames;
  hj["isolated_frame_share"] = rate(sum.isolated_frames, sum.frames);
  hj["clips_with_isolated_segments"] = ht.with_isolated;
  hj["border_short_segments"] = sum.border_short_segments;
  hj["worst_clips"] = std::move(worst);
  return hj;
}

}  // namespace

Json section_temporal(const AuditInputs& in, std::vector<Candidate>& candidates) {
  const LabelSet& L = in.labels;
  const std::size_t short_frames = static_cast<std::size_t>(in.config.temporal.short_segment_frames);
  Json heads = Json::object();
  for (const std::string& hn : in.config.temporal.heads) {
    if (!L.has_head(hn)) continue;
    const HeadSpec& h = *find_head(hn);
    HeadTemporal ht;
    for (const auto& [clip, f] : L.files.at(hn)) {
      if (!f.error.empty()) continue;
      ht.add(clip, f.codes, short_frames);
      if (hn == "camera")
        for (const Segment& s : ht.rows.back().iso)
          candidates.push_back(
              {"isolated_segment", clip, s.first,
               "isolated " + std::to_string(s.length) + "-frame " + code_name(h, s.code) + " segment"});
    }
    Json worst = worst_temporal(ht.rows, h, in.config);
    heads[hn] = head_temporal_json(ht, std::move(worst));
  }
  return {{"short_segment_frames", short_frames}, {"heads", heads}};
}

}  // namespace dmoe::audit
