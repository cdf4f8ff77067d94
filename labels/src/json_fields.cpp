#include "json_fields.h"

#include "dmoe/core/error.h"

namespace dmoe::labels::detail {

Json parse_object(std::string_view text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const std::exception& e) {
    throw_data_error(source, "<root>", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw_data_error(source, "<root>", "expected an object");
  return j;
}

Fields::Fields(const Json& obj, const std::string& source, std::string path)
    : obj_(obj), source_(source), path_(std::move(path)) {}

std::string Fields::field(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

void Fields::fail(const char* key, const std::string& message) const {
  throw_data_error(source_, field(key), message);
}

bool Fields::has(const char* key) const { return obj_.contains(key); }

const Json& Fields::at(const char* key) const {
  const auto it = obj_.find(key);
  if (it == obj_.end()) fail(key, "missing");
  return *it;
}

Fields Fields::object(const char* key) const {
  const Json& v = at(key);
  if (!v.is_object()) fail(key, "expected an object");
  return Fields(v, source_, field(key));
}

std::string Fields::str(const char* key) const {
  const Json& v = at(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.get<std::string>();
}

std::optional<std::string> Fields::str_or_null(const char* key) const {
  if (!has(key) || at(key).is_null()) return std::nullopt;
  return str(key);
}

bool Fields::boolean(const char* key) const {
  const Json& v = at(key);
  if (!v.is_boolean()) fail(key, "expected true or false");
  return v.get<bool>();
}

std::int64_t Fields::i64(const char* key) const {
  const Json& v = at(key);
  if (!v.is_number_integer()) fail(key, "expected an integer");
  return v.get<std::int64_t>();
}

std::uint64_t Fields::u64(const char* key) const {
  const Json& v = at(key);
  if (!v.is_number_unsigned()) fail(key, "expected a non-negative integer");
  return v.get<std::uint64_t>();
}

std::optional<std::uint64_t> Fields::opt_u64(const char* key) const {
  if (!has(key)) return std::nullopt;
  return u64(key);
}

std::vector<std::string> Fields::strings(const char* key) const {
  const Json& v = at(key);
  if (!v.is_array()) fail(key, "expected a list of strings");
  std::vector<std::string> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string())
      throw_data_error(source_, field(key) + "[" + std::to_string(i) + "]", "expected a string");
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

std::vector<std::pair<std::string, std::uint64_t>> Fields::counts(const char* key) const {
  const Json& v = at(key);
  if (!v.is_object()) fail(key, "expected an object of counts");
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!it.value().is_number_unsigned())
      throw_data_error(source_, field(key) + "." + it.key(), "expected a non-negative integer");
    out.emplace_back(it.key(), it.value().get<std::uint64_t>());
  }
  return out;
}

}  // namespace dmoe::labels::detail
