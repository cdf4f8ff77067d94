#include "dmoe/labels/provenance.h"

#include <fmt/format.h>

#include <type_traits>

#include "dmoe/core/error.h"
#include "dmoe/core/json.h"
#include "record_fields.h"

namespace dmoe::labels {
using detail::Json;

namespace {

constexpr std::string_view kFiredPrefix = "fired:";

// A JSON string `prefix` + `s`: '"' and '\\' escaped, control characters as \u00XX, UTF-8 kept.
void append_string(std::string& out, std::string_view s, std::string_view prefix = {}) {
  out.push_back('"');
  out += prefix;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (static_cast<unsigned char>(c) < 0x20) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}",
                     static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out.push_back(c);
    }
  }
  out.push_back('"');
}

void append_member(std::string& out, std::string_view key, std::string_view value) {
  out.push_back('"');
  out += key;
  out += "\":";
  append_string(out, value);
}

const char* bool_text(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string format_provenance_header(const ProvenanceHeader& h) {
  Json j = Json::object();
  j["format"] = kProvenanceFormat;
  j["version"] = kProvenanceVersion;
  detail::JsonWriter(j).fields(h);
  return j.dump();
}

ProvenanceHeader parse_provenance_header(std::string_view line, const std::string& source) {
  const Json j = detail::parse_object(line, source);
  detail::check_format(j, kProvenanceFormat, source);
  detail::JsonReader r(j, source);
  ProvenanceHeader h;
  visit_fields(h, r);
  return h;
}

void append_provenance_frame(std::string& out, const ProvenanceFrame& f) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{{\"i\":{},\"frame\":{},", f.i, f.frame);
  append_member(out, "label", f.label);
  out.push_back(',');
  append_member(out, "raw", f.raw);
  out.push_back(',');
  append_member(out, "rule", f.rule);
  out.push_back(',');
  append_member(out, "reason", f.reason);
  if (!f.smoothing.empty()) {
    out.push_back(',');
    append_member(out, "smoothing", f.smoothing);
  }
  out.push_back(',');
  append_member(out, "skill", f.skill);
  fmt::format_to(it, ",\"map\":{}", bool_text(f.map));
  if (f.lane) fmt::format_to(it, ",\"lane\":[{},{}]", f.lane->road, f.lane->lane);
  fmt::format_to(it, ",\"junction\":{},\"opposing\":{}", bool_text(f.junction), bool_text(f.opposing));
  if (f.rig_fallback) out += ",\"rig_fallback\":true";
  out += ",\"triggers\":[";
  for (std::size_t k = 0; k < f.triggers.size(); ++k) {
    if (k) out.push_back(',');
    append_string(out, f.triggers[k]);
  }
  out += "],\"considered\":{";
  for (std::size_t k = 0; k < f.considered.size(); ++k) {
    const RuleConsidered& c = f.considered[k];
    if (k) out.push_back(',');
    append_string(out, c.rule);
    out.push_back(':');
    append_string(out, c.reason, c.fired ? kFiredPrefix : std::string_view());
  }
  out += "}";
  if (f.evidence) {
    const ProvenanceEvidence& e = *f.evidence;
    out += ",\"evidence\":{";
    bool first = true;
    auto sep = [&] {
      if (!first) out.push_back(',');
      first = false;
    };
    if (!e.actor.empty()) sep(), append_member(out, "actor", e.actor);
    if (e.distance) sep(), fmt::format_to(it, "\"distance\":{:.2f}", *e.distance);
    if (e.ego_xy) sep(), fmt::format_to(it, "\"ego_xy\":[{:.2f},{:.2f}]", (*e.ego_xy)[0], (*e.ego_xy)[1]);
    if (e.bearing) sep(), fmt::format_to(it, "\"bearing\":{:.1f}", *e.bearing);
    if (e.target_lane)
      sep(), fmt::format_to(it, "\"target_lane\":[{},{}]", e.target_lane->road, e.target_lane->lane);
    if (e.merge_point)
      sep(), fmt::format_to(it, "\"merge_point\":[{:.2f},{:.2f}]", (*e.merge_point)[0], (*e.merge_point)[1]);
    if (e.side) sep(), append_member(out, "side", e.side < 0 ? "left" : "right");
    if (!e.direction.empty()) sep(), append_member(out, "direction", e.direction);
    if (!e.camera.empty()) sep(), append_member(out, "camera", e.camera);
    out += "}";
  }
  out += "}\n";
}

namespace {

// Typed members of one frame line; a present member of the wrong type is an error.
class LineFields {
 public:
  LineFields(const json::Value& obj, const std::string& source, std::size_t line)
      : obj_(obj), source_(source), line_(line) {}

  [[noreturn]] void fail(std::string_view field, const std::string& message) const {
    throw_data_error(source_, "line " + std::to_string(line_) + ": " + std::string(field), message);
  }
  json::Value get(std::string_view key, json::Type type, const char* what) const {
    const json::Value v = obj_.find(key);
    if (v.valid() && v.type() != type) fail(key, std::string("expected ") + what);
    return v;
  }
  void str(std::string_view key, std::string_view& out) const {
    const json::Value v = get(key, json::Type::kString, "a string");
    if (v.valid()) out = v.as_string();
  }
  void boolean(std::string_view key, bool& out) const {
    const json::Value v = get(key, json::Type::kBool, "true or false");
    if (v.valid()) out = v.as_bool();
  }
  template <typename T>
  void integer(std::string_view key, T& out) const {
    const json::Value v = obj_.find(key);
    if (!v.valid()) return;
    if (!v.is_integer()) fail(key, "expected an integer");
    out = static_cast<T>(v.as_int64());
  }
  template <typename T>
  void number(std::string_view key, std::optional<T>& out) const {
    const json::Value v = get(key, json::Type::kNumber, "a number");
    if (v.valid()) out = v.as_double();
  }
  // [a, b] of integers or numbers.
  template <typename Pair>
  void pair(std::string_view key, std::optional<Pair>& out, bool integers) const {
    const json::Value v = get(key, json::Type::kArray, "a list of two numbers");
    if (!v.valid()) return;
    if (v.size() != 2 || !(integers ? v.at(0).is_integer() && v.at(1).is_integer()
                                    : v.at(0).is_number() && v.at(1).is_number()))
      fail(key, integers ? "expected two integers" : "expected two numbers");
    if constexpr (std::is_same_v<Pair, dataset::LaneKey>)
      out = dataset::LaneKey{static_cast<std::int32_t>(v.at(0).as_int64()),
                             static_cast<std::int32_t>(v.at(1).as_int64())};
    else
      out = Pair{v.at(0).as_double(), v.at(1).as_double()};
  }

 private:
  const json::Value& obj_;
  const std::string& source_;
  std::size_t line_;
};

void read_frame(const json::Value& root, const std::string& src, std::size_t line_no, ProvenanceFrame& f) {
  const LineFields l(root, src, line_no);
  l.integer("i", f.i);
  l.integer("frame", f.frame);
  l.str("label", f.label);
  l.str("raw", f.raw);
  l.str("rule", f.rule);
  l.str("reason", f.reason);
  l.str("smoothing", f.smoothing);
  l.str("skill", f.skill);
  l.boolean("map", f.map);
  l.pair("lane", f.lane, true);
  l.boolean("junction", f.junction);
  l.boolean("opposing", f.opposing);
  l.boolean("rig_fallback", f.rig_fallback);
  const json::Value trig = l.get("triggers", json::Type::kArray, "a list of strings");
  for (std::size_t k = 0; k < trig.size(); ++k) {
    if (!trig.at(k).is_string()) l.fail("triggers[" + std::to_string(k) + "]", "expected a string");
    f.triggers.push_back(trig.at(k).as_string());
  }
  const json::Value cons = l.get("considered", json::Type::kObject, "an object of rule -> reason");
  for (std::size_t k = 0; k < cons.size(); ++k) {
    const json::Value v = cons.value_at(k);
    if (!v.is_string()) l.fail("considered." + std::string(cons.key_at(k)), "expected a string");
    std::string_view reason = v.as_string();
    const bool fired = reason.substr(0, kFiredPrefix.size()) == kFiredPrefix;
    if (fired) reason.remove_prefix(kFiredPrefix.size());
    f.considered.push_back({cons.key_at(k), fired, reason});
  }
  const json::Value ev = l.get("evidence", json::Type::kObject, "an object");
  if (ev.valid()) {
    ProvenanceEvidence& e = f.evidence.emplace();
    const LineFields el(ev, src, line_no);
    el.str("actor", e.actor);
    el.number("distance", e.distance);
    el.pair("ego_xy", e.ego_xy, false);
    el.number("bearing", e.bearing);
    el.pair("target_lane", e.target_lane, true);
    el.pair("merge_point", e.merge_point, false);
    std::string_view side;
    el.str("side", side);
    e.side = side == "left" ? -1 : side == "right" ? 1 : 0;
    el.str("direction", e.direction);
    el.str("camera", e.camera);
  }
}

}  // namespace

void parse_provenance(std::string text, const std::string& src,
                      const std::function<void(const ProvenanceHeader&)>& header,
                      const std::function<void(const ProvenanceFrame&, std::size_t line)>& frame) {
  json::Document doc;
  std::size_t pos = 0, line_no = 0;
  std::string line;
  ProvenanceFrame f;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view view(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (view.empty()) continue;
    if (line_no == 1) {
      try {
        const ProvenanceHeader h = parse_provenance_header(view, src);
        if (header) header(h);
      } catch (const Error& e) {
        throw Error(e.code(), e.file(), "line 1: " + e.field(), e.message());
      }
      continue;
    }
    line.assign(view);
    doc.reparse(std::move(line), src + ":" + std::to_string(line_no));
    const json::Value root = doc.root();
    if (!root.is_object()) throw_data_error(src, "line " + std::to_string(line_no), "expected a JSON object");
    // A fresh record that keeps the capacity of its lists.
    std::vector<std::string_view> triggers = std::move(f.triggers);
    std::vector<RuleConsidered> considered = std::move(f.considered);
    triggers.clear();
    considered.clear();
    f = ProvenanceFrame{};
    f.triggers = std::move(triggers);
    f.considered = std::move(considered);
    read_frame(root, src, line_no, f);
    if (frame) frame(f, line_no);
    line = doc.release_text();
  }
  if (line_no == 0) throw_data_error(src, "line 1", "empty provenance file");
}

}  // namespace dmoe::labels
