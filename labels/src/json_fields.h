// Typed reads of nlohmann JSON members with errors that name the file and
// the field (private to dmoe_labels).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dmoe::labels::detail {

using Json = nlohmann::ordered_json;

// Parses JSON text; Error(kDataErr, source, "<root>") when it is none or no object.
Json parse_object(std::string_view text, const std::string& source);

class Fields {
 public:
  // `obj` must outlive the reader; `path` prefixes the field names ("record.map").
  Fields(const Json& obj, const std::string& source, std::string path = "");

  bool has(const char* key) const;
  const Json& at(const char* key) const;  // required member
  std::string field(const char* key) const;
  [[noreturn]] void fail(const char* key, const std::string& message) const;
  Fields object(const char* key) const;

  std::string str(const char* key) const;
  std::optional<std::string> str_or_null(const char* key) const;  // absent or null -> nullopt
  bool boolean(const char* key) const;
  std::int64_t i64(const char* key) const;
  std::uint64_t u64(const char* key) const;
  std::optional<std::uint64_t> opt_u64(const char* key) const;  // absent -> nullopt
  std::vector<std::string> strings(const char* key) const;
  // An object of counts, in file order.
  std::vector<std::pair<std::string, std::uint64_t>> counts(const char* key) const;

  const std::string& source() const { return source_; }

 private:
  const Json& obj_;
  const std::string& source_;
  std::string path_;
};

}  // namespace dmoe::labels::detail
