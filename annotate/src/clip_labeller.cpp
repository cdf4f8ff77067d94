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
#include "dmoe/rules/camera_rules.h"
#include "dmoe/rules/label_file.h"

namespace dmoe::annotate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using rules::CameraLabel;
using rules::SkillScheme;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Json scheme_names(const std::vector<SkillScheme>& v) {
  Json a = Json::array();
  for (SkillScheme s : v) a.push_back(rules::scheme_name(s));
  return a;
}

void append_escaped(std::string& out, std::string_view s) {
  out.push_back('"');
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out.push_back(c);
    }
  }
  out.push_back('"');
}

// One provenance line (compact JSON, fixed number formats: byte-stable).
void append_frame_line(std::string& out, std::size_t i, const rules::FrameResult& r, std::string_view skill) {
  auto it = std::back_inserter(out);
  fmt::format_to(it,
                 "{{\"i\":{},\"frame\":{},\"label\":\"{}\",\"raw\":\"{}\",\"rule\":\"{}\",\"reason\":\"{}\"",
                 i, r.frame, rules::camera_label_name(r.label), rules::camera_label_name(r.raw),
                 rules::rule_name(r.rule), r.reason);
  if (*r.smoothing) fmt::format_to(it, ",\"smoothing\":\"{}\"", r.smoothing);
  out += ",\"skill\":";
  append_escaped(out, skill);
  fmt::format_to(it, ",\"map\":{}", r.map ? "true" : "false");
  if (r.ego_lane) fmt::format_to(it, ",\"lane\":[{},{}]", r.ego_lane->road, r.ego_lane->lane);
  fmt::format_to(it, ",\"junction\":{},\"opposing\":{}", r.in_junction ? "true" : "false",
                 r.ego_opposing ? "true" : "false");
  if (r.rig_fallback) out += ",\"rig_fallback\":true";
  out += ",\"triggers\":[";
  bool first = true;
  for (std::size_t k = 0; k < rules::kTriggerCount; ++k)
    if (r.triggers.test(k)) {
      if (!first) out.push_back(',');
      first = false;
      fmt::format_to(it, "\"{}\"", rules::trigger_name(static_cast<rules::Trigger>(k)));
    }
  out += "],\"considered\":{";
  for (std::size_t k = 0; k < r.considered_count; ++k) {
    const rules::RuleOutcome& o = r.considered[k];
    if (k) out.push_back(',');
    fmt::format_to(it, "\"{}\":\"{}{}\"", rules::rule_name(o.rule), o.fired ? "fired:" : "", o.reason);
  }
  out += "}";
  if (r.rule != rules::RuleId::kNone) {
    const rules::Evidence& e = r.evidence;
    out += ",\"evidence\":{";
    bool f = true;
    auto sep = [&] {
      if (!f) out.push_back(',');
      f = false;
    };
    if (!e.actor_id.empty()) {
      sep();
      out += "\"actor\":";
      append_escaped(out, e.actor_id);
    }
    if (e.distance) sep(), fmt::format_to(it, "\"distance\":{:.2f}", *e.distance);
    if (e.x && e.y) sep(), fmt::format_to(it, "\"ego_xy\":[{:.2f},{:.2f}]", *e.x, *e.y);
    if (e.bearing) sep(), fmt::format_to(it, "\"bearing\":{:.1f}", *e.bearing);
    if (e.target_lane)
      sep(), fmt::format_to(it, "\"target_lane\":[{},{}]", e.target_lane->road, e.target_lane->lane);
    if (e.merge_x && e.merge_y)
      sep(), fmt::format_to(it, "\"merge_point\":[{:.2f},{:.2f}]", *e.merge_x, *e.merge_y);
    if (e.side) sep(), fmt::format_to(it, "\"side\":\"{}\"", e.side < 0 ? "left" : "right");
    if (*e.direction) sep(), fmt::format_to(it, "\"direction\":\"{}\"", e.direction);
    if (*e.camera) sep(), fmt::format_to(it, "\"camera\":\"{}\"", e.camera);
    out += "}";
  }
  out += "}\n";
}

}  // namespace

std::string camera_label_path(const std::string& clip) { return "camera_labels/" + clip + ".json"; }
std::string scenario_label_path(const std::string& clip) { return "scenario_labels/" + clip + ".json"; }
std::string skill_label_path(SkillScheme s, const std::string& clip) {
  return std::string("skill_labels/") + rules::scheme_name(s) + "/" + clip + ".json";
}
std::string provenance_path(const std::string& clip) { return "provenance/" + clip + ".jsonl"; }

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
  std::ifstream in(ctx_.out / provenance_path(name));
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line)) return false;
  Json h;
  try {
    h = Json::parse(line);
  } catch (const std::exception&) {
    return false;
  }
  if (!h.is_object() || h.value("format", "") != "dmoe-annotate-provenance" ||
      h.value("config_hash", "") != ctx_.config_hash ||
      h.value("tool_version", "") != std::string(version()) ||
      h.value("schemes", Json()) != scheme_names(ctx_.schemes) || !h.contains("record"))
    return false;
  // Every output must be there with the size recorded when it was written (a
  // file lost or cut short by a power failure before the final sync is relabelled).
  std::error_code ec;
  const Json& sizes = h.value("sizes", Json::object());
  std::vector<std::string> want = {camera_label_path(name), scenario_label_path(name)};
  for (SkillScheme s : ctx_.schemes) want.push_back(skill_label_path(s, name));
  for (const std::string& rel : want) {
    if (!sizes.contains(rel)) return false;
    const auto n = fs::file_size(ctx_.out / rel, ec);
    if (ec || n != sizes[rel].get<std::uintmax_t>()) return false;
  }
  const auto total = fs::file_size(ctx_.out / provenance_path(name), ec);
  if (ec || total != line.size() + 1 + h.value("body_bytes", std::uintmax_t{0})) return false;
  out.record = h["record"];
  out.frames = out.record.value("frames", std::size_t{0});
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
    Json active = Json::object();
    if (skills) {
      std::vector<rules::TriggerSet> trig(n);
      for (std::size_t i = 0; i < n; ++i) trig[i] = rs[i].triggers;
      const rules::ActivePart part = rules::find_active_part(skills->drivemoe7, trig, cfg.skills.active_part);
      const std::vector<rules::Skill> per = rules::drivemoe7_frames(skills->drivemoe7, part, n);
      for (std::size_t i = 0; i < n; ++i) skill7[i] = rules::skill_name(per[i]);
      active["class"] = rules::skill_name(skills->drivemoe7);
      active["how"] = part.how;
      if (part.any) {
        active["first"] = part.first;
        active["last"] = part.last;
      }
      active["trigger_frames"] = part.trigger_frames;
    } else {
      active["class"] = cfg.skills.fallback.drivemoe7;
      active["how"] = "fallback";
    }
    t.rules += since(t_skill);

    // Outputs: labels first, provenance (the done marker) last.
    const auto t_write = Clock::now();
    Json sizes = Json::object();
    auto put = [&](const std::string& rel, const std::string& text) {
      // A rerun (--force, or a new config that leaves a file's labels as they
      // were) keeps identical files instead of replacing them.
      write_file_if_changed(ctx_.out / rel, text, ctx_.durability, scratch_);
      sizes[rel] = text.size();
    };
    {
      std::vector<std::string_view> cam(n);
      for (std::size_t i = 0; i < n; ++i) cam[i] = rules::camera_label_name(rs[i].label);
      put(camera_label_path(out.name), rules::format_label_file(cam));
    }
    const std::string scenario_text = rules::format_label_file(skill7);
    put(scenario_label_path(out.name), scenario_text);
    for (SkillScheme s : ctx_.schemes) {
      std::string text;
      if (s == SkillScheme::kDriveMoE7) {
        text = scenario_text;
      } else if (s == SkillScheme::kB2d5) {
        const std::vector<std::string> labels =
            skills ? rules::scheme_labels(s, *skills) : cfg.skills.fallback.b2d5;
        text = rules::format_multi_label_file(std::vector<std::vector<std::string>>(n, labels));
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
        text = rules::format_label_file(v);
      }
      put(skill_label_path(s, out.name), text);
    }

    // The manifest record (integers and strings only: it round-trips byte-exactly).
    Json rec = Json::object();
    rec["clip"] = out.name;
    rec["scenario"] = scenario;
    rec["scenario_type"] = canonical ? Json(std::string(*canonical)) : Json();
    rec["scenario_status"] = scenario_status;
    rec["town"] = town;
    rec["frames"] = n;
    rec["first_frame"] = clip.frames.empty() ? 0 : clip.frames.front();
    rec["frame_gaps"] = clip.missing_frame_count;
    std::size_t with_lane = 0, rig = 0;
    std::array<std::size_t, 6> cam_counts{};
    std::array<std::size_t, 5> rule_counts{};
    std::size_t smoothed = 0;
    for (const auto& r : rs) {
      with_lane += r.map ? 1 : 0;
      rig += r.rig_fallback ? 1 : 0;
      ++cam_counts[static_cast<std::size_t>(r.label)];
      ++rule_counts[static_cast<std::size_t>(r.rule)];
      smoothed += *r.smoothing ? 1 : 0;
    }
    Json mp = Json::object();
    mp["town"] = town;
    mp["file"] = map ? Json(map->file) : Json();
    mp["status"] = map ? map->status : std::string("no_town");
    if (map && map->status == "error") mp["error"] = relative_message(map->error, ctx_.data_root);
    mp["frames_on_lane"] = with_lane;
    rec["map"] = mp;
    Json cc = Json::object();
    for (CameraLabel l : rules::kAllCameraLabels)
      cc[rules::camera_label_name(l)] = cam_counts[static_cast<std::size_t>(l)];
    rec["camera"] = cc;
    Json rc = Json::object();
    rc["none"] = rule_counts[0];
    for (rules::RuleId r : rules::kAllRules)
      rc[rules::rule_name(r)] = rule_counts[static_cast<std::size_t>(r)];
    rc["smoothed"] = smoothed;
    rec["rules"] = rc;
    Json sc = Json::object();
    for (rules::Skill s : rules::kAllSkills) {
      std::size_t k = 0;
      for (auto v : skill7) k += v == rules::skill_name(s) ? 1 : 0;
      sc[rules::skill_name(s)] = k;
    }
    rec["drivemoe7"] = sc;
    rec["active_part"] = active;
    rec["rig_fallback_frames"] = rig;
    Json notes = Json::array();
    if (clip.name)
      for (const auto& s : clip.name->notes) notes.push_back(s);
    for (const auto& s : clip.notes) notes.push_back(relative_message(s, ctx_.data_root));
    rec["notes"] = notes;

    Json header = Json::object();
    header["format"] = "dmoe-annotate-provenance";
    header["version"] = 1;
    header["clip"] = out.name;
    header["tool_version"] = version();
    header["config_hash"] = ctx_.config_hash;
    header["schemes"] = scheme_names(ctx_.schemes);
    header["record"] = rec;
    header["sizes"] = sizes;
    body_.clear();
    if (ctx_.provenance)
      for (std::size_t i = 0; i < n; ++i) append_frame_line(body_, i, rs[i], skill7[i]);
    header["body_bytes"] = body_.size();
    buf_.clear();
    buf_ += header.dump();
    buf_.push_back('\n');
    buf_ += body_;
    write_file_if_changed(ctx_.out / provenance_path(out.name), buf_, ctx_.durability, scratch_);
    t.write += since(t_write);
    t.cpu = thread_cpu_s() - cpu0;
    out.record = std::move(rec);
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
