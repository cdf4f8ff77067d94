#include "dmoe/rules/label_file.h"

#include <charconv>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"

namespace dmoe::rules {
namespace {

// json.dumps string escaping (ensure_ascii=True) for the characters a label can hold.
void append_string(std::string& out, std::string_view s) {
  out.push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (c < 0x20 || c >= 0x7f) {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\u00";
          out.push_back(kHex[c >> 4]);
          out.push_back(kHex[c & 15]);
        } else {
          out.push_back(static_cast<char>(c));
        }
    }
  }
  out.push_back('"');
}

void append_key(std::string& out, std::size_t i) {
  char buf[24];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, i);
  (void)ec;
  out += "    \"";
  out.append(buf, p);
  out += "\": ";
}

}  // namespace

std::string format_label_file(std::span<const std::string_view> labels) {
  if (labels.empty()) return "{}";
  std::string out;
  out.reserve(labels.size() * 28 + 4);
  out += "{\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    append_key(out, i);
    append_string(out, labels[i]);
    out += i + 1 < labels.size() ? ",\n" : "\n";
  }
  out += "}";
  return out;
}

std::string format_multi_label_file(const std::vector<std::vector<std::string>>& labels) {
  if (labels.empty()) return "{}";
  std::string out;
  out += "{\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    append_key(out, i);
    const auto& v = labels[i];
    if (v.empty()) {
      out += "[]";
    } else {
      out += "[\n";
      for (std::size_t k = 0; k < v.size(); ++k) {
        out += "        ";
        append_string(out, v[k]);
        out += k + 1 < v.size() ? ",\n" : "\n";
      }
      out += "    ]";
    }
    out += i + 1 < labels.size() ? ",\n" : "\n";
  }
  out += "}";
  return out;
}

std::vector<std::string> parse_label_file(std::string text, std::string_view source) {
  const json::Document doc = json::Document::parse(std::move(text), source);
  const json::Value root = doc.root();
  const std::string src(source);
  if (!root.is_object())
    throw_data_error(src, "<root>", std::string("expected an object, got ") + json::type_name(root.type()));
  std::vector<std::string> out;
  out.reserve(root.size());
  for (std::size_t i = 0; i < root.size(); ++i) {
    const std::string want = std::to_string(i);
    const std::string_view key = root.key_at(i);
    if (key != want)
      throw_data_error(src, "key " + std::string(key),
                       "expected key \"" + want + "\" (keys must be 0..N-1 in order)");
    const json::Value v = root.value_at(i);
    if (!v.is_string())
      throw_data_error(src, "value of " + want,
                       std::string("expected a string, got ") + json::type_name(v.type()));
    out.emplace_back(v.as_string());
  }
  return out;
}

std::vector<std::string> read_label_file(const std::filesystem::path& path) {
  return parse_label_file(read_file(path, std::uint64_t{1} << 28), path.string());
}

}  // namespace dmoe::rules
