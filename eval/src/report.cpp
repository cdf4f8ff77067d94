#include "dmoe/eval/report.h"

#include <fmt/format.h>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/core/markup.h"
#include "dmoe/core/py_json.h"

namespace dmoe::eval {
namespace fs = std::filesystem;
using dataset::Ability;

namespace {

void append(Warnings& to, const Warnings& from) { to.insert(to.end(), from.begin(), from.end()); }

bool differs(double a, double b) { return std::fabs(a - b) > 1e-9 * std::max(1.0, std::fabs(b)); }

// The order of the published tables (bench2drive-format.md §6.6).
constexpr std::array<Ability, 5> kTableOrder = {Ability::kMerging, Ability::kOvertaking,
                                                Ability::kEmergencyBrake, Ability::kGiveWay,
                                                Ability::kTrafficSigns};

std::string rounded2(double v) { return fmt::format("{:.2f}", v); }

}  // namespace

EvalReport evaluate(const EvalOptions& o) {
  if (o.junctions && !o.routes)
    throw Error(ExitCode::kUsage, o.junctions->string(), "--junctions",
                "the junction table is used for Traffic_Signs, which needs --routes (the route XML)");
  EvalReport r;
  r.options = o;
  r.results = load_results(o.input);
  append(r.warnings, r.results.warnings);

  r.driving = compute_driving_score(r.results.records);  // merged order, see driving_score.h
  if (r.results.kind == InputKind::kMergedFile) {
    const ResultFile& f = r.results.files.front();
    if (f.stated_driving_score() && differs(*f.stated_driving_score(), r.driving.driving_score))
      r.warnings.push_back(fmt::format("{}: states driving score {} but its records give {}", f.source(),
                                       *f.stated_driving_score(), r.driving.driving_score));
    if (f.stated_success_rate() && differs(*f.stated_success_rate(), r.driving.success_rate))
      r.warnings.push_back(fmt::format("{}: states success rate {} but its records give {}", f.source(),
                                       *f.stated_success_rate(), r.driving.success_rate));
    if (f.stated_eval_num() && *f.stated_eval_num() != static_cast<std::int64_t>(r.driving.eval_num))
      r.warnings.push_back(fmt::format("{}: states eval num {} but holds {} records", f.source(),
                                       *f.stated_eval_num(), r.driving.eval_num));
  }
  if (r.driving.eval_num != static_cast<std::size_t>(kBenchmarkRoutes))
    r.warnings.push_back(fmt::format(
        "{} records, not {}: DS and SR still divide by {} (merge_route_json.py), missing routes count as 0",
        r.driving.eval_num, kBenchmarkRoutes, kBenchmarkRoutes));

  r.routes.reserve(r.results.records.size());
  for (const RouteRecord* rec : r.results.records) {
    RouteOutcome out;
    out.record = rec;
    out.success = is_success(*rec);
    out.penalty = check_penalty(*rec);
    check_record(*rec, r.warnings);
    r.routes.push_back(out);
  }

  if (o.routes) {
    r.route_file = dataset::RouteFile::load(*o.routes);
    if (o.junctions) r.junction_table = JunctionTable::load(*o.junctions);
    r.abilities = compute_abilities(r.results.records, *r.route_file, o.ability_version,
                                    r.junction_table ? &*r.junction_table : nullptr);
    append(r.warnings, r.abilities->warnings);
  }

  r.efficiency = compute_efficiency(r.results.records);
  if (!r.efficiency.value) r.warnings.push_back("efficiency not computed: " + r.efficiency.error);

  if (o.metric_info) {
    r.smoothness = compute_smoothness(r.results.records, *o.metric_info);
    if (!r.smoothness->value) r.warnings.push_back("smoothness not computed: " + r.smoothness->error);
  }
  return r;
}

std::string report_table(const EvalReport& r) {
  std::string t;
  const ResultSet& rs = r.results;
  t += "Bench2Drive closed-loop metrics (bench2drive-format.md §6)\n";
  t += fmt::format("input       {} ({}, {} file{}, {} records)\n", rs.path, input_kind_name(rs.kind),
                   rs.files.size(), rs.files.size() == 1 ? "" : "s", r.driving.eval_num);
  if (r.route_file)
    t += fmt::format("routes      {} ({} routes), abilities v{}\n", r.route_file->source(),
                     r.route_file->size(), ability_version_name(r.options.ability_version));
  t += "\n";
  t += fmt::format("{:<22}{:>9}\n", "Driving Score", rounded2(r.driving.driving_score));
  t += fmt::format("{:<22}{:>9}   {}/{}\n", "Success Rate (%)", rounded2(100 * r.driving.success_rate),
                   r.driving.success_count, kBenchmarkRoutes);
  if (r.efficiency.value)
    t += fmt::format("{:<22}{:>9}\n", "Efficiency", rounded2(*r.efficiency.value));
  else
    t += fmt::format("{:<22}{:>9}   {}\n", "Efficiency", "n/a", r.efficiency.error);
  if (r.smoothness && r.smoothness->value)
    t += fmt::format("{:<22}{:>9}\n", "Comfortness (%)", rounded2(100 * *r.smoothness->value));
  else if (r.smoothness)
    t += fmt::format("{:<22}{:>9}   {}\n", "Comfortness (%)", "n/a", r.smoothness->error);
  else
    t += fmt::format("{:<22}{:>9}   needs --metric-info DIR\n", "Comfortness (%)", "n/a");
  t += "\n";
  if (!r.abilities) {
    t += "Abilities: not computed, they need the route XML: --routes bench2drive220.xml\n";
  } else {
    const AbilityResult& a = *r.abilities;
    t += fmt::format("{:<22}{:>9}   {}\n", "Ability", "Success", "succ/total");
    for (Ability ab : kTableOrder) {
      const AbilityCount& c = a[ab];
      if (c.rate) {
        t += fmt::format("{:<22}{:>9}   {}/{}", dataset::ability_name(ab), rounded2(100 * *c.rate), c.success,
                         c.total);
        if (ab == Ability::kTrafficSigns)
          t +=
              fmt::format("   ({} successes + {} junction passes{})", a.traffic_signs.full_success,
                          a.traffic_signs.junction_pass,
                          a.version == AbilityVersion::kV003 ? ", each TS route counted twice (v0.0.3)" : "");
        t += "\n";
      } else if (c.reason == kNeedsJunctionTable) {
        t += fmt::format(
            "{:<22}{:>9}   {} junction check(s) needed ({} present TS routes); see --help, --junctions\n",
            dataset::ability_name(ab), kNeedsJunctionTable, a.traffic_signs.junction_checks,
            a.traffic_signs.present);
      } else {
        t += fmt::format("{:<22}{:>9}   {}\n", dataset::ability_name(ab), "n/a", c.reason);
      }
    }
    if (a.mean)
      t += fmt::format("{:<22}{:>9}\n", "Mean", rounded2(100 * *a.mean));
    else
      t += fmt::format("{:<22}{:>9}\n", "Mean", a.mean_reason);
    if (a.crashed.empty()) {
      t += "\nEvery route of the XML has a record.\n";
    } else {
      t += fmt::format("\n{} route(s) without a record (\"crashed\", out of the ability denominators):",
                       a.crashed.size());
      for (const auto& [type, id] : a.crashed) t += fmt::format(" {} ({})", id, type);
      t += "\n";
    }
  }
  if (!r.warnings.empty())
    t += fmt::format("\n{} warning(s): see stderr or \"warnings\" in --json\n", r.warnings.size());
  return t;
}

namespace {

Json ability_count_json(const AbilityResult& a, Ability ab) {
  const AbilityCount& c = a[ab];
  Json j = Json::object();
  const bool ts = ab == Ability::kTrafficSigns;
  if (c.rate) {
    j["rate"] = *c.rate;
    j["success"] = c.success;
    j["total"] = c.total;
  } else {
    j["rate"] = nullptr;
    j["status"] = c.reason;
    if (!ts) j["total"] = c.total;
  }
  if (ts) {
    const TrafficSignsDetail& d = a.traffic_signs;
    j["present"] = d.present;
    j["full_success"] = d.full_success;
    j["junction_checks"] = d.junction_checks;
    if (c.rate) j["junction_pass"] = d.junction_pass;
    j["missing_junction_routes"] = d.missing_junction_routes;
    j["formula"] = a.version == AbilityVersion::kV003
                       ? "(full_success + junction_pass) / (2 * present)"
                       : "(full_success + junction_pass among failed) / present";
  }
  return j;
}

Json official_ability(const EvalReport& r) {
  const AbilityResult& a = *r.abilities;
  Json j = Json::object();
  for (Ability ab : dataset::kAllAbilities) {
    const AbilityCount& c = a[ab];
    if (c.rate)
      j[dataset::ability_name(ab)] = *c.rate;
    else
      j[dataset::ability_name(ab)] = c.reason;
  }
  if (a.mean)
    j["mean"] = *a.mean;
  else
    j["mean"] = a.mean_reason;
  if (r.efficiency.value) j["Driving Efficiency"] = *r.efficiency.value;
  if (r.smoothness && r.smoothness->value) j["Driving Smoothness"] = *r.smoothness->value;
  Json crashed = Json::array();
  for (const auto& [type, id] : a.crashed) crashed.push_back({type, id});
  j["crashed"] = crashed;
  return j;
}

}  // namespace

Json report_json(const EvalReport& r) {
  const ResultSet& rs = r.results;
  Json j = Json::object();
  Json input = Json::object();
  input["path"] = rs.path;
  input["kind"] = input_kind_name(rs.kind);
  Json files = Json::array();
  for (const ResultFile& f : rs.files) {
    Json fj = Json::object();
    fj["path"] = f.source();
    fj["kind"] = result_kind_name(f.kind());
    fj["records"] = f.records().size();
    fj["entry_status"] = f.entry_status() ? Json(*f.entry_status()) : Json(nullptr);
    fj["progress"] = f.progress() ? Json({(*f.progress())[0], (*f.progress())[1]}) : Json(nullptr);
    files.push_back(std::move(fj));
  }
  input["files"] = std::move(files);
  input["skipped_files"] = rs.skipped_files;
  j["input"] = std::move(input);
  j["routes_file"] = r.options.routes ? Json(r.options.routes->string()) : Json(nullptr);
  j["ability_version"] = ability_version_name(r.options.ability_version);
  j["junction_table"] = r.options.junctions ? Json(r.options.junctions->string()) : Json(nullptr);
  j["metric_info"] = r.options.metric_info ? Json(r.options.metric_info->string()) : Json(nullptr);
  j["benchmark_routes"] = kBenchmarkRoutes;
  j["eval_num"] = r.driving.eval_num;
  j["driving_score"] = r.driving.driving_score;
  j["success_rate"] = r.driving.success_rate;
  j["success_count"] = r.driving.success_count;

  Json eff = Json::object();
  eff["value"] = r.efficiency.value ? Json(*r.efficiency.value) : Json(nullptr);
  eff["routes"] = r.efficiency.routes;
  eff["skipped_routes_without_min_speed"] = r.efficiency.skipped_routes;
  eff["values"] = r.efficiency.values;
  eff["dropped_values_over_1000"] = r.efficiency.dropped_values;
  if (!r.efficiency.value) eff["error"] = r.efficiency.error;
  j["efficiency"] = std::move(eff);

  Json sm = Json::object();
  if (!r.smoothness) {
    sm["value"] = nullptr;
    sm["status"] = "not computed: needs --metric-info DIR";
  } else {
    sm["value"] = r.smoothness->value ? Json(*r.smoothness->value) : Json(nullptr);
    sm["routes"] = r.smoothness->route_scores.size();
    sm["frames"] = r.smoothness->frames;
    if (!r.smoothness->value) {
      sm["error"] = r.smoothness->error;
      sm["missing"] = r.smoothness->missing;
    }
  }
  j["smoothness"] = std::move(sm);

  if (r.abilities) {
    const AbilityResult& a = *r.abilities;
    Json ab = Json::object();
    for (Ability x : dataset::kAllAbilities) ab[dataset::ability_name(x)] = ability_count_json(a, x);
    Json mean = Json::object();
    mean["rate"] = a.mean ? Json(*a.mean) : Json(nullptr);
    if (!a.mean) mean["status"] = a.mean_reason;
    ab["mean"] = std::move(mean);
    ab["routes"] = a.routes;
    ab["routes_present"] = a.routes_present;
    j["abilities"] = std::move(ab);
  } else {
    j["abilities"] = {{"status", "not computed: needs --routes bench2drive220.xml"}};
  }

  Json official = Json::object();
  official["merged"] = {{"driving score", r.driving.driving_score},
                        {"success rate", r.driving.success_rate},
                        {"eval num", r.driving.eval_num}};
  official["ability"] = r.abilities ? official_ability(r) : Json(nullptr);
  j["official"] = std::move(official);

  Json routes = Json::array();
  for (const RouteOutcome& o : r.routes) {
    const RouteRecord& rec = *o.record;
    Json x = Json::object();
    x["route_id"] = rec.route_id;
    x["status"] = rec.status;
    x["success"] = o.success;
    x["score_composed"] = rec.score_composed;
    x["score_route"] = rec.score_route;
    x["score_penalty"] = rec.score_penalty;
    x["expected_penalty"] = o.penalty.expected;
    Json inf = Json::object();
    for (const auto& l : rec.infractions)
      if (!l.messages.empty()) inf[std::string(l.key)] = l.messages.size();
    x["infractions"] = std::move(inf);
    routes.push_back(std::move(x));
  }
  j["routes"] = std::move(routes);
  j["warnings"] = r.warnings;
  return j;
}

std::string ability_json(const EvalReport& r) {
  if (!r.abilities) throw Error(ExitCode::kUsage, "", "--routes", "abilities need the route XML");
  const AbilityResult& a = *r.abilities;
  std::string out = "{";
  bool first = true;
  auto key = [&](std::string_view k) {
    out += first ? "" : ",";
    first = false;
    append_py_newline(out, 1);
    append_py_string(out, k);
    out += ": ";
  };
  for (Ability ab : dataset::kAllAbilities) {
    key(dataset::ability_name(ab));
    const AbilityCount& c = a[ab];
    if (c.rate)
      append_py_float(out, *c.rate);
    else
      append_py_string(out, c.reason);
  }
  key("mean");
  if (a.mean)
    append_py_float(out, *a.mean);
  else
    append_py_string(out, a.mean_reason);
  if (r.efficiency.value) {
    key("Driving Efficiency");
    append_py_float(out, *r.efficiency.value);
  }
  if (r.smoothness && r.smoothness->value) {
    key("Driving Smoothness");
    append_py_float(out, *r.smoothness->value);
  }
  key("crashed");
  if (a.crashed.empty()) {
    out += "[]";
  } else {
    out += "[";
    for (std::size_t i = 0; i < a.crashed.size(); ++i) {
      out += i ? "," : "";
      append_py_newline(out, 2);
      out += "[";
      append_py_newline(out, 3);
      append_py_string(out, a.crashed[i].first);
      out += ",";
      append_py_newline(out, 3);
      append_py_string(out, a.crashed[i].second);
      append_py_newline(out, 2);
      out += "]";
    }
    append_py_newline(out, 1);
    out += "]";
  }
  out += "\n}";
  return out;
}

std::string ability_chart_svg(const EvalReport& r) {
  constexpr int kWidth = 760, kLeft = 170, kBarMax = 420, kRowH = 44, kTop = 96;
  constexpr const char* kColors[5] = {"#4e79a7", "#f28e2b", "#e15759", "#59a14f",
                                      "#b07aa1"};  // by kTableOrder
  const int rows = 6;
  const int height = kTop + rows * kRowH + 48;
  std::string s;
  s += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"DejaVu Sans, Arial, sans-serif\">\n",
      kWidth, height);
  s += "<defs><pattern id=\"hatch\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" "
       "patternTransform=\"rotate(45)\"><rect width=\"8\" height=\"8\" fill=\"#f2f2f2\"/>"
       "<line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"#bbbbbb\" stroke-width=\"3\"/></pattern></defs>\n";
  s += fmt::format("<rect width=\"{}\" height=\"{}\" fill=\"white\"/>\n", kWidth, height);
  const std::string stem = fs::path(r.results.path).filename().string();
  s += fmt::format(
      "<text x=\"20\" y=\"32\" font-size=\"20\" font-weight=\"bold\">Bench2Drive multi-ability success "
      "rate (%) — {}</text>\n",
      xml_escape(stem.empty() ? r.results.path : stem));
  std::string sub = fmt::format(
      "DS {} · SR {}% · Efficiency {} · Comfort {}", rounded2(r.driving.driving_score),
      rounded2(100 * r.driving.success_rate),
      r.efficiency.value ? rounded2(*r.efficiency.value) : std::string("n/a"),
      r.smoothness && r.smoothness->value ? rounded2(100 * *r.smoothness->value) + "%" : std::string("n/a"));
  if (r.abilities)
    sub += fmt::format(" · ability v{} · {} of {} routes present", ability_version_name(r.abilities->version),
                       r.abilities->routes_present, r.abilities->routes);
  s += fmt::format("<text x=\"20\" y=\"58\" font-size=\"13\" fill=\"#444\">{}</text>\n", xml_escape(sub));
  // Grid lines and axis labels at 0, 25, 50, 75, 100 %.
  for (int g = 0; g <= 100; g += 25) {
    const int x = kLeft + kBarMax * g / 100;
    s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#dddddd\"/>\n", x, kTop - 8,
                     kTop + rows * kRowH - 8);
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#666\" text-anchor=\"middle\">{}</text>\n", x,
        kTop + rows * kRowH + 8, g);
  }
  for (int i = 0; i < rows; ++i) {
    const int y = kTop + i * kRowH;
    std::string label, value_text, color = "#333333";
    std::optional<double> value;
    if (i < 5) {
      const Ability ab = kTableOrder[static_cast<std::size_t>(i)];
      label = dataset::ability_name(ab);
      color = kColors[i];
      if (r.abilities) {
        const AbilityCount& c = (*r.abilities)[ab];
        if (c.rate) {
          value = *c.rate;
          value_text = fmt::format("{}%  ({}/{})", rounded2(100 * *c.rate), c.success, c.total);
        } else {
          value_text = c.reason == kNeedsJunctionTable ? "needs junction table (--junctions FILE)" : c.reason;
        }
      } else {
        value_text = "needs --routes";
      }
    } else {
      label = "Mean";
      if (r.abilities && r.abilities->mean) {
        value = *r.abilities->mean;
        value_text = rounded2(100 * *value) + "%";
      } else {
        value_text = r.abilities ? r.abilities->mean_reason : "needs --routes";
      }
    }
    s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"14\" text-anchor=\"end\"{}>{}</text>\n", kLeft - 10,
                     y + 19, i == 5 ? " font-weight=\"bold\"" : "", xml_escape(label));
    if (value) {
      const double w = std::clamp(*value, 0.0, 1.0) * kBarMax;
      s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"26\" fill=\"{}\"/>\n", kLeft, y, w,
                       color);
      s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"13\">{}</text>\n", kLeft + w + 8, y + 18,
                       xml_escape(value_text));
    } else {
      s += fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"26\" fill=\"url(#hatch)\" stroke=\"#999\" "
          "stroke-dasharray=\"4 3\"/>\n",
          kLeft, y, kBarMax);
      s += fmt::format(
          "<text x=\"{}\" y=\"{}\" font-size=\"13\" fill=\"#555\" font-style=\"italic\">{}</text>\n",
          kLeft + 10, y + 18, xml_escape(value_text));
    }
  }
  s += fmt::format(
      "<text x=\"20\" y=\"{}\" font-size=\"11\" fill=\"#777\">Success rate per ability over the routes "
      "present (bench2drive-format.md §6.3); dmoe eval bench2drive</text>\n",
      height - 12);
  s += "</svg>\n";
  return s;
}

}  // namespace dmoe::eval
