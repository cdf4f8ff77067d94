// Lenient-on-NaN, strict-otherwise JSON reader (see json.h).
//
// Design for speed (Bench2Drive: ~2M frames of ~96 KB pretty-printed JSON):
//  - one iterative pass, no recursion (depth bounded by ParseOptions);
//  - nodes are built on a scratch stack; when a container closes its children
//    are copied, contiguous, into a block arena (one memcpy, no per-node heap
//    allocation); the arena and the scratch stack are reused by reparse();
//  - strings are decoded in place inside the owned text (escape sequences
//    never grow), so every string points into the text;
//  - whitespace (57% of an indent=4 anno file) is skipped 8 bytes at a time;
//  - digits are read 8 at a time (SWAR) into a 64-bit mantissa; integers are
//    exact; decimals up to 19 significant digits are converted exactly by
//    Clinger's fast path or by a 128-bit reciprocal multiply (correctly
//    rounded, checked bit for bit against std::from_chars in the tests);
//    anything else (and the rare near-halfway case) goes to std::from_chars;
//  - arrays of numbers (vectors, matrices: most of an anno file) take a
//    dedicated loop.
#include "dmoe/core/json.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/numeric.h"

namespace dmoe::json {

const char* type_name(Type t) {
  switch (t) {
    case Type::kNull: return "null";
    case Type::kBool: return "bool";
    case Type::kNumber: return "number";
    case Type::kString: return "string";
    case Type::kArray: return "array";
    case Type::kObject: return "object";
  }
  return "?";
}

std::int64_t Value::as_int64() const {
  if (n_->flags & Node::kIntegerFlag) return n_->u.i;
  return truncate_to_int64(n_->u.d);
}

Value Value::find(std::string_view key) const {
  if (!n_ || n_->type != Type::kObject) return Value();
  const Node* k = n_->u.kids;
  const std::size_t n = n_->size;
  for (std::size_t i = 0; i < n; ++i, k += 2) {
    if (k->size == key.size() && std::memcmp(k->u.s, key.data(), key.size()) == 0) return Value(k + 1);
  }
  return Value();
}

namespace {

// Block arena: container children are stored contiguously; blocks never move.
class Arena {
 public:
  Node* alloc(std::size_t n) {
    while (cur_ < blocks_.size()) {
      Block& b = blocks_[cur_];
      if (b.cap - used_ >= n) {
        Node* r = b.mem.get() + used_;
        used_ += n;
        return r;
      }
      ++cur_;
      used_ = 0;
    }
    const std::size_t cap = std::max(n, next_cap_);
    next_cap_ = std::min<std::size_t>(next_cap_ * 2, std::size_t{1} << 24);
    blocks_.push_back(Block{Mem(static_cast<Node*>(std::malloc(cap * sizeof(Node)))), cap});
    if (!blocks_.back().mem) {
      blocks_.pop_back();
      throw std::bad_alloc();
    }
    cur_ = blocks_.size() - 1;
    used_ = n;
    return blocks_.back().mem.get();
  }

  // Forgets all nodes; keeps the memory. Several blocks are merged into one
  // so that the next document of similar size needs no allocation.
  void reset(std::size_t hint_nodes) {
    std::size_t total = 0;
    for (const Block& b : blocks_) total += b.cap;
    if (blocks_.size() > 1) {
      blocks_.clear();
      next_cap_ = total;
    } else if (blocks_.empty()) {
      next_cap_ = std::max<std::size_t>(hint_nodes, 1024);
    }
    cur_ = 0;
    used_ = 0;
  }

 private:
  struct Free {
    void operator()(Node* p) const { std::free(p); }
  };
  using Mem = std::unique_ptr<Node[], Free>;
  struct Block {
    Mem mem;
    std::size_t cap = 0;
  };
  std::vector<Block> blocks_;
  std::size_t cur_ = 0, used_ = 0;
  std::size_t next_cap_ = 1024;
};

struct Frame {
  std::uint32_t begin;  // index in the scratch stack of the first child
  bool is_object;
};

constexpr std::uint64_t kOnes = 0x0101010101010101ull;
constexpr std::uint64_t kHighs = 0x8080808080808080ull;
constexpr bool kLittle = std::endian::native == std::endian::little;

inline std::uint64_t load8(const char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}
inline std::uint64_t has_zero_byte(std::uint64_t v) { return (v - kOnes) & ~v & kHighs; }

inline bool is_digit(char c) { return static_cast<unsigned char>(c - '0') < 10; }

}  // namespace

namespace detail {
struct DocState {
  std::string text;
  std::string source;
  Arena arena;
  std::vector<Node> scratch;
  std::vector<Frame> frames;
  const Node* root = nullptr;
  std::size_t nodes = 0;
};
}  // namespace detail

struct Document::Impl : detail::DocState {};

namespace {

class Parser {
 public:
  Parser(detail::DocState& d, int max_depth)
      : d_(d),
        begin_(d.text.data()),
        end_(d.text.data() + d.text.size()),
        max_depth_(max_depth < 1 ? 1 : static_cast<std::size_t>(max_depth)) {}

  void run();

 private:
  [[noreturn]] [[gnu::cold]] [[gnu::noinline]] void fail(const char* at, const std::string& what) const;
  [[noreturn]] [[gnu::cold]] [[gnu::noinline]] void fail_unexpected(const char* at, const char* expected) const;

  // The scratch stack is used through a raw top pointer: each node is written
  // in place (no 16-byte temporary to reload, which stalls store forwarding).
  Node* push() {
    if (top_ == cap_) [[unlikely]] grow();
    return base_ + top_++;
  }
  [[gnu::noinline]] void grow() {
    d_.scratch.resize(std::max<std::size_t>(1024, d_.scratch.size() * 2));
    base_ = d_.scratch.data();
    cap_ = d_.scratch.size();
  }

  // Skips JSON whitespace (space, tab, LF, CR). Relies on the NUL that
  // std::string keeps after the last character. Runs of spaces (indentation:
  // 57% of an indent=4 anno file) go 8 bytes at a time.
  char* skip_ws(char* p) const {
    for (;;) {
      const char c = *p;
      if (static_cast<unsigned char>(c) > ' ') return p;
      if (c == ' ') {
        if constexpr (kLittle) {
          while (end_ - p >= 8) {
            const std::uint64_t x = load8(p) ^ (kOnes * ' ');
            if (x != 0) {
              p += std::countr_zero(x) >> 3;
              goto next;
            }
            p += 8;
          }
        }
        while (*p == ' ') ++p;
      next:
        continue;
      }
      if (c == '\n' || c == '\r' || c == '\t') {
        ++p;
        continue;
      }
      return p;
    }
  }

  char* parse_string(char* p, Node& out);  // p: after the opening quote
  char* parse_escaped(char* start, char* p, Node& out);
  [[gnu::always_inline]] inline char* parse_number(char* p, Node& out);
  char* scan_digits(char* p, std::uint64_t& w) const;
  [[gnu::noinline]] char* parse_double_slow(char* start, char* p, char* int_begin, bool neg, Node& out);
  char* parse_literal(char* p, Node& out);
  void close_container();
  void open_container(const char* at, bool is_object);

  detail::DocState& d_;
  Node* base_ = nullptr;
  std::size_t top_ = 0, cap_ = 0;
  Frame* frames_ = nullptr;  // open containers (storage: d_.frames)
  std::size_t depth_ = 0;
  bool in_object_ = false;   // innermost open container is an object
  char* begin_;
  char* end_;
  std::size_t max_depth_;
};

void Parser::fail(const char* at, const std::string& what) const {
  std::size_t line = 1;
  const char* line_start = begin_;
  for (const char* q = begin_; q < at; ++q) {
    if (*q == '\n') {
      ++line;
      line_start = q + 1;
    }
  }
  const std::size_t col = static_cast<std::size_t>(at - line_start) + 1;
  throw Error(ExitCode::kDataErr, d_.source, "line " + std::to_string(line) + " column " + std::to_string(col),
              what);
}

void Parser::fail_unexpected(const char* at, const char* expected) const {
  if (at >= end_) fail(at, std::string("unexpected end of input, expected ") + expected);
  const unsigned char c = static_cast<unsigned char>(*at);
  if (c == '/') fail(at, "comments are not allowed");
  if (c == '\'') fail(at, "strings must use double quotes");
  char buf[64];
  if (c >= 0x20 && c < 0x7f) {
    std::snprintf(buf, sizeof buf, "unexpected character '%c', expected ", c);
  } else {
    std::snprintf(buf, sizeof buf, "unexpected byte 0x%02x, expected ", c);
  }
  fail(at, std::string(buf) + expected);
}

char* Parser::parse_string(char* p, Node& out) {
  char* const start = p;
  for (;;) {
    if constexpr (kLittle) {
      while (end_ - p >= 8) {
        const std::uint64_t w = load8(p);
        // Bytes equal to '"' or '\\', or below 0x20. The lowest flagged byte
        // is exact (false positives only above a true one).
        const std::uint64_t m = has_zero_byte(w ^ (kOnes * '"')) | has_zero_byte(w ^ (kOnes * '\\')) |
                                ((w - kOnes * 0x20) & ~w & kHighs);
        if (m != 0) {
          p += std::countr_zero(m) >> 3;
          goto found;
        }
        p += 8;
      }
    }
    while (static_cast<unsigned char>(*p) >= 0x20 && *p != '"' && *p != '\\') ++p;
  found:
    if (*p == '"') {
      out.type = Type::kString;
      out.flags = 0;
      out.size = static_cast<std::uint32_t>(p - start);
      out.u.s = start;
      return p + 1;
    }
    if (*p == '\\') return parse_escaped(start, p, out);
    if (p >= end_) fail(p, "unterminated string");
    char buf[48];
    std::snprintf(buf, sizeof buf, "control character U+%04X in string", static_cast<unsigned>(*p));
    fail(p, buf);
  }
}

namespace {
inline int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

// Decodes a string with escapes in place: the write cursor w never passes
// the read cursor p because every escape is at least as long as its UTF-8.
char* Parser::parse_escaped(char* start, char* p, Node& out) {
  char* w = p;
  for (;;) {
    const unsigned char c = static_cast<unsigned char>(*p);
    if (c == '"') {
      out.type = Type::kString;
      out.flags = 0;
      out.size = static_cast<std::uint32_t>(w - start);
      out.u.s = start;
      return p + 1;
    }
    if (c < 0x20) {
      if (p >= end_) fail(p, "unterminated string");
      char buf[48];
      std::snprintf(buf, sizeof buf, "control character U+%04X in string", static_cast<unsigned>(c));
      fail(p, buf);
    }
    if (c != '\\') {
      *w++ = static_cast<char>(c);
      ++p;
      continue;
    }
    char* const esc = p;
    const char e = p[1];
    p += 2;
    switch (e) {
      case '"': *w++ = '"'; break;
      case '\\': *w++ = '\\'; break;
      case '/': *w++ = '/'; break;
      case 'b': *w++ = '\b'; break;
      case 'f': *w++ = '\f'; break;
      case 'n': *w++ = '\n'; break;
      case 'r': *w++ = '\r'; break;
      case 't': *w++ = '\t'; break;
      case 'u': {
        auto hex4 = [&](char* q) -> long {
          if (end_ - q < 4) return -1;
          long v = 0;
          for (int i = 0; i < 4; ++i) {
            const int h = hex_value(q[i]);
            if (h < 0) return -1;
            v = v * 16 + h;
          }
          return v;
        };
        long cp = hex4(p);
        if (cp < 0) fail(esc, "invalid \\u escape (need 4 hex digits)");
        p += 4;
        if (cp >= 0xD800 && cp <= 0xDBFF) {
          if (p[0] != '\\' || p[1] != 'u') fail(esc, "unpaired high surrogate in \\u escape");
          const long lo = hex4(p + 2);
          if (lo < 0xDC00 || lo > 0xDFFF) fail(esc, "unpaired high surrogate in \\u escape");
          cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          p += 6;
        } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
          fail(esc, "unpaired low surrogate in \\u escape");
        }
        if (cp < 0x80) {
          *w++ = static_cast<char>(cp);
        } else if (cp < 0x800) {
          *w++ = static_cast<char>(0xC0 | (cp >> 6));
          *w++ = static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
          *w++ = static_cast<char>(0xE0 | (cp >> 12));
          *w++ = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          *w++ = static_cast<char>(0x80 | (cp & 0x3F));
        } else {
          *w++ = static_cast<char>(0xF0 | (cp >> 18));
          *w++ = static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
          *w++ = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          *w++ = static_cast<char>(0x80 | (cp & 0x3F));
        }
        break;
      }
      default:
        if (esc + 1 >= end_) fail(esc, "unterminated string");
        fail(esc, std::string("invalid escape '\\") +
                      (static_cast<unsigned char>(e) >= 0x20 && static_cast<unsigned char>(e) < 0x7f
                           ? std::string(1, e)
                           : std::string("?")) +
                      "'");
    }
  }
}

namespace {

// Value of eight digits held as byte values 0..9, loaded little endian (the
// first digit is the low byte): pairs, then quads, then the octet, each step
// one multiply.
inline std::uint64_t combine_eight(std::uint64_t v) {
  v = (v * 10 + (v >> 8)) & 0x00FF00FF00FF00FFull;    // 16-bit lanes: 2 digits
  v = (v * 100 + (v >> 16)) & 0x0000FFFF0000FFFFull;  // 32-bit lanes: 4 digits
  return (v * 10000 + (v >> 32)) & 0xFFFFFFFFull;       // 8 digits
}

// Exact powers of ten as doubles (10^22 is the largest exact one).
constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                               1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// Correctly rounded w / 10^k for 1 <= k <= 54 and any w < 2^64, in integer
// arithmetic: w / 10^k = (w / 5^k) * 2^-k, and 1 / 5^k is held as the
// truncated 128-bit M_k = floor(2^(127 + L_k) / 5^k), L_k = bit length of 5^k
// (so 2^127 < M_k < 2^128). The normalized product T = (w << lz) * M_k is at
// most 2^64 below the exact one; its top 64 bits give the 53-bit mantissa,
// the 11 bits below decide the rounding. Only when those bits sit within the
// error of the halfway point does the caller fall back to std::from_chars.
__extension__ typedef unsigned __int128 u128;

struct Reciprocal {
  std::uint64_t hi = 0, lo = 0;
  int bits = 0;  // L_k
};

constexpr int kMaxDivideExp = 54;  // 5^54 < 2^126 keeps the long division below in u128

constexpr std::array<Reciprocal, kMaxDivideExp + 1> make_reciprocals() {
  std::array<Reciprocal, kMaxDivideExp + 1> t{};
  u128 p5 = 1;
  for (int k = 1; k <= kMaxDivideExp; ++k) {
    p5 *= 5;
    int len = 0;
    for (u128 x = p5; x != 0; x >>= 1) ++len;
    // Long division of 2^(127 + len) (a one, then 127 + len zeros) by 5^k.
    u128 q = 0;
    u128 r = 0;
    for (int i = 0; i <= 127 + len; ++i) {
      r = r * 2 + (i == 0 ? 1 : 0);  // r < 2 * 5^k < 2^127
      q <<= 1;
      if (r >= p5) {
        r -= p5;
        q |= 1;
      }
    }
    t[static_cast<std::size_t>(k)] = Reciprocal{static_cast<std::uint64_t>(q >> 64), static_cast<std::uint64_t>(q), len};
  }
  return t;
}
constexpr std::array<Reciprocal, kMaxDivideExp + 1> kReciprocals = make_reciprocals();

inline bool divide_pow10(std::uint64_t w, long k, double& out) {
  const Reciprocal& m = kReciprocals[static_cast<std::size_t>(k)];
  const int lz = std::countl_zero(w);
  const std::uint64_t wn = w << lz;
  const u128 lo = static_cast<u128>(wn) * m.lo;
  const u128 u = static_cast<u128>(wn) * m.hi + (lo >> 64);  // floor(T / 2^64); exact value is in [u, u + 2)
  int s;
  std::uint64_t h, rest;
  if (static_cast<std::uint64_t>(u >> 127) != 0) {
    s = 0;
    h = static_cast<std::uint64_t>(u >> 64);
    rest = static_cast<std::uint64_t>(u);
  } else {
    s = 1;
    h = static_cast<std::uint64_t>(u >> 63);
    rest = static_cast<std::uint64_t>(u) << 1;
  }
  const std::uint64_t dropped = h & 0x7FF;
  // The error (< 4 units of `rest`) could straddle the midpoint 0x400:0.
  if ((dropped == 0x400 && rest < 4) || (dropped == 0x3FF && rest > ~std::uint64_t{0} - 4)) return false;
  std::uint64_t mant = (h >> 11) + (dropped >= 0x400 ? 1 : 0);
  int e = 12 - s - static_cast<int>(k) - lz - m.bits;  // value = mant * 2^e
  if ((mant >> 53) != 0) {
    mant >>= 1;
    ++e;
  }
  const std::uint64_t bits = (static_cast<std::uint64_t>(e + 52 + 1023) << 52) | (mant & ((std::uint64_t{1} << 52) - 1));
  std::memcpy(&out, &bits, 8);
  return true;
}

}  // namespace

// 10^n as integers, n = 0..8.
constexpr std::uint64_t kPow10Int[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};

// Accumulates a run of digits into w (wrapping past 19 digits: the caller
// checks the digit count before trusting w). Eight bytes at a time; the last
// partial group is parsed without a per-digit loop: its non-digit tail is
// shifted out and replaced by leading '0's, which do not change the value.
inline char* Parser::scan_digits(char* p, std::uint64_t& w) const {
  if constexpr (kLittle) {
    while (end_ - p >= 8) {
      const std::uint64_t x = load8(p);
      const std::uint64_t v = x - 0x3030303030303030ull;  // digit values where x holds digits
      // High bit set in every byte that is not '0'..'9' (below: the
      // subtraction wraps; above: adding 0x46 reaches 0x80). Borrows and
      // carries only travel to later bytes, so the lowest marked byte is exact.
      const std::uint64_t t = ((x + 0x4646464646464646ull) | v) & kHighs;
      if (t == 0) {
        w = w * 100000000ull + combine_eight(v);
        p += 8;
        continue;
      }
      const unsigned n = static_cast<unsigned>(std::countr_zero(t)) >> 3;  // leading digits, 0..7
      if (n != 0) {
        // Shift the n digits to the top; the zero bytes below are leading zeros.
        w = w * kPow10Int[n] + combine_eight(v << (64 - 8 * n));
        p += n;
      }
      return p;
    }
  }
  while (is_digit(*p)) {
    w = w * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  return p;
}

char* Parser::parse_number(char* p, Node& out) {
  char* const start = p;
  const bool neg = (*p == '-');
  if (neg) {
    ++p;
    if (*p == 'I') {
      if (end_ - p >= 8 && std::memcmp(p, "Infinity", 8) == 0) {
        out.type = Type::kNumber;
        out.flags = 0;
        out.u.d = -std::numeric_limits<double>::infinity();
        return p + 8;
      }
      fail(start, "invalid literal (expected -Infinity)");
    }
  }
  std::uint64_t w = 0;
  char* const int_begin = p;
  if (*p == '0') {
    ++p;
    if (is_digit(*p)) fail(start, "leading zeros are not allowed in numbers");
  } else if (is_digit(*p)) {
    do {  // integer parts are short (1-3 digits in anno files): a plain loop
      w = w * 10 + static_cast<unsigned>(*p - '0');
      ++p;
    } while (is_digit(*p));
  } else {
    fail(start, "invalid number: expected a digit");
  }
  const std::ptrdiff_t int_digits = p - int_begin;
  out.type = Type::kNumber;
  std::ptrdiff_t frac_digits = 0;
  long exp10 = 0;
  std::ptrdiff_t sig_digits = int_digits;  // digits that went into w (bounds its overflow)
  if (*p == '.') {
    ++p;
    char* const frac_begin = p;
    if (w == 0) {
      while (*p == '0') ++p;  // 0.000123: leading zeros carry no significance
      sig_digits = 0;
    }
    char* const sig_begin = p;
    p = scan_digits(p, w);
    frac_digits = p - frac_begin;
    sig_digits += p - sig_begin;
    if (frac_digits == 0) fail(p, "invalid number: expected a digit after '.'");
  } else if (*p != 'e' && *p != 'E') {
    // An integer.
    if (int_digits <= 18) {
      out.flags = Node::kIntegerFlag;
      out.u.i = neg ? -static_cast<std::int64_t>(w) : static_cast<std::int64_t>(w);
      return p;
    }
    std::int64_t v = 0;
    const auto r = std::from_chars(start, p, v);
    if (r.ec == std::errc() && r.ptr == p) {
      out.flags = Node::kIntegerFlag;
      out.u.i = v;
      return p;
    }
    // Beyond int64: a double, as Python's float(int) would give.
    return parse_double_slow(start, p, int_begin, neg, out);
  }
  if (*p == 'e' || *p == 'E') {
    ++p;
    bool eneg = false;
    if (*p == '+' || *p == '-') eneg = (*p++ == '-');
    if (!is_digit(*p)) fail(p, "invalid number: expected a digit in the exponent");
    do {
      if (exp10 < 100000) exp10 = exp10 * 10 + (*p - '0');
      ++p;
    } while (is_digit(*p));
    if (eneg) exp10 = -exp10;
  }
  out.flags = 0;
  // Clinger's fast path: mantissa and 10^|q| are exact doubles, so one IEEE
  // multiply or divide gives the correctly rounded result.
  if (sig_digits <= 19) {
    const long q = exp10 - static_cast<long>(frac_digits);
    if (w == 0) {
      out.u.d = neg ? -0.0 : 0.0;
      return p;
    }
    if (w <= (std::uint64_t{1} << 53) && q >= -22 && q <= 22) {
      const double m = static_cast<double>(w);
      const double d = q < 0 ? m / kPow10[-q] : m * kPow10[q];
      out.u.d = neg ? -d : d;
      return p;
    }
    // Up to 19 digits (most anno floats: 16-17 digit reprs of float32 values).
    double d;
    if (q >= -kMaxDivideExp && q <= -1 && divide_pow10(w, -q, d)) {
      out.u.d = neg ? -d : d;
      return p;
    }
  }
  return parse_double_slow(start, p, int_begin, neg, out);
}

char* Parser::parse_double_slow(char* start, char* p, char* int_begin, bool neg, Node& out) {
  out.flags = 0;
  double d = 0;
  const auto r = std::from_chars(start, p, d);
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow -> ±inf, underflow -> ±0 (what Python's float() does). The
    // magnitude is 10^(first significant digit position + exponent).
    long pos = 0;  // decimal exponent of the first significant digit
    const char* q = int_begin;
    bool seen = false;
    long int_len = 0;
    for (; q < p && is_digit(*q); ++q, ++int_len) {
      if (*q != '0' && !seen) {
        seen = true;
        pos = int_len;  // digits before it in the integer part
      }
    }
    if (seen) pos = int_len - pos;
    if (q < p && *q == '.') {
      ++q;
      long frac = 0;
      for (; q < p && is_digit(*q); ++q) {
        ++frac;
        if (!seen && *q != '0') {
          seen = true;
          pos = -frac + 1;
        }
      }
    }
    long ex = 0;
    if (q < p && (*q == 'e' || *q == 'E')) {
      ++q;
      bool eneg = false;
      if (*q == '+' || *q == '-') eneg = (*q++ == '-');
      for (; q < p && is_digit(*q); ++q) ex = std::min<long>(ex * 10 + (*q - '0'), 100000000L);
      if (eneg) ex = -ex;
    }
    const double mag = (seen && pos + ex > 0) ? std::numeric_limits<double>::infinity() : 0.0;
    d = neg ? -mag : mag;
  } else if (r.ec != std::errc() || r.ptr != p) {
    fail(start, "invalid number");
  }
  out.u.d = d;
  return p;
}

char* Parser::parse_literal(char* p, Node& out) {
  auto match = [&](const char* word, std::size_t n) {
    return static_cast<std::size_t>(end_ - p) >= n && std::memcmp(p, word, n) == 0;
  };
  out.flags = 0;
  switch (*p) {
    case 't':
      if (match("true", 4)) {
        out.type = Type::kBool;
        out.u.b = true;
        return p + 4;
      }
      break;
    case 'f':
      if (match("false", 5)) {
        out.type = Type::kBool;
        out.u.b = false;
        return p + 5;
      }
      break;
    case 'n':
      if (match("null", 4)) {
        out.type = Type::kNull;
        out.u.i = 0;
        return p + 4;
      }
      break;
    case 'N':
      if (match("NaN", 3)) {
        out.type = Type::kNumber;
        out.u.d = std::numeric_limits<double>::quiet_NaN();
        return p + 3;
      }
      break;
    case 'I':
      if (match("Infinity", 8)) {
        out.type = Type::kNumber;
        out.u.d = std::numeric_limits<double>::infinity();
        return p + 8;
      }
      break;
    default:
      break;
  }
  fail_unexpected(p, "a value");
}

inline void Parser::close_container() {
  const Frame f = frames_[--depth_];
  in_object_ = depth_ != 0 && frames_[depth_ - 1].is_object;
  const std::size_t n = top_ - f.begin;
  Node node;
  node.type = f.is_object ? Type::kObject : Type::kArray;
  node.size = static_cast<std::uint32_t>(f.is_object ? n / 2 : n);
  if (n != 0) {
    Node* dst = d_.arena.alloc(n);
    const Node* src = base_ + f.begin;
    if (n <= 8) {
      for (std::size_t i = 0; i < n; ++i) dst[i] = src[i];  // vectors, matrix rows: no libc call
    } else {
      std::memcpy(static_cast<void*>(dst), src, n * sizeof(Node));
    }
    node.u.kids = dst;
    d_.nodes += n;
  } else {
    node.u.kids = nullptr;
  }
  top_ = f.begin;
  *push() = node;  // (an empty container may sit at the top of a full stack)
}

inline void Parser::open_container(const char* at, bool is_object) {
  if (depth_ >= max_depth_) fail(at, "nesting deeper than " + std::to_string(max_depth_) + " levels");
  if (depth_ == d_.frames.size()) {
    d_.frames.resize(std::max<std::size_t>(64, d_.frames.size() * 2));
    frames_ = d_.frames.data();
  }
  frames_[depth_++] = Frame{static_cast<std::uint32_t>(top_), is_object};
  in_object_ = is_object;
}

void Parser::run() {
  frames_ = d_.frames.data();
  depth_ = 0;
  in_object_ = false;
  base_ = d_.scratch.data();
  cap_ = d_.scratch.size();
  top_ = 0;
  d_.nodes = 0;
  char* p = skip_ws(begin_);
  if (p >= end_) fail(p, "empty document, expected a value");

value:
  switch (*p) {
    case '{':
      open_container(p, true);
      p = skip_ws(p + 1);
      if (*p == '}') {
        ++p;
        close_container();
        goto after_value;
      }
      goto key;
    case '[':
      open_container(p, false);
      p = skip_ws(p + 1);
      if (*p == ']') {
        ++p;
        close_container();
        goto after_value;
      }
      // Arrays of numbers (vectors, matrix rows, corners: most of an anno
      // file) take a tight loop; anything else continues generically.
      while (is_digit(*p) || *p == '-') {
        p = skip_ws(parse_number(p, *push()));
        if (*p == ',') {
          p = skip_ws(p + 1);
          if (*p == ']') fail(p, "trailing comma before ']'");
          continue;
        }
        if (*p == ']') {
          ++p;
          close_container();
          goto after_value;
        }
        fail_unexpected(p, "',' or ']' after an array element");
      }
      goto value;
    case '"':
      p = parse_string(p + 1, *push());
      break;
    case '-':
    case '0':
    case '1':
    case '2':
    case '3':
    case '4':
    case '5':
    case '6':
    case '7':
    case '8':
    case '9':
      p = parse_number(p, *push());
      break;
    default:
      p = parse_literal(p, *push());
      break;
  }

after_value:
  if (depth_ == 0) goto done;
  p = skip_ws(p);
  if (*p == ',') {
    p = skip_ws(p + 1);
    if (in_object_) {
      if (*p == '}') fail(p, "trailing comma before '}'");
      goto key;
    }
    if (*p == ']') fail(p, "trailing comma before ']'");
    goto value;
  }
  if (*p == (in_object_ ? '}' : ']')) {
    ++p;
    close_container();
    goto after_value;
  }
  fail_unexpected(p, in_object_ ? "',' or '}' after an object member" : "',' or ']' after an array element");

key:
  if (*p != '"') fail_unexpected(p, "a string key");
  p = parse_string(p + 1, *push());
  p = skip_ws(p);
  if (*p != ':') fail_unexpected(p, "':' after an object key");
  p = skip_ws(p + 1);
  goto value;

done:
  p = skip_ws(p);
  if (p < end_) fail_unexpected(p, "the end of input after the JSON value");
  Node* r = d_.arena.alloc(1);
  *r = base_[top_ - 1];
  d_.root = r;
  d_.nodes += 1;
  top_ = 0;
}

}  // namespace

Document::Document() : impl_(std::make_unique<Impl>()) {}
Document::Document(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Document::Document(Document&&) noexcept = default;
Document& Document::operator=(Document&&) noexcept = default;
Document::~Document() = default;

Document Document::parse(std::string text, std::string_view source, const ParseOptions& opt) {
  Document doc;
  doc.reparse(std::move(text), source, opt);
  return doc;
}

void Document::reparse(std::string text, std::string_view source, const ParseOptions& opt) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& d = *impl_;
  d.root = nullptr;
  d.nodes = 0;
  d.text = std::move(text);
  d.source.assign(source.data(), source.size());
  if (d.text.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ExitCode::kDataErr, d.source, "", "JSON document larger than 4 GiB");
  }
  // About one node per 28 bytes of indent=4 anno JSON; over-estimate a bit.
  d.arena.reset(d.text.size() / 16);
  Parser parser(d, opt.max_depth);
  parser.run();
}

std::string Document::release_text() {
  if (!impl_) return {};
  impl_->root = nullptr;
  impl_->nodes = 0;
  return std::move(impl_->text);
}

Value Document::root() const { return Value(impl_ ? impl_->root : nullptr); }

const std::string& Document::source() const {
  static const std::string kEmpty;
  return impl_ ? impl_->source : kEmpty;
}

std::size_t Document::node_count() const { return impl_ ? impl_->nodes : 0; }

}  // namespace dmoe::json
