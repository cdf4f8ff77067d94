#include "xml_util.h"

#include <charconv>
#include <cmath>
#include <cstring>

#include "dmoe/core/error.h"

namespace dmoe::dataset::detail {
namespace {

std::string line_col(std::string_view text, std::ptrdiff_t offset) {
  if (offset < 0) return "unknown position";
  const std::size_t off = std::min<std::size_t>(static_cast<std::size_t>(offset), text.size());
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < off; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + " column " + std::to_string(col);
}

}  // namespace

pugi::xml_node load_xml(pugi::xml_document& doc, std::string_view text, const std::string& source,
                        const char* root_name) {
  const pugi::xml_parse_result r =
      doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_auto);
  if (!r) throw_data_error(source, "xml", std::string(r.description()) + " at " + line_col(text, r.offset));
  pugi::xml_node root = doc.document_element();
  if (!root) throw_data_error(source, "xml", "no document element");
  if (std::strcmp(root.name(), root_name) != 0)
    throw_data_error(source, "xml",
                     "document element is <" + std::string(root.name()) + ">, expected <" + root_name + ">");
  return root;
}

std::optional<double> parse_number(std::string_view t) {
  while (!t.empty() && (t.front() == ' ' || t.front() == '\t' || t.front() == '\n' || t.front() == '\r'))
    t.remove_prefix(1);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t' || t.back() == '\n' || t.back() == '\r'))
    t.remove_suffix(1);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return std::nullopt;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string XmlSource::where(const pugi::xml_node& node) const { return line_col(text, node.offset_debug()); }

void XmlSource::fail(const pugi::xml_node& node, const std::string& field, const std::string& message) const {
  throw_data_error(name, field, message + " (" + where(node) + ")");
}

std::string XmlSource::require_attr(const pugi::xml_node& node, const char* attr,
                                    const std::string& path) const {
  const pugi::xml_attribute a = node.attribute(attr);
  if (!a) fail(node, path + "@" + attr, "missing attribute");
  return a.value();
}

double XmlSource::require_number(const pugi::xml_node& node, const char* attr,
                                 const std::string& path) const {
  const std::string v = require_attr(node, attr, path);
  const std::optional<double> d = parse_number(v);
  if (!d) fail(node, path + "@" + attr, "'" + v + "' is not a finite number");
  return *d;
}

}  // namespace dmoe::dataset::detail
