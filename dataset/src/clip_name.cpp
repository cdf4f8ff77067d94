#include "dmoe/dataset/clip_name.h"

#include <cstddef>

#include "dmoe/core/error.h"

namespace dmoe::dataset {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_alnum(char c) { return is_digit(c) || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// Consumes a literal at `pos`; false (pos unchanged) if absent.
bool eat(std::string_view s, std::size_t& pos, std::string_view lit) {
  if (s.substr(pos, lit.size()) != lit) return false;
  pos += lit.size();
  return true;
}
// Consumes one or more digits.
bool eat_digits(std::string_view s, std::size_t& pos, std::string_view* out) {
  const std::size_t start = pos;
  while (pos < s.size() && is_digit(s[pos])) ++pos;
  if (pos == start) return false;
  *out = s.substr(start, pos - start);
  return true;
}

constexpr std::string_view kGrammar = "<Scenario>_<Town>_Route<id>_Weather<id>";
constexpr std::string_view kWeather = "_Weather";

[[noreturn]] void fail(std::string_view text, std::string_view source, const std::string& why) {
  throw Error(ExitCode::kDataErr, std::string(source.empty() ? text : source), "clip name",
              "'" + std::string(text) + "' " + why + " (expected " + std::string(kGrammar) + ")");
}

}  // namespace

std::string_view clip_name_stem(std::string_view text) {
  while (!text.empty() && text.back() == '/') text.remove_suffix(1);
  if (const auto slash = text.rfind('/'); slash != std::string_view::npos) text.remove_prefix(slash + 1);
  constexpr std::string_view kTarGz = ".tar.gz";
  if (text.size() > kTarGz.size() && text.substr(text.size() - kTarGz.size()) == kTarGz)
    text.remove_suffix(kTarGz.size());
  return text;
}

std::string format_clip_name(std::string_view scenario, std::string_view town, std::string_view route_id,
                             int weather_id) {
  std::string out;
  out.reserve(scenario.size() + town.size() + route_id.size() + 20);
  out.append(scenario).append("_").append(town).append("_Route").append(route_id);
  out.append(kWeather).append(std::to_string(weather_id));
  return out;
}

std::string ClipName::to_string() const {
  if (weather_id) return format_clip_name(scenario, town, route_id, *weather_id);
  return scenario + "_" + town + "_Route" + route_id + truncated_tail;
}

ClipName parse_clip_name(std::string_view text, ParseMode mode, std::string_view source) {
  const std::string_view s = clip_name_stem(text);
  ClipName out;
  std::size_t pos = 0;

  // Scenario: [A-Za-z0-9]+ (never contains '_', §1.2).
  while (pos < s.size() && is_alnum(s[pos])) ++pos;
  if (pos == 0) fail(text, source, "has no scenario part");
  out.scenario = std::string(s.substr(0, pos));

  // Town\d+(HD)?
  std::string_view digits;
  const std::size_t town_start = pos + 1;
  if (!eat(s, pos, "_Town") || !eat_digits(s, pos, &digits)) fail(text, source, "has no _Town<NN> part");
  eat(s, pos, "HD");
  out.town = std::string(s.substr(town_start, pos - town_start));

  if (!eat(s, pos, "_Route") || !eat_digits(s, pos, &digits)) fail(text, source, "has no _Route<id> part");
  out.route_id = std::string(digits);

  const std::string_view rest = s.substr(pos);
  if (eat(s, pos, kWeather) && eat_digits(s, pos, &digits) && pos == s.size()) {
    if (digits.size() > 9) fail(text, source, "has an out-of-range weather id");
    int w = 0;
    for (char c : digits) w = w * 10 + (c - '0');
    out.weather_id = w;
    return out;
  }
  // Truncated weather part: a prefix of "_Weather" (possibly empty digits).
  const bool truncated_form =
      !rest.empty() && rest.size() <= kWeather.size() && kWeather.substr(0, rest.size()) == rest;
  if (truncated_form && mode == ParseMode::kTolerant) {
    out.truncated_tail = std::string(rest);
    out.notes.push_back("weather part truncated to '" + std::string(rest) + "': weather id unknown");
    return out;
  }
  if (truncated_form) fail(text, source, "has a truncated _Weather<id> part");
  fail(text, source, "has no valid _Weather<id> ending");
}

std::optional<ClipName> try_parse_clip_name(std::string_view text, ParseMode mode) {
  try {
    return parse_clip_name(text, mode);
  } catch (const Error&) {
    return std::nullopt;
  }
}

}  // namespace dmoe::dataset
