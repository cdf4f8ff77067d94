// A streaming POSIX ustar writer with deterministic headers, the format of
// WebDataset shards (../shared/reference/ecosystem.md §1.6 items 3 and 8):
// typeflag '0' only, mode 0444, uid/gid 0, uname/gname "dmoe", mtime 0,
// every member padded to 512 bytes, two zero blocks at the end. Member names
// fit the 100-byte `name` field (no `prefix`, pax or GNU long names, which
// wids cannot read) and are checked at write time, never truncated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "dmoe/core/sha256.h"

namespace dmoe::shards {

namespace tar {
inline constexpr std::size_t kBlock = 512;
inline constexpr std::size_t kMaxName = 100;  // the ustar `name` field
// ustar's 11 octal digits of `size`.
inline constexpr std::uint64_t kMaxMemberBytes = (std::uint64_t{1} << 33) - 1;

// Why `name` cannot be a member name: empty when it can. Rules: 1..100 bytes of
// [A-Za-z0-9_./-], not absolute, no empty, "." or ".." path component.
std::string member_name_problem(std::string_view name);

// The 512-byte header of a regular file `name` of `size` bytes (name checked).
void encode_header(std::string_view name, std::uint64_t size, char out[kBlock]);

// Bytes a member occupies in the archive: header + data padded to 512.
constexpr std::uint64_t member_bytes(std::uint64_t size) {
  return kBlock + (size + kBlock - 1) / kBlock * kBlock;
}
}  // namespace tar

class TarWriter {
 public:
  // Streams into `path` (created or truncated). Error(kCantCreate) when it cannot be opened.
  explicit TarWriter(const std::filesystem::path& path);
  // Streams into memory (for tests and small archives).
  explicit TarWriter(std::string* memory);
  ~TarWriter();  // closes without finishing when finish() was not called
  TarWriter(const TarWriter&) = delete;
  TarWriter& operator=(const TarWriter&) = delete;

  // Appends a regular file. Error(kSoftware, path, name, ...) for a bad name.
  void add(std::string_view name, std::string_view data);
  // Writes the end-of-archive marker, flushes and (for files) fsyncs and closes.
  void finish();

  std::uint64_t bytes_written() const { return written_; }
  // SHA-256 of everything written; valid after finish().
  const std::string& sha256() const { return sha_hex_; }

 private:
  void put(const char* data, std::size_t n);
  void flush();
  void write_fd(const char* data, std::size_t size);

  std::string path_;
  int fd_ = -1;
  std::string* memory_ = nullptr;
  std::string buf_;
  std::uint64_t written_ = 0;
  std::uint64_t on_disk_ = 0, synced_ = 0;  // bytes handed to the kernel / whose write-back was started
  Sha256 sha_;
  std::string sha_hex_;
  bool finished_ = false;
};

}  // namespace dmoe::shards
