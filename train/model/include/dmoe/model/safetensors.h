// The safetensors file format, torch-free: a strict reader and the reference
// writer's layout (../shared/reference/training-reference.md §1).
//
//   [0, 8)        N, u64 little-endian (at most 100,000,000)
//   [8, 8+N)      UTF-8 JSON object, starting with '{', right-padded with spaces:
//                 {"__metadata__": {str: str}, "name": {"dtype": "F32",
//                  "shape": [2, 3], "data_offsets": [BEGIN, END]}, ...}
//   [8+N, EOF)    the tensors' bytes, little-endian, row-major, packed
//
// Every refusal is Error(kDataErr) naming the file and the field
// ("<tensor>.data_offsets", "__metadata__.<key>", ...).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dmoe::model {

// The dtype names of the format, in the reference's increasing alignment order
// (the writer sorts by it, descending).
enum class Dtype : std::uint8_t {
  kBool,
  kF4,
  kF6E2M3,
  kF6E3M2,
  kU8,
  kI8,
  kF8E5M2,
  kF8E4M3,
  kF8E8M0,
  kF8E4M3Fnuz,
  kF8E5M2Fnuz,
  kI16,
  kU16,
  kF16,
  kBF16,
  kI32,
  kU32,
  kF32,
  kC64,
  kF64,
  kI64,
  kU64,
};

// "F32", "BF16", ... as in the header.
std::string_view dtype_name(Dtype dtype);
std::optional<Dtype> parse_dtype(std::string_view name);
// Bits per element (4 for F4, 6 for the F6 types).
int dtype_bits(Dtype dtype);

// Header metadata (`__metadata__`), string to string, in document order.
using Metadata = std::vector<std::pair<std::string, std::string>>;

// The largest header the reference reader accepts.
inline constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;
// The largest integer the schema allows in shape and data_offsets (2^48 - 1).
inline constexpr std::uint64_t kMaxHeaderInteger = (std::uint64_t{1} << 48) - 1;

struct TensorInfo {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0;  // data_offsets, relative to the start of the data buffer
  std::uint64_t end = 0;    // one past the last byte
  std::uint64_t bytes() const { return end - begin; }
  std::int64_t numel() const;
};

// A parsed and validated header.
struct Header {
  std::vector<TensorInfo> tensors;  // sorted by data_offsets (file order)
  Metadata metadata;
  std::uint64_t header_bytes = 0;  // N
  std::uint64_t data_start() const { return 8 + header_bytes; }
  // The tensor named `name`, or nullptr.
  const TensorInfo* find(std::string_view name) const;
};

// Parses the JSON header `json` (the N bytes after the length) of a file of
// `file_size` bytes and applies every check of the reference reader plus the
// schema's (no unknown keys, integers <= 2^48 - 1, no duplicate keys).
// `source` names the file in errors.
Header parse_header(std::string_view json, std::uint64_t file_size, const std::string& source);

// An open safetensors file: the header is read and validated at open(); the
// data is read on demand (pread), so a caller reads only the tensors it needs.
// Only regular files are accepted (a FIFO or device is refused, never waited on).
class SafetensorsFile {
 public:
  // Throws Error(kNoInput) when missing or unreadable, Error(kDataErr) when
  // not a regular file or not a valid safetensors file.
  static SafetensorsFile open(const std::filesystem::path& path);

  SafetensorsFile(SafetensorsFile&& other) noexcept;
  SafetensorsFile& operator=(SafetensorsFile&& other) noexcept;
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;
  ~SafetensorsFile();

  const std::string& path() const { return path_; }
  const Header& header() const { return header_; }
  const std::vector<TensorInfo>& tensors() const { return header_.tensors; }
  const Metadata& metadata() const { return header_.metadata; }
  const TensorInfo* find(std::string_view name) const { return header_.find(name); }

  // Copies the bytes of `info` (a tensor of this file) to `dst`, which must
  // hold info.bytes() bytes. Throws Error(kIoErr / kDataErr) on a failed or
  // short read (the file shrank after open).
  void read(const TensorInfo& info, void* dst) const;
  std::string read(const TensorInfo& info) const;

 private:
  SafetensorsFile(std::string path, int fd, Header header);
  std::string path_;
  int fd_ = -1;
  Header header_;
};

// One tensor to write: raw little-endian row-major bytes (not copied).
struct TensorBytes {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;
  std::string_view bytes;
};

// The file the reference writer would produce: tensors sorted by dtype
// alignment descending, then by name; offsets contiguous from 0;
// `__metadata__` first, {"format": "pt"} followed by `metadata` (a "format"
// entry there replaces "pt"); the header right-padded with spaces to a
// multiple of 8. Throws Error(kDataErr) naming `source` and the tensor for a
// duplicate or invalid name, or bytes that do not match dtype x shape.
std::string serialize_safetensors(const std::vector<TensorBytes>& tensors, const Metadata& metadata = {},
                                  const std::string& source = "safetensors");
// serialize_safetensors, written atomically (temp file beside `path`, fsync,
// rename: core/file_io.h write_file_atomic). The whole file is built in
// memory first.
void write_safetensors(const std::filesystem::path& path, const std::vector<TensorBytes>& tensors,
                       const Metadata& metadata = {});

// Sharded checkpoints: `model.safetensors.index.json` =
// {"metadata": {...}, "weight_map": {"tensor name": "shard file name", ...}}.
struct SafetensorsIndex {
  std::vector<std::filesystem::path> shards;                    // distinct, in first-mention order
  std::vector<std::pair<std::string, std::size_t>> weight_map;  // tensor name -> index into shards
};
// True when `path`'s file name ends with ".index.json".
bool is_safetensors_index(const std::filesystem::path& path);
// Reads an index; shard paths are resolved against the index's folder and
// must be relative names without "..". Error(kDataErr) naming the field.
SafetensorsIndex read_safetensors_index(const std::filesystem::path& path);

// Several files read as one name space: a single file, a sharded checkpoint
// (its index.json; every weight_map entry must be in its shard and every
// shard tensor in the weight_map), or a list of files. A name in two files is
// refused.
class SafetensorsCheckpoint {
 public:
  struct Entry {
    const SafetensorsFile* file = nullptr;
    const TensorInfo* info = nullptr;
  };
  // A .safetensors file or a .index.json.
  static SafetensorsCheckpoint open(const std::filesystem::path& file_or_index);
  static SafetensorsCheckpoint open(const std::vector<std::filesystem::path>& files);

  const std::vector<SafetensorsFile>& files() const { return files_; }
  // Every tensor, file by file, each file in data order.
  const std::vector<Entry>& tensors() const { return entries_; }
  // The tensor named `name`, or nullptr.
  const Entry* find(std::string_view name) const;
  // "a.safetensors" or "index.json (3 shards)", for messages.
  const std::string& description() const { return description_; }

 private:
  void add(SafetensorsFile file);
  void index_entries();
  std::vector<SafetensorsFile> files_;
  std::vector<Entry> entries_;
  std::vector<std::size_t> by_name_;  // entries_ indices sorted by name
  std::string description_;
};

}  // namespace dmoe::model
