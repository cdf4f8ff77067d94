// The strict YAML config reader shared by the versioned configs (rules,
// audit): a key nobody expects is an error, every value is type-checked, and
// each error is Error(kConfig) naming the file and the dotted key path (with
// its line), e.g. "rules.yaml: camera.lane.lane_wdith: unknown key (line 4);
// expected one of: lane_width, ...". A key that is absent keeps the caller's
// default; a key that is present must have a value.
//
// Scalars are read by these rules, not yaml-cpp's conversions:
//  - numbers: std::from_chars (an optional leading '+'), finite only;
//  - integers: decimal digits with an optional sign, within int;
//  - booleans: YAML 1.2's true/True/TRUE and false/False/FALSE (no yes/no/on/off);
//  - strings: the scalar as written; lists: a sequence of scalars;
//  - an optional number may be null (the setting is off).
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::yaml {

// Error(kConfig, source, key, message).
[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& message);
// "a.b" from "a" and "b" (just "b" at the root).
std::string join(const std::string& path, std::string_view key);
// " (line N)" of a node from the text, "" for one without a position.
std::string where(const YAML::Node& n);

// Parses `text`; a syntax error names "line L column C" as its key.
YAML::Node load(std::string_view text, const std::string& source);

// `--set key=value` and preset overlays: sets the dotted `path` of `root` to `value`
// (parsed as YAML: a scalar, or a flow sequence/mapping such as "[a, b]"), creating
// mappings on the way. A path segment addresses a sequence element by its "name"
// key (stages.stage2.lr with stages a list of {name: ...} maps) or by its index.
// Error(kConfig, source, path) for a malformed assignment, an empty path segment,
// or a segment that meets a scalar or an element that does not exist. The typed
// Reader then checks the result like any other key (an unknown key is refused).
void set_path(YAML::Node& root, std::string_view path, std::string_view value, const std::string& source);
// "a.b=value" split at the first '=' and applied with set_path; `source`
// names the option in errors (e.g. "--set").
void apply_assignment(YAML::Node& root, std::string_view assignment, const std::string& source);

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  // Fails unless n is a mapping whose keys are all in `allowed`.
  void expect_map(const YAML::Node& n, const std::string& path,
                  std::initializer_list<std::string_view> allowed);
  // The child mapping parent[key] checked by expect_map; an undefined node
  // when it is absent (each getter then keeps its default).
  YAML::Node map(const YAML::Node& parent, const std::string& path, std::string_view key,
                 std::initializer_list<std::string_view> allowed);
  // parent[key]: undefined when absent (or parent is not a mapping); fails
  // when the key is there with no value.
  YAML::Node child(const YAML::Node& parent, const std::string& path, std::string_view key);

  // A node's value, `key` naming it in errors.
  std::string scalar(const YAML::Node& n, const std::string& key);
  double number(const YAML::Node& n, const std::string& key);
  int integer(const YAML::Node& n, const std::string& key);
  bool boolean(const YAML::Node& n, const std::string& key);
  std::vector<std::string> list(const YAML::Node& n, const std::string& key);

  // parent[key] into `out` when present; `out` is unchanged when absent.
  void get(const YAML::Node& parent, const std::string& path, std::string_view key, double& out);
  void get(const YAML::Node& parent, const std::string& path, std::string_view key, int& out);
  void get(const YAML::Node& parent, const std::string& path, std::string_view key, bool& out);
  void get(const YAML::Node& parent, const std::string& path, std::string_view key, std::string& out);
  void get(const YAML::Node& parent, const std::string& path, std::string_view key,
           std::vector<std::string>& out);
  // A number, or null: out.reset().
  void get(const YAML::Node& parent, const std::string& path, std::string_view key,
           std::optional<double>& out);

 private:
  std::string source_;
};

}  // namespace dmoe::yaml
