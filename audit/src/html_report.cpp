#include "dmoe/audit/html_report.h"

#include "dmoe/core/markup.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace dmoe::audit {
namespace {

std::string num(const Json& v, int decimals = 3) {
  if (v.is_null()) return "–";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) return fmt::format("{:.{}f}", v.get<double>(), decimals);
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}
std::string pct(const Json& v) {
  if (!v.is_number()) return "–";
  return fmt::format("{:.1f}%", 100.0 * v.get<double>());
}
std::string esc(const Json& v) { return xml_escape(v.is_string() ? v.get<std::string>() : num(v)); }
std::string short_class(const std::string& s) { return s.rfind("CAM_", 0) == 0 ? s.substr(4) : s; }

const Json& at(const Json& j, std::initializer_list<const char*> path) {
  static const Json null_json;
  const Json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return null_json;
    p = &(*p)[k];
  }
  return *p;
}

constexpr const char* kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                    "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

struct Html {
  std::string s;
  Html& operator<<(std::string_view t) {
    s += t;
    return *this;
  }
};

void table_open(Html& h, std::initializer_list<std::string> head) {
  h << "<table><thead><tr>";
  for (const std::string& c : head) h << "<th>" << xml_escape(c) << "</th>";
  h << "</tr></thead><tbody>";
}
void row(Html& h, const std::vector<std::string>& cells) {
  h << "<tr>";
  for (const std::string& c : cells) h << "<td>" << c << "</td>";
  h << "</tr>";
}
void table_close(Html& h) { h << "</tbody></table>"; }

void provenance_html(Html& h, const Json& a) {
  const Json& p = a["provenance"];
  h << "<h2 id=\"provenance\">Provenance</h2>";
  table_open(h, {"input", "value"});
  row(h, {"tool", esc(p["tool"]) + " " + esc(p["tool_version"])});
  const Json& L = p["labels"];
  row(h, {"labels", esc(L["path"]) + " (" + esc(L["layout"]) + ", " + num(L["label_files"]) +
                        " files, sha256 " + esc(L["labels_sha256"]).substr(0, 16) + "…)"});
  if (L.contains("rules_config"))
    row(h, {"rules config",
            esc(at(L, {"rules_config", "name"})) + " hash " + esc(at(L, {"rules_config", "hash"}))});
  if (L.contains("annotate_tool_version")) row(h, {"annotate version", esc(L["annotate_tool_version"])});
  row(h, {"data", esc(at(p, {"data", "path"})) + " (" + num(at(p, {"data", "clips"})) +
                      " clips, clip list sha256 " + esc(at(p, {"data", "clip_list_sha256"})).substr(0, 16) +
                      "…)"});
  if (!p["against"].is_null()) row(h, {"against", esc(at(p, {"against", "path"}))});
  if (!p["truth"].is_null())
    row(h, {"synthetic truth", num(at(p, {"truth", "files"})) + " synth_truth.json files"});
  if (!p["splits"].is_null()) row(h, {"splits", esc(at(p, {"splits", "path"}))});
  row(h,
      {"audit config", esc(at(p, {"audit_config", "name"})) + " (" + esc(at(p, {"audit_config", "source"})) +
                           ") hash " + esc(at(p, {"audit_config", "hash"})).substr(0, 16) + "…"});
  row(h, {"seed", num(p["seed"])});
  table_close(h);
}

void checks_html(Html& h, const Json& a) {
  const Json& c = a["checks"];
  h << "<h2 id=\"checks\">Checks</h2>";
  h << (c["passed"].get<bool>() ? "<p class=\"ok\">All thresholds pass.</p>"
                                : "<p class=\"bad\">" + std::to_string(c["failed"].size()) +
                                      " check(s) failed: exit code 3.</p>");
  table_open(h, {"check", "value", "threshold", "result"});
  for (const Json& e : c["evaluated"])
    row(h, {esc(e["check"]), num(e["value"], 4), esc(e["op"]) + " " + num(e["threshold"], 4),
            e["passed"].get<bool>() ? "<span class=\"ok\">pass</span>" : "<span class=\"bad\">FAIL</span>"});
  for (const Json& e : c["skipped"]) row(h, {esc(e["check"]), "–", "–", "skipped: " + esc(e["reason"])});
  table_close(h);
}

void integrity_html(Html& h, const Json& a) {
  const Json& i = a["integrity"];
  h << "<h2 id=\"integrity\">Integrity</h2>";
  table_open(h, {"item", "count"});
  for (const char* k :
       {"clips_scanned", "clips_labelled", "frames_labelled", "clips_skipped_count", "clips_unlabelled_count",
        "clips_unreadable_count", "labels_without_clip_count", "length_mismatch_count",
        "unreadable_label_files_count", "invalid_values_count", "missing_head_files_count", "errors"})
    row(h, {k, num(i[k])});
  table_close(h);
  if (!i["clips_skipped"].empty()) {
    h << "<h3>Skipped clips (manifest)</h3>";
    table_open(h, {"clip", "reason"});
    for (const Json& s : i["clips_skipped"]) row(h, {esc(s["clip"]), esc(s["reason"])});
    table_close(h);
  }
  if (!i["length_mismatch"].empty()) {
    h << "<h3>Label files whose length differs from the frame count</h3>";
    table_open(h, {"head", "clip", "label frames", "anno frames"});
    for (const Json& s : i["length_mismatch"])
      row(h, {esc(s["head"]), esc(s["clip"]), num(s["label_frames"]), num(s["anno_frames"])});
    table_close(h);
  }
  if (!i["unreadable_label_files"].empty()) {
    h << "<h3>Unreadable label files</h3>";
    table_open(h, {"head", "clip", "error"});
    for (const Json& s : i["unreadable_label_files"])
      row(h, {esc(s["head"]), esc(s["clip"]), esc(s["error"])});
    table_close(h);
  }
}

void balance_html(Html& h, const Json& a) {
  const Json& b = a["balance"];
  h << "<h2 id=\"balance\">Class balance</h2>";
  for (const auto& [head, hj] : b["heads"].items()) {
    h << "<h3>" << xml_escape(head) << (hj["multi_label"].get<bool>() ? " (multi-label)" : "") << "</h3>";
    const Json& all = hj["by_split"]["all"];
    std::vector<std::string> labels;
    std::vector<double> values;
    for (const Json& c : hj["classes"]) {
      labels.push_back(c.get<std::string>());
      values.push_back(all["counts"][c.get<std::string>()].get<double>());
    }
    h << "<div class=\"chart\">" << svg_bar_chart(labels, values, head + ": frames per class (all)")
      << "</div>";
    for (const auto& [split, s] : hj["by_split"].items()) {
      h << "<p><b>" << xml_escape(split) << "</b>: " << num(s["clips"]) << " clips, " << num(s["frames"])
        << " frames; normalized entropy " << num(s["normalized_entropy"]) << "; majority "
        << esc(s["majority_class"]) << " (baseline " << pct(s["majority_baseline"]) << "); max/min "
        << num(s["max_min_ratio"], 1) << "</p>";
      for (const Json& w : s["warnings"]) h << "<p class=\"warn\">⚠ " << esc(w) << "</p>";
    }
    table_open(h, {"class", "frames (all)", "share", "balanced weight"});
    for (const Json& c : hj["classes"]) {
      const std::string k = c.get<std::string>();
      row(h, {xml_escape(k), num(all["counts"][k]), pct(all["share"][k]), num(all["class_weights"][k], 4)});
    }
    table_close(h);
  }
}

void crosstab_html(Html& h, const std::string& title, const Json& classes, const Json& rows) {
  h << "<h4>" << xml_escape(title)
    << "</h4><table class=\"x\"><thead><tr><th></th><th>clips</th><th>frames</th>";
  for (const Json& c : classes) h << "<th>" << xml_escape(short_class(c.get<std::string>())) << "</th>";
  h << "</tr></thead><tbody>";
  for (const auto& [key, r] : rows.items()) {
    const bool degenerate = r.contains("degenerate") && r["degenerate"].get<bool>();
    h << "<tr" << (degenerate ? " class=\"degenerate\"" : "") << "><td>" << xml_escape(key)
      << (degenerate ? " ⚠" : "") << "</td><td>" << num(r["clips"]) << "</td><td>" << num(r["frames"])
      << "</td>";
    const double frames = r["frames"].get<double>();
    for (const Json& c : classes) {
      const double v = r["counts"][c.get<std::string>()].get<double>();
      const double share = frames > 0 ? v / frames : 0;
      h << "<td style=\"background:rgba(78,121,167," << fmt::format("{:.2f}", 0.08 + 0.8 * share) << ")\">"
        << (v > 0 ? fmt::format("{:.0f}", v) : "") << "</td>";
    }
    h << "</tr>";
  }
  h << "</tbody></table>";
}

void breakdowns_html(Html& h, const Json& a) {
  h << "<h2 id=\"breakdowns\">Breakdowns</h2><p>Rows flagged ⚠ carry one class on every frame.</p>";
  for (const auto& [head, hj] : a["breakdowns"].items()) {
    h << "<h3>" << xml_escape(head) << "</h3>";
    crosstab_html(h, "scenario type × label", hj["classes"], hj["scenario_type"]);
    crosstab_html(h, "town × label", hj["classes"], hj["town"]);
    crosstab_html(h, "weather × label", hj["classes"], hj["weather"]);
  }
}

void rules_html(Html& h, const Json& a) {
  const Json& r = a["rules"];
  h << "<h2 id=\"rules\">Rules</h2>";
  if (!r["available"].get<bool>()) {
    h << "<p>" << esc(r["reason"]) << "</p>";
    return;
  }
  const Json& d = r["dataset"];
  h << "<p>" << num(r["frames"]) << " frames of " << num(r["clips"]) << " clips. Label coverage "
    << pct(d["label_coverage"]) << ", overlap " << pct(d["label_overlap"]) << ", default (NULL, no rule) "
    << pct(d["default_share"]) << "; changed by smoothing: " << num(d["label_changed_by_smoothing"])
    << " frames.</p>";
  h << "<p class=\"note\">" << esc(r["note"]) << "</p>";
  table_open(h, {"rule", "polarity", "coverage", "overlaps", "won", "overridden", "accuracy vs against",
                 "accuracy vs truth", "top abstain reasons"});
  for (const Json& t : r["table"]) {
    std::string pol;
    for (const Json& p : t["polarity"]) pol += (pol.empty() ? "" : ", ") + short_class(p.get<std::string>());
    std::vector<std::pair<std::uint64_t, std::string>> reasons;
    for (const auto& [k, v] : t["abstain_reasons"].items()) reasons.push_back({v.get<std::uint64_t>(), k});
    std::stable_sort(reasons.begin(), reasons.end(),
                     [](const auto& x, const auto& y) { return x.first > y.first; });
    std::string rs;
    for (std::size_t i = 0; i < reasons.size() && i < 3; ++i)
      rs += (rs.empty() ? "" : ", ") + xml_escape(reasons[i].second) + " " + std::to_string(reasons[i].first);
    row(h,
        {esc(t["rule"]), xml_escape(pol), pct(t["coverage"]), pct(t["overlaps"]), num(t["won"]),
         num(t["overridden"]), t["accuracy_against"].is_null() ? "–" : pct(t["accuracy_against"]["accuracy"]),
         t["accuracy_truth"].is_null() ? "–" : pct(t["accuracy_truth"]["accuracy"]), rs});
  }
  table_close(h);
  if (!r["overlap_pairs"].empty()) {
    h << "<h3>Overlapping rule pairs</h3>";
    table_open(h, {"rules", "frames", "decided by", "examples"});
    for (const Json& p : r["overlap_pairs"]) {
      std::string dec, ex;
      for (const auto& [k, v] : p["decided_by"].items())
        dec += (dec.empty() ? "" : ", ") + k + " " + v.dump();
      for (const Json& e : p["examples"]) ex += (ex.empty() ? "" : ", ") + e.get<std::string>();
      row(h, {esc(p["rules"][0]) + " + " + esc(p["rules"][1]), num(p["frames"]), xml_escape(dec),
              xml_escape(ex)});
    }
    table_close(h);
  }
}

void temporal_html(Html& h, const Json& a) {
  const Json& t = a["temporal"];
  h << "<h2 id=\"temporal\">Temporal consistency</h2><p>Isolated segments: at most "
    << num(t["short_segment_frames"]) << " frames with a neighbour segment on both sides.</p>";
  for (const auto& [head, hj] : t["heads"].items()) {
    h << "<h3>" << xml_escape(head) << "</h3><p>" << num(hj["flips"]) << " flips over "
      << num(hj["transitions"]) << " transitions (flip rate " << pct(hj["flip_rate"]) << ", "
      << num(hj["flips_per_clip"], 2) << " per clip); " << num(hj["isolated_segments"])
      << " isolated segments (" << pct(hj["isolated_frame_share"]) << " of the frames) in "
      << num(hj["clips_with_isolated_segments"]) << " clips; " << num(hj["border_short_segments"])
      << " short segments at clip borders.</p>";
    std::vector<std::string> labels;
    std::vector<double> values;
    for (const auto& [k, v] : hj["segment_length_histogram"].items()) {
      labels.push_back(k + " frames");
      values.push_back(v.get<double>());
    }
    h << "<div class=\"chart\">" << svg_bar_chart(labels, values, head + ": segment lengths") << "</div>";
    if (!hj["worst_clips"].empty()) {
      table_open(h, {"clip", "frames", "flips", "flip rate", "isolated segments (first:length label)"});
      for (const Json& w : hj["worst_clips"]) {
        std::string iso;
        for (const Json& s : w["isolated_segments"])
          iso += (iso.empty() ? "" : ", ") + s["first"].dump() + ":" + s["length"].dump() + " " +
                 short_class(s["label"].get<std::string>());
        row(h, {esc(w["clip"]), num(w["frames"]), num(w["flips"]), pct(w["flip_rate"]), xml_escape(iso)});
      }
      table_close(h);
    }
  }
}

void agreement_block(Html& h, const std::string& head, const Json& m, const std::string& ref) {
  h << "<p><b>" << xml_escape(head) << "</b>: " << num(m["frames"]) << " frames, raw agreement "
    << pct(m["raw_agreement"]) << ", Cohen's κ " << num(m["kappa"]) << "</p>";
  std::vector<std::string> classes;
  for (const Json& c : m["classes"]) classes.push_back(short_class(c.get<std::string>()));
  std::vector<std::vector<double>> mat;
  for (const Json& r : m["confusion"]) {
    std::vector<double> rr;
    for (const Json& v : r) rr.push_back(v.get<double>());
    mat.push_back(rr);
  }
  if (!classes.empty())
    h << "<div class=\"chart\">" << svg_confusion(classes, mat, head + ": confusion", "labels", ref)
      << "</div>";
  if (m.contains("worst_clips") && !m["worst_clips"].empty()) {
    table_open(h, {"worst clip", "frames", "disagree", "agreement", "first disagreeing frames"});
    for (const Json& w : m["worst_clips"]) {
      std::string ex;
      for (const Json& e : w["first_disagreements"]) ex += (ex.empty() ? "" : ", ") + e.dump();
      row(h, {esc(w["clip"]), num(w["frames"]), num(w["disagree"]), pct(w["agreement"]), ex});
    }
    table_close(h);
  }
}

void agreement_html(Html& h, const Json& a) {
  const Json& ag = a["agreement"];
  h << "<h2 id=\"agreement\">Agreement</h2>";
  if (ag["against"].is_null() && ag["truth"].is_null()) h << "<p>No --against labels and no --truth.</p>";
  if (!ag["against"].is_null()) {
    h << "<h3>vs --against " << esc(ag["against"]["path"]) << "</h3>";
    for (const auto& [head, m] : ag["against"]["heads"].items()) {
      agreement_block(h, head, m, "against");
      h << "<p>clips compared " << num(m["clips_compared"]) << ", changed " << num(m["clips_changed"])
        << ", only in labels " << num(m["clips_only_in_labels"]) << ", only in against "
        << num(m["clips_only_in_against"]) << "</p>";
    }
  }
  if (!ag["truth"].is_null() && ag["truth"]["available"].get<bool>()) {
    const Json& t = ag["truth"]["heads"]["camera"];
    h << "<h3>vs the synthetic truth (camera)</h3><p>Compared on the frames where the sidecar names a view "
         "(truth.compare_maneuvers, truth.side_views_only); "
         "CAM_FRONT "
         "counts as "
      << esc(ag["truth"]["front_view_label"]) << ".</p>";
    agreement_block(h, "camera (compared maneuvers)", t["compared"], "truth");
    h << "<p>All truth frames: raw agreement " << pct(t["all_frames"]["raw_agreement"]) << ", κ "
      << num(t["all_frames"]["kappa"]) << "</p>";
    table_open(h, {"maneuver", "frames", "agreement", "compared"});
    for (const auto& [k, v] : t["by_maneuver"].items())
      row(h, {xml_escape(k), num(v["frames"]), pct(v["agreement"]), num(v["compared"])});
    table_close(h);
  }
}

void samples_html(Html& h, const Json& a, const std::vector<SampleImages>& images) {
  const Json& s = a["samples"];
  h << "<h2 id=\"samples\">Samples</h2><p>" << num(s["frames"].size()) << " of " << num(s["candidates"])
    << " candidate frames (disagreements, isolated segments), chosen with seed " << num(s["seed"])
    << ". BEV: ego (white) driving up, future path green; camera views: labels orange, --against cyan, truth "
       "magenta.</p>";
  std::map<std::string, const SampleImages*> by_id;
  for (const SampleImages& i : images) by_id[i.id] = &i;
  for (const Json& f : s["frames"]) {
    h << "<div class=\"sample\"><p><b>" << esc(f["clip"]) << "</b> frame " << num(f["frame"]) << " — "
      << esc(f["what"]);
    for (const auto& [k, v] : f["labels"].items()) h << "; " << xml_escape(k) << ": " << esc(v);
    h << "</p>";
    const auto it = by_id.find(f["id"].get<std::string>());
    if (it != by_id.end()) {
      h << "<img class=\"bev\" alt=\"BEV\" src=\"data:image/png;base64," << base64_encode(it->second->bev)
        << "\">";
      h << "<img class=\"cams\" alt=\"cameras\" src=\"data:image/jpeg;base64,"
        << base64_encode(it->second->cams) << "\">";
    } else if (f.contains("error")) {
      h << "<p class=\"bad\">" << esc(f["error"]) << "</p>";
    }
    h << "</div>";
  }
  if (!a["gltf"].is_null())
    h << "<p>glTF scene: <a href=\"" << esc(a["gltf"]["files"][0]) << "\">" << esc(a["gltf"]["files"][0])
      << "</a> (" << num(a["gltf"]["meshes"]) << " meshes)</p>";
}

}  // namespace

std::string svg_bar_chart(const std::vector<std::string>& labels, const std::vector<double>& values,
                          const std::string& title, const std::string& suffix) {
  const int label_w = 200, bar_w = 320, row_h = 22, top = 28;
  const int h = top + row_h * static_cast<int>(labels.size()) + 8, w = label_w + bar_w + 90;
  double mx = 0;
  for (double v : values) mx = std::max(mx, v);
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "role=\"img\">"
      "<title>{}</title><text x=\"4\" y=\"18\" class=\"t\">{}</text>",
      w, h, w, h, xml_escape(title), xml_escape(title));
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int y = top + static_cast<int>(i) * row_h;
    const double len = mx > 0 ? values[i] / mx * bar_w : 0;
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>"
        "<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{}\" fill=\"{}\"/>"
        "<text x=\"{:.1f}\" y=\"{}\">{:.0f}{}</text>",
        label_w - 6, y + 15, xml_escape(labels[i]), label_w, y + 3, std::max(len, values[i] > 0 ? 1.0 : 0.0),
        row_h - 6, kPalette[i % 10], label_w + len + 4, y + 15, values[i], xml_escape(suffix));
  }
  s += "</svg>";
  return s;
}

std::string svg_confusion(const std::vector<std::string>& classes, const std::vector<std::vector<double>>& m,
                          const std::string& title, const std::string& row_title,
                          const std::string& col_title) {
  const int k = static_cast<int>(classes.size()), cell = 46, left = 150, top = 130;
  const int w = left + k * cell + 20, h = top + k * cell + 40;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "role=\"img\">"
      "<title>{}</title><text x=\"4\" y=\"18\" class=\"t\">{}</text>"
      "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" class=\"axis\">{} →</text>"
      "<text x=\"12\" y=\"{}\" class=\"axis\" transform=\"rotate(-90 12 {})\" text-anchor=\"middle\">{} "
      "→</text>",
      w, h, w, h, xml_escape(title), xml_escape(title), left + k * cell / 2, 40, xml_escape(col_title),
      top + k * cell / 2, top + k * cell / 2, xml_escape(row_title));
  for (int c = 0; c < k; ++c) {
    const int x = left + c * cell + cell / 2;
    s += fmt::format("<text x=\"{}\" y=\"{}\" transform=\"rotate(-50 {} {})\">{}</text>", x, top - 6, x,
                     top - 6, xml_escape(classes[static_cast<std::size_t>(c)]));
  }
  for (int r = 0; r < k; ++r) {
    double row_sum = 0;
    for (double v : m[static_cast<std::size_t>(r)]) row_sum += v;
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>", left - 6,
                     top + r * cell + cell / 2 + 5, xml_escape(classes[static_cast<std::size_t>(r)]));
    for (int c = 0; c < k; ++c) {
      const double v = m[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      const double f = row_sum > 0 ? v / row_sum : 0;
      const int shade = static_cast<int>(std::lround(255 - 200 * f));
      const char* stroke = r == c ? "#333" : "#ddd";
      s += fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"rgb({},{},255)\" stroke=\"{}\"/>"
          "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"{}\">{}</text>",
          left + c * cell, top + r * cell, cell, cell, shade, shade, stroke, left + c * cell + cell / 2,
          top + r * cell + cell / 2 + 5, f > 0.6 ? "#fff" : "#222", v > 0 ? fmt::format("{:.0f}", v) : "");
    }
  }
  s += "</svg>";
  return s;
}

std::string render_html(const Json& a, const std::vector<SampleImages>& samples) {
  Html h;
  const bool ok = a["checks"]["passed"].get<bool>();
  h << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>dmoe audit</title><style>"
       "body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1400px}"
       "h1{margin:0 0 8px}h2{border-bottom:2px solid #999;padding-bottom:2px;margin-top:32px}"
       "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px "
       "8px;text-align:left;"
       "vertical-align:top}th{background:#f0f3f7}table.x td{text-align:right}table.x "
       "td:first-child{text-align:left}"
       "tr.degenerate td:first-child{color:#b3401a;font-weight:600}"
       ".ok{color:#2a7a2a;font-weight:600}.bad{color:#c0282d;font-weight:600}.warn{color:#a05a00;margin:2px "
       "0}"
       ".note{color:#666}.chart{margin:8px 0}svg text{font:12px system-ui,sans-serif}svg "
       "text.t{font-weight:600;"
       "font-size:13px}svg text.axis{fill:#555}.sample{margin:12px 0;padding:8px;border:1px solid #ddd}"
       ".sample img{margin-right:8px;vertical-align:top;max-width:100%}nav a{margin-right:12px}"
       "</style></head><body>";
  h << "<h1>Label audit</h1><p>"
    << (ok ? "<span class=\"ok\">checks pass</span>" : "<span class=\"bad\">checks FAIL</span>") << " · "
    << num(a["integrity"]["clips_labelled"]) << " labelled clips · " << num(a["integrity"]["frames_labelled"])
    << " frames · format " << esc(a["format"]) << " v" << num(a["version"]) << "</p>";
  h << "<nav><a href=\"#checks\">checks</a><a href=\"#provenance\">provenance</a><a "
       "href=\"#integrity\">integrity</a>"
       "<a href=\"#balance\">balance</a><a href=\"#breakdowns\">breakdowns</a><a href=\"#rules\">rules</a>"
       "<a href=\"#temporal\">temporal</a><a href=\"#agreement\">agreement</a><a "
       "href=\"#samples\">samples</a></nav>";
  checks_html(h, a);
  provenance_html(h, a);
  integrity_html(h, a);
  balance_html(h, a);
  breakdowns_html(h, a);
  rules_html(h, a);
  temporal_html(h, a);
  agreement_html(h, a);
  samples_html(h, a, samples);
  h << "</body></html>\n";
  return h.s;
}

std::string render_markdown(const Json& a) {
  std::string m;
  auto line = [&](const std::string& s) { m += s + "\n"; };
  line("# Label audit");
  line("");
  line(std::string("Checks: **") + (a["checks"]["passed"].get<bool>() ? "pass" : "FAIL") + "**");
  line("");
  line("| check | value | threshold | result |");
  line("| --- | --- | --- | --- |");
  for (const Json& e : a["checks"]["evaluated"])
    line("| " + e["check"].get<std::string>() + " | " + num(e["value"], 4) + " | " +
         e["op"].get<std::string>() + " " + num(e["threshold"], 4) + " | " +
         (e["passed"].get<bool>() ? "pass" : "FAIL") + " |");
  line("");
  const Json& i = a["integrity"];
  line("## Integrity");
  line("");
  line("clips scanned " + num(i["clips_scanned"]) + ", labelled " + num(i["clips_labelled"]) + ", skipped " +
       num(i["clips_skipped_count"]) + ", unlabelled " + num(i["clips_unlabelled_count"]) +
       "; length mismatches " + num(i["length_mismatch_count"]) + "; integrity errors " + num(i["errors"]) +
       ".");
  line("");
  line("## Class balance (all)");
  for (const auto& [head, hj] : a["balance"]["heads"].items()) {
    const Json& all = hj["by_split"]["all"];
    line("");
    line("### " + head + " — entropy " + num(all["normalized_entropy"]) + ", majority baseline " +
         pct(all["majority_baseline"]));
    line("");
    line("| class | frames | share | balanced weight |");
    line("| --- | ---: | ---: | ---: |");
    for (const Json& c : hj["classes"]) {
      const std::string k = c.get<std::string>();
      line("| " + k + " | " + num(all["counts"][k]) + " | " + pct(all["share"][k]) + " | " +
           num(all["class_weights"][k], 4) + " |");
    }
  }
  line("");
  line("## Temporal consistency");
  line("");
  line("| head | flips | flip rate | isolated segments | isolated frame share |");
  line("| --- | ---: | ---: | ---: | ---: |");
  for (const auto& [head, t] : a["temporal"]["heads"].items())
    line("| " + head + " | " + num(t["flips"]) + " | " + pct(t["flip_rate"]) + " | " +
         num(t["isolated_segments"]) + " | " + pct(t["isolated_frame_share"]) + " |");
  const Json& ag = a["agreement"];
  if (!ag["against"].is_null() || (!ag["truth"].is_null() && ag["truth"]["available"].get<bool>())) {
    line("");
    line("## Agreement");
    line("");
    line("| reference | head | frames | raw agreement | Cohen's kappa |");
    line("| --- | --- | ---: | ---: | ---: |");
    if (!ag["against"].is_null())
      for (const auto& [head, h] : ag["against"]["heads"].items())
        line("| against | " + head + " | " + num(h["frames"]) + " | " + pct(h["raw_agreement"]) + " | " +
             num(h["kappa"]) + " |");
    if (!ag["truth"].is_null() && ag["truth"]["available"].get<bool>()) {
      const Json& c = ag["truth"]["heads"]["camera"]["compared"];
      line("| truth (compared maneuvers) | camera | " + num(c["frames"]) + " | " + pct(c["raw_agreement"]) +
           " | " + num(c["kappa"]) + " |");
    }
  }
  // Dataset-card stub (HF datasetcard template headings, ecosystem.md §3.2 item 12).
  const Json& p = a["provenance"];
  line("");
  line("## Dataset card stub");
  line("");
  line("### Annotations");
  line("");
  line("#### Annotation process");
  line("");
  line("Labels written by `dmoe annotate` (rule engine config " +
       esc(at(p, {"labels", "rules_config", "name"})) + ", hash " +
       esc(at(p, {"labels", "rules_config", "hash"})) + ") over " + num(i["clips_labelled"]) + " clips / " +
       num(i["frames_labelled"]) + " frames; audited with `dmoe audit` " + esc(p["tool_version"]) +
       " (config " + esc(at(p, {"audit_config", "name"})) + ").");
  line("");
  line("#### Who are the annotators?");
  line("");
  line("A rule engine (" + esc(at(p, {"labels", "rules_config", "name"})) +
       "): the DriveMoE paper's four camera rules and the scenario → skill schemes; no human annotators.");
  line("");
  line("### Splits criteria");
  line("");
  line(p["splits"].is_null()
           ? std::string("No split file given: one split \"all\".")
           : "Split file " + esc(p["splits"]["path"]) + "; clips not listed form \"unlisted\".");
  return m;
}

}  // namespace dmoe::audit
