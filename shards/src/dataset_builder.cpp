#include "dmoe/shards/dataset_builder.h"

#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "dmoe/core/blocking_queue.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/core/random.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/dataset/split_file.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/label_store.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/shards/sample.h"
#include "dmoe/shards/stats.h"
#include "dmoe/shards/tar_writer.h"

namespace dmoe::shards {
namespace fs = std::filesystem;
using dataset::encode_npy;

namespace {

// ---------------------------------------------------------------- helpers

std::uint64_t file_size_or_zero(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_size);
}

bool split_name_ok(std::string_view s) {
  if (s.empty() || s.size() > 32) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::string shard_name(const std::string& split, std::size_t index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "-%06zu.tar", index);
  return split + buf;
}

fs::path build_dir(const fs::path& out) { return out / ".build"; }
fs::path plan_file(const fs::path& out) { return build_dir(out) / "plan.json"; }
fs::path done_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "done" / (shard + ".json");
}
fs::path values_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "values" / (shard + ".f32");
}
fs::path partial_file(const fs::path& out, const std::string& shard) {
  return build_dir(out) / "tmp" / (shard + ".partial");
}

Json parse_json_file(const fs::path& p) {
  const std::string text = read_file(p, std::uint64_t{1} << 30);
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    throw_data_error(p.string(), "", std::string("bad JSON: ") + e.what());
  }
}

std::string dump(const Json& j) {
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::strict) + "\n";
}

// ---------------------------------------------------------------- splits

struct SplitAssign {
  Json source;                               // recorded in the config
  std::map<std::string, std::string> split;  // clip -> split (clips not listed: train)
  std::string of(const std::string& clip) const {
    auto it = split.find(clip);
    return it == split.end() ? "train" : it->second;
  }
};

SplitAssign load_splits(const BuildConfig& c) {
  SplitAssign s;
  auto from_split_file = [&](std::string_view text, const std::string& source) {
    const dataset::SplitFile f = dataset::SplitFile::parse(text, source, dataset::ParseMode::kTolerant);
    for (const dataset::Split& sp : f.splits()) {
      if (!split_name_ok(sp.name))
        throw Error(ExitCode::kConfig, source, sp.name,
                    "split names use [a-z0-9_] only (they name the shards)");
      for (const dataset::SplitEntry& e : sp.clips) s.split[e.name.to_string()] = sp.name;
    }
  };
  if (c.val_list) {
    const std::string text = read_file(*c.val_list, std::uint64_t{64} << 20);
    const std::string src = c.val_list->string();
    const auto first = text.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && text[first] == '{') {
      from_split_file(text, src);
    } else {
      std::size_t pos = 0;
      while (pos <= text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(pos, end - pos);
        pos = end + 1;
        if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos) continue;
        line = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
        s.split[std::string(dataset::clip_name_stem(line))] = "val";
      }
    }
    s.source = {
        {"kind", "val_list"}, {"file", c.val_list->filename().string()}, {"sha256", sha256_hex(text)}};
  } else if (c.split_file) {
    const std::string text = read_file(*c.split_file, std::uint64_t{64} << 20);
    from_split_file(text, c.split_file->string());
    s.source = {
        {"kind", "split_file"}, {"file", c.split_file->filename().string()}, {"sha256", sha256_hex(text)}};
  } else {
    from_split_file(official_base_split_json(), "official bench2drive_base_train_val_split.json");
    s.source = {{"kind", "official"},
                {"file", "Bench2DriveZoo data/splits/bench2drive_base_train_val_split.json"},
                {"sha256", sha256_hex(official_base_split_json())}};
  }
  return s;
}

// ---------------------------------------------------------------- plan

struct ClipEntry {
  std::string name;
  fs::path dir;
  std::string split;
  long long frames = 0;
  long long samples = 0;
  double sample_bytes = 0;
  std::optional<dataset::ClipName> parsed;
};

struct Skip {
  std::string clip, reason;
};

struct Piece {
  std::size_t clip;
  long long first, count;
};

struct ShardSpec {
  std::string name, split;
  std::vector<Piece> pieces;
  long long samples = 0;
};

struct Plan {
  Json config;
  std::string config_hash;
  std::vector<ClipEntry> clips;
  std::vector<ShardSpec> shards;
  std::vector<Skip> skipped;
  Json json;
};

constexpr double kSampleOverheadBytes = 12 * 1024;  // headers, padding, npy and meta members (estimate)

Json config_json(const BuildConfig& c, const SplitAssign& splits, const LabelStore& labels) {
  Json j;
  j["format"] = kManifestFormat;
  j["tool_version"] = dmoe::version();
  j["horizon"] = c.horizon;
  j["history"] = kHistoryFrames;
  j["seed"] = c.seed;
  j["shard_size_mb"] = c.shard_size_mb;
  j["split_source"] = splits.source;
  if (c.resize_width > 0) {
    j["resize"] = {c.resize_width, c.resize_height};
    j["jpeg_quality"] = c.jpeg_quality;
  } else {
    j["resize"] = nullptr;
    j["jpeg_quality"] = nullptr;
  }
  j["box_radius"] = c.box_radius;
  j["max_boxes"] = c.max_boxes;
  j["strict"] = c.strict;
  Json schemes = Json::array();
  for (const SkillScheme& s : labels.schemes())
    schemes.push_back({{"name", s.name},
                       {"classes", s.classes},
                       {"class_source", s.class_source},
                       {"required", s.required}});
  j["schemes"] = schemes;
  return j;
}

Plan make_plan(const BuildConfig& c, const LabelStore& labels, int threads) {
  Plan plan;
  const SplitAssign splits = load_splits(c);
  plan.config = config_json(c, splits, labels);
  plan.config_hash = sha256_hex(plan.config.dump());

  const std::vector<fs::path> dirs = dataset::discover_clips(c.data_root);
  struct Result {
    std::optional<ClipEntry> entry;
    std::optional<Skip> skip;
    std::optional<Error> fatal;  // --strict: reported for the first such clip in discovery order
  };
  std::vector<Result> results(dirs.size());
  parallel_for(dirs.size(), threads, [&](std::size_t i) {
    const fs::path& dir = dirs[i];
    const std::string name = dir.filename().string();
    Result& r = results[i];
    auto skip = [&](const std::string& why, bool bad_data) {
      if (bad_data && c.strict) r.fatal = Error(ExitCode::kDataErr, dir.string(), "", why);
      r.skip = Skip{name, why};
    };
    try {
      (void)sample_key(name, 0);
    } catch (const Error& e) {
      return skip("clip name is not usable as a shard key: " + e.message(), true);
    }
    dataset::Clip clip;
    try {
      clip = dataset::open_clip(dir);
    } catch (const Error& e) {
      return skip(e.what(), true);
    }
    const long long n = static_cast<long long>(clip.frame_count());
    if (!clip.contiguous() || clip.frames.front() != 0)
      return skip("anno frames are not contiguous from 00000 (" + std::to_string(clip.missing_frame_count) +
                      " missing)",
                  true);
    const long long samples = samples_in_clip(n, c.horizon);
    if (samples <= 0)
      return skip("shorter than the window: " + std::to_string(n) + " anno frames, a sample needs " +
                      std::to_string(c.horizon + 1),
                  false);
    // Frames 0 … N-2 are read (the last is dropped, §4).
    for (std::size_t ci = 0; ci < dataset::kCameraCount; ++ci) {
      std::size_t missing = 0;
      long long first = -1;
      for (long long k : clip.missing_images[ci])
        if (k <= n - 2) {
          if (first < 0) first = k;
          ++missing;
        }
      if (missing > 0)
        return skip(std::to_string(missing) + " missing " + dataset::camera_folder(dataset::kAllCameras[ci]) +
                        " image(s), first " + clip.camera_image(first, dataset::kAllCameras[ci]).string(),
                    true);
    }
    try {
      (void)labels.load(name, static_cast<std::size_t>(n));
    } catch (const Error& e) {
      return skip(e.what(), true);
    }
    ClipEntry e;
    e.name = name;
    e.dir = dir;
    e.frames = n;
    e.samples = samples;
    e.parsed = clip.name;
    // Bytes per sample: image sizes at three probe frames.
    double img = 0;
    const long long probes[3] = {0, (samples - 1) / 2, samples - 1};
    for (long long t : probes) {
      if (c.resize_width > 0) {
        img += 7.0 * c.resize_width * c.resize_height * 0.25;
        continue;
      }
      for (dataset::Camera cam : dataset::kAllCameras)
        img += static_cast<double>(file_size_or_zero(clip.camera_image(t, cam)));
      img += static_cast<double>(
          file_size_or_zero(clip.camera_image(std::max<long long>(0, t - 1), dataset::Camera::kFront)));
    }
    e.sample_bytes = img / 3.0 + kSampleOverheadBytes;
    r.entry = std::move(e);
  });

  // Whatever the thread timing, --strict names the first bad clip in order.
  for (const Result& r : results)
    if (r.fatal) throw *r.fatal;
  std::set<std::string> seen;
  for (Result& r : results) {
    if (r.skip) {
      plan.skipped.push_back(*r.skip);
      continue;
    }
    ClipEntry& e = *r.entry;
    if (!seen.insert(e.name).second) {
      if (c.strict)
        throw Error(ExitCode::kDataErr, e.dir.string(), "", "clip name found twice under the data root");
      plan.skipped.push_back({e.name, "duplicate clip name (" + e.dir.string() + ")"});
      continue;
    }
    e.split = splits.of(e.name);
    plan.clips.push_back(std::move(e));
  }
  std::sort(plan.clips.begin(), plan.clips.end(),
            [](const ClipEntry& a, const ClipEntry& b) { return a.name < b.name; });
  std::sort(plan.skipped.begin(), plan.skipped.end(), [](const Skip& a, const Skip& b) {
    return std::tie(a.clip, a.reason) < std::tie(b.clip, b.reason);
  });

  // Splits in order: train, val, then the others by name.
  std::vector<std::string> split_names;
  for (const ClipEntry& e : plan.clips)
    if (std::find(split_names.begin(), split_names.end(), e.split) == split_names.end())
      split_names.push_back(e.split);
  auto rank = [](const std::string& s) { return s == "train" ? 0 : s == "val" ? 1 : 2; };
  std::sort(split_names.begin(), split_names.end(), [&](const std::string& a, const std::string& b) {
    return std::make_pair(rank(a), a) < std::make_pair(rank(b), b);
  });

  const double target = std::max(1.0, c.shard_size_mb * 1024.0 * 1024.0);
  for (const std::string& split : split_names) {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < plan.clips.size(); ++i)
      if (plan.clips[i].split == split) order.push_back(i);
    SplitMix64 rng(seed_from_parts({c.seed, fnv1a("clips/" + split)}));
    rng.shuffle(order);
    ShardSpec cur;
    double bytes = 0;
    std::size_t index = 0;
    auto close = [&] {
      if (cur.samples == 0) return;
      cur.name = shard_name(split, index++);
      cur.split = split;
      plan.shards.push_back(std::move(cur));
      cur = ShardSpec{};
      bytes = 0;
    };
    for (std::size_t ci : order) {
      const ClipEntry& e = plan.clips[ci];
      long long left = e.samples;
      while (left > 0) {
        const double room = target - bytes;
        long long n = static_cast<long long>(std::ceil(room / e.sample_bytes));
        n = std::clamp<long long>(n, 1, left);
        cur.pieces.push_back({ci, e.samples - left, n});
        cur.samples += n;
        bytes += static_cast<double>(n) * e.sample_bytes;
        left -= n;
        if (bytes >= target) close();
      }
    }
    close();
  }

  Json j;
  j["config"] = plan.config;
  j["config_hash"] = plan.config_hash;
  Json clips = Json::array();
  for (const ClipEntry& e : plan.clips)
    clips.push_back({{"clip", e.name}, {"split", e.split}, {"frames", e.frames}, {"samples", e.samples}});
  j["clips"] = clips;
  Json skipped = Json::array();
  for (const Skip& s : plan.skipped) skipped.push_back({{"clip", s.clip}, {"reason", s.reason}});
  j["skipped_clips"] = skipped;
  Json notes = Json::array();
  for (const std::string& n : labels.notes()) notes.push_back(n);
  j["notes"] = notes;
  Json shards = Json::array();
  for (const ShardSpec& s : plan.shards) {
    Json pieces = Json::array();
    for (const Piece& p : s.pieces) pieces.push_back({plan.clips[p.clip].name, p.first, p.count});
    shards.push_back({{"name", s.name}, {"split", s.split}, {"samples", s.samples}, {"pieces", pieces}});
  }
  j["shards"] = shards;
  plan.json = std::move(j);
  return plan;
}

// ---------------------------------------------------------------- one shard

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

struct ShardContext {
  const BuildConfig* config;
  const Plan* plan;
  const LabelStore* labels;
};

// A shard whose samples are all handed to its TarWriter, which is finishing
// (draining, fsync) in its own threads; complete_shard() waits for it,
// renames the file to its final name and writes the records.
struct ShardDraft {
  std::unique_ptr<TarWriter> tar;
  fs::path tmp, out;
  std::string name, split, values;
  Json rec;
  double prepare_s = 0, tar_s = 0;
};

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

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// How the build's small files reach the disk: fsync, or (--no-fsync) not.
Durability durability(const BuildConfig& c) { return c.fsync ? Durability::kFsync : Durability::kDeferred; }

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

// Writes one shard's samples (the finisher completes it with complete_shard):
// every piece is read first, a piece that fails (labels, anno) is skipped
// (--strict: the error of the first such piece), the samples of the others
// are written in their shuffled order.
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
      const ClipLabels labels = ctx.labels->load(clip.name, static_cast<std::size_t>(clip.frames));
      const long long f0 = first_frame_needed(p.first);
      const long long f1 = last_frame_needed(p.first + p.count - 1, c.horizon);
      std::vector<FrameState> states;
      states.reserve(static_cast<std::size_t>(f1 - f0 + 1));
      for (long long k = f0; k <= f1; ++k)
        states.push_back(read_frame_state(reader, frame, clip.dir / "anno", k));
      for (long long t = p.first; t < p.first + p.count; ++t) {
        const long long w0 = first_frame_needed(t), w1 = last_frame_needed(t, c.horizon);
        const std::span<const FrameState> window(states.data() + (w0 - f0),
                                                 static_cast<std::size_t>(w1 - w0 + 1));
        piece.push_back(make_pending(ctx, clip, labels, window, t, scfg, piece_nonfinite));
      }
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

// Waits for the shard's writer (drained, fsynced, closed), gives the file its
// final name and writes the records; returns the record.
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

// A shard whose record exists and whose file has the recorded size.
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

// ---------------------------------------------------------------- finalize

Json add_counts(Json a, const Json& b) {
  if (a.is_null()) return b;
  if (a.is_number()) return a.get<std::uint64_t>() + b.get<std::uint64_t>();
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = add_counts(a[i], b[i]);
    return a;
  }
  for (auto it = b.begin(); it != b.end(); ++it)
    a[it.key()] = add_counts(a.contains(it.key()) ? a[it.key()] : Json(), it.value());
  return a;
}

// Writes stats.json and manifest.json when every shard of the stored plan is
// done. Returns the list of shards still missing (nothing written then).
// `dur`: kDeferred for a --no-fsync build (an fsync here would flush
// all its shards).
std::vector<std::string> finalize(const fs::path& out, Durability dur = Durability::kFsync) {
  const Json plan = parse_json_file(plan_file(out));
  std::vector<std::string> missing;
  for (const Json& s : plan["shards"])
    if (!shard_done(out, s["name"].get<std::string>())) missing.push_back(s["name"].get<std::string>());
  if (!missing.empty()) return missing;

  const Json& config = plan["config"];
  Json shards = Json::array();
  Json splits = Json::object();
  std::vector<fs::path> train_values;
  std::map<std::pair<std::string, std::string>, bool> skipped;
  for (const Json& s : plan["skipped_clips"])
    skipped[{s["clip"].get<std::string>(), s["reason"].get<std::string>()}] = true;
  std::uint64_t train_samples = 0, nonfinite = 0;
  for (const Json& s : plan["shards"]) {
    const std::string name = s["name"].get<std::string>();
    Json rec = parse_json_file(done_file(out, name));
    for (const Json& k : rec["skipped_clips"])
      skipped[{k["clip"].get<std::string>(), k["reason"].get<std::string>()}] = true;
    rec.erase("skipped_clips");
    const std::string split = rec["split"].get<std::string>();
    Json& sp = splits[split];
    if (sp.is_null()) {
      sp = {{"shards", 0},
            {"samples", 0},
            {"clips", 0},
            {"camera_labels", nullptr},
            {"camera_ids", nullptr},
            {"skills", nullptr},
            {"shard_files", Json::array()}};
    }
    sp["shards"] = sp["shards"].get<std::uint64_t>() + 1;
    sp["samples"] = sp["samples"].get<std::uint64_t>() + rec["samples"].get<std::uint64_t>();
    sp["camera_labels"] = add_counts(sp["camera_labels"], rec["camera_labels"]);
    sp["camera_ids"] = add_counts(sp["camera_ids"], rec["camera_ids"]);
    sp["skills"] = add_counts(sp["skills"], rec["skills"]);
    sp["shard_files"].push_back(name);
    nonfinite += rec["nonfinite_values"].get<std::uint64_t>();
    if (split == "train") {
      train_values.push_back(values_file(out, name));
      train_samples += rec["samples"].get<std::uint64_t>();
    }
    shards.push_back(rec);
  }
  // Clips per split: those with at least one written sample.
  std::map<std::string, std::set<std::string>> clips_by_split;
  for (const Json& r : shards)
    for (const Json& c : r["clips"])
      clips_by_split[r["split"].get<std::string>()].insert(c.get<std::string>());
  for (auto it = splits.begin(); it != splits.end(); ++it)
    it.value()["clips"] = clips_by_split[it.key()].size();

  const auto summary = summarize_values(train_values);
  const Json stats = stats_json(summary, config["horizon"].get<int>(), train_samples);
  if (train_samples == 0)
    spdlog::warn("{}: the train split is empty; stats.json has null ranges", out.string());

  Json schemes = Json::array();
  for (const Json& s : config["schemes"]) schemes.push_back({{"name", s["name"]}, {"classes", s["classes"]}});
  Json arrays = {{"state.npy", {{"dtype", "<f4"}, {"shape", {kHistoryFrames, kStateDim}}}},
                 {"nav.npy", {{"dtype", "<f4"}, {"shape", {2}}}},
                 {"traj.npy", {{"dtype", "<f4"}, {"shape", {config["horizon"], 2}}}},
                 {"boxes.npy", {{"dtype", "<f4"}, {"shape", {"K", config["horizon"], kBoxFields}}}}};
  Json m;
  m["format"] = kManifestFormat;
  m["tool"] = {{"name", "dmoe"}, {"version", dmoe::version()}};
  m["config"] = config;
  m["config_hash"] = plan["config_hash"];
  m["schema"] = {{"key", "<clip>/<frame:05d>"},
                 {"members", kMemberExtensions},
                 {"arrays", arrays},
                 {"state_fields",
                  {"speed", "acc_x", "acc_y", "acc_z", "angvel_x", "angvel_y", "angvel_z", "rel_heading",
                   "target_far_x", "target_far_y"}},
                 {"box_fields", {"x", "y", "half_length", "half_width", "yaw", "valid"}},
                 {"views",
                  {"rgb_front.jpg", "rgb_front_prev.jpg", "rgb_front_left.jpg", "rgb_front_right.jpg",
                   "rgb_back.jpg", "rgb_back_left.jpg", "rgb_back_right.jpg"}},
                 {"camera_ids", labels::candidate_view_names()},
                 {"schemes", schemes}};
  m["splits"] = splits;
  m["shards"] = shards;
  Json sk = Json::array();
  for (const auto& [k, v] : skipped) sk.push_back({{"clip", k.first}, {"reason", k.second}});
  m["skipped_clips"] = sk;
  m["nonfinite_values"] = nonfinite;
  m["notes"] = plan["notes"];
  m["stats"] = {{"file", kStatsFile}, {"split", "train"}, {"samples", train_samples}};
  write_file_atomic(out / kStatsFile, dump(stats), dur);
  write_file_atomic(out / kManifestFile, dump(m), dur);
  std::error_code ec;
  fs::remove_all(build_dir(out) / "tmp", ec);  // partial files of killed runs
  return {};
}

int abort_after() {
  const char* v = std::getenv(kAbortEnv);
  if (!v || !*v) return 0;
  return std::max(0, std::atoi(v));
}

}  // namespace

void BuildConfig::validate() const {
  options::require(!data_root.empty(), "DATA_ROOT", "a data root is required");
  options::require(!labels.empty(), "--labels", "a labels folder is required");
  options::require(!out.empty(), "--out", "an output folder is required");
  options::require(
      horizon == 10 || horizon == 20, "--horizon",
      "must be 10 or 20 (DriveMoE: 10 closed loop, 20 open loop), got " + std::to_string(horizon));
  options::positive("--shard-size", shard_size_mb, 1024.0 * 1024.0);
  options::at_least("--workers", threads, 0);
  options::part("--num-shards", num_parts, "--shard-index", part_index);
  options::require((resize_width > 0) == (resize_height > 0), "--resize",
                   "expects WIDTHxHEIGHT, both positive");
  options::int_range("--resize", resize_width, 0, 16384);
  options::int_range("--resize", resize_height, 0, 16384);
  options::int_range("--jpeg-quality", jpeg_quality, 1, 100);
  options::finite_range("--box-radius", box_radius, 0.0, 1e6);
  options::at_least("--max-boxes", max_boxes, 0);
}

Json build_dataset(const BuildConfig& c) {
  c.validate();
  const int threads = resolve_workers(c.threads);

  const LabelStore labels = LabelStore::open(c.labels);
  spdlog::info("dataset build: planning ({} threads)", threads);
  const auto t_plan = std::chrono::steady_clock::now();
  const Plan plan = make_plan(c, labels, threads);
  spdlog::debug("dataset build: planned in {:.3f} s", seconds_since(t_plan));

  std::error_code ec;
  fs::create_directories(build_dir(c.out) / "done", ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, c.out.string(), "",
                "cannot create the output folder: " + ec.message());
  const std::string plan_text = dump(plan.json);
  if (fs::exists(plan_file(c.out))) {
    if (read_file(plan_file(c.out)) != plan_text)
      throw Error(ExitCode::kConfig, plan_file(c.out).string(), "",
                  "the output folder holds a build with another config or other inputs; "
                  "use a new --out or remove it");
  } else {
    write_file_atomic(plan_file(c.out), plan_text, durability(c));
  }

  std::vector<std::size_t> todo;
  std::size_t reused = 0;
  for (std::size_t g = 0; g < plan.shards.size(); ++g) {
    if (static_cast<int>(g % static_cast<std::size_t>(c.num_parts)) != c.part_index) continue;
    if (shard_done(c.out, plan.shards[g].name))
      ++reused;
    else
      todo.push_back(g);
  }
  spdlog::info(
      "dataset build: {} clips ({} skipped), {} shards in the plan; part {}/{}: {} to write, {} done",
      plan.clips.size(), plan.skipped.size(), plan.shards.size(), c.part_index, c.num_parts, todo.size(),
      reused);

  // Largest shards first, so that the threads finish together (the output does not depend on the order).
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) {
    return plan.shards[a].samples > plan.shards[b].samples;
  });
  const ShardContext ctx{&c, &plan, &labels};
  const int stop_after = abort_after();
  std::atomic<int> written{0};
  std::atomic<long long> samples_written{0};
  std::size_t todo_samples = 0;
  for (std::size_t g : todo) todo_samples += static_cast<std::size_t>(plan.shards[g].samples);
  Progress progress("dataset build", todo.size(), todo_samples, "samples",
                    static_cast<ProgressMode>(c.progress));
  // Workers write shards; one finisher thread completes them in the order they
  // are handed over (waits for each fsync, renames, writes the records), so
  // that a worker starts its next shard while the disk catches up.
  BlockingQueue<ShardDraft> fin_queue;  // unbounded: a worker never waits for the disk
  std::exception_ptr fin_error;         // the finisher's; read after it joined
  std::atomic<bool> fin_failed{false};
  std::thread finisher([&] {
    while (std::optional<ShardDraft> next = fin_queue.pop()) {
      ShardDraft& d = *next;
      if (fin_failed) continue;  // drop what is left after an error
      try {
        const Json rec = complete_shard(c, d);
        samples_written += rec["samples"].get<long long>();
        progress.item_done(rec["samples"].get<std::size_t>());
        const int n = ++written;
        spdlog::debug("dataset build: wrote {} ({} samples, {:.1f} MB) [{}/{}]", d.name,
                      rec["samples"].get<long long>(), rec["bytes"].get<double>() / 1e6, n, todo.size());
        if (stop_after > 0 && n >= stop_after) {
          spdlog::warn("dataset build: {}={} reached, exiting with 137", kAbortEnv, stop_after);
          std::fflush(nullptr);
          ::_exit(137);
        }
      } catch (...) {
        fin_error = std::current_exception();
        fin_failed = true;
      }
    }
  });
  auto stop_finisher = [&] {
    fin_queue.close();
    finisher.join();
  };
  try {
    parallel_for(todo.size(), threads, [&](std::size_t i) {
      if (fin_failed) throw Error(ExitCode::kSoftware, c.out.string(), "", "stopped after an error");
      fin_queue.push(write_shard(ctx, plan.shards[todo[i]]));
    });
  } catch (...) {
    stop_finisher();
    if (fin_error) std::rethrow_exception(fin_error);  // the first error
    throw;
  }
  stop_finisher();
  if (fin_error) std::rethrow_exception(fin_error);

  const auto t_final = std::chrono::steady_clock::now();
  const std::vector<std::string> missing = finalize(c.out, durability(c));
  spdlog::debug("dataset build: finalized in {:.3f} s", seconds_since(t_final));
  Json j;
  j["out"] = c.out.string();
  j["config_hash"] = plan.config_hash;
  j["clips"] = plan.clips.size();
  j["skipped_clips"] = plan.skipped.size();
  j["shards_in_plan"] = plan.shards.size();
  j["part"] = {c.part_index, c.num_parts};
  j["shards_written"] = todo.size();
  j["shards_reused"] = reused;
  j["samples_written"] = samples_written.load();
  j["complete"] = missing.empty();
  if (!missing.empty()) {
    j["shards_missing"] = missing.size();
    spdlog::info(
        "dataset build: {} shards of other parts still missing; run `dmoe dataset merge {}` when all parts "
        "are done",
        missing.size(), c.out.string());
  }
  return j;
}

Json merge_dataset(const fs::path& out, const std::vector<fs::path>& parts) {
  std::error_code ec;
  fs::create_directories(build_dir(out) / "done", ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, out.string(), "", "cannot create the output folder: " + ec.message());
  std::size_t moved = 0;
  for (const fs::path& part : parts) {
    if (fs::equivalent(part, out, ec)) continue;
    if (!fs::exists(plan_file(part)))
      throw_no_input(plan_file(part).string(), "not a build folder (no .build/plan.json)");
    const std::string ptext = read_file(plan_file(part));
    if (fs::exists(plan_file(out))) {
      if (read_file(plan_file(out)) != ptext)
        throw Error(ExitCode::kConfig, part.string(), "",
                    "this part was built with another plan than " + out.string());
    } else {
      write_file_atomic(plan_file(out), ptext);
    }
    const Json plan = Json::parse(ptext);
    for (const Json& s : plan["shards"]) {
      const std::string name = s["name"].get<std::string>();
      if (!shard_done(part, name) || shard_done(out, name)) continue;
      auto move = [&](const fs::path& from, const fs::path& to) {
        fs::create_directories(to.parent_path());
        std::error_code e;
        fs::rename(from, to, e);
        if (e) {  // another file system: copy
          fs::copy_file(from, to, fs::copy_options::overwrite_existing);
          fs::remove(from);
        }
      };
      move(part / name, out / name);
      if (fs::exists(values_file(part, name))) move(values_file(part, name), values_file(out, name));
      move(done_file(part, name), done_file(out, name));
      ++moved;
    }
  }
  if (!fs::exists(plan_file(out)))
    throw_no_input(plan_file(out).string(), "not a build folder (no .build/plan.json)");
  const std::vector<std::string> missing = finalize(out);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + missing[i];
    throw Error(ExitCode::kNoInput, out.string(), "",
                std::to_string(missing.size()) + " shard(s) of the plan are not built yet: " + list +
                    (missing.size() > 10 ? ", ..." : ""));
  }
  const Json manifest = parse_json_file(out / kManifestFile);
  Json j;
  j["out"] = out.string();
  j["shards_moved"] = moved;
  j["shards"] = manifest["shards"].size();
  j["complete"] = true;
  return j;
}

}  // namespace dmoe::shards
