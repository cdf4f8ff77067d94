#include "record_json.h"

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

void check_format(const Json& obj, std::string_view format, const std::string& source) {
  const auto it = obj.find("format");
  if (it == obj.end() || !it->is_string() || it->get<std::string>() != format)
    throw_data_error(source, "format", "expected \"" + std::string(format) + "\"");
}

}  // namespace dmoe::labels::detail
