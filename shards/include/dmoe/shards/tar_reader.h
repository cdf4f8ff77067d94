// A streaming tar reader for shards, safe on untrusted input: it rejects
// members with absolute paths or '..' components, links, devices and pax/GNU
// extension records, checks every header checksum, and bounds member sizes
// and counts. Directory entries are skipped (WebDataset ignores them too,
// ecosystem.md §1.1). Reads ustar and old-style (v7/GNU) headers; a
// ustar `prefix` is joined to the name.
//
// Errors: Error(kNoInput) for a missing file; Error(kDataErr, file,
// member name or "header at byte N", message) for bad data.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "dmoe/core/sha256.h"

namespace dmoe::shards {

struct TarReaderOptions {
  std::uint64_t max_member_bytes = std::uint64_t{256} << 20;  // a 1600x900 JPEG is ~0.1-1 MB
  std::uint64_t max_members = std::uint64_t{1} << 24;
  // A missing end-of-archive marker (two zero blocks) is a truncated archive.
  bool require_end_marker = true;
  // Hash every byte of the file (for `dmoe dataset verify`); skip() then reads instead of seeking.
  bool hash = false;
};

struct TarMember {
  std::string name;
  std::uint64_t size = 0;
  std::uint64_t data_offset = 0;  // byte offset of the data in the archive
};

class TarReader {
 public:
  explicit TarReader(const std::filesystem::path& path, TarReaderOptions options = {});
  ~TarReader();
  TarReader(const TarReader&) = delete;
  TarReader& operator=(const TarReader&) = delete;

  // Advances to the next regular file (the previous member's unread data is
  // skipped). False at the end of the archive.
  bool next(TarMember& member);
  // The current member's data (capacity of `out` reused). Once per member.
  void read(std::string& out);
  // Skips the current member's data.
  void skip();

  // With options.hash: reads to the end of the file and returns its SHA-256.
  std::string file_sha256();
  std::uint64_t file_size() const { return file_size_; }
  const std::string& path() const { return path_; }

 private:
  void read_exact(char* dst, std::size_t n, const std::string& what);
  void skip_bytes(std::uint64_t n, const std::string& what);
  [[noreturn]] void fail(const std::string& field, const std::string& message) const;

  std::string path_;
  TarReaderOptions opt_;
  int fd_ = -1;
  std::uint64_t file_size_ = 0;
  std::uint64_t pos_ = 0;          // logical position in the archive
  std::uint64_t pending_ = 0;      // unread data bytes of the current member
  std::uint64_t pending_pad_ = 0;  // its padding
  std::uint64_t members_ = 0;
  bool at_end_ = false;
  std::string buf_;  // read buffer
  std::size_t buf_pos_ = 0;
  std::string current_;  // current member name (for messages)
  Sha256 sha_;
};

}  // namespace dmoe::shards
