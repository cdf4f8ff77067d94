#include "dmoe/core/error.h"

namespace dmoe {
namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& message) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!field.empty()) out += field + ": ";
  out += message;
  return out;
}
}  // namespace

Error::Error(ExitCode code, std::string file, std::string field, const std::string& message)
    : std::runtime_error(compose(file, field, message)),
      code_(code),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(message) {}

void throw_data_error(const std::string& file, const std::string& field, const std::string& message) {
  throw Error(ExitCode::kDataErr, file, field, message);
}

void throw_no_input(const std::string& file, const std::string& message) {
  throw Error(ExitCode::kNoInput, file, "", message);
}

}  // namespace dmoe
