#include "dmoe/train/metrics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/markup.h"

namespace dmoe::train {

std::vector<Json> read_metrics(const std::filesystem::path& path) {
  std::vector<Json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) continue;  // a torn line from a kill
    out.push_back(std::move(j));
  }
  return out;
}

MetricsLog::MetricsLog(std::filesystem::path path, std::int64_t keep_until_step) : path_(std::move(path)) {
  if (keep_until_step >= 0 && std::filesystem::exists(path_)) {
    std::string kept;
    for (const Json& j : read_metrics(path_)) {
      if (j.value("step", std::int64_t{0}) <= keep_until_step) kept += dump_json(j, false) + "\n";
    }
    write_file_atomic(path_, kept);
  }
  out_.open(path_, std::ios::app);
  if (!out_)
    throw Error(ExitCode::kCantCreate, path_.string(), "", "cannot open the metrics log for writing");
}

void MetricsLog::write(const Json& record) {
  out_ << dump_json(record, false) << '\n';
  out_.flush();
  if (!out_) throw Error(ExitCode::kIoErr, path_.string(), "", "write failed");
}

namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

struct Series {
  std::string name;
  std::vector<double> x, y;
};

std::string fmt_num(double v) {
  if (v == 0) return "0";
  const double a = std::fabs(v);
  if (a >= 1e4 || a < 1e-3) return fmt::format("{:.2e}", v);
  return fmt::format("{:.4g}", v);
}

// A line chart of several series; log-scale y when asked and all y > 0.
std::string line_chart(const std::string& title, const std::vector<Series>& series, bool log_y) {
  constexpr int W = 460, H = 220, L = 58, R = 10, T = 24, B = 30;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  bool any = false;
  for (const Series& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (log_y && s.y[i] <= 0) log_y = false;
      any = true;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  std::ostringstream o;
  o << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"11\">",
      W, H, W, H);
  o << fmt::format("<text x=\"{}\" y=\"15\" font-weight=\"bold\">{}</text>", L, xml_escape(title));
  if (!any) {
    o << fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#888\">no data</text></svg>", L, H / 2);
    return o.str();
  }
  const auto ty = [&](double v) { return log_y ? std::log10(v) : v; };
  double ly0 = ty(y0), ly1 = ty(y1);
  if (ly1 - ly0 < 1e-12) {
    ly0 -= 0.5;
    ly1 += 0.5;
  }
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  const auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  const auto py = [&](double y) { return T + (1 - (ty(y) - ly0) / (ly1 - ly0)) * (H - T - B); };
  o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#ccc\"/>", L, T,
                   W - L - R, H - T - B);
  for (int k = 0; k <= 4; ++k) {
    const double ly = ly0 + (ly1 - ly0) * k / 4.0;
    const double v = log_y ? std::pow(10.0, ly) : ly;
    const double yy = T + (1 - k / 4.0) * (H - T - B);
    o << fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>", L - 4, yy + 4, fmt_num(v));
  }
  o << fmt::format(
      "<text x=\"{}\" y=\"{}\">{}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">step {}</text>", L, H - 8,
      fmt_num(x0), W - R, H - 8, fmt_num(x1));
  for (std::size_t si = 0; si < series.size(); ++si) {
    const Series& s = series[si];
    const char* col = kColours[si % std::size(kColours)];
    std::string pts;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (log_y && s.y[i] <= 0)) continue;
      pts += fmt::format("{:.1f},{:.1f} ", px(s.x[i]), py(s.y[i]));
    }
    o << fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>", col, pts);
    o << fmt::format("<text x=\"{}\" y=\"{}\" fill=\"{}\">{}</text>", W - R - 120, T + 14 + 13 * si, col,
                     xml_escape(s.name));
  }
  o << "</svg>";
  return o.str();
}

// Rows: GT class; columns: expert; cells shaded by the row-normalised count.
std::string usage_heatmap(const std::string& title, const Json& usage) {
  const auto& classes = usage["classes"];
  const auto& counts = usage["counts"];
  const int n = static_cast<int>(classes.size());
  constexpr int cell = 30, L = 130, T = 40;
  const int W = L + cell * n + 10, H = T + cell * n + 10;
  std::ostringstream o;
  o << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" "
      "font-size=\"10\"><text x=\"4\" y=\"14\" font-weight=\"bold\">{}</text>"
      "<text x=\"{}\" y=\"30\">chosen expert &#8594;</text>",
      W, H, xml_escape(title), L);
  for (int r = 0; r < n; ++r) {
    double total = 0;
    for (int c = 0; c < n; ++c) total += counts[r][c].get<double>();
    o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>", L - 4, T + cell * r + 19,
                     xml_escape(classes[r].get<std::string>()));
    for (int c = 0; c < n; ++c) {
      const double v = counts[r][c].get<double>();
      const double f = total > 0 ? v / total : 0;
      const int shade = static_cast<int>(255 - 200 * f);
      o << fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"rgb({},{},255)\" "
          "stroke=\"#fff\"><title>{} → "
          "expert {}: {}</title></rect>",
          L + cell * c, T + cell * r, cell, cell, shade, shade, xml_escape(classes[r].get<std::string>()), c,
          v);
    }
  }
  o << "</svg>";
  return o.str();
}

}  // namespace

std::string curves_html(const std::vector<Json>& records, const std::string& title, const Json& config) {
  // series per (metric, stage)
  std::vector<std::string> stages;
  for (const Json& j : records) {
    const std::string s = j.value("stage", "");
    if (std::find(stages.begin(), stages.end(), s) == stages.end()) stages.push_back(s);
  }
  const auto collect = [&](const std::string& kind, const std::string& key) {
    std::vector<Series> out;
    for (const std::string& st : stages) {
      Series s{st + (key.empty() ? "" : ""), {}, {}};
      for (const Json& j : records) {
        if (j.value("kind", "") != kind || j.value("stage", "") != st || !j.contains(key) ||
            !j[key].is_number())
          continue;
        s.x.push_back(j["step"].get<double>());
        s.y.push_back(j[key].get<double>());
      }
      if (!s.x.empty()) out.push_back(std::move(s));
    }
    return out;
  };
  std::ostringstream o;
  o << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" << xml_escape(title)
    << "</title><style>body{font-family:sans-serif;margin:20px;color:#222}"
       ".grid{display:flex;flex-wrap:wrap;gap:12px}pre{background:#f6f6f6;padding:8px;font-size:11px}"
       "</style></head><body><h1>"
    << xml_escape(title) << "</h1>";
  o << "<h2>Training</h2><div class=\"grid\">";
  const std::pair<const char*, bool> train_keys[] = {{"loss", true},       {"fm", true},
                                                     {"cam", true},        {"act", true},
                                                     {"lr_vlm", false},    {"lr_action", false},
                                                     {"grad_norm", true},  {"cam_acc", false},
                                                     {"skill_acc", false}, {"samples_per_s", false}};
  for (const auto& [k, lg] : train_keys) o << line_chart(k, collect("train", k), lg);
  o << "</div><h2>Validation</h2><div class=\"grid\">";
  for (const char* k : {"fm", "ade", "cam_acc", "skill_acc"})
    o << line_chart(std::string("val ") + k, collect("val", k), false);
  o << "</div><h2>Expert usage</h2><div class=\"grid\">";
  bool any_usage = false;
  for (const Json& j : records) {
    if (j.value("kind", "") != "usage") continue;
    any_usage = true;
    o << usage_heatmap("stage " + j.value("stage", "") + ": GT skill class vs chosen expert", j);
  }
  if (!any_usage) o << "<p>No Action MoE in this run.</p>";
  o << "</div><h2>Effective config</h2><details><summary>recipe</summary><pre>"
    << xml_escape(dump_json(config)) << "</pre></details></body></html>\n";
  return o.str();
}

}  // namespace dmoe::train
