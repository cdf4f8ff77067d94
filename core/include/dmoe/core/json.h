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

// Internal node layout (16 bytes). Exposed only so that Value's accessors
// inline; treat it as private to the implementation.
struct Node {
  Type type = Type::kNull;
  std::uint8_t flags = 0;  // kIntegerFlag for numbers held exactly as int64
  std::uint16_t pad = 0;
  std::uint32_t size = 0;  // string length / array elements / object members
  union Payload {
    double d;
    std::int64_t i;
    bool b;
    const char* s;
    const Node* kids;  // arrays: size nodes; objects: 2*size nodes (key, value, ...)
  } u{0.0};
  static constexpr std::uint8_t kIntegerFlag = 1;
};

class Value {
 public:
  Value() = default;
  explicit Value(const Node* n) : n_(n) {}

  bool valid() const { return n_ != nullptr; }
  // An invalid Value reports kNull.
  Type type() const { return n_ ? n_->type : Type::kNull; }
  bool is_null() const { return type() == Type::kNull; }
  bool is_bool() const { return type() == Type::kBool; }
  bool is_number() const { return type() == Type::kNumber; }
  bool is_string() const { return type() == Type::kString; }
  bool is_array() const { return type() == Type::kArray; }
  bool is_object() const { return type() == Type::kObject; }
  // True for numbers written without fraction or exponent (and in int64 range).
  bool is_integer() const { return n_ && n_->type == Type::kNumber && (n_->flags & Node::kIntegerFlag); }

  // Unchecked accessors: the caller checked type() first. (Checked access
  // with file/field errors lives in the readers that know the field names.)
  bool as_bool() const { return n_->u.b; }
  double as_double() const {  // NaN / ±Infinity allowed
    return (n_->flags & Node::kIntegerFlag) ? static_cast<double>(n_->u.i) : n_->u.d;
  }
  std::int64_t as_int64() const;  // exact for integers; truncates otherwise (saturating, NaN -> 0)
  std::string_view as_string() const { return {n_->u.s, n_->size}; }

  // Arrays and objects: number of elements / members (0 for other types).
  std::size_t size() const {
    return (n_ && (n_->type == Type::kArray || n_->type == Type::kObject)) ? n_->size : 0;
  }
  // Array element i (0 <= i < size()).
  Value at(std::size_t i) const { return Value(n_->u.kids + i); }
  // Object member by key (first match); an invalid Value when absent or not an object.
  Value find(std::string_view key) const;
  // Object member i: key and value, in document order.
  std::string_view key_at(std::size_t i) const {
    const Node& k = n_->u.kids[2 * i];
    return {k.u.s, k.size};
  }
  Value value_at(std::size_t i) const { return Value(n_->u.kids + 2 * i + 1); }

  const Node* node() const { return n_; }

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

  // An empty document (root() is invalid) to be filled with reparse().
  Document();
  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;
  ~Document();

  // Parses `text` into this document, reusing its node arena and scratch
  // buffers (hot path: one Document per reader, millions of files). On error
  // the document is left empty.
  void reparse(std::string text, std::string_view source, const ParseOptions& opt = {});
  // Moves the text buffer out (the document becomes empty) so that its
  // capacity can be reused for the next file.
  std::string release_text();

  Value root() const;
  const std::string& source() const;
  // Number of nodes of the parsed tree (keys included).
  std::size_t node_count() const;

 private:
  struct Impl;
  explicit Document(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dmoe::json
