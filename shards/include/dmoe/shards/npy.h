// NumPy .npy v1.0 arrays (../shared/reference/ecosystem.md §1.6 item 7):
// magic "\x93NUMPY", version 1.0, a little-endian uint16 header length, a
// Python-literal dict {'descr': ..., 'fortran_order': False, 'shape': (...), }
// space-padded and ended by '\n' so that the data starts on a 64-byte
// boundary; C order. Only plain little-endian numeric dtypes (never object
// dtypes: readers pass allow_pickle=False).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::shards {

// The dtypes the shards use.
enum class NpyType : std::uint8_t { kFloat32, kInt64, kUint8 };
const char* npy_descr(NpyType t);  // "<f4", "<i8", "|u1"
std::size_t npy_item_size(NpyType t);

// The header (magic … '\n') for an array; its length is a multiple of 64.
std::string npy_header(NpyType type, std::span<const std::size_t> shape);

// A whole .npy file. `data` holds prod(shape) elements in C order.
std::string encode_npy(std::span<const float> data, std::span<const std::size_t> shape);
std::string encode_npy(std::span<const std::int64_t> data, std::span<const std::size_t> shape);

// A parsed .npy: the dtype, shape and a view of the raw little-endian data.
struct NpyView {
  NpyType type = NpyType::kFloat32;
  std::vector<std::size_t> shape;
  std::string_view data;  // points into the buffer given to parse_npy
  std::size_t count() const;
};

// Parses a v1.0/v2.0 .npy buffer. Error(kDataErr, source, field, ...) for a
// bad magic, header, unsupported dtype (big-endian, object, ...), Fortran
// order, or a data size that does not match the shape.
NpyView parse_npy(std::string_view bytes, std::string_view source, std::string_view field);

// Copies float32 data out (the buffer may be unaligned).
std::vector<float> npy_floats(const NpyView& v);

}  // namespace dmoe::shards
