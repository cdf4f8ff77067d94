#include "dmoe/shards/npy.h"

#include <bit>
#include <cstring>

#include "dmoe/core/error.h"

namespace dmoe::shards {

const char* npy_descr(NpyType t) {
  switch (t) {
    case NpyType::kFloat32:
      return "<f4";
    case NpyType::kInt64:
      return "<i8";
    case NpyType::kUint8:
      return "|u1";
  }
  return "?";
}

std::size_t npy_item_size(NpyType t) {
  switch (t) {
    case NpyType::kFloat32:
      return 4;
    case NpyType::kInt64:
      return 8;
    case NpyType::kUint8:
      return 1;
  }
  return 0;
}

std::string npy_header(NpyType type, std::span<const std::size_t> shape) {
  // The dict exactly as numpy.lib.format writes it.
  std::string dict = "{'descr': '";
  dict += npy_descr(type);
  dict += "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) dict += ", ";
    dict += std::to_string(shape[i]);
  }
  if (shape.size() == 1) dict += ",";
  dict += "), }";
  // magic(6) + version(2) + len(2) + dict + padding + '\n' ≡ 0 (mod 64)
  const std::size_t unpadded = 10 + dict.size() + 1;
  const std::size_t total = (unpadded + 63) / 64 * 64;
  dict.append(total - unpadded, ' ');
  dict += '\n';
  const std::size_t hlen = dict.size();
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(hlen & 0xff);
  out += static_cast<char>((hlen >> 8) & 0xff);
  out += dict;
  return out;
}

namespace {
std::size_t product(std::span<const std::size_t> shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

template <class T>
std::string encode(NpyType type, std::span<const T> data, std::span<const std::size_t> shape) {
  if (data.size() != product(shape))
    throw Error(ExitCode::kSoftware, "", "npy", "data size does not match the shape");
  std::string out = npy_header(type, shape);
  const std::size_t off = out.size();
  out.resize(off + data.size() * sizeof(T));
  // x86-64 and aarch64 are little-endian, as '<' requires.
  static_assert(std::endian::native == std::endian::little);
  if (!data.empty()) std::memcpy(out.data() + off, data.data(), data.size() * sizeof(T));
  return out;
}
}  // namespace

std::string encode_npy(std::span<const float> data, std::span<const std::size_t> shape) {
  return encode(NpyType::kFloat32, data, shape);
}
std::string encode_npy(std::span<const std::int64_t> data, std::span<const std::size_t> shape) {
  return encode(NpyType::kInt64, data, shape);
}

std::size_t NpyView::count() const { return product(shape); }

namespace {
// Value of key `key` in the header dict: the text after "'key':" up to the
// next top-level ',' or '}' (tuples kept whole).
bool dict_value(std::string_view dict, std::string_view key, std::string_view& out) {
  const std::string pat = "'" + std::string(key) + "'";
  std::size_t k = dict.find(pat);
  if (k == std::string_view::npos) {
    const std::string pat2 = "\"" + std::string(key) + "\"";
    k = dict.find(pat2);
    if (k == std::string_view::npos) return false;
  }
  std::size_t p = dict.find(':', k + pat.size());
  if (p == std::string_view::npos) return false;
  ++p;
  while (p < dict.size() && dict[p] == ' ') ++p;
  std::size_t e = p;
  int depth = 0;
  while (e < dict.size()) {
    const char c = dict[e];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (depth == 0 && (c == ',' || c == '}')) break;
    ++e;
  }
  out = dict.substr(p, e - p);
  while (!out.empty() && out.back() == ' ') out.remove_suffix(1);
  return true;
}
}  // namespace

NpyView parse_npy(std::string_view bytes, std::string_view source, std::string_view field) {
  const std::string src(source), fld(field);
  auto bad = [&](const std::string& msg) { throw_data_error(src, fld, msg); };
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6))
    bad("not a .npy file (bad magic)");
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t hlen = 0, hstart = 0;
  if (major == 1) {
    hlen = static_cast<unsigned char>(bytes[8]) | (std::size_t{static_cast<unsigned char>(bytes[9])} << 8);
    hstart = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) bad("truncated .npy header");
    hlen = 0;
    for (int i = 0; i < 4; ++i) hlen |= std::size_t{static_cast<unsigned char>(bytes[8 + i])} << (8 * i);
    hstart = 12;
  } else {
    bad("unsupported .npy version " + std::to_string(major));
  }
  if (hstart + hlen > bytes.size()) bad("truncated .npy header");
  const std::string_view dict = bytes.substr(hstart, hlen);
  std::string_view descr, fortran, shape;
  if (!dict_value(dict, "descr", descr) || !dict_value(dict, "fortran_order", fortran) ||
      !dict_value(dict, "shape", shape))
    bad(".npy header lacks descr, fortran_order or shape");
  NpyView v;
  if (descr == "'<f4'")
    v.type = NpyType::kFloat32;
  else if (descr == "'<i8'")
    v.type = NpyType::kInt64;
  else if (descr == "'|u1'" || descr == "'<u1'")
    v.type = NpyType::kUint8;
  else
    bad("unsupported dtype " + std::string(descr) + " (expected '<f4', '<i8' or '|u1')");
  if (fortran != "False") bad("Fortran-order arrays are not supported");
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')') bad("bad shape " + std::string(shape));
  std::string_view s = shape.substr(1, shape.size() - 2);
  while (!s.empty()) {
    while (!s.empty() && (s.front() == ' ' || s.front() == ',')) s.remove_prefix(1);
    if (s.empty()) break;
    std::size_t d = 0, i = 0;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
      if (d > (std::size_t{1} << 40)) bad("shape dimension too large");
      d = d * 10 + static_cast<std::size_t>(s[i] - '0');
    }
    if (i == 0) bad("bad shape " + std::string(shape));
    v.shape.push_back(d);
    s.remove_prefix(i);
  }
  std::size_t n = 1;
  for (std::size_t d : v.shape) {
    if (d != 0 && n > (std::size_t{1} << 40) / d) bad("array too large");
    n *= d;
  }
  const std::size_t need = n * npy_item_size(v.type);
  const std::size_t data_start = hstart + hlen;
  if (bytes.size() - data_start != need)
    bad("data is " + std::to_string(bytes.size() - data_start) + " bytes, shape needs " +
        std::to_string(need));
  v.data = bytes.substr(data_start);
  return v;
}

std::vector<float> npy_floats(const NpyView& v) {
  std::vector<float> out(v.count());
  if (v.type != NpyType::kFloat32) throw Error(ExitCode::kSoftware, "", "npy", "not a float32 array");
  if (!out.empty()) std::memcpy(out.data(), v.data.data(), out.size() * sizeof(float));
  return out;
}

}  // namespace dmoe::shards
