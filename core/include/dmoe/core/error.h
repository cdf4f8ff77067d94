// Errors with a sysexits(3) exit code, the file and the field they concern.
#pragma once

#include <stdexcept>
#include <string>

namespace dmoe {

// Exit codes from sysexits(3); the CLI returns these.
enum class ExitCode : int {
  kOk = 0,
  kUsage = 64,        // EX_USAGE: bad command line
  kDataErr = 65,      // EX_DATAERR: input data was incorrect
  kNoInput = 66,      // EX_NOINPUT: input file missing or unreadable
  kUnavailable = 69,  // EX_UNAVAILABLE: a needed program is not installed
  kSoftware = 70,     // EX_SOFTWARE: internal error
  kCantCreate = 73,   // EX_CANTCREAT: cannot create an output file
  kIoErr = 74,        // EX_IOERR: error while doing I/O
  kConfig = 78,       // EX_CONFIG: bad configuration
};

// The one exception type of the toolkit. what() reads
//   "<file>: <field>: <message>"  (file and field omitted when empty).
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, std::string file, std::string field, const std::string& message);

  ExitCode code() const noexcept { return code_; }
  const std::string& file() const noexcept { return file_; }
  const std::string& field() const noexcept { return field_; }
  const std::string& message() const noexcept { return message_; }

 private:
  ExitCode code_;
  std::string file_;
  std::string field_;
  std::string message_;
};

// Shorthands for the two most common codes.
[[noreturn]] void throw_data_error(const std::string& file, const std::string& field,
                                   const std::string& message);
[[noreturn]] void throw_no_input(const std::string& file, const std::string& message);

}  // namespace dmoe
