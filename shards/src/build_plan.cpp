// make_plan(): the splits, a survey of every clip (kept, or skipped with a
// reason), the kept clips of each split shuffled by seed and cut into shards
// of about --shard-size, and the plan's JSON (build_internal.h).
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include "build_internal.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/random.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/split_file.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/shards/sample.h"

namespace dmoe::shards::builder {
namespace fs = std::filesystem;

namespace {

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

// ---------------------------------------------------------------- splits

struct SplitAssign {
  Json source;                               // recorded in the config
  std::map<std::string, std::string> split;  // clip -> split (clips not listed: train)
  std::string of(const std::string& clip) const {
    auto it = split.find(clip);
    return it == split.end() ? "train" : it->second;
  }
};

// A --val-list of one clip name per line (`#` comments, blank lines): val.
void add_val_lines(std::string_view text, SplitAssign& s) {
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    line = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
    s.split[std::string(dataset::clip_name_stem(line))] = "val";
  }
}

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
    if (first != std::string::npos && text[first] == '{')
      from_split_file(text, src);
    else
      add_val_lines(text, s);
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

// ---------------------------------------------------------------- config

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

// ---------------------------------------------------------------- clips

// One clip of the data root: kept (entry), or skipped with a reason; with
// --strict a skip for bad data is also an error (fatal).
struct Survey {
  std::optional<ClipEntry> entry;
  std::optional<Skip> skip;
  std::optional<Error> fatal;
};

// The first camera with images missing among frames 0 … n-2 (those read, §4):
// a skip reason, or empty.
std::string missing_images(const dataset::Clip& clip, long long n) {
  for (std::size_t ci = 0; ci < dataset::kCameraCount; ++ci) {
    std::size_t missing = 0;
    long long first = -1;
    for (long long k : clip.missing_images[ci])
      if (k <= n - 2) {
        if (first < 0) first = k;
        ++missing;
      }
    if (missing > 0)
      return std::to_string(missing) + " missing " + dataset::camera_folder(dataset::kAllCameras[ci]) +
             " image(s), first " + clip.camera_image(first, dataset::kAllCameras[ci]).string();
  }
  return {};
}

// Bytes per sample: image sizes at three probe frames, plus the overhead.
double estimate_sample_bytes(const dataset::Clip& clip, long long samples, const BuildConfig& c) {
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
  return img / 3.0 + kSampleOverheadBytes;
}

Survey survey_clip(const fs::path& dir, const BuildConfig& c, const LabelStore& labels) {
  const std::string name = dir.filename().string();
  auto skip = [&](const std::string& why, bool bad_data) {
    Survey r;
    if (bad_data && c.strict) r.fatal = Error(ExitCode::kDataErr, dir.string(), "", why);
    r.skip = Skip{name, why};
    return r;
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
  if (const std::string why = missing_images(clip, n); !why.empty()) return skip(why, true);
  try {
    (void)labels.load(name, static_cast<std::size_t>(n));
  } catch (const Error& e) {
    return skip(e.what(), true);
  }
  Survey r;
  ClipEntry& e = r.entry.emplace();
  e.name = name;
  e.dir = dir;
  e.frames = n;
  e.samples = samples;
  e.parsed = clip.name;
  e.sample_bytes = estimate_sample_bytes(clip, samples, c);
  return r;
}

// The surveys (in discovery order) into plan.clips (by name, with their
// split) and plan.skipped (by clip and reason). Whatever the thread timing,
// --strict names the first bad clip in order.
void collect_clips(std::vector<Survey>& surveys, const BuildConfig& c, const SplitAssign& splits,
                   Plan& plan) {
  for (const Survey& r : surveys)
    if (r.fatal) throw *r.fatal;
  std::set<std::string> seen;
  for (Survey& r : surveys) {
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
}

// ---------------------------------------------------------------- shards

// The splits of the kept clips in order: train, val, then the others by name.
std::vector<std::string> split_order(const std::vector<ClipEntry>& clips) {
  std::vector<std::string> names;
  for (const ClipEntry& e : clips)
    if (std::find(names.begin(), names.end(), e.split) == names.end()) names.push_back(e.split);
  auto rank = [](const std::string& s) { return s == "train" ? 0 : s == "val" ? 1 : 2; };
  std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    return std::make_pair(rank(a), a) < std::make_pair(rank(b), b);
  });
  return names;
}

// Appends the shards of `split`: its clips shuffled by seed, cut into shards
// of about `target` estimated bytes (a clip may span two shards).
void cut_split(const std::string& split, double target, const BuildConfig& c, Plan& plan) {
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

// ---------------------------------------------------------------- plan.json

Json plan_json(const Plan& plan, const LabelStore& labels) {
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
  return j;
}

}  // namespace

Plan make_plan(const BuildConfig& c, const LabelStore& labels, int threads) {
  Plan plan;
  const SplitAssign splits = load_splits(c);
  plan.config = config_json(c, splits, labels);
  plan.config_hash = sha256_hex(plan.config.dump());

  const std::vector<fs::path> dirs = dataset::discover_clips(c.data_root);
  std::vector<Survey> surveys(dirs.size());
  parallel_for(dirs.size(), threads, [&](std::size_t i) { surveys[i] = survey_clip(dirs[i], c, labels); });
  collect_clips(surveys, c, splits, plan);

  const double target = std::max(1.0, c.shard_size_mb * 1024.0 * 1024.0);
  for (const std::string& split : split_order(plan.clips)) cut_split(split, target, c, plan);
  plan.json = plan_json(plan, labels);
  return plan;
}

}  // namespace dmoe::shards::builder
