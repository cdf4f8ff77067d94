#include "dmoe/dataset/clip.h"

#include <algorithm>
#include <charconv>
#include <system_error>

#include "dmoe/core/error.h"
#include "dmoe/dataset/scenario_types.h"

namespace dmoe::dataset {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kListMax = 10;  // file names quoted in one message / summary

// The frame index of a canonical stem (frame_stem(k) == stem); nullopt otherwise.
std::optional<long long> parse_stem(std::string_view stem, bool allow_negative) {
  if (stem.empty() || stem.size() > 18) return std::nullopt;
  if (stem.front() == '-' && !allow_negative) return std::nullopt;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), v);
  if (ec != std::errc() || ptr != stem.data() + stem.size()) return std::nullopt;
  if (frame_stem(v) != stem) return std::nullopt;
  return v;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() > suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// File names of the regular files (or links to them) in `dir`.
std::vector<std::string> list_files(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  if (ec) throw Error(ExitCode::kNoInput, dir.string(), "", "cannot list folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    std::error_code fec;
    if (it->is_regular_file(fec)) out.push_back(it->path().filename().string());
  }
  if (ec) throw Error(ExitCode::kNoInput, dir.string(), "", "cannot list folder: " + ec.message());
  return out;
}

// Frame indices present in `dir` as <stem><ext>; counts the other files.
std::vector<long long> list_frames(const fs::path& dir, std::string_view ext, bool allow_negative,
                                   std::size_t* stray) {
  std::vector<long long> out;
  for (const std::string& name : list_files(dir)) {
    std::optional<long long> k;
    if (ends_with(name, ext))
      k = parse_stem(std::string_view(name).substr(0, name.size() - ext.size()), allow_negative);
    if (k) {
      out.push_back(*k);
    } else if (stray != nullptr) {
      ++*stray;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

FileCoverage coverage(const fs::path& dir, std::string_view ext, const std::vector<long long>& frames,
                      long long offset) {
  FileCoverage c;
  c.folder = is_dir(dir);
  if (!c.folder) {
    c.missing = frames.size();
    return c;
  }
  const std::vector<long long> have = list_frames(dir, ext, /*allow_negative=*/true, nullptr);
  for (long long k : frames) {
    if (std::binary_search(have.begin(), have.end(), k + offset)) {
      ++c.present;
    } else {
      ++c.missing;
    }
  }
  return c;
}

Json coverage_json(const FileCoverage& c) {
  Json j;
  j["folder"] = c.folder;
  j["present"] = c.present;
  j["missing"] = c.missing;
  return j;
}

std::string join_stems(const std::vector<long long>& v, std::size_t max) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) s += (i ? ", " : "") + frame_stem(v[i]);
  if (v.size() > max) s += ", …";
  return s;
}

}  // namespace

std::string frame_stem(long long frame) {
  // Python's f'{frame:05}': width 5 including the sign, zero padded after it.
  const bool neg = frame < 0;
  const unsigned long long mag =
      neg ? 0ULL - static_cast<unsigned long long>(frame) : static_cast<unsigned long long>(frame);
  std::string digits = std::to_string(mag);
  const std::size_t width = neg ? 4 : 5;
  if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  return neg ? "-" + digits : digits;
}

fs::path Clip::camera_image(long long frame, Camera c) const {
  return path / "camera" / camera_folder(c) / (frame_stem(frame) + ".jpg");
}
fs::path Clip::expert_assessment_file(long long frame) const {
  return path / "expert_assessment" / (frame_stem(frame - 1) + ".npz");  // §1.4: written under c-1
}
fs::path Clip::lidar_file(long long frame) const { return path / "lidar" / (frame_stem(frame) + ".laz"); }
fs::path Clip::radar_file(long long frame) const { return path / "radar" / (frame_stem(frame) + ".h5"); }

std::vector<fs::path> discover_clips(const fs::path& root) {
  if (!is_dir(root)) throw_no_input(root.string(), "data root is not a directory");
  auto is_clip = [](const fs::path& p) { return is_dir(p / "anno"); };
  auto subdirs = [](const fs::path& dir) {
    std::vector<fs::path> out;
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    if (ec) throw Error(ExitCode::kNoInput, dir.string(), "", "cannot list folder: " + ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) break;
      const std::string name = it->path().filename().string();
      std::error_code dec;
      if (!name.empty() && name.front() != '.' && it->is_directory(dec)) out.push_back(it->path());
    }
    if (ec) throw Error(ExitCode::kNoInput, dir.string(), "", "cannot list folder: " + ec.message());
    return out;
  };
  if (is_clip(root)) return {root};
  std::vector<fs::path> clips;
  for (const fs::path& child : subdirs(root)) {
    if (is_clip(child)) {
      clips.push_back(child);
      continue;
    }
    for (const fs::path& grandchild : subdirs(child))
      if (is_clip(grandchild)) clips.push_back(grandchild);
  }
  std::sort(clips.begin(), clips.end());
  return clips;
}

Clip open_clip(const fs::path& path, const ClipOpenOptions& options) {
  if (!is_dir(path)) throw_no_input(path.string(), "clip folder does not exist or is not a directory");
  Clip clip;
  clip.path = path;
  clip.folder_name =
      path.filename().empty() ? path.parent_path().filename().string() : path.filename().string();
  try {
    clip.name = parse_clip_name(clip.folder_name, ParseMode::kTolerant, path.string());
    for (const std::string& n : clip.name->notes) clip.notes.push_back("name: " + n);
  } catch (const Error& e) {
    clip.name_error = e.message();
  }

  // anno/: NNNNN.json.gz (or an uncompressed NNNNN.json).
  const fs::path anno = path / "anno";
  if (!is_dir(anno)) throw Error(ExitCode::kNoInput, path.string(), "anno", "clip has no anno/ folder");
  struct AnnoFile {
    long long k;
    bool gz;
    std::string name;
  };
  std::vector<AnnoFile> files;
  std::size_t stray = 0;
  std::string stray_example;
  for (const std::string& name : list_files(anno)) {
    std::optional<long long> k;
    bool gz = false;
    const std::string_view sv(name);
    if (ends_with(sv, ".json.gz")) {
      gz = true;
      k = parse_stem(sv.substr(0, sv.size() - 8), false);
    } else if (ends_with(sv, ".json")) {
      k = parse_stem(sv.substr(0, sv.size() - 5), false);
    }
    if (k) {
      files.push_back({*k, gz, name});
    } else {
      if (stray++ == 0) stray_example = name;
    }
  }
  if (stray > 0)
    clip.notes.push_back("anno: " + std::to_string(stray) + " file(s) ignored (not NNNNN.json[.gz]), e.g. " +
                         stray_example);
  if (files.empty())
    throw Error(ExitCode::kDataErr, path.string(), "anno", "anno/ folder has no NNNNN.json.gz frame");
  // Ascending frame, .json.gz before .json for the same frame.
  std::sort(files.begin(), files.end(),
            [](const AnnoFile& a, const AnnoFile& b) { return a.k != b.k ? a.k < b.k : a.gz > b.gz; });
  std::size_t duplicates = 0;
  for (const AnnoFile& f : files) {
    if (!clip.frames.empty() && clip.frames.back() == f.k) {
      ++duplicates;
      continue;
    }
    clip.frames.push_back(f.k);
    clip.anno_files.push_back(anno / f.name);
    clip.gz_frames += f.gz ? 1 : 0;
  }
  if (duplicates > 0)
    clip.notes.push_back("anno: " + std::to_string(duplicates) +
                         " frame(s) present as both .json.gz and .json; using .json.gz");

  // Contiguity from 00000 (§1.1): walk the gaps between consecutive frames.
  {
    long long expect = 0;
    for (long long k : clip.frames) {
      if (k > expect) {
        clip.missing_frame_count += static_cast<std::size_t>(k - expect);
        for (long long m = expect; m < k && clip.missing_frames.size() < Clip::kMaxRecordedGaps; ++m)
          clip.missing_frames.push_back(m);
      }
      expect = k + 1;
    }
  }
  if (clip.missing_frame_count > 0) {
    const std::string msg = "frames not contiguous from 00000: " + std::to_string(clip.missing_frame_count) +
                            " missing: " + join_stems(clip.missing_frames, kListMax);
    if (options.strict) throw Error(ExitCode::kDataErr, anno.string(), "frames", msg);
    clip.notes.push_back("anno: " + msg);
  }

  // RGB cameras.
  std::size_t missing_total = 0;
  for (std::size_t ci = 0; ci < kCameraCount; ++ci) {
    const fs::path dir = path / "camera" / camera_folder(kAllCameras[ci]);
    clip.camera_folder_present[ci] = is_dir(dir);
    std::vector<long long> have;
    if (clip.camera_folder_present[ci]) have = list_frames(dir, ".jpg", false, nullptr);
    for (long long k : clip.frames)
      if (!std::binary_search(have.begin(), have.end(), k)) clip.missing_images[ci].push_back(k);
    missing_total += clip.missing_images[ci].size();
  }
  if (options.require_images && missing_total > 0) {
    std::string list;
    std::size_t listed = 0;
    for (std::size_t ci = 0; ci < kCameraCount && listed < kListMax; ++ci)
      for (long long k : clip.missing_images[ci]) {
        if (listed == kListMax) break;
        list += (listed++ ? ", " : "") +
                ("camera/" + std::string(camera_folder(kAllCameras[ci])) + "/" + frame_stem(k) + ".jpg");
      }
    throw Error(ExitCode::kNoInput, path.string(), "camera",
                std::to_string(missing_total) + " rgb image(s) missing: " + list +
                    (missing_total > listed ? ", …" : ""));
  }

  clip.expert_assessment = coverage(path / "expert_assessment", ".npz", clip.frames, -1);
  clip.lidar = coverage(path / "lidar", ".laz", clip.frames, 0);
  clip.radar = coverage(path / "radar", ".h5", clip.frames, 0);
  return clip;
}

Json json_summary(const Clip& clip) {
  Json j;
  j["kind"] = "clip";
  j["path"] = clip.path.string();
  j["name"] = clip.folder_name;
  if (clip.name) {
    Json n;
    n["scenario"] = clip.name->scenario;
    n["town"] = clip.name->town;
    n["route_id"] = clip.name->route_id;
    n["weather_id"] = clip.name->weather_id ? Json(*clip.name->weather_id) : Json(nullptr);
    j["name_parts"] = n;
    Json sc;
    sc["name"] = clip.name->scenario;
    const auto type = find_scenario_type(clip.name->scenario);
    sc["type"] = type ? Json(std::string(type->name)) : Json(nullptr);
    Json ab = Json::array();
    if (type)
      for (Ability a : type->ability_list()) ab.push_back(ability_name(a));
    sc["abilities"] = ab;
    j["scenario"] = sc;
  } else {
    j["name_parts"] = nullptr;
    j["name_error"] = clip.name_error;
  }

  Json fr;
  fr["count"] = clip.frame_count();
  fr["first"] = clip.frames.empty() ? Json(nullptr) : Json(clip.frames.front());
  fr["last"] = clip.frames.empty() ? Json(nullptr) : Json(clip.frames.back());
  fr["contiguous"] = clip.contiguous();
  fr["missing"] = clip.missing_frame_count;
  Json miss = Json::array();
  for (std::size_t i = 0; i < clip.missing_frames.size() && i < kListMax; ++i)
    miss.push_back(frame_stem(clip.missing_frames[i]));
  fr["missing_first"] = miss;
  fr["json_gz"] = clip.gz_frames;
  fr["json"] = clip.frame_count() - clip.gz_frames;
  j["frames"] = fr;

  Json cams = Json::object();
  std::size_t complete = 0, missing_total = 0;
  for (std::size_t ci = 0; ci < kCameraCount; ++ci) {
    Json c;
    c["folder"] = clip.camera_folder_present[ci];
    c["present"] = clip.frame_count() - clip.missing_images[ci].size();
    c["missing"] = clip.missing_images[ci].size();
    cams[camera_folder(kAllCameras[ci])] = c;
    complete += clip.missing_images[ci].empty() ? 1 : 0;
    missing_total += clip.missing_images[ci].size();
  }
  j["cameras"] = cams;
  j["cameras_complete"] = complete;
  j["images_missing"] = missing_total;
  Json ea = coverage_json(clip.expert_assessment);
  ea["frame_offset"] = -1;  // anno k <-> npz k-1 (§1.4)
  j["expert_assessment"] = ea;
  j["lidar"] = coverage_json(clip.lidar);
  j["radar"] = coverage_json(clip.radar);
  Json notes = Json::array();
  for (const std::string& n : clip.notes) notes.push_back(n);
  j["notes"] = notes;
  return j;
}

}  // namespace dmoe::dataset
