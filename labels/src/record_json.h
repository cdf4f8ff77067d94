// The JSON of the records (private to dmoe_labels): each record lists its
// fields once, in key order (record_fields.h: visit_fields(record, visitor)),
// and the same list writes it (JsonWriter) and reads it (JsonReader, with
// errors that name the file and the field, e.g. "clips[3].map.status").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dmoe/core/error.h"

namespace dmoe::labels::detail {

using Json = nlohmann::ordered_json;

// What an empty optional writes: nothing (the key is left out) or null.
enum class Empty : std::uint8_t { kOmit, kNull };

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};
// name -> value lists (Counts, roles), written as JSON objects.
template <typename T>
struct IsNamedList : std::false_type {};
template <typename T>
struct IsNamedList<std::vector<std::pair<std::string, T>>> : std::true_type {};

class JsonWriter;
template <typename T>
concept Record = requires(T& r, JsonWriter& w) {
  visit_fields(r, w);
};

class JsonWriter {
 public:
  explicit JsonWriter(Json& obj) : obj_(obj) {}

  // Writes every field of a record into the object.
  template <typename T>
  void fields(const T& record) {
    visit_fields(const_cast<T&>(record), *this);  // one field list for both directions; the writer only reads
  }

  template <typename T>
  void operator()(const char* key, const T& v, Empty empty = Empty::kOmit) {
    if constexpr (IsOptional<T>::value) {
      if (v)
        obj_[key] = to_json(*v);
      else if (empty == Empty::kNull)
        obj_[key] = nullptr;
    } else {
      obj_[key] = to_json(v);
    }
  }

  template <typename T>
  static Json to_json(const T& v) {
    if constexpr (Record<T>) {
      Json o = Json::object();
      JsonWriter(o).fields(v);
      return o;
    } else if constexpr (IsNamedList<T>::value) {
      Json o = Json::object();
      for (const auto& [k, x] : v) o[k] = to_json(x);
      return o;
    } else if constexpr (IsVector<T>::value) {
      Json a = Json::array();
      for (const auto& x : v) a.push_back(to_json(x));
      return a;
    } else {
      return Json(v);
    }
  }

 private:
  Json& obj_;
};

class JsonReader {
 public:
  // `obj` (a JSON object) and `source` must outlive the reader; `path`
  // prefixes the field names.
  JsonReader(const Json& obj, const std::string& source, std::string path = "")
      : obj_(obj), source_(source), path_(std::move(path)) {}

  template <typename T>
  void operator()(const char* key, T& v, Empty = Empty::kOmit) {
    const auto it = obj_.find(key);
    if constexpr (IsOptional<T>::value) {
      if (it == obj_.end() || it->is_null()) {
        v.reset();
        return;
      }
      from_json(*it, field(key), v.emplace());
    } else {
      if (it == obj_.end()) throw_data_error(source_, field(key), "missing");
      from_json(*it, field(key), v);
    }
  }

  std::string field(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  template <typename T>
  void from_json(const Json& j, const std::string& field, T& v) const {
    auto expect = [&](bool ok, const char* what) {
      if (!ok) throw_data_error(source_, field, std::string("expected ") + what);
    };
    if constexpr (Record<T>) {
      expect(j.is_object(), "an object");
      JsonReader r(j, source_, field);
      visit_fields(v, r);
    } else if constexpr (std::is_same_v<T, Json>) {
      v = j;
    } else if constexpr (std::is_same_v<T, std::string>) {
      expect(j.is_string(), "a string");
      v = j.get<std::string>();
    } else if constexpr (std::is_same_v<T, bool>) {
      expect(j.is_boolean(), "true or false");
      v = j.get<bool>();
    } else if constexpr (std::is_unsigned_v<T>) {
      expect(j.is_number_unsigned(), "a non-negative integer");
      v = j.get<T>();
    } else if constexpr (std::is_integral_v<T>) {
      expect(j.is_number_integer(), "an integer");
      v = j.get<T>();
    } else if constexpr (IsNamedList<T>::value) {
      expect(j.is_object(), "an object");
      v.clear();
      for (auto it = j.begin(); it != j.end(); ++it)
        from_json(it.value(), field + "." + it.key(),
                  v.emplace_back(it.key(), typename T::value_type::second_type{}).second);
    } else {
      static_assert(IsVector<T>::value, "no JSON form for this type");
      expect(j.is_array(), "a list");
      v.clear();
      v.reserve(j.size());
      for (std::size_t i = 0; i < j.size(); ++i)
        from_json(j[i], field + "[" + std::to_string(i) + "]", v.emplace_back());
    }
  }

 private:
  const Json& obj_;
  const std::string& source_;
  std::string path_;
};

// Parses JSON text; Error(kDataErr, source, "<root>") when it is none or no object.
Json parse_object(std::string_view text, const std::string& source);
// Error(kDataErr, source, "format") unless obj["format"] == format.
void check_format(const Json& obj, std::string_view format, const std::string& source);

}  // namespace dmoe::labels::detail
