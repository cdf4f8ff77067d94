// write_shard() / complete_shard(): one shard of the plan — its samples'
// arrays and metadata encoded, the image files named, all written in their
// shuffled order through a TarWriter, then the file renamed into place and its
// record written (build_internal.h); shard_done() for a rerun.
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <set>
#include <span>

#include <opencv2/imgproc.hpp>

#include "build_internal.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/random.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/sample.h"
#include "dmoe/shards/stats.h"

namespace dmoe::shards::builder {
namespace fs = std::filesystem;
using dataset::encode_npy;

namespace {

struct Pending {
  std::string key;
  std::array<std::string, kMemberCount> arrays;  // non-image members, encoded
  std::array<fs::path, kMemberCount> images;
  labels::CameraLabel camera = labels::CameraLabel::kNull;
  std::vector<int> skill;
  std::array<float, kHistoryFrames * kStateDim> state{};
  std::vector<float> traj;
};

Json meta_json(const ClipEntry& clip, const SampleArrays& s, const ClipLabels& labels,
               const LabelStore& store, int horizon, const std::string& key) {
  Json m;
  m["key"] = key;
  m["clip"] = clip.name;
  m["frame"] = s.frame;
  m["split"] = clip.split;
  if (clip.parsed) {
    m["scenario"] = clip.parsed->scenario;
    m["town"] = clip.parsed->town;
    m["route"] = clip.parsed->route_id;
    m["weather"] = clip.parsed->weather_id ? Json(*clip.parsed->weather_id) : Json(nullptr);
  } else {
    m["scenario"] = nullptr;
    m["town"] = nullptr;
    m["route"] = nullptr;
    m["weather"] = nullptr;
  }
  const auto t = static_cast<std::size_t>(s.frame);
  m["camera_label"] = labels::camera_label_name(labels.camera[t]);
  m["camera_id"] = labels::camera_training_id(labels.camera[t]);
  Json skills = Json::object();
  for (std::size_t k = 0; k < store.schemes().size(); ++k) {
    const int id = labels.skill[k][t];
    skills[store.schemes()[k].name] = {{"label", id < 0 ? Json(nullptr) : Json(labels.raw[k][t])},
                                       {"id", id}};
  }
  m["skills"] = skills;
  m["horizon"] = horizon;
  m["dt"] = kFrameDt;
  m["history_frames"] = s.history_frames;
  m["prev_front_frame"] = s.prev_front_frame;
  m["ego_extent"] = Json::array();
  m["box_ids"] = s.box_ids;
  Json classes = Json::array();
  for (std::uint8_t w : s.box_walker) classes.push_back(w ? "walker" : "vehicle");
  m["box_classes"] = classes;
  return m;
}

// Reads anno frame k of a clip (json.gz, else json) into its FrameState.
FrameState read_frame_state(dataset::AnnoReader& reader, dataset::AnnoFrame& frame, const fs::path& anno_dir,
                            long long k) {
  fs::path file = anno_dir / (dataset::frame_stem(k) + ".json.gz");
  if (!fs::exists(file)) file = anno_dir / (dataset::frame_stem(k) + ".json");
  reader.read_into(file, frame);
  frame.index = static_cast<int>(k);
  return frame_state(frame);
}

// Sample t of `clip`: its arrays and metadata encoded, its image files named.
// `window` covers first_frame_needed(t) … last_frame_needed(t, H).
Pending make_pending(const ShardContext& ctx, const ClipEntry& clip, const ClipLabels& labels,
                     std::span<const FrameState> window, long long t, const SampleConfig& scfg,
                     long long& nonfinite) {
  const int H = scfg.horizon;
  const SampleArrays s = make_sample(window, t, scfg);
  nonfinite += s.nonfinite;
  Pending q;
  q.key = sample_key(clip.name, t);
  const std::size_t st_shape[2] = {kHistoryFrames, kStateDim};
  const std::size_t nav_shape[1] = {2};
  const std::size_t traj_shape[2] = {static_cast<std::size_t>(H), 2};
  const std::size_t box_shape[3] = {s.box_count, static_cast<std::size_t>(H), kBoxFields};
  q.arrays[member_index(Member::kState)] = encode_npy(std::span<const float>(s.state), st_shape);
  q.arrays[member_index(Member::kNav)] = encode_npy(std::span<const float>(s.nav), nav_shape);
  q.arrays[member_index(Member::kTraj)] = encode_npy(std::span<const float>(s.traj), traj_shape);
  q.arrays[member_index(Member::kBoxes)] = encode_npy(std::span<const float>(s.boxes), box_shape);
  Json meta = meta_json(clip, s, labels, *ctx.labels, H, q.key);
  const FrameState& cur = window[static_cast<std::size_t>(t - window.front().index)];
  meta["ego_extent"] = cur.ego_extent;
  meta["command_far"] = cur.command_far;
  meta["command_near"] = cur.command_near;
  q.arrays[member_index(Member::kMeta)] = meta.dump();
  for (Member m : kViews) {
    const long long k = m == Member::kFrontPrev ? s.prev_front_frame : t;
    q.images[member_index(m)] =
        clip.dir / "camera" / dataset::camera_folder(member_camera(m)) / (dataset::frame_stem(k) + ".jpg");
  }
  q.camera = labels.camera[static_cast<std::size_t>(t)];
  for (const auto& v : labels.skill) q.skill.push_back(v[static_cast<std::size_t>(t)]);
  q.state = s.state;
  q.traj = s.traj;
  return q;
}

// The writing half of a shard: samples go to its TarWriter (at the temp name)
// in the order they are added, and are counted for its record.
class ShardOutput {
 public:
  ShardOutput(const ShardContext& ctx, const ShardSpec& spec)
      : c_(*ctx.config), spec_(spec), schemes_(ctx.labels->schemes()), tmp_(partial_file(c_.out, spec.name)) {
    fs::create_directories(tmp_.parent_path());
    tar_ = std::make_unique<TarWriter>(tmp_, c_.fsync, c_.direct_io);
    skill_counts_.resize(schemes_.size());
    skill_missing_.assign(schemes_.size(), 0);
    for (std::size_t k = 0; k < schemes_.size(); ++k) skill_counts_[k].assign(schemes_[k].classes.size(), 0);
    if (c_.resize_width > 0) codec_ = std::make_unique<image::JpegCodec>();
  }

  void add(Pending& q) {
    std::array<std::string_view, kMemberCount> views;
    std::array<const fs::path*, kMemberCount> pass_through{};  // images copied untouched
    for (std::size_t m = 0; m < kMemberCount; ++m) {
      if (!is_image(static_cast<Member>(m))) {
        views[m] = q.arrays[m];
        continue;
      }
      if (!codec_) {
        pass_through[m] = &q.images[m];
        continue;
      }
      read_file_into(q.images[m], files_[m], std::uint64_t{256} << 20);
      codec_->decode_into(files_[m], q.images[m].string(),
                          {image::PixelOrder::kRgb, c_.resize_width, c_.resize_height, true}, decoded_);
      cv::resize(decoded_, resized_, cv::Size(c_.resize_width, c_.resize_height), 0, 0, cv::INTER_AREA);
      reencoded_[m] = codec_->encode(resized_, {image::PixelOrder::kRgb, c_.jpeg_quality, true});
      views[m] = reencoded_[m];
    }
    write_sample(*tar_, q.key, views, pass_through);
    ++samples_;
    ++cam_counts_[static_cast<std::size_t>(q.camera)];
    ++id_counts_[static_cast<std::size_t>(labels::camera_training_id(q.camera))];
    for (std::size_t k = 0; k < schemes_.size(); ++k) {
      if (q.skill[k] < 0)
        ++skill_missing_[k];
      else
        ++skill_counts_[k][static_cast<std::size_t>(q.skill[k])];
    }
    clips_in_.insert(q.key.substr(0, q.key.rfind('/')));
    if (spec_.split == "train") values_.add_sample(q.state, q.traj);
  }

  // Hands the archive to its writer's threads (they drain and fsync) and
  // returns the shard with its record (sha256 filled in by complete_shard).
  ShardDraft finish(long long nonfinite, const std::vector<Skip>& skipped) {
    tar_->finish_async();
    ShardDraft d;
    d.tmp = tmp_;
    d.out = c_.out / spec_.name;
    d.name = spec_.name;
    d.split = spec_.split;
    Json& rec = d.rec;
    rec["name"] = spec_.name;
    rec["split"] = spec_.split;
    rec["samples"] = samples_;
    rec["bytes"] = tar_->bytes_written();
    rec["sha256"] = "";  // known once the writer is done (complete_shard)
    rec["clips"] = clips_in_;
    Json cams = Json::object();
    for (labels::CameraLabel l : labels::kAllCameraLabels)
      cams[labels::camera_label_name(l)] = cam_counts_[static_cast<std::size_t>(l)];
    rec["camera_labels"] = cams;
    rec["camera_ids"] = id_counts_;
    Json sk = Json::object();
    for (std::size_t k = 0; k < schemes_.size(); ++k) {
      Json counts = Json::object();
      for (std::size_t cl = 0; cl < schemes_[k].classes.size(); ++cl)
        counts[schemes_[k].classes[cl]] = skill_counts_[k][cl];
      counts["null"] = skill_missing_[k];
      sk[schemes_[k].name] = counts;
    }
    rec["skills"] = sk;
    rec["nonfinite_values"] = nonfinite;
    Json sj = Json::array();
    for (const Skip& s : skipped) sj.push_back({{"clip", s.clip}, {"reason", s.reason}});
    rec["skipped_clips"] = sj;
    if (spec_.split == "train") d.values = values_.serialize();
    d.tar = std::move(tar_);
    return d;
  }

 private:
  const BuildConfig& c_;
  const ShardSpec& spec_;
  const std::vector<SkillScheme>& schemes_;
  fs::path tmp_;
  std::unique_ptr<TarWriter> tar_;
  std::size_t samples_ = 0;
  FeatureValues values_;
  std::array<std::uint64_t, labels::kCameraLabelCount> cam_counts_{};
  std::array<std::uint64_t, labels::kCandidateViewCount> id_counts_{};
  std::vector<std::vector<std::uint64_t>> skill_counts_;
  std::vector<std::uint64_t> skill_missing_;
  std::set<std::string> clips_in_;
  // Re-encoding only (capacity reused).
  std::unique_ptr<image::JpegCodec> codec_;
  std::array<std::string, kMemberCount> files_, reencoded_;
  cv::Mat decoded_, resized_;
};

SampleConfig sample_config(const BuildConfig& c) {
  SampleConfig scfg;
  scfg.horizon = c.horizon;
  scfg.box_radius = c.box_radius;
  scfg.max_boxes = c.max_boxes;
  return scfg;
}

// The order samples take inside a shard of n: shuffled by seed.
std::vector<std::size_t> sample_order(const BuildConfig& c, const ShardSpec& spec, std::size_t n) {
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  SplitMix64(seed_from_parts({c.seed, fnv1a("samples/" + spec.name)})).shuffle(order);
  return order;
}

// The samples of piece `p` of `clip`, in frame order; its anno frames are
// read once (a sample's window overlaps its neighbours').
std::vector<Pending> read_piece(const ShardContext& ctx, const ClipEntry& clip, const Piece& p,
                                const SampleConfig& scfg, dataset::AnnoReader& reader,
                                dataset::AnnoFrame& frame, long long& nonfinite) {
  const ClipLabels labels = ctx.labels->load(clip.name, static_cast<std::size_t>(clip.frames));
  const long long f0 = first_frame_needed(p.first);
  const long long f1 = last_frame_needed(p.first + p.count - 1, scfg.horizon);
  std::vector<FrameState> states;
  states.reserve(static_cast<std::size_t>(f1 - f0 + 1));
  for (long long k = f0; k <= f1; ++k)
    states.push_back(read_frame_state(reader, frame, clip.dir / "anno", k));
  std::vector<Pending> piece;
  for (long long t = p.first; t < p.first + p.count; ++t) {
    const long long w0 = first_frame_needed(t), w1 = last_frame_needed(t, scfg.horizon);
    const std::span<const FrameState> window(states.data() + (w0 - f0),
                                             static_cast<std::size_t>(w1 - w0 + 1));
    piece.push_back(make_pending(ctx, clip, labels, window, t, scfg, nonfinite));
  }
  return piece;
}

}  // namespace

ShardDraft write_shard(const ShardContext& ctx, const ShardSpec& spec) {
  const BuildConfig& c = *ctx.config;
  const SampleConfig scfg = sample_config(c);
  const auto t_start = std::chrono::steady_clock::now();
  std::vector<Pending> samples;
  samples.reserve(static_cast<std::size_t>(spec.samples));
  std::vector<Skip> skipped;
  long long nonfinite = 0;
  dataset::AnnoReader reader;
  dataset::AnnoFrame frame;
  for (const Piece& p : spec.pieces) {
    const ClipEntry& clip = ctx.plan->clips[p.clip];
    std::vector<Pending> piece;
    long long piece_nonfinite = 0;
    try {
      piece = read_piece(ctx, clip, p, scfg, reader, frame, piece_nonfinite);
    } catch (const Error& e) {
      if (c.strict) throw;
      spdlog::warn("{}: skipping clip {} samples {}..{}: {}", spec.name, clip.name, p.first,
                   p.first + p.count - 1, e.what());
      skipped.push_back({clip.name, e.what()});
      continue;
    }
    nonfinite += piece_nonfinite;
    for (Pending& q : piece) samples.push_back(std::move(q));
  }
  const double prepare_s = seconds_since(t_start);
  const auto t_tar = std::chrono::steady_clock::now();
  ShardOutput out(ctx, spec);
  for (std::size_t i : sample_order(c, spec, samples.size())) {
    out.add(samples[i]);
    samples[i] = Pending{};  // free as we go
  }
  ShardDraft d = out.finish(nonfinite, skipped);
  d.prepare_s = prepare_s;
  d.tar_s = seconds_since(t_tar);
  return d;
}

Json complete_shard(const BuildConfig& c, ShardDraft& d) {
  const auto t0 = std::chrono::steady_clock::now();
  d.tar->wait();
  fs::rename(d.tmp, d.out);
  d.rec["sha256"] = d.tar->sha256();
  d.tar.reset();
  if (d.split == "train") write_file_atomic(values_file(c.out, d.name), d.values, durability(c));
  write_file_atomic(done_file(c.out, d.name), dump(d.rec), durability(c));
  spdlog::debug(
      "dataset build: {}: samples prepared in {:.3f} s, tar written in {:.3f} s, completed (fsync) {:.3f} s "
      "later",
      d.name, d.prepare_s, d.tar_s, seconds_since(t0));
  return d.rec;
}

bool shard_done(const fs::path& out, const std::string& name) {
  const fs::path rec = done_file(out, name);
  std::error_code ec;
  if (!fs::exists(rec, ec)) return false;
  Json j;
  try {
    j = parse_json_file(rec);
  } catch (const Error&) {
    return false;
  }
  if (!j.is_object() || j.value("name", "") != name || !j.contains("bytes")) return false;
  if (j.value("split", "") == "train" && !fs::exists(values_file(out, name), ec)) return false;
  const auto size = fs::file_size(out / name, ec);
  return !ec && size == j["bytes"].get<std::uint64_t>();
}

}  // namespace dmoe::shards::builder
