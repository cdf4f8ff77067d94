#include "dmoe/shards/manifest.h"

#include <algorithm>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/parallel.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/image_codec.h"
#include "dmoe/shards/sample.h"
#include "dmoe/shards/stats.h"

namespace dmoe::shards {
namespace fs = std::filesystem;
using dataset::npy_floats;
using dataset::NpyType;
using dataset::NpyView;
using dataset::parse_npy;

Manifest Manifest::load(const fs::path& dir) {
  Manifest m;
  m.dir_ = dir;
  const fs::path file = dir / kManifestFile;
  const std::string src = file.string();
  if (!fs::exists(file)) throw_no_input(src, "no manifest.json (not a shard folder, or an unfinished build)");
  try {
    m.json_ = Json::parse(read_file(file, std::uint64_t{1} << 30));
  } catch (const nlohmann::json::exception& e) {
    throw_data_error(src, "", std::string("bad JSON: ") + e.what());
  }
  const Json& j = m.json_;
  try {
    if (!j.is_object() || j.value("format", "") != kManifestFormat)
      throw_data_error(src, "format", std::string("expected \"") + kManifestFormat + "\"");
    m.horizon_ = j.at("config").at("horizon").get<int>();
    for (const Json& s : j.at("schema").at("schemes"))
      m.schemes_.push_back(
          {s.at("name").get<std::string>(), s.at("classes").get<std::vector<std::string>>()});
    for (const Json& s : j.at("shards")) {
      ShardInfo info;
      info.name = s.at("name").get<std::string>();
      info.split = s.at("split").get<std::string>();
      info.samples = s.at("samples").get<std::uint64_t>();
      info.bytes = s.at("bytes").get<std::uint64_t>();
      info.sha256 = s.at("sha256").get<std::string>();
      info.record = s;
      if (info.name.find('/') != std::string::npos || info.name.find("..") != std::string::npos)
        throw_data_error(src, "shards", "shard name '" + info.name + "' is not a plain file name");
      m.shards_.push_back(std::move(info));
    }
  } catch (const nlohmann::json::exception& e) {
    throw_data_error(src, "", std::string("unexpected manifest layout: ") + e.what());
  }
  return m;
}

std::vector<fs::path> Manifest::shard_paths(std::string_view split) const {
  std::vector<fs::path> out;
  for (const ShardInfo& s : shards_)
    if (split.empty() || s.split == split) out.push_back(dir_ / s.name);
  return out;
}

std::uint64_t Manifest::samples(std::string_view split) const {
  std::uint64_t n = 0;
  for (const ShardInfo& s : shards_)
    if (split.empty() || s.split == split) n += s.samples;
  return n;
}

namespace {

// The meta.json fields, in order (dataset_builder.cpp meta_json).
constexpr std::array<std::string_view, 20> kMetaFields = {
    "key",        "clip",    "frame",       "split",          "scenario",
    "town",       "route",   "weather",     "camera_label",   "camera_id",
    "skills",     "horizon", "dt",          "history_frames", "prev_front_frame",
    "ego_extent", "box_ids", "box_classes", "command_far",    "command_near"};
constexpr std::size_t kMetaFieldCount = kMetaFields.size();

struct ShardCheck {
  std::vector<std::string> problems;
  std::vector<std::string> keys;
  std::uint64_t samples = 0;
  Json camera_labels, camera_ids, skills;
};

void check_shard(const Manifest& man, const ShardInfo& info, bool decode, ShardCheck& out) {
  const fs::path path = man.dir() / info.name;
  const std::string file = path.string();
  auto problem = [&](const std::string& field, const std::string& msg) {
    out.problems.push_back(file + ": " + field + ": " + msg);
  };
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return problem("", "missing shard file");
  if (size != info.bytes)
    problem("bytes", std::to_string(size) + " bytes, the manifest says " + std::to_string(info.bytes));
  const int H = man.horizon();
  std::array<std::uint64_t, labels::kCameraLabelCount> cams{};
  std::array<std::uint64_t, labels::kCandidateViewCount> ids{};
  std::vector<std::vector<std::uint64_t>> skill(man.schemes().size());
  std::vector<std::uint64_t> skill_null(man.schemes().size(), 0);
  for (std::size_t k = 0; k < skill.size(); ++k) skill[k].assign(man.schemes()[k].classes.size(), 0);
  std::unique_ptr<image::JpegCodec> codec;
  if (decode) codec = std::make_unique<image::JpegCodec>();
  try {
    TarReaderOptions topt;
    topt.hash = true;
    SampleReader reader(path, topt);
    RawSample s;
    while (reader.next(s)) {
      out.keys.push_back(s.key);
      auto arr = [&](Member m, std::vector<std::size_t> shape, bool free_first) {
        const std::string field = s.key + "." + std::string(kMemberExtensions[member_index(m)]);
        const NpyView v = parse_npy(s[m], file, field);
        if (v.type != NpyType::kFloat32) throw_data_error(file, field, "dtype is not <f4");
        if (v.shape.size() != shape.size()) throw_data_error(file, field, "wrong number of dimensions");
        for (std::size_t i = free_first ? 1 : 0; i < shape.size(); ++i)
          if (v.shape[i] != shape[i]) throw_data_error(file, field, "wrong shape");
        for (float f : npy_floats(v))
          if (!std::isfinite(f)) throw_data_error(file, field, "non-finite value");
      };
      arr(Member::kState, {kHistoryFrames, kStateDim}, false);
      arr(Member::kNav, {2}, false);
      arr(Member::kTraj, {static_cast<std::size_t>(H), 2}, false);
      arr(Member::kBoxes, {0, static_cast<std::size_t>(H), kBoxFields}, true);
      const std::string mfield = s.key + ".meta.json";
      json::Document doc = json::Document::parse(s[Member::kMeta], file + ": " + mfield);
      const json::Value meta = doc.root();
      if (!meta.is_object() || meta.size() != kMetaFieldCount)
        throw_data_error(file, mfield, "unexpected field set");
      for (std::size_t i = 0; i < kMetaFieldCount; ++i)
        if (meta.key_at(i) != kMetaFields[i])
          throw_data_error(file, mfield,
                           "field " + std::to_string(i) + " is '" + std::string(meta.key_at(i)) +
                               "', expected '" + std::string(kMetaFields[i]) + "'");
      if (!meta.find("key").is_string() || meta.find("key").as_string() != s.key)
        throw_data_error(file, mfield + ".key", "does not match the member key");
      const std::string clip = s.key.substr(0, s.key.rfind('/'));
      if (meta.find("clip").as_string() != clip)
        throw_data_error(file, mfield + ".clip", "does not match the key");
      const auto cl = labels::camera_label_from_name(
          meta.find("camera_label").is_string() ? meta.find("camera_label").as_string() : "");
      if (!cl) throw_data_error(file, mfield + ".camera_label", "unknown camera label");
      const json::Value cid = meta.find("camera_id");
      if (!cid.is_integer() || cid.as_int64() != labels::camera_training_id(*cl))
        throw_data_error(file, mfield + ".camera_id", "does not match camera_label");
      ++cams[static_cast<std::size_t>(*cl)];
      ++ids[static_cast<std::size_t>(cid.as_int64())];
      const json::Value sk = meta.find("skills");
      if (!sk.is_object() || sk.size() != man.schemes().size())
        throw_data_error(file, mfield + ".skills", "does not list the manifest's schemes");
      for (std::size_t k = 0; k < man.schemes().size(); ++k) {
        const json::Value v = sk.find(man.schemes()[k].name);
        const json::Value id = v.find("id");
        if (!id.is_integer() || id.as_int64() < -1 ||
            id.as_int64() >= static_cast<std::int64_t>(man.schemes()[k].classes.size()))
          throw_data_error(file, mfield + ".skills." + man.schemes()[k].name, "bad id");
        if (id.as_int64() < 0)
          ++skill_null[k];
        else
          ++skill[k][static_cast<std::size_t>(id.as_int64())];
      }
      for (Member m : kViews) {
        const std::string& jpg = s[m];
        const std::string field = s.key + "." + std::string(kMemberExtensions[member_index(m)]);
        if (jpg.size() < 4 || static_cast<unsigned char>(jpg[0]) != 0xFF ||
            static_cast<unsigned char>(jpg[1]) != 0xD8)
          throw_data_error(file, field, "not a JPEG (no SOI marker)");
        if (codec) (void)codec->decode(jpg, file + ": " + field, {image::PixelOrder::kRgb, 1, 1, true});
      }
      ++out.samples;
    }
    const std::string sha = reader.tar().file_sha256();
    if (sha != info.sha256) problem("sha256", "is " + sha + ", the manifest says " + info.sha256);
  } catch (const Error& e) {
    out.problems.push_back(e.what());
    return;
  }
  if (out.samples != info.samples)
    problem("samples",
            std::to_string(out.samples) + " samples, the manifest says " + std::to_string(info.samples));
  Json c = Json::object();
  for (labels::CameraLabel l : labels::kAllCameraLabels)
    c[labels::camera_label_name(l)] = cams[static_cast<std::size_t>(l)];
  if (info.record.contains("camera_labels") && info.record["camera_labels"] != c)
    problem("camera_labels", "counts differ from the manifest");
  Json sj = Json::object();
  for (std::size_t k = 0; k < man.schemes().size(); ++k) {
    Json counts = Json::object();
    for (std::size_t i = 0; i < skill[k].size(); ++i) counts[man.schemes()[k].classes[i]] = skill[k][i];
    counts["null"] = skill_null[k];
    sj[man.schemes()[k].name] = counts;
  }
  if (info.record.contains("skills") && info.record["skills"] != sj)
    problem("skills", "counts differ from the manifest");
}

}  // namespace

Json verify_dataset(const fs::path& dir, int threads, bool decode_images) {
  const Manifest man = Manifest::load(dir);
  std::vector<ShardCheck> checks(man.shards().size());
  parallel_for(checks.size(), resolve_workers(threads, checks.size()),
               [&](std::size_t i) { check_shard(man, man.shards()[i], decode_images, checks[i]); });

  Json problems = Json::array();
  std::uint64_t samples = 0;
  std::set<std::string> keys;
  for (std::size_t i = 0; i < checks.size(); ++i) {
    for (const std::string& p : checks[i].problems) problems.push_back(p);
    samples += checks[i].samples;
    for (const std::string& k : checks[i].keys)
      if (!keys.insert(k).second)
        problems.push_back((dir / man.shards()[i].name).string() + ": " + k + ": key appears in two samples");
  }
  try {
    const NormStats st = NormStats::load(dir / kStatsFile);
    if (st.horizon != man.horizon())
      problems.push_back((dir / kStatsFile).string() + ": horizon: does not match the manifest");
  } catch (const Error& e) {
    if (man.samples("train") > 0) problems.push_back(e.what());
  }
  Json j;
  j["dir"] = dir.string();
  j["ok"] = problems.empty();
  j["shards"] = man.shards().size();
  j["samples"] = samples;
  j["problems"] = problems;
  return j;
}

}  // namespace dmoe::shards
