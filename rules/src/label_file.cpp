#include "dmoe/rules/label_file.h"

#include <charconv>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/py_json.h"

namespace dmoe::rules {
namespace {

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
    append_py_string(out, labels[i]);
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
        append_py_string(out, v[k]);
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
