#include "dmoe/dataset/npy.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "dmoe/core/error.h"
#include "dmoe/core/numeric.h"
#include "dmoe/dataset/zip_archive.h"

namespace dmoe::dataset {
namespace {

// numpy format.py: magic "\x93NUMPY", major, minor, header length (u16 LE in
// 1.0, u32 LE in 2.0/3.0).
constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;
constexpr std::size_t kMaxHeader = std::size_t{1} << 20;

[[noreturn]] void bad(std::string_view source, const std::string& msg) {
  throw Error(ExitCode::kDataErr, std::string(source), "npy header", msg);
}

// A tiny parser for the header's Python literal dict.
class Literal {
 public:
  Literal(std::string_view s, std::string_view source) : s_(s), source_(source) {}

  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) bad(source_, std::string("expected '") + c + "' in the header dict");
  }
  std::string str() {
    ws();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"'))
      bad(source_, "expected a quoted string in the header");
    const char q = s_[i_++];
    std::string out;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) ++i_;
      out += s_[i_++];
    }
    if (i_ >= s_.size()) bad(source_, "unterminated string in the header");
    ++i_;
    return out;
  }
  bool boolean() {
    ws();
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    bad(source_, "expected True or False in the header");
  }
  std::vector<std::uint64_t> shape() {
    expect('(');
    std::vector<std::uint64_t> dims;
    for (;;) {
      if (eat(')')) return dims;
      ws();
      std::uint64_t v = 0;
      const auto r = std::from_chars(s_.data() + i_, s_.data() + s_.size(), v);
      if (r.ec != std::errc()) bad(source_, "bad shape entry in the header");
      i_ = static_cast<std::size_t>(r.ptr - s_.data());
      if (i_ < s_.size() && s_[i_] == 'L') ++i_;  // Python 2 long suffix
      dims.push_back(v);
      if (dims.size() > 64) bad(source_, "too many dimensions");
      if (eat(')')) return dims;
      expect(',');
    }
  }
  char peek() {
    ws();
    return i_ < s_.size() ? s_[i_] : '\0';
  }

 private:
  std::string_view s_;
  std::string_view source_;
  std::size_t i_ = 0;
};

NpyHeader parse_dict(std::string_view text, int major, int minor, std::size_t total,
                     std::string_view source) {
  NpyHeader h;
  h.major = major;
  h.minor = minor;
  h.header_bytes = total;
  Literal p(text, source);
  p.expect('{');
  bool has_descr = false, has_order = false, has_shape = false;
  for (;;) {
    if (p.eat('}')) break;
    const std::string key = p.str();
    p.expect(':');
    if (key == "descr") {
      if (p.peek() == '[') bad(source, "structured dtypes are not supported");
      h.descr = p.str();
      has_descr = true;
    } else if (key == "fortran_order") {
      h.fortran_order = p.boolean();
      has_order = true;
    } else if (key == "shape") {
      h.shape = p.shape();
      has_shape = true;
    } else {
      bad(source, "unexpected key '" + key + "' in the header");
    }
    if (p.eat('}')) break;
    p.expect(',');
  }
  if (!has_descr || !has_order || !has_shape) bad(source, "header lacks descr, fortran_order or shape");
  return h;
}

std::size_t prefix_len(int major) { return major == 1 ? kMagicLen + 2 + 2 : kMagicLen + 2 + 4; }

void check_prefix(const unsigned char* p, std::size_t n, std::string_view source, int& major, int& minor,
                  std::size_t& hlen) {
  if (n < kMagicLen + 2 || std::memcmp(p, kMagic, kMagicLen) != 0)
    bad(source, "not a .npy payload (bad magic)");
  major = p[6];
  minor = p[7];
  if (major < 1 || major > 3 || minor != 0)
    bad(source, "unsupported .npy format version " + std::to_string(major) + "." + std::to_string(minor));
  if (n < prefix_len(major)) bad(source, "truncated .npy header");
  hlen = major == 1 ? static_cast<std::size_t>(p[8] | (p[9] << 8))
                    : static_cast<std::size_t>(p[8] | (p[9] << 8) | (p[10] << 16) |
                                               (static_cast<std::uint32_t>(p[11]) << 24));
  if (hlen > kMaxHeader) bad(source, "header of " + std::to_string(hlen) + " bytes is too large");
}

void read_exact(ByteSource& in, char* dst, std::size_t n, std::string_view source, const char* what) {
  std::size_t got = 0;
  while (got < n) {
    const std::size_t k = in.read(dst + got, n - got);
    if (k == 0) throw Error(ExitCode::kDataErr, std::string(source), what, "truncated .npy data");
    got += k;
  }
}

// Decodes a numeric descr ("<f8", "|b1", "=i4", ...).
void parse_numeric_descr(const std::string& d, NpyArray& a, std::string_view source) {
  std::size_t i = 0;
  a.big_endian = false;
  if (!d.empty() && (d[0] == '<' || d[0] == '>' || d[0] == '|' || d[0] == '=')) {
    a.big_endian = d[0] == '>';
    i = 1;
  }
  if (i >= d.size()) bad(source, "empty dtype");
  a.kind = d[i++];
  std::size_t sz = 0;
  const auto r = std::from_chars(d.data() + i, d.data() + d.size(), sz);
  const bool ok_kind = (a.kind == 'f' && (sz == 2 || sz == 4 || sz == 8)) ||
                       ((a.kind == 'i' || a.kind == 'u') && (sz == 1 || sz == 2 || sz == 4 || sz == 8)) ||
                       (a.kind == 'b' && sz == 1);
  if (r.ec != std::errc() || r.ptr != d.data() + d.size() || !ok_kind)
    bad(source, "unsupported dtype '" + d + "' (numeric f2/f4/f8, i/u 1-8, b1 only)");
  a.itemsize = sz;
}

double half_to_double(std::uint16_t h) {
  const int e = (h >> 10) & 0x1F;
  const int m = h & 0x3FF;
  const double sign = (h & 0x8000) ? -1.0 : 1.0;
  if (e == 0) return sign * std::ldexp(m, -24);
  if (e == 31)
    return m ? std::numeric_limits<double>::quiet_NaN() : sign * std::numeric_limits<double>::infinity();
  return sign * std::ldexp(m + 1024, e - 25);
}

}  // namespace

std::uint64_t NpyHeader::element_count(std::string_view source) const {
  std::uint64_t n = 1;
  for (auto d : shape) {
    if (d != 0 && n > std::numeric_limits<std::uint64_t>::max() / d) bad(source, "shape overflows");
    n *= d;
  }
  return n;
}

NpyHeader parse_npy_header(std::string_view data, std::string_view source) {
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  int major = 0, minor = 0;
  std::size_t hlen = 0;
  check_prefix(p, data.size(), source, major, minor, hlen);
  const std::size_t pre = prefix_len(major);
  if (data.size() - pre < hlen) bad(source, "truncated .npy header");
  return parse_dict(data.substr(pre, hlen), major, minor, pre + hlen, source);
}

NpyHeader read_npy_header(ByteSource& in, std::string_view source) {
  std::string buf(kMagicLen + 2, '\0');
  read_exact(in, buf.data(), buf.size(), source, "npy header");
  int major = buf[6];
  const std::size_t pre = prefix_len(major >= 1 && major <= 3 ? major : 1);
  buf.resize(pre);
  read_exact(in, buf.data() + kMagicLen + 2, pre - kMagicLen - 2, source, "npy header");
  int minor = 0;
  std::size_t hlen = 0;
  check_prefix(reinterpret_cast<const unsigned char*>(buf.data()), buf.size(), source, major, minor, hlen);
  std::string text(hlen, '\0');
  read_exact(in, text.data(), hlen, source, "npy header");
  return parse_dict(text, major, minor, pre + hlen, source);
}

double NpyArray::as_double(std::size_t i) const {
  unsigned char b[8];
  std::memcpy(b, data.data() + i * itemsize, itemsize);
  if (big_endian)
    for (std::size_t k = 0; k < itemsize / 2; ++k) std::swap(b[k], b[itemsize - 1 - k]);
  switch (kind) {
    case 'f':
      if (itemsize == 2) {
        std::uint16_t h;
        std::memcpy(&h, b, 2);
        return half_to_double(h);
      }
      if (itemsize == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      }
      {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    case 'u':
    case 'b': {
      std::uint64_t u = 0;
      std::memcpy(&u, b, itemsize);
      return static_cast<double>(u);
    }
    default:
      return static_cast<double>(as_int(i));
  }
}

std::int64_t NpyArray::as_int(std::size_t i) const {
  if (kind == 'f') return truncate_to_int64(as_double(i));
  unsigned char b[8] = {0};
  std::memcpy(b, data.data() + i * itemsize, itemsize);
  if (big_endian)
    for (std::size_t k = 0; k < itemsize / 2; ++k) std::swap(b[k], b[itemsize - 1 - k]);
  std::uint64_t u = 0;
  std::memcpy(&u, b, 8);
  if (kind == 'i' && itemsize < 8 && (b[itemsize - 1] & 0x80)) u |= ~std::uint64_t{0} << (8 * itemsize);
  return static_cast<std::int64_t>(u);
}

std::vector<double> NpyArray::to_doubles() const {
  std::vector<double> out(size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = as_double(i);
  return out;
}

NpyArray read_npy(std::string_view npy_bytes, std::string_view source) {
  MemorySource src(npy_bytes);
  return read_npy(src, source);
}

NpyArray read_npy(ByteSource& in, std::string_view source) {
  NpyArray a;
  a.header = read_npy_header(in, source);
  if (a.header.is_object()) bad(source, "object arrays need the pickle path (read_npz_object_member)");
  parse_numeric_descr(a.header.descr, a, source);
  const std::uint64_t count = a.header.element_count(source);
  if (count > std::numeric_limits<std::uint64_t>::max() / a.itemsize) bad(source, "array too large");
  const std::uint64_t bytes = count * a.itemsize;
  if (in.size_hint() != UINT64_MAX && bytes > in.size_hint())
    throw Error(ExitCode::kDataErr, std::string(source), "npy data",
                "payload shorter than the shape requires");
  // Grow in chunks so a lying header cannot force a huge allocation up front.
  constexpr std::size_t kChunk = std::size_t{1} << 24;
  std::uint64_t left = bytes;
  while (left > 0) {
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(left, kChunk));
    const std::size_t old = a.data.size();
    a.data.resize(old + k);
    read_exact(in, a.data.data() + old, k, source, "npy data");
    left -= k;
  }
  char extra;
  if (in.read(&extra, 1) != 0)
    throw Error(ExitCode::kDataErr, std::string(source), "npy data", "trailing bytes after the array data");
  return a;
}

std::string npy_header(std::string_view descr, std::span<const std::size_t> shape) {
  std::string dict = "{'descr': '";
  dict += descr;
  dict += "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) dict += ", ";
    dict += std::to_string(shape[i]);
  }
  if (shape.size() == 1) dict += ",";
  dict += "), }";
  // magic(6) + version(2) + length(2) + dict + padding + '\n' = 0 (mod 64)
  const std::size_t unpadded = prefix_len(1) + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string out(kMagic, kMagicLen);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>((dict.size() >> 8) & 0xff);
  out += dict;
  return out;
}

namespace {

template <class T>
std::string encode(std::string_view descr, std::span<const T> data, std::span<const std::size_t> shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  if (data.size() != n) throw Error(ExitCode::kSoftware, "", "npy", "data size does not match the shape");
  std::string out = npy_header(descr, shape);
  const std::size_t off = out.size();
  out.resize(off + data.size() * sizeof(T));
  static_assert(std::endian::native == std::endian::little);  // as '<' requires
  if (!data.empty()) std::memcpy(out.data() + off, data.data(), data.size() * sizeof(T));
  return out;
}

}  // namespace

std::string encode_npy(std::span<const float> data, std::span<const std::size_t> shape) {
  return encode("<f4", data, shape);
}
std::string encode_npy(std::span<const std::int64_t> data, std::span<const std::size_t> shape) {
  return encode("<i8", data, shape);
}

std::size_t NpyView::count() const {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

NpyView parse_npy(std::string_view bytes, std::string_view source, std::string_view field) {
  const std::string src(source), fld(field);
  auto bad_view = [&](const std::string& msg) { throw_data_error(src, fld, msg); };
  NpyHeader h;
  std::uint64_t n = 0;
  try {  // the header's errors, under the caller's field
    h = parse_npy_header(bytes, source);
    n = h.element_count(source);
  } catch (const Error& e) {
    bad_view(e.message());
  }
  NpyView v;
  std::size_t item = 0;
  if (h.descr == "<f4") {
    v.type = NpyType::kFloat32;
    item = 4;
  } else if (h.descr == "<i8") {
    v.type = NpyType::kInt64;
    item = 8;
  } else if (h.descr == "|u1" || h.descr == "<u1") {
    v.type = NpyType::kUint8;
    item = 1;
  } else {
    bad_view("unsupported dtype '" + h.descr + "' (expected '<f4', '<i8' or '|u1')");
  }
  if (h.fortran_order) bad_view("Fortran-order arrays are not supported");
  if (n > (std::uint64_t{1} << 40)) bad_view("array too large");
  const std::size_t need = static_cast<std::size_t>(n) * item;
  const std::size_t have = bytes.size() - h.header_bytes;
  if (have != need)
    bad_view("data is " + std::to_string(have) + " bytes, shape needs " + std::to_string(need));
  v.shape.assign(h.shape.begin(), h.shape.end());
  v.data = bytes.substr(h.header_bytes);
  return v;
}

std::vector<float> npy_floats(const NpyView& v) {
  if (v.type != NpyType::kFloat32) throw Error(ExitCode::kSoftware, "", "npy", "not a float32 array");
  std::vector<float> out(v.count());
  if (!out.empty()) std::memcpy(out.data(), v.data.data(), out.size() * sizeof(float));
  return out;
}

PickleDoc read_npz_object_member(const ZipArchive& zip, std::string_view member, const PickleLimits& limits,
                                 NpyHeader* header_out, std::uint64_t in_memory_max) {
  const std::string field = printable_name(member);
  auto check_header = [&](ByteSource& src) {
    NpyHeader h;
    try {
      h = read_npy_header(src, zip.path());
    } catch (const Error& e) {
      if (e.field() == "npy header") throw Error(e.code(), zip.path(), field + ": npy header", e.message());
      throw;
    }
    if (!h.is_object())
      throw Error(ExitCode::kDataErr, zip.path(), field,
                  "expected an object array (descr '|O'), got descr '" + h.descr + "'");
    if (header_out) *header_out = h;
    return h;
  };
  PickleDecoder dec(zip.path(), limits);
  const ZipEntry* entry = zip.find(member);
  if (entry && entry->uncompressed_size <= in_memory_max) {
    const BigBuffer bytes = zip.read_whole(member);  // size and CRC-32 verified
    MemorySource src(bytes.view());
    const NpyHeader h = check_header(src);
    return dec.decode(bytes.view().substr(static_cast<std::size_t>(h.header_bytes)));
  }
  std::unique_ptr<ByteSource> first = zip.open(member);
  const NpyHeader h = check_header(*first);
  auto open = [&]() -> std::unique_ptr<ByteSource> {
    if (first) return std::move(first);  // the header is already consumed
    std::unique_ptr<ByteSource> s = zip.open(member);
    std::vector<char> skip(h.header_bytes);
    read_exact(*s, skip.data(), skip.size(), zip.path(), "npy header");
    return s;
  };
  return dec.decode(open);
}

}  // namespace dmoe::dataset
