#include "dmoe/labels/label_file.h"

#include <charconv>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/py_json.h"

namespace dmoe::labels {
namespace {

constexpr std::uint64_t kMaxLabelFileBytes = std::uint64_t{1} << 28;

void append_key(std::string& out, std::size_t i) {
  char buf[24];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, i);
  (void)ec;
  out += "    \"";
  out.append(buf, p);
  out += "\": ";
}

// "\"<s>\"" built by appends (GCC 12 -O3 reports a false -Wrestrict on the operator+ chain).
std::string quote_key(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  out += s;
  out += '"';
  return out;
}

// A frame index as json.dumps writes it: decimal, no sign, no leading zero.
std::optional<std::size_t> frame_index(std::string_view key) {
  if (key.empty() || key.size() > 9 || (key.size() > 1 && key[0] == '0')) return std::nullopt;
  std::size_t k = 0;
  for (char c : key) {
    if (c < '0' || c > '9') return std::nullopt;
    k = k * 10 + static_cast<std::size_t>(c - '0');
  }
  return k;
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

std::string format_multi_label_file(std::span<const std::vector<std::string>> labels) {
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

std::vector<std::string> LabelFile::strings() const {
  std::vector<std::string> out;
  out.reserve(size());
  for (std::size_t k = 0; k < size(); ++k) out.push_back(list_[k] ? multi_label_key(labels(k)) : label(k));
  return out;
}

LabelFile parse_label_file(std::string text, std::string_view source, const LabelFileShape& shape) {
  const json::Document doc = json::Document::parse(std::move(text), source);
  const json::Value root = doc.root();
  const std::string src(source);
  if (!root.is_object())
    throw_data_error(
        src, "<root>",
        std::string("expected an object of frame index -> label, got ") + json::type_name(root.type()));
  const std::size_t n = root.size();
  if (shape.frames && n != *shape.frames)
    throw_data_error(src, "frames",
                     std::to_string(n) + " labels for " + std::to_string(*shape.frames) + " anno frames");
  // Members by frame index (json.dumps writes them in order; any order reads).
  std::vector<std::uint32_t> member(n, UINT32_MAX);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view key = root.key_at(i);
    const auto k = frame_index(key);
    if (!k) throw_data_error(src, quote_key(key), "key is not a frame index (a decimal integer)");
    if (*k >= n) throw_data_error(src, quote_key(key), "frame index outside 0.." + std::to_string(n - 1));
    if (member[*k] != UINT32_MAX) throw_data_error(src, quote_key(key), "frame index listed twice");
    member[*k] = static_cast<std::uint32_t>(i);
  }
  LabelFile f;
  f.labels_.reserve(n);
  f.begin_.reserve(n + 1);
  f.list_.reserve(n);
  f.begin_.push_back(0);
  for (std::size_t k = 0; k < n; ++k) {
    const json::Value v = root.value_at(member[k]);
    if (v.is_string() && shape.values != LabelValues::kLists) {
      f.labels_.emplace_back(v.as_string());
      f.list_.push_back(false);
    } else if (v.is_array() && shape.values != LabelValues::kStrings) {
      for (std::size_t j = 0; j < v.size(); ++j) {
        const json::Value e = v.at(j);
        if (!e.is_string())
          throw_data_error(src, quote_key(std::to_string(k)) + "[" + std::to_string(j) + "]",
                           std::string("expected a label string, got ") + json::type_name(e.type()));
        f.labels_.emplace_back(e.as_string());
      }
      f.list_.push_back(true);
    } else {
      const char* want = shape.values == LabelValues::kStrings ? "a label string"
                         : shape.values == LabelValues::kLists ? "a list of label strings"
                                                               : "a label string or a list of them";
      throw_data_error(src, quote_key(std::to_string(k)),
                       std::string("expected ") + want + ", got " + json::type_name(v.type()));
    }
    f.begin_.push_back(static_cast<std::uint32_t>(f.labels_.size()));
  }
  return f;
}

LabelFile read_label_file(const std::filesystem::path& path, const LabelFileShape& shape) {
  return parse_label_file(read_file(path, kMaxLabelFileBytes), path.string(), shape);
}

std::string multi_label_key(std::span<const std::string> labels) {
  if (labels.empty()) return std::string(kNoLabels);
  std::string out;
  for (const std::string& l : labels) {
    if (!out.empty()) out += '+';
    out += l;
  }
  return out;
}

}  // namespace dmoe::labels
