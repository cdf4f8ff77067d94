// Escaping for text written into XML / SVG / HTML (element text and
// double-quoted attribute values): & < > " become entities.
#pragma once

#include <string>
#include <string_view>

namespace dmoe {

std::string xml_escape(std::string_view s);

}  // namespace dmoe
