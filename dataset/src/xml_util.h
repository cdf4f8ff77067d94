// Internal helpers shared by the XML readers (route_file.cpp,
// weather_presets.cpp): parse with pugixml, checked attribute access with
// "file: field: message" errors.
#pragma once

#include <optional>
#include <pugixml.hpp>
#include <string>
#include <string_view>

namespace dmoe::dataset::detail {

// Parses `text` into `doc`; throws Error(kDataErr, source, "xml", "<what> at line L column C").
// Checks that the document element is named `root_name`.
pugi::xml_node load_xml(pugi::xml_document& doc, std::string_view text, const std::string& source,
                        const char* root_name);

// A float as Python's float() reads it (surrounding blanks and a leading '+'
// allowed); nullopt when the text is not a finite number.
std::optional<double> parse_number(std::string_view text);

// The file being read: its name (for errors) and its text (for line numbers).
struct XmlSource {
  const std::string& name;
  std::string_view text;

  // "line L column C" of a node.
  std::string where(const pugi::xml_node& node) const;
  // Error(kDataErr, name, field, message + " (line L column C)").
  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& field,
                         const std::string& message) const;
  // Attribute access: a missing attribute or a non-number is Error(kDataErr,
  // name, "<path>@<attr>", ...).
  std::string require_attr(const pugi::xml_node& node, const char* attr, const std::string& path) const;
  double require_number(const pugi::xml_node& node, const char* attr, const std::string& path) const;
};

}  // namespace dmoe::dataset::detail
