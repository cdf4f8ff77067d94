// numpy .npy files (format versions 1.0, 2.0, 3.0; ecosystem.md §1.6 item 7):
// magic "\x93NUMPY", version, little-endian header length (2 bytes in v1, 4 in
// v2/v3), then a Python dict literal {'descr': ..., 'fortran_order': ...,
// 'shape': (...), } padded with spaces and a newline. Object arrays (descr
// "|O") carry a pickle as payload (decoded with the safe PickleDecoder, never
// executed); numeric arrays a raw buffer. The one npy module of the toolkit:
// the HD-map reader, the synthetic map writer and the shards use it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/dataset/byte_source.h"
#include "dmoe/dataset/pickle.h"

namespace dmoe::dataset {

class ZipArchive;

struct NpyHeader {
  int major = 1, minor = 0;
  std::string descr;  // e.g. "|O", "<f8", "<i4", "|b1"
  bool fortran_order = false;
  std::vector<std::uint64_t> shape;
  std::size_t header_bytes = 0;  // magic + version + length + dict text: offset of the payload

  bool is_object() const { return descr == "|O" || descr == "O" || descr == "<O" || descr == ">O"; }
  // Product of the shape (1 for a scalar); Error when it overflows.
  std::uint64_t element_count(std::string_view source) const;
};

// Parses the header at the start of `data` (the payload may follow).
NpyHeader parse_npy_header(std::string_view data, std::string_view source);
// Reads exactly the header bytes from a stream.
NpyHeader read_npy_header(ByteSource& in, std::string_view source);

// A numeric array: the raw payload plus its element type.
struct NpyArray {
  NpyHeader header;
  char kind = 'f';          // 'f' float, 'i' signed, 'u' unsigned, 'b' bool
  std::size_t itemsize = 8;  // bytes per element
  bool big_endian = false;
  std::string data;          // element_count * itemsize bytes

  std::size_t size() const { return itemsize ? data.size() / itemsize : 0; }
  double as_double(std::size_t i) const;        // any kind, converted
  std::int64_t as_int(std::size_t i) const;      // integer/bool kinds (floats truncated)
  std::vector<double> to_doubles() const;
};

// A numeric .npy (Error(kDataErr) for object/structured/string dtypes).
NpyArray read_npy(std::string_view npy_bytes, std::string_view source);
NpyArray read_npy(ByteSource& in, std::string_view source);

// ---- writing (version 1.0, C order, as numpy.lib.format writes it)

// The header (magic ... '\n') of an array of dtype `descr` ("<f4", "<i8",
// "|O", ...) and `shape`; its length is a multiple of 64 (ARRAY_ALIGN), so the
// data that follows is aligned.
std::string npy_header(std::string_view descr, std::span<const std::size_t> shape);
// A whole little-endian .npy: the header and prod(shape) elements in C order.
std::string encode_npy(std::span<const float> data, std::span<const std::size_t> shape);
std::string encode_npy(std::span<const std::int64_t> data, std::span<const std::size_t> shape);

// ---- zero-copy view of a small numeric .npy (the shards' sample members)

enum class NpyType : std::uint8_t { kFloat32, kInt64, kUint8 };  // "<f4", "<i8", "|u1"

struct NpyView {
  NpyType type = NpyType::kFloat32;
  std::vector<std::size_t> shape;
  std::string_view data;  // points into the buffer given to parse_npy
  std::size_t count() const;
};

// Parses a whole .npy buffer. Error(kDataErr, source, field, ...) for a bad
// magic or header, a dtype other than the three above (big-endian, object,
// ...), Fortran order, or a data size that does not match the shape.
NpyView parse_npy(std::string_view bytes, std::string_view source, std::string_view field);
// Copies float32 data out (the buffer may be unaligned).
std::vector<float> npy_floats(const NpyView& v);

// An object-array member of an .npz: header checked, payload decoded by the
// safe pickle decoder. A member of at most `in_memory_max` uncompressed bytes
// is inflated once into memory (libdeflate, one call) and decoded there; a
// larger one in two streaming passes (memo pre-scan, then decode), so it is
// never held in memory whole. `source` names the file in errors.
inline constexpr std::uint64_t kNpzInMemoryMax = std::uint64_t{1} << 30;
PickleDoc read_npz_object_member(const ZipArchive& zip, std::string_view member,
                                 const PickleLimits& limits, NpyHeader* header_out = nullptr,
                                 std::uint64_t in_memory_max = kNpzInMemoryMax);

}  // namespace dmoe::dataset
