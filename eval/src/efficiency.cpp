#include "dmoe/eval/efficiency.h"

#include <fmt/format.h>
#include <charconv>

namespace dmoe::eval {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word(char c) {
  const auto u = static_cast<unsigned char>(c);
  return is_digit(c) || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || u >= 0x80;
}

}  // namespace

std::optional<double> first_percent(std::string_view s) {
  // Leftmost match of \b\d+\.?\d*% : a start must be a digit at a word
  // boundary (start of string or a non-word character before it; the digit is
  // a word character). From there the greedy digits [. digits] must be followed
  // by '%': backtracking cannot help, since any shorter prefix is followed by a
  // digit or '.', never by '%'.
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!is_digit(s[i]) || (i > 0 && is_word(s[i - 1]))) continue;
    std::size_t j = i;
    while (j < s.size() && is_digit(s[j])) ++j;
    if (j < s.size() && s[j] == '.') {
      ++j;
      while (j < s.size() && is_digit(s[j])) ++j;
    }
    if (j < s.size() && s[j] == '%') {
      double v = 0;
      // float("12.") and float("12.5") both parse; from_chars accepts "12." too.
      const auto r = std::from_chars(s.data() + i, s.data() + j, v);
      if (r.ec == std::errc()) return v;
    }
  }
  return std::nullopt;
}

EfficiencyResult compute_efficiency(const std::vector<const RouteRecord*>& records) {
  EfficiencyResult res;
  double sum = 0;
  for (const RouteRecord* r : records) {
    const auto msgs = r->list(Infraction::kMinSpeedInfractions);
    if (msgs.empty()) {
      ++res.skipped_routes;
      continue;
    }
    double route_sum = 0;
    std::size_t n = 0;
    for (std::string_view m : msgs) {
      const auto v = first_percent(m);
      if (!v) {
        res.error = fmt::format("{}: {}: min_speed_infractions message without a percentage: '{}'", r->source,
                                r->route_id, m);
        return res;
      }
      if (*v > kEfficiencyMaxPercent) {
        ++res.dropped_values;
        continue;
      }
      route_sum += *v;
      ++n;
    }
    if (n == 0) {
      res.error = fmt::format("{}: {}: every min-speed value is > 1000 (the official script divides by zero)",
                              r->source, r->route_id);
      return res;
    }
    res.values += n;
    sum += route_sum / static_cast<double>(n);
    ++res.routes;
  }
  if (res.routes == 0) {
    res.error = "no record has min_speed_infractions messages";
    return res;
  }
  res.value = sum / static_cast<double>(res.routes);
  return res;
}

}  // namespace dmoe::eval
