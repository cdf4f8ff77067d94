// Bench2Drive clip names: <Scenario>_<Town>_Route<routeId>_Weather<weatherId>
// (../shared/reference/bench2drive-format.md §1.2), e.g.
// "AccidentTwoWays_Town12_Route1102_Weather10". Grammar (the §1.2 regex):
//   ^([A-Za-z0-9]+)_(Town\d+(?:HD)?)_Route(\d+)_Weather(\d+)$
// Tolerated around it: any leading folders ("v1/", "/data/bench2drive/v1/"),
// a trailing '/', and a ".tar.gz" suffix.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::dataset {

enum class ParseMode {
  kStrict,    // anything off the grammar is an Error(kDataErr)
  kTolerant,  // known defects are accepted and recorded as notes
};

struct ClipName {
  std::string scenario;           // as written, e.g. "TJunction" (canonicalize with scenario_types.h)
  std::string town;               // "Town03", "Town10HD"
  std::string route_id;           // digits as written ("24816"); same namespace as route XML ids
  std::optional<int> weather_id;  // nullopt only for a truncated name (tolerant mode)
  // Tolerant mode only: the text after Route<id> when the weather part is cut
  // off (e.g. "_Weathe" in bench2drive_base_1000.json), kept for to_string().
  std::string truncated_tail;
  std::vector<std::string> notes;  // what tolerant mode accepted

  // The bare name. For a truncated name: "<S>_<T>_Route<id>" + truncated_tail,
  // i.e. the name exactly as it was written (round trip).
  // (A weather id written with leading zeros comes back without them; no
  // official name has any.)
  std::string to_string() const;
  bool truncated() const { return !weather_id.has_value(); }
};

// Parses `text` (a name, a path, or an archive name). Throws
// Error(kDataErr, source, "clip name", ...) when it does not match; `source`
// names the file the name came from (the text itself when empty).
//
// Tolerant mode additionally accepts a name whose "_Weather<id>" part is
// truncated to any prefix of "_Weather" (possibly with no digits): the one
// official case is "VehicleTurningRoutePedestrian_Town15_Route523_Weathe.tar.gz"
// in B2D docs/bench2drive_base_1000.json (§1.2). weather_id is then nullopt
// and a note is recorded.
ClipName parse_clip_name(std::string_view text, ParseMode mode = ParseMode::kStrict,
                         std::string_view source = {});

// Non-throwing form: nullopt when parse_clip_name would throw.
std::optional<ClipName> try_parse_clip_name(std::string_view text, ParseMode mode = ParseMode::kStrict);

// Builds "<scenario>_<town>_Route<route_id>_Weather<weather_id>".
std::string format_clip_name(std::string_view scenario, std::string_view town, std::string_view route_id,
                             int weather_id);

// Strips leading folders, a trailing '/', and ".tar.gz" — the bare name part.
std::string_view clip_name_stem(std::string_view text);

}  // namespace dmoe::dataset
