// The per-route junction table that the Traffic_Signs ability needs
// (bench2drive-format.md §6.3): the official script densifies each route with
// CARLA's GlobalRoutePlanner (1.0 m), takes the 1-based index `count` of the
// first waypoint with is_junction, and uses
//   junction_completion = (count + 8) / len(dense route)
// ("+8 to ensure the ego pass the trigger volume"). No public table exists, so
// it is an input: a small CSV file (format in eval/README.md "Junction table"):
//
//   # comment lines and blank lines are ignored
//   route_id,first_junction_index,dense_route_length
//   2204,57,230
//   2215,31,144
//
// or, when only the ratio is known,
//
//   route_id,junction_completion
//   2204,0.28260869565217395
//
// (both forms may be combined in one header: all three columns, checked for
// consistency). route_id is the XML route id. first_junction_index is the
// 1-based `count` (1 <= count <= dense_route_length).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::eval {

struct JunctionEntry {
  std::string route_id;
  std::optional<long long> first_junction_index;  // `count`, 1-based
  std::optional<long long> dense_route_length;    // len(waypoint_route)
  double junction_completion = 0;                 // (count + 8) / len, as a Python float division
  int line = 0;                                   // line number in the file
};

class JunctionTable {
 public:
  // Throws Error(kNoInput) for a missing file; Error(kDataErr, file, "line N")
  // for an unknown header, a bad number, count outside 1..len, a duplicated
  // route, or inconsistent columns.
  static JunctionTable load(const std::filesystem::path& path);
  static JunctionTable parse(std::string_view text, std::string source);

  const std::string& source() const { return source_; }
  const std::vector<JunctionEntry>& entries() const { return entries_; }
  const JunctionEntry* find(std::string_view route_id) const;  // nullptr when absent

 private:
  std::string source_;
  std::vector<JunctionEntry> entries_;
  std::map<std::string, std::size_t, std::less<>> by_id_;
};

}  // namespace dmoe::eval
