// A fast, read-only JSON DOM that also accepts what Python's json module
// writes: the literals NaN, Infinity and -Infinity (Bench2Drive anno files
// contain "brake": NaN; ../shared/reference/bench2drive-format.md §2, §8.1).
//
// All nodes live in one arena owned by the Document; Values are cheap
// handles that stay valid as long as their Document lives. Strings without
// escapes point into the source text, which the Document keeps.
//
// Writing JSON is done with nlohmann::json (ordered), not with this class.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace dmoe::json {

enum class Type : std::uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };

const char* type_name(Type t);

struct Node;  // internal layout, defined in the implementation

class Value {
 public:
  Value() = default;
  explicit Value(const Node* n) : n_(n) {}

  bool valid() const { return n_ != nullptr; }
  Type type() const;
  bool is_null() const { return type() == Type::kNull; }
  bool is_bool() const { return type() == Type::kBool; }
  bool is_number() const { return type() == Type::kNumber; }
  bool is_string() const { return type() == Type::kString; }
  bool is_array() const { return type() == Type::kArray; }
  bool is_object() const { return type() == Type::kObject; }
  // True for numbers written without fraction or exponent (and in int64 range).
  bool is_integer() const;

  // Unchecked accessors: the caller checked type() first. (Checked access
  // with file/field errors lives in the readers that know the field names.)
  bool as_bool() const;
  double as_double() const;           // NaN / ±Infinity allowed
  std::int64_t as_int64() const;      // exact for integers; truncates otherwise
  std::string_view as_string() const;

  // Arrays and objects: number of elements / members.
  std::size_t size() const;
  // Array element i (0 <= i < size()).
  Value at(std::size_t i) const;
  // Object member by key (first match); an invalid Value when absent.
  Value find(std::string_view key) const;
  // Object member i: key and value, in document order.
  std::string_view key_at(std::size_t i) const;
  Value value_at(std::size_t i) const;

 private:
  const Node* n_ = nullptr;
};

struct ParseOptions {
  int max_depth = 256;  // deeper nesting is an error, never a stack overflow
};

class Document {
 public:
  // Parses `text` (takes ownership). `source` names the file in errors.
  // Throws dmoe::Error(kDataErr) with "line L column C: <what>" as field/message.
  static Document parse(std::string text, std::string_view source, const ParseOptions& opt = {});

  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;
  ~Document();

  Value root() const;
  const std::string& source() const;

 private:
  struct Impl;
  explicit Document(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dmoe::json
