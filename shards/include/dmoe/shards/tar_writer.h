// A streaming POSIX ustar writer with deterministic headers, the format of
// WebDataset shards (../shared/reference/ecosystem.md §1.6 items 3 and 8):
// typeflag '0' only, mode 0444, uid/gid 0, uname/gname "dmoe", mtime 0,
// every member padded to 512 bytes, two zero blocks at the end. Member names
// fit the 100-byte `name` field (no `prefix`, pax or GNU long names, which
// wids cannot read) and are checked at write time, never truncated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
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

// Writing a file is pipelined: the caller's thread encodes headers and copies
// member bytes (or reads member files straight) into 4 MiB chunks; a hasher
// thread hashes each chunk (SHA-256) and a writer thread writes them in order,
// so that hashing and the disk run beside the reading of the next members.
// Files are written with O_DIRECT where the file system allows it (no copy
// into the page cache; an fsync has only the metadata and the disk's cache
// left to flush). At most kQueuedChunks chunks wait at a time (16 MiB); chunks are
// kept for the next writer of the process. Errors of the two threads are
// rethrown by the next add/finish/wait.
class TarWriter {
 public:
  // Streams into `path` (created or truncated). Error(kCantCreate) when it
  // cannot be opened. `fsync`: finish() makes the file durable (without direct
  // I/O, write-back is started every 8 MiB on the way); false leaves that to
  // the kernel. `direct_io`: false writes through the page cache.
  explicit TarWriter(const std::filesystem::path& path, bool fsync = true, bool direct_io = true);
  // Streams into memory (for tests and small archives; no writer thread).
  explicit TarWriter(std::string* memory);
  ~TarWriter();  // stops the writer thread and closes without finishing when finish() was not called
  TarWriter(const TarWriter&) = delete;
  TarWriter& operator=(const TarWriter&) = delete;

  // Appends a regular file. Error(kSoftware, path, name, ...) for a bad name.
  void add(std::string_view name, std::string_view data);
  // Appends the contents of the regular file `file`, read straight into the
  // archive's buffers. Error(kNoInput, file) when it is missing or not a
  // regular file, Error(kDataErr, file) above max_bytes, Error(kIoErr, file)
  // when reading fails or the file shrinks while being read.
  void add_file(std::string_view name, const std::filesystem::path& file,
                std::uint64_t max_bytes = std::uint64_t{256} << 20);
  // Writes the end-of-archive marker, flushes and (for files) fsyncs and closes.
  void finish();
  // The same in two steps: finish_async() queues the end of the archive and
  // returns at once (the writer thread drains, fsyncs and closes); wait()
  // blocks until that is done and rethrows its errors. finish() = both.
  void finish_async();
  void wait();

  std::uint64_t bytes_written() const { return written_; }
  // SHA-256 of everything written; valid after finish().
  const std::string& sha256() const { return sha_hex_; }

  static constexpr std::size_t kChunkBytes = std::size_t{4} << 20;
  static constexpr std::size_t kQueuedChunks = 4;

 private:
  struct Pipeline;
  void header(std::string_view name, std::uint64_t size);
  void put(const char* data, std::size_t n);
  void pad(std::uint64_t size);
  char* room(std::size_t& n);  // writable space in the current chunk (n: at most that many bytes)
  void commit(std::size_t n);  // n bytes of room() were filled
  void check_writer() const;

  std::string path_;
  std::string* memory_ = nullptr;
  std::unique_ptr<Pipeline> pipe_;
  std::uint64_t written_ = 0;
  Sha256 sha_;  // memory mode only (the pipeline hashes in its thread)
  std::string sha_hex_;
  bool finished_ = false;
};

}  // namespace dmoe::shards
