#include "dmoe/labels/truth.h"

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "record_fields.h"

namespace dmoe::labels {
using detail::Json;

std::string format_truth(const SynthTruth& t) {
  Json j = Json::object();
  j["format"] = kTruthFormat;
  j["version"] = kTruthVersion;
  detail::JsonWriter(j).fields(t);
  return j.dump(1);
}

SynthTruth parse_truth(std::string_view text, const std::string& source) {
  const Json j = detail::parse_object(text, source);
  detail::check_format(j, kTruthFormat, source);
  detail::JsonReader r(j, source);
  SynthTruth t;
  visit_fields(t, r);
  return t;
}

SynthTruth read_truth(const std::filesystem::path& file) {
  return parse_truth(read_file(file, std::uint64_t{1} << 28), file.string());
}

}  // namespace dmoe::labels
