#include "clip_labeller.h"

#include <fmt/format.h>

#include <time.h>

#include <chrono>
#include <fstream>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/labels/label_file.h"
#include "dmoe/labels/layout.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/rules/camera_rules.h"

namespace dmoe::annotate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using labels::SkillScheme;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<std::string> scheme_names(const std::vector<SkillScheme>& v) {
  std::vector<std::string> out;
  for (SkillScheme s : v) out.emplace_back(labels::scheme_name(s));
  return out;
}

// The provenance record of one frame (views into `r`, which must outlive it).
void provenance_frame(std::size_t i, const rules::FrameResult& r, std::string_view skill,
                      labels::ProvenanceFrame& f) {
  f.i = i;
  f.frame = r.frame;
  f.label = labels::camera_label_name(r.label);
  f.raw = labels::camera_label_name(r.raw);
  f.rule = rules::rule_name(r.rule);
  f.reason = r.reason;
  f.smoothing = r.smoothing;
  f.skill = skill;
  f.map = r.map;
  f.lane = r.ego_lane;
  f.junction = r.in_junction;
  f.opposing = r.ego_opposing;
  f.rig_fallback = r.rig_fallback;
  f.triggers.clear();
  for (std::size_t k = 0; k < rules::kTriggerCount; ++k)
    if (r.triggers.test(k)) f.triggers.push_back(rules::trigger_name(static_cast<rules::Trigger>(k)));
  f.considered.clear();
  for (std::size_t k = 0; k < r.considered_count; ++k) {
    const rules::RuleOutcome& o = r.considered[k];
    f.considered.push_back({rules::rule_name(o.rule), o.fired, o.reason});
  }
  f.evidence.reset();
  if (r.rule != rules::RuleId::kNone) {
    const rules::Evidence& e = r.evidence;
    labels::ProvenanceEvidence& v = f.evidence.emplace();
    v.actor = e.actor_id;
    v.distance = e.distance;
    if (e.x && e.y) v.ego_xy = std::array<double, 2>{*e.x, *e.y};
    v.bearing = e.bearing;
    v.target_lane = e.target_lane;
    if (e.merge_x && e.merge_y) v.merge_point = std::array<double, 2>{*e.merge_x, *e.merge_y};
    v.side = e.side;
    v.direction = e.direction;
    v.camera = e.camera;
  }
}

}  // namespace

std::string relative_message(const std::string& message, const fs::path& data_root) {
  std::string root = data_root.lexically_normal().string();
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  if (root.empty() || root == ".") return message;
  std::string out;
  std::size_t pos = 0;
  const std::string pat = root + "/";
  for (;;) {
    const std::size_t k = message.find(pat, pos);
    if (k == std::string::npos) break;
    out.append(message, pos, k - pos);
    pos = k + pat.size();
  }
  out.append(message, pos, std::string::npos);
  return out;
}

ClipLabeller::ClipLabeller(const RunContext& ctx) : ctx_(ctx) {}

void ClipLabeller::read_frame(const fs::path& p, StageTimes& t) {
  const std::string& source = p.native();
  auto t0 = Clock::now();
  read_file_into(p, file_);
  auto t1 = Clock::now();
  t.read += std::chrono::duration<double>(t1 - t0).count();
  if (is_gzip(file_)) {
    gunzip_into(file_, source, text_, dataset::kMaxAnnoJsonBytes);
  } else {
    text_.swap(file_);
  }
  auto t2 = Clock::now();
  t.inflate += std::chrono::duration<double>(t2 - t1).count();
  try {
    doc_.reparse(std::move(text_), source);
    dataset::anno_frame_from_json(doc_.root(), source,
                                  dataset::anno_index_from_filename(p.filename().native()), frame_);
  } catch (...) {
    text_ = doc_.release_text();
    throw;
  }
  text_ = doc_.release_text();
  t.parse += since(t2);
}

bool ClipLabeller::try_reuse(const std::string& name, ClipOutcome& out) const {
  std::ifstream in(ctx_.out / labels::provenance_path(name));
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line)) return false;
  labels::ProvenanceHeader h;
  try {
    h = labels::parse_provenance_header(line, name);
  } catch (const Error&) {
    return false;
  }
  if (h.config_hash != ctx_.config_hash || h.tool_version != version() ||
      h.schemes != scheme_names(ctx_.schemes))
    return false;
  // Every output must be there with the size recorded when it was written (a
  // file lost or cut short by a power failure before the final sync is relabelled).
  std::error_code ec;
  std::vector<std::string> want = {labels::camera_label_path(name), labels::scenario_label_path(name)};
  for (SkillScheme s : ctx_.schemes) want.push_back(labels::skill_label_path(labels::scheme_name(s), name));
  for (const std::string& rel : want) {
    const auto it =
        std::find_if(h.sizes.begin(), h.sizes.end(), [&](const auto& e) { return e.first == rel; });
    if (it == h.sizes.end()) return false;
    const auto n = fs::file_size(ctx_.out / rel, ec);
    if (ec || n != it->second) return false;
  }
  const auto total = fs::file_size(ctx_.out / labels::provenance_path(name), ec);
  if (ec || total != line.size() + 1 + h.body_bytes) return false;
  out.frames = h.record.frames;
  out.record = std::move(h.record);
  out.ok = true;
  out.reused = true;
  return true;
}

ClipOutcome ClipLabeller::run(const fs::path& clip_dir) {
  ClipOutcome out;
  out.name = clip_dir.filename().string();
  const rules::RulesConfig& cfg = *ctx_.config;
  try {
    if (!ctx_.force && try_reuse(out.name, out)) return out;
    StageTimes& t = out.times;
    const double cpu0 = thread_cpu_s();
    dataset::ClipOpenOptions oo;
    oo.strict = ctx_.strict;
    const dataset::Clip clip = dataset::open_clip(clip_dir, oo);

    // Scenario and town from the clip name (bench2drive-format.md §1.2).
    const std::string scenario = clip.name ? clip.name->scenario : std::string();
    const std::string town = clip.name ? clip.name->town : std::string();
    const auto canonical = dataset::canonical_scenario_type(scenario);
    const char* scenario_status =
        !canonical ? "unknown" : (*canonical == dataset::kNoScenario ? "no_scenario" : "known");
    if (!canonical && ctx_.strict)
      throw Error(
          ExitCode::kDataErr, clip_dir.string(), "scenario",
          clip.name ? "unknown scenario type '" + scenario + "'" : "not a clip name: " + clip.name_error);
    std::shared_ptr<const MapEntry> map;
    if (!town.empty()) {
      const auto t_map = Clock::now();
      map = ctx_.maps->get(town);
      t.map_load += since(t_map);
    }
    if (map && map->status == "error" && ctx_.strict)
      throw Error(ExitCode::kDataErr, map->file, "", "cannot load the HD map: " + map->error);
    const rules::MapContext* map_ctx = map ? map->map.get() : nullptr;

    rules::CameraRuleEngine engine(cfg, map_ctx, scenario, ctx_.measure);
    for (const fs::path& p : clip.anno_files) {
      read_frame(p, t);
      engine.add(frame_);
    }
    std::vector<rules::FrameResult> rs = engine.finish();
    t.map += engine.timing().map_s;
    t.rules += engine.timing().rules_s;
    const auto t_skill = Clock::now();
    const std::size_t n = rs.size();
    out.frames = n;

    // Skills (drivemoe7 per frame, the route-level schemes).
    const auto skills = rules::scenario_skills(scenario);
    std::vector<std::string_view> skill7(n, cfg.skills.fallback.drivemoe7);
    labels::ClipRecord rec;
    labels::ActivePartRecord& active = rec.active_part;
    if (skills) {
      std::vector<rules::TriggerSet> trig(n);
      for (std::size_t i = 0; i < n; ++i) trig[i] = rs[i].triggers;
      const rules::ActivePart part = rules::find_active_part(skills->drivemoe7, trig, cfg.skills.active_part);
      const std::vector<labels::Skill> per = rules::drivemoe7_frames(skills->drivemoe7, part, n);
      for (std::size_t i = 0; i < n; ++i) skill7[i] = labels::skill_name(per[i]);
      active.cls = labels::skill_name(skills->drivemoe7);
      active.how = part.how;
      if (part.any) {
        active.first = part.first;
        active.last = part.last;
      }
      active.trigger_frames = part.trigger_frames;
    } else {
      active.cls = cfg.skills.fallback.drivemoe7;
      active.how = "fallback";
    }
    t.rules += since(t_skill);

    // Outputs: labels first, provenance (the done marker) last.
    const auto t_write = Clock::now();
    labels::ProvenanceHeader header;
    auto put = [&](std::string rel, const std::string& text) {
      // A rerun (--force, or a new config that leaves a file's labels as they
      // were) keeps identical files instead of replacing them.
      write_file_if_changed(ctx_.out / rel, text, ctx_.durability, scratch_);
      header.sizes.emplace_back(std::move(rel), text.size());
    };
    {
      std::vector<std::string_view> cam(n);
      for (std::size_t i = 0; i < n; ++i) cam[i] = labels::camera_label_name(rs[i].label);
      put(labels::camera_label_path(out.name), labels::format_label_file(cam));
    }
    const std::string scenario_text = labels::format_label_file(skill7);
    put(labels::scenario_label_path(out.name), scenario_text);
    for (SkillScheme s : ctx_.schemes) {
      std::string text;
      if (s == SkillScheme::kDriveMoE7) {
        text = scenario_text;
      } else if (s == SkillScheme::kB2d5) {
        const std::vector<std::string> b2d5 =
            skills ? rules::scheme_labels(s, *skills) : cfg.skills.fallback.b2d5;
        text = labels::format_multi_label_file(std::vector<std::vector<std::string>>(n, b2d5));
      } else {
        std::string label;
        if (skills) {
          label = rules::scheme_labels(s, *skills).front();
        } else if (s == SkillScheme::kDriveMoE6) {
          label = cfg.skills.fallback.drivemoe6;
        } else if (s == SkillScheme::kScenario13) {
          label = cfg.skills.fallback.scenario13;
        } else {
          label = cfg.skills.fallback.scenario44;
        }
        std::vector<std::string_view> v(n, label);
        text = labels::format_label_file(v);
      }
      put(labels::skill_label_path(labels::scheme_name(s), out.name), text);
    }

    // The manifest record (integers and strings only: it round-trips byte-exactly).
    rec.clip = out.name;
    rec.scenario = scenario;
    if (canonical) rec.scenario_type = std::string(*canonical);
    rec.scenario_status = scenario_status;
    rec.town = town;
    rec.frames = n;
    rec.first_frame = clip.frames.empty() ? 0 : clip.frames.front();
    rec.frame_gaps = clip.missing_frame_count;
    std::size_t with_lane = 0, rig = 0;
    std::array<std::size_t, labels::kCameraLabelCount> cam_counts{};
    std::array<std::size_t, rules::kAllRules.size() + 1> rule_counts{};
    std::size_t smoothed = 0;
    for (const auto& r : rs) {
      with_lane += r.map ? 1 : 0;
      rig += r.rig_fallback ? 1 : 0;
      ++cam_counts[static_cast<std::size_t>(r.label)];
      ++rule_counts[static_cast<std::size_t>(r.rule)];
      smoothed += *r.smoothing ? 1 : 0;
    }
    rec.map.town = town;
    if (map) rec.map.file = map->file;
    rec.map.status = map ? map->status : std::string("no_town");
    if (map && map->status == "error") rec.map.error = relative_message(map->error, ctx_.data_root);
    rec.map.frames_on_lane = with_lane;
    for (labels::CameraLabel l : labels::kAllCameraLabels)
      rec.camera.emplace_back(labels::camera_label_name(l), cam_counts[static_cast<std::size_t>(l)]);
    rec.rules.emplace_back(rules::rule_name(rules::RuleId::kNone), rule_counts[0]);
    for (rules::RuleId r : rules::kAllRules)
      rec.rules.emplace_back(rules::rule_name(r), rule_counts[static_cast<std::size_t>(r)]);
    rec.rules.emplace_back("smoothed", smoothed);
    for (labels::Skill s : labels::kAllSkills) {
      std::size_t k = 0;
      for (auto v : skill7) k += v == labels::skill_name(s) ? 1 : 0;
      rec.drivemoe7.emplace_back(labels::skill_name(s), k);
    }
    rec.rig_fallback_frames = rig;
    if (clip.name) rec.notes = clip.name->notes;
    for (const auto& s : clip.notes) rec.notes.push_back(relative_message(s, ctx_.data_root));

    header.clip = out.name;
    header.tool_version = version();
    header.config_hash = ctx_.config_hash;
    header.schemes = scheme_names(ctx_.schemes);
    header.record = std::move(rec);
    body_.clear();
    if (ctx_.provenance)
      for (std::size_t i = 0; i < n; ++i) {
        provenance_frame(i, rs[i], skill7[i], frame_record_);
        labels::append_provenance_frame(body_, frame_record_);
      }
    header.body_bytes = body_.size();
    buf_ = labels::format_provenance_header(header);
    buf_.push_back('\n');
    buf_ += body_;
    write_file_if_changed(ctx_.out / labels::provenance_path(out.name), buf_, ctx_.durability, scratch_);
    out.record = std::move(header.record);
    t.write += since(t_write);
    t.cpu = thread_cpu_s() - cpu0;
    out.ok = true;
  } catch (const Error& e) {
    out.ok = false;
    out.skip_reason = relative_message(e.what(), ctx_.data_root);
    out.exit_code = static_cast<int>(e.code());
  } catch (const std::exception& e) {
    out.ok = false;
    out.skip_reason = relative_message(e.what(), ctx_.data_root);
    out.exit_code = static_cast<int>(ExitCode::kSoftware);
  }
  return out;
}

}  // namespace dmoe::annotate
