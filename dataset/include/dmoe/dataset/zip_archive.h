// A read-only, bounded zip reader (PKWARE APPNOTE 6.3: end-of-central-directory
// record, ZIP64 locator/record, central directory, local headers, ZIP64 extra
// field 0x0001). Methods: 0 (stored) and 8 (raw deflate: zlib's streaming API
// for open(), libdeflate's whole-buffer API for read_whole()). numpy's savez/savez_compressed write with force_zip64=True,
// so local headers carry a ZIP64 extra field (bench2drive-format.md §4).
//
// Nothing read from the file is trusted: every offset and length is
// bounds-checked, sizes are limited (ZipLimits), the declared size is checked
// against what actually inflates and CRC-32 is verified at the end of each
// member. Errors: Error(kDataErr, <archive path>, <member name> or "zip", ...);
// a missing/unreadable file is Error(kNoInput).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "dmoe/core/big_buffer.h"
#include "dmoe/dataset/byte_source.h"

namespace dmoe::dataset {

struct ZipLimits {
  std::uint64_t max_member_size = std::uint64_t{4} << 30;  // uncompressed bytes per member
  std::uint64_t max_total_size = std::uint64_t{16} << 30;  // uncompressed bytes, all members
  // Largest allowed uncompressed/compressed ratio, enforced on members whose
  // uncompressed size exceeds ratio_min_size (deflate itself tops out near
  // 1032:1; real map pickles compress well under 20:1).
  double max_ratio = 250.0;
  std::uint64_t ratio_min_size = std::uint64_t{1} << 20;
  std::uint64_t max_entries = 1u << 20;
  std::uint64_t max_central_directory = std::uint64_t{256} << 20;
};

struct ZipEntry {
  std::string name;
  std::uint16_t method = 0;  // 0 stored, 8 deflate
  std::uint16_t flags = 0;
  std::uint32_t crc32 = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint64_t local_header_offset = 0;  // absolute (prefix-adjusted) offset
};

class ZipArchive;

// Streams one member's uncompressed bytes. At the end of the stream it has
// checked the size and the CRC-32; a member that inflates beyond its declared
// size fails as soon as the first extra byte appears. Holds a pointer to its
// archive, which must outlive it.
class ZipMemberReader final : public ByteSource {
 public:
  ~ZipMemberReader() override;
  ZipMemberReader(const ZipMemberReader&) = delete;
  ZipMemberReader& operator=(const ZipMemberReader&) = delete;

  std::size_t read(char* dst, std::size_t n) override;
  std::uint64_t size_hint() const override { return entry_->uncompressed_size; }
  const ZipEntry& entry() const { return *entry_; }

 private:
  friend class ZipArchive;
  ZipMemberReader(const ZipArchive& zip, const ZipEntry& entry, std::uint64_t data_offset);
  [[noreturn]] void fail(const std::string& message) const;
  void fill_input();
  void finish();

  const ZipArchive* zip_;
  const ZipEntry* entry_;
  std::uint64_t next_in_offset_;  // absolute file offset of the next compressed byte
  std::uint64_t in_left_;         // compressed bytes not yet read from the file
  std::uint64_t produced_ = 0;
  std::uint64_t consumed_ = 0;  // compressed bytes handed to the inflater
  std::uint32_t crc_ = 0;
  bool done_ = false;
  bool stream_end_ = false;
  std::vector<unsigned char> inbuf_;
  struct Inflater;
  std::unique_ptr<Inflater> z_;
};

class ZipArchive {
 public:
  // Opens `path` and parses its central directory. Throws Error(kNoInput) when
  // the file is missing, Error(kDataErr) when it is not a well-formed zip or
  // breaks a limit.
  explicit ZipArchive(const std::filesystem::path& path, const ZipLimits& limits = {});
  ~ZipArchive();
  ZipArchive(const ZipArchive&) = delete;
  ZipArchive& operator=(const ZipArchive&) = delete;

  const std::vector<ZipEntry>& entries() const { return entries_; }
  const ZipEntry* find(std::string_view name) const;  // nullptr when absent
  const std::string& path() const { return path_; }
  const ZipLimits& limits() const { return limits_; }
  std::uint64_t file_size() const { return file_size_; }

  // A streaming reader for a member (Error(kDataErr, path, name) when absent).
  std::unique_ptr<ZipMemberReader> open(std::string_view name) const;
  // The whole member in memory, size and CRC-32 verified; deflated members are
  // inflated in one call of libdeflate into a huge-page buffer (see BigBuffer).
  BigBuffer read_whole(std::string_view name) const;
  std::string read(std::string_view name) const;  // the same, copied into a string

  // Uncompressed bytes produced so far by all readers (the total limit applies to it).
  std::uint64_t inflated_total() const { return inflated_total_.load(); }

 private:
  friend class ZipMemberReader;
  void pread_exact(std::uint64_t offset, void* dst, std::size_t n, const std::string& field) const;
  [[noreturn]] void fail(const std::string& field, const std::string& message) const;
  void parse(const ZipLimits& limits);

  std::string path_;
  ZipLimits limits_;
  int fd_ = -1;
  std::uint64_t file_size_ = 0;
  std::uint64_t cd_start_ = 0;  // absolute offset of the central directory
  std::vector<ZipEntry> entries_;
  std::unordered_map<std::string, std::size_t> by_name_;
  mutable std::atomic<std::uint64_t> inflated_total_{0};
};

// Member names as they appear in messages: control and non-ASCII bytes escaped.
std::string printable_name(std::string_view name);

}  // namespace dmoe::dataset
