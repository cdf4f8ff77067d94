#include "dmoe/dataset/pickle.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "dmoe/core/error.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/core/utf8.h"

namespace dmoe::dataset {

// ---------------------------------------------------------------- object storage

struct PickleDoc::ListObj {
  std::vector<PyValue> items;        // generic mode
  std::vector<double> pts;           // point mode: 6 doubles per element
  std::vector<std::uint8_t> pflags;  // point mode: per element flags
  bool point_mode = false;  // every element is a compact point held in pts
  bool demoted = false;     // was in point mode; items now reference the frozen pts
  std::size_t size() const { return point_mode ? pflags.size() : items.size(); }
};

struct PickleDoc::DictObj {
  std::vector<std::pair<PyValue, PyValue>> items;
  // Built once a dict grows past a few entries: key hash -> item index.
  std::unique_ptr<std::unordered_multimap<std::uint64_t, std::uint32_t>> index;
};

struct PickleDoc::NdArrayObj {
  std::vector<std::int64_t> shape;
  PyValue dtype;
  bool fortran = false;
  PyValue data;
  bool built = false;
};

struct PickleDoc::DtypeObj {
  std::string code;  // e.g. "O8", "f8"
  char byteorder = '|';
  bool built = false;
};

namespace {

constexpr std::size_t kSmallDict = 8;  // linear key search up to this size

std::string escape_ascii(std::string_view s) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) {
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '\'') {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

const char* py_global_name(PyGlobal g) {
  switch (g) {
    case PyGlobal::kReconstruct: return "numpy.core.multiarray._reconstruct";
    case PyGlobal::kNdarray: return "numpy.ndarray";
    case PyGlobal::kDtype: return "numpy.dtype";
  }
  return "?";
}

const char* py_type_name(PyType t) {
  switch (t) {
    case PyType::kNone: return "NoneType";
    case PyType::kBool: return "bool";
    case PyType::kInt: return "int";
    case PyType::kFloat: return "float";
    case PyType::kStr: return "str";
    case PyType::kBytes: return "bytes";
    case PyType::kTuple: return "tuple";
    case PyType::kList: return "list";
    case PyType::kDict: return "dict";
    case PyType::kNdArray: return "numpy.ndarray";
    case PyType::kDtype: return "numpy.dtype";
    case PyType::kGlobal: return "global";
  }
  return "?";
}

PyType PyValue::type() const noexcept {
  switch (tag_) {
    case Tag::kNone: return PyType::kNone;
    case Tag::kBool: return PyType::kBool;
    case Tag::kInt: return PyType::kInt;
    case Tag::kFloat: return PyType::kFloat;
    case Tag::kStr: return PyType::kStr;
    case Tag::kBytes: return PyType::kBytes;
    case Tag::kTuple:
    case Tag::kFloatTuple:
    case Tag::kPoint: return PyType::kTuple;
    case Tag::kList: return PyType::kList;
    case Tag::kDict: return PyType::kDict;
    case Tag::kNdArray: return PyType::kNdArray;
    case Tag::kDtype: return PyType::kDtype;
    case Tag::kGlobal: return PyType::kGlobal;
  }
  return PyType::kNone;
}

// ---------------------------------------------------------------- PickleDoc accessors

PickleDoc::PickleDoc() = default;
PickleDoc::~PickleDoc() = default;
PickleDoc::PickleDoc(PickleDoc&&) noexcept = default;
PickleDoc& PickleDoc::operator=(PickleDoc&&) noexcept = default;

void PickleDoc::type_error(PyValue v, const char* expected) const {
  throw Error(ExitCode::kDataErr, source_, "pickle",
              std::string("expected ") + expected + ", got " + py_type_name(v.type()));
}

const double* PickleDoc::doubles(std::uint32_t store, std::uint64_t offset) const {
  if (store == 0) return doubles_.data() + offset;
  if (store == 1) return scratch_.data() + offset;
  return lists_[store - 2].pts.data() + offset;
}

bool PickleDoc::as_bool(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kBool) type_error(v, "bool");
  return v.u_ != 0;
}

std::int64_t PickleDoc::as_int(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kInt) type_error(v, "int");
  return static_cast<std::int64_t>(v.u_);
}

double PickleDoc::as_number(PyValue v) const {
  if (v.tag_ == PyValue::Tag::kFloat) return std::bit_cast<double>(v.u_);
  if (v.tag_ == PyValue::Tag::kInt) return static_cast<double>(static_cast<std::int64_t>(v.u_));
  type_error(v, "float or int");
}

std::string_view PickleDoc::as_str(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kStr) type_error(v, "str");
  return std::string_view(bytes_).substr(v.u_, v.n_);
}

std::string_view PickleDoc::as_bytes(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kBytes) type_error(v, "bytes");
  return std::string_view(bytes_).substr(v.u_, v.n_);
}

PyGlobal PickleDoc::as_global(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kGlobal) type_error(v, "global");
  return static_cast<PyGlobal>(v.small_);
}

std::size_t PickleDoc::size(PyValue v) const {
  using T = PyValue::Tag;
  switch (v.tag_) {
    case T::kStr:
    case T::kBytes:
    case T::kTuple: return v.n_;
    case T::kFloatTuple: return v.small_;
    case T::kPoint: return (v.flags_ & 1) ? 3 : 2;
    case T::kList: return lists_[v.u_].size();
    case T::kDict: return dicts_[v.u_].items.size();
    default: type_error(v, "a container");
  }
}

PyValue PickleDoc::at(PyValue seq, std::size_t i) const {
  using T = PyValue::Tag;
  const std::size_t n = size(seq);
  if (seq.tag_ == T::kStr || seq.tag_ == T::kBytes || seq.tag_ == T::kDict) type_error(seq, "tuple or list");
  if (i >= n)
    throw Error(ExitCode::kDataErr, source_, "pickle",
                "index " + std::to_string(i) + " out of range for a " + py_type_name(seq.type()) + " of " +
                    std::to_string(n));
  PyValue out;
  switch (seq.tag_) {
    case T::kTuple: return tuples_[seq.u_ + i];
    case T::kFloatTuple:
      out.tag_ = T::kFloat;
      out.u_ = std::bit_cast<std::uint64_t>(doubles(seq.n_, seq.u_)[i]);
      return out;
    case T::kPoint:
      if (i == 2) {
        out.tag_ = T::kBool;
        out.u_ = (seq.flags_ & 2) ? 1 : 0;
        return out;
      }
      out.tag_ = T::kFloatTuple;
      out.small_ = 3;
      out.n_ = seq.n_;
      out.u_ = seq.u_ + 3 * i;
      return out;
    case T::kList: {
      const ListObj& l = lists_[seq.u_];
      if (!l.point_mode) return l.items[i];
      out.tag_ = T::kPoint;
      out.flags_ = l.pflags[i];
      out.n_ = static_cast<std::uint32_t>(seq.u_ + 2);
      out.u_ = 6 * i;
      return out;
    }
    default: type_error(seq, "tuple or list");
  }
}

PyValue PickleDoc::key_at(PyValue dict, std::size_t i) const {
  if (dict.tag_ != PyValue::Tag::kDict) type_error(dict, "dict");
  const auto& items = dicts_[dict.u_].items;
  if (i >= items.size()) throw Error(ExitCode::kDataErr, source_, "pickle", "dict index out of range");
  return items[i].first;
}

PyValue PickleDoc::value_at(PyValue dict, std::size_t i) const {
  if (dict.tag_ != PyValue::Tag::kDict) type_error(dict, "dict");
  const auto& items = dicts_[dict.u_].items;
  if (i >= items.size()) throw Error(ExitCode::kDataErr, source_, "pickle", "dict index out of range");
  return items[i].second;
}

std::optional<PyValue> PickleDoc::find_key(PyValue dict, PyValue key) const {
  const DictObj& d = dicts_[dict.u_];
  if (d.index) {
    const auto range = d.index->equal_range(hash_key(key, 0));
    for (auto it = range.first; it != range.second; ++it)
      if (equal_rec(d.items[it->second].first, key, 0)) return d.items[it->second].second;
    return std::nullopt;
  }
  for (const auto& kv : d.items)
    if (equal_rec(kv.first, key, 0)) return kv.second;
  return std::nullopt;
}

std::optional<PyValue> PickleDoc::get(PyValue dict, std::string_view str_key) const {
  if (dict.tag_ != PyValue::Tag::kDict) type_error(dict, "dict");
  const DictObj& d = dicts_[dict.u_];
  if (!d.index) {
    for (const auto& kv : d.items)
      if (kv.first.tag_ == PyValue::Tag::kStr && as_str(kv.first) == str_key) return kv.second;
    return std::nullopt;
  }
  const auto range = d.index->equal_range(fmix64(fnv1a(str_key) ^ 0x5354));
  for (auto it = range.first; it != range.second; ++it) {
    const PyValue k = d.items[it->second].first;
    if (k.tag_ == PyValue::Tag::kStr && as_str(k) == str_key) return d.items[it->second].second;
  }
  return std::nullopt;
}

std::optional<PyValue> PickleDoc::get(PyValue dict, std::int64_t int_key) const {
  if (dict.tag_ != PyValue::Tag::kDict) type_error(dict, "dict");
  PyValue k;
  k.tag_ = PyValue::Tag::kInt;
  k.u_ = static_cast<std::uint64_t>(int_key);
  return find_key(dict, k);
}

NdArrayView PickleDoc::ndarray(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kNdArray) type_error(v, "numpy.ndarray");
  const NdArrayObj& a = arrays_[v.u_];
  NdArrayView out;
  out.shape = a.shape;
  out.dtype = a.dtype.tag_ == PyValue::Tag::kDtype ? dtype_descr(a.dtype) : std::string();
  out.fortran_order = a.fortran;
  out.data = a.data;
  return out;
}

std::string PickleDoc::dtype_descr(PyValue v) const {
  if (v.tag_ != PyValue::Tag::kDtype) type_error(v, "numpy.dtype");
  const DtypeObj& d = dtypes_[v.u_];
  return std::string(1, d.byteorder) + d.code;
}

std::optional<PyPoint6> PickleDoc::point(PyValue v, int* flag) const {
  if (v.tag_ != PyValue::Tag::kPoint) return std::nullopt;
  const double* d = doubles(v.n_, v.u_);
  if (flag) *flag = (v.flags_ & 1) ? ((v.flags_ & 2) ? 1 : 0) : -1;
  return PyPoint6{d[0], d[1], d[2], d[3], d[4], d[5]};
}

bool PickleDoc::is_point_list(PyValue list) const {
  return list.tag_ == PyValue::Tag::kList && lists_[list.u_].point_mode;
}

PointListView PickleDoc::point_list(PyValue list) const {
  if (list.tag_ != PyValue::Tag::kList) type_error(list, "list");
  const ListObj& l = lists_[list.u_];
  PointListView v;
  if (!l.point_mode) return v;
  v.data = l.pts.data();
  v.flags = l.pflags.data();
  v.size = l.pflags.size();
  return v;
}

void PickleDoc::release(PyValue list) {
  if (list.tag_ != PyValue::Tag::kList) type_error(list, "list");
  ListObj& l = lists_[list.u_];
  std::vector<PyValue>().swap(l.items);
  std::vector<double>().swap(l.pts);
  std::vector<std::uint8_t>().swap(l.pflags);
  l.point_mode = false;
  l.demoted = true;
}

std::uint64_t PickleDoc::identity(PyValue v) const {
  switch (v.tag_) {
    case PyValue::Tag::kList: return (std::uint64_t{1} << 62) | (v.u_ + 1);
    case PyValue::Tag::kDict: return (std::uint64_t{2} << 62) | (v.u_ + 1);
    case PyValue::Tag::kNdArray: return (std::uint64_t{3} << 62) | (v.u_ + 1);
    default: return 0;
  }
}

bool PickleDoc::equal(PyValue a, PyValue b) const { return equal_rec(a, b, 0); }

bool PickleDoc::equal_rec(PyValue a, PyValue b, std::size_t depth) const {
  if (depth > max_depth_) throw Error(ExitCode::kDataErr, source_, "pickle", "value nesting exceeds the depth limit");
  const PyType ta = a.type(), tb = b.type();
  auto numeric = [](PyType t) { return t == PyType::kBool || t == PyType::kInt || t == PyType::kFloat; };
  if (numeric(ta) && numeric(tb)) {
    if (ta != PyType::kFloat && tb != PyType::kFloat) return a.u_ == b.u_;  // bool/int as int64
    const double fa = ta == PyType::kFloat ? std::bit_cast<double>(a.u_) : static_cast<double>(static_cast<std::int64_t>(a.u_));
    const double fb = tb == PyType::kFloat ? std::bit_cast<double>(b.u_) : static_cast<double>(static_cast<std::int64_t>(b.u_));
    if (ta != PyType::kFloat || tb != PyType::kFloat) {
      // int vs float: equal only when the float is exactly that integer.
      const double f = ta == PyType::kFloat ? fa : fb;
      const std::int64_t i = static_cast<std::int64_t>(ta == PyType::kFloat ? b.u_ : a.u_);
      if (!(f >= -9.2233720368547758e18 && f < 9.2233720368547758e18)) return false;
      return std::trunc(f) == f && static_cast<std::int64_t>(f) == i;
    }
    return fa == fb;
  }
  if (ta != tb) return false;
  switch (ta) {
    case PyType::kNone: return true;
    case PyType::kStr:
    case PyType::kBytes:
      return a.n_ == b.n_ && std::string_view(bytes_).substr(a.u_, a.n_) == std::string_view(bytes_).substr(b.u_, b.n_);
    case PyType::kTuple:
    case PyType::kList: {
      if (ta == PyType::kList && a.u_ == b.u_) return true;
      const std::size_t n = size(a);
      if (n != size(b)) return false;
      for (std::size_t i = 0; i < n; ++i)
        if (!equal_rec(at(a, i), at(b, i), depth + 1)) return false;
      return true;
    }
    case PyType::kDict: {
      if (a.u_ == b.u_) return true;
      const DictObj& da = dicts_[a.u_];
      if (da.items.size() != dicts_[b.u_].items.size()) return false;
      for (const auto& kv : da.items) {
        const auto other = find_key(b, kv.first);
        if (!other || !equal_rec(kv.second, *other, depth + 1)) return false;
      }
      return true;
    }
    case PyType::kGlobal: return a.small_ == b.small_;
    default: return a.u_ == b.u_;  // ndarray / dtype: identity
  }
}

std::uint64_t PickleDoc::hash_key(PyValue v, std::size_t depth) const {
  if (depth > max_depth_) throw Error(ExitCode::kDataErr, source_, "pickle", "value nesting exceeds the depth limit");
  switch (v.type()) {
    case PyType::kNone: return 0x9e3779b97f4a7c15ULL;
    case PyType::kBool:
    case PyType::kInt: return fmix64(v.u_);
    case PyType::kFloat: {
      const double f = std::bit_cast<double>(v.u_);
      if (f >= -9.2233720368547758e18 && f < 9.2233720368547758e18 && std::trunc(f) == f)
        return fmix64(static_cast<std::uint64_t>(static_cast<std::int64_t>(f)));
      return fmix64(v.u_ ^ 0x466c6f6174ULL);
    }
    case PyType::kStr: return fmix64(fnv1a(std::string_view(bytes_).substr(v.u_, v.n_)) ^ 0x5354);
    case PyType::kBytes: return fmix64(fnv1a(std::string_view(bytes_).substr(v.u_, v.n_)) ^ 0x4259);
    case PyType::kTuple: {
      std::uint64_t h = 0x7475706c65ULL;
      const std::size_t n = size(v);
      for (std::size_t i = 0; i < n; ++i) h = fmix64(h * 31 + hash_key(at(v, i), depth + 1));
      return h;
    }
    case PyType::kGlobal: return fmix64(0x676c6f62ULL + v.small_);
    default:
      throw Error(ExitCode::kDataErr, source_, "pickle",
                  std::string("unhashable dict key of type '") + py_type_name(v.type()) + "'");
  }
}

std::size_t PickleDoc::memory_bytes() const {
  std::size_t n = bytes_.capacity() + tuples_.capacity() * sizeof(PyValue) +
                  (doubles_.capacity() + scratch_.capacity()) * sizeof(double) +
                  lists_.capacity() * sizeof(ListObj) + dicts_.capacity() * sizeof(DictObj) +
                  arrays_.capacity() * sizeof(NdArrayObj) + dtypes_.capacity() * sizeof(DtypeObj);
  for (const auto& l : lists_)
    n += l.items.capacity() * sizeof(PyValue) + l.pts.capacity() * sizeof(double) + l.pflags.capacity();
  for (const auto& d : dicts_) n += d.items.capacity() * sizeof(d.items[0]) + (d.index ? d.index->size() * 32 : 0);
  return n;
}

// ---------------------------------------------------------------- input

namespace detail {

class Input {
 public:
  Input(std::string_view mem, const std::string& source) : source_(source) {
    start_ = p_ = mem.data();
    e_ = mem.data() + mem.size();
  }
  Input(ByteSource& src, const std::string& source) : source_(source), src_(&src) {
    buf_.resize(std::size_t{1} << 20);
    start_ = p_ = e_ = buf_.data();
  }

  std::uint64_t offset() const { return origin_ + static_cast<std::uint64_t>(p_ - start_); }

  // n contiguous bytes (n is small: fixed-size arguments, GLOBAL lines).
  const unsigned char* need(std::size_t n) {
    if (static_cast<std::size_t>(e_ - p_) >= n) {
      const char* r = p_;
      p_ += n;
      return reinterpret_cast<const unsigned char*>(r);
    }
    return need_slow(n);
  }

  // Appends n bytes to dst, in bounded chunks (a lying length cannot make us
  // allocate more than the data that actually exists, plus one chunk).
  void read_into(std::string& dst, std::uint64_t n) {
    const std::size_t have = static_cast<std::size_t>(std::min<std::uint64_t>(n, static_cast<std::uint64_t>(e_ - p_)));
    dst.append(p_, have);
    p_ += have;
    n -= have;
    if (n == 0) return;
    if (!src_) truncated(n);
    constexpr std::size_t kChunk = std::size_t{1} << 20;
    while (n > 0) {
      const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(n, kChunk));
      const std::size_t old = dst.size();
      dst.resize(old + want);
      std::size_t got = 0;
      while (got < want) {
        const std::size_t k = src_->read(dst.data() + old + got, want - got);
        if (k == 0) {
          dst.resize(old + got);
          origin_ += got;
          truncated(n - got);
        }
        got += k;
      }
      origin_ += want;
      n -= want;
    }
  }

  void skip(std::uint64_t n) {
    const std::size_t have = static_cast<std::size_t>(std::min<std::uint64_t>(n, static_cast<std::uint64_t>(e_ - p_)));
    p_ += have;
    n -= have;
    if (n == 0) return;
    if (!src_) truncated(n);
    while (n > 0) {
      const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(n, buf_.size()));
      origin_ += static_cast<std::uint64_t>(p_ - start_);
      start_ = p_ = e_ = buf_.data();
      const std::size_t k = src_->read(buf_.data(), want);
      if (k == 0) truncated(n);
      origin_ += k;
      n -= k;
    }
  }

  [[noreturn]] void truncated(std::uint64_t missing) const {
    throw Error(ExitCode::kDataErr, source_, "pickle",
                "truncated pickle: " + std::to_string(missing) + " more byte(s) needed at byte " +
                    std::to_string(offset()));
  }

 private:
  const unsigned char* need_slow(std::size_t n) {
    if (!src_) truncated(n - static_cast<std::size_t>(e_ - p_));
    // Compact the unread tail to the front, grow if needed, refill.
    const std::size_t left = static_cast<std::size_t>(e_ - p_);
    origin_ += static_cast<std::uint64_t>(p_ - start_);
    std::memmove(buf_.data(), p_, left);
    if (buf_.size() < n) buf_.resize(n);
    start_ = p_ = buf_.data();
    e_ = p_ + left;
    while (static_cast<std::size_t>(e_ - p_) < n) {
      const std::size_t k = src_->read(buf_.data() + (e_ - start_), buf_.size() - static_cast<std::size_t>(e_ - start_));
      if (k == 0) truncated(n - static_cast<std::size_t>(e_ - p_));
      e_ += k;
    }
    const char* r = p_;
    p_ += n;
    return reinterpret_cast<const unsigned char*>(r);
  }

  const std::string& source_;
  ByteSource* src_ = nullptr;
  std::vector<char> buf_;
  const char* start_ = nullptr;  // buffer position whose stream offset is origin_
  const char* p_ = nullptr;
  const char* e_ = nullptr;
  std::uint64_t origin_ = 0;
};

// ---------------------------------------------------------------- the VM

namespace op {
// Opcode values from CPython's Lib/pickle.py (protocols 0-5).
enum : unsigned char {
  MARK = '(', STOP = '.', POP = '0', POP_MARK = '1', DUP = '2', FLOAT = 'F', INT = 'I', BININT = 'J',
  BININT1 = 'K', LONG = 'L', BININT2 = 'M', NONE = 'N', PERSID = 'P', BINPERSID = 'Q', REDUCE = 'R',
  STRING = 'S', BINSTRING = 'T', SHORT_BINSTRING = 'U', UNICODE = 'V', BINUNICODE = 'X', APPEND = 'a',
  BUILD = 'b', GLOBAL = 'c', DICT = 'd', EMPTY_DICT = '}', APPENDS = 'e', GET = 'g', BINGET = 'h', INST = 'i',
  LONG_BINGET = 'j', LIST = 'l', EMPTY_LIST = ']', OBJ = 'o', PUT = 'p', BINPUT = 'q', LONG_BINPUT = 'r',
  SETITEM = 's', TUPLE = 't', EMPTY_TUPLE = ')', SETITEMS = 'u', BINFLOAT = 'G',
  PROTO = 0x80, NEWOBJ = 0x81, EXT1 = 0x82, EXT2 = 0x83, EXT4 = 0x84, TUPLE1 = 0x85, TUPLE2 = 0x86,
  TUPLE3 = 0x87, NEWTRUE = 0x88, NEWFALSE = 0x89, LONG1 = 0x8a, LONG4 = 0x8b,
  BINBYTES = 'B', SHORT_BINBYTES = 'C',
  SHORT_BINUNICODE = 0x8c, BINUNICODE8 = 0x8d, BINBYTES8 = 0x8e, EMPTY_SET = 0x8f, ADDITEMS = 0x90,
  FROZENSET = 0x91, NEWOBJ_EX = 0x92, STACK_GLOBAL = 0x93, MEMOIZE = 0x94, FRAME = 0x95,
  BYTEARRAY8 = 0x96, NEXT_BUFFER = 0x97, READONLY_BUFFER = 0x98,
};
}  // namespace op

std::string opcode_label(unsigned char c) {
  static const char* hex = "0123456789abcdef";
  std::string s = "0x";
  s += hex[c >> 4];
  s += hex[c & 15];
  if (c >= 0x20 && c < 0x7f) {
    s += " '";
    s += static_cast<char>(c);
    s += "'";
  }
  return s;
}

class PickleVm {
  using Tag = PyValue::Tag;

 public:
  PickleVm(const std::string& source, const PickleLimits& limits, PickleDoc& doc)
      : source_(source), lim_(limits), doc_(doc) {}

  // Pass 1: walks the opcodes, recording which memo slots are ever read.
  void prescan(Input& in) {
    keep_all_memo_ = false;
    for (;;) {
      op_offset_ = in.offset();
      const unsigned char c = *in.need(1);
      switch (c) {
        case op::STOP: return;
        case op::BINGET: set_bit(memo_ref_, check_memo_index(*in.need(1), in)); break;
        case op::LONG_BINGET: set_bit(memo_ref_, check_memo_index(rd32(in.need(4)), in)); break;
        case op::BINPUT: note_put(check_memo_index(*in.need(1), in)); break;
        case op::LONG_BINPUT: note_put(check_memo_index(rd32(in.need(4)), in)); break;
        case op::MEMOIZE: note_put(check_memo_index(memo_count_, in)); break;
        case op::GLOBAL: {
          const std::string module = read_line(in), name = read_line(in);
          resolve_global(module, name);
          break;
        }
        default: skip_args(c, in); break;
      }
    }
  }

  // Pass 2: the decoding stack machine.
  PyValue run(Input& in) {
    memo_set_.clear();
    memo_count_ = 0;
    for (;;) {
      if (scratch_live_ == 0 && !doc_.scratch_.empty()) doc_.scratch_.clear();
      op_offset_ = in.offset();
      const unsigned char c = *in.need(1);
      switch (c) {
        case op::PROTO: {
          const unsigned v = *in.need(1);
          if (v > 5) fail("unsupported pickle protocol " + std::to_string(v));
          break;
        }
        case op::FRAME: in.need(8); break;  // framing is only a read-ahead hint
        case op::STOP: {
          PyValue root = persist(pop());
          finish();
          return root;
        }
        case op::MARK:
          if (marks_.size() >= lim_.max_mark_depth) fail("MARK nesting exceeds the limit of " + std::to_string(lim_.max_mark_depth));
          marks_.push_back(stack_.size());
          break;
        case op::POP:
          if (avail() > 0) {
            pop();
          } else if (!marks_.empty()) {
            pop_mark();
          } else {
            underflow();
          }
          break;
        case op::POP_MARK: truncate(pop_mark()); break;
        case op::DUP: push(top()); break;
        case op::NONE: push(PyValue()); break;
        case op::NEWTRUE: push(make_bool(true)); break;
        case op::NEWFALSE: push(make_bool(false)); break;
        case op::BININT: push(make_int(static_cast<std::int32_t>(rd32(in.need(4))))); break;
        case op::BININT1: push(make_int(*in.need(1))); break;
        case op::BININT2: {
          const unsigned char* p = in.need(2);
          push(make_int(p[0] | (p[1] << 8)));
          break;
        }
        case op::LONG1: push(make_long(in, *in.need(1))); break;
        case op::LONG4: {
          const std::int32_t n = static_cast<std::int32_t>(rd32(in.need(4)));
          if (n < 0) fail("LONG4 with a negative byte count");
          push(make_long(in, static_cast<std::uint64_t>(n)));
          break;
        }
        case op::BINFLOAT: {
          const unsigned char* p = in.need(8);
          std::uint64_t bits = 0;
          for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];  // big-endian
          PyValue v;
          v.tag_ = Tag::kFloat;
          v.u_ = bits;
          push(v);
          break;
        }
        case op::SHORT_BINUNICODE: push(make_bytes(in, *in.need(1), Tag::kStr)); break;
        case op::BINUNICODE: push(make_bytes(in, rd32(in.need(4)), Tag::kStr)); break;
        case op::BINUNICODE8: push(make_bytes(in, rd64(in.need(8)), Tag::kStr)); break;
        case op::SHORT_BINSTRING: push(make_bytes(in, *in.need(1), Tag::kStr)); break;
        case op::BINSTRING: {
          const std::int32_t n = static_cast<std::int32_t>(rd32(in.need(4)));
          if (n < 0) fail("BINSTRING with a negative length");
          push(make_bytes(in, static_cast<std::uint64_t>(n), Tag::kStr));
          break;
        }
        case op::SHORT_BINBYTES: push(make_bytes(in, *in.need(1), Tag::kBytes)); break;
        case op::BINBYTES: push(make_bytes(in, rd32(in.need(4)), Tag::kBytes)); break;
        case op::BINBYTES8:
        case op::BYTEARRAY8: push(make_bytes(in, rd64(in.need(8)), Tag::kBytes)); break;
        case op::EMPTY_TUPLE: push(make_tuple(stack_.size(), 0)); break;
        case op::TUPLE1:
        case op::TUPLE2:
        case op::TUPLE3: {
          const std::size_t n = static_cast<std::size_t>(c - op::TUPLE1 + 1);
          if (avail() < n) underflow();
          const std::size_t k = stack_.size() - n;
          const PyValue t = make_tuple(k, n);
          truncate(k);
          push(t);
          break;
        }
        case op::TUPLE: {
          const std::size_t k = pop_mark();
          const PyValue t = make_tuple(k, stack_.size() - k);
          truncate(k);
          push(t);
          break;
        }
        case op::EMPTY_LIST: push(new_list()); break;
        case op::LIST: {
          const std::size_t k = pop_mark();
          const PyValue l = new_list();
          list_extend(l, k, stack_.size() - k);
          truncate(k);
          push(l);
          break;
        }
        case op::APPEND: {
          if (avail() < 2) underflow();
          const PyValue l = stack_[stack_.size() - 2];
          if (l.tag_ != Tag::kList) fail(std::string("APPEND to a ") + py_type_name(l.type()) + " (only lists are allowed)");
          list_extend(l, stack_.size() - 1, 1);
          truncate(stack_.size() - 1);
          break;
        }
        case op::APPENDS: {
          const std::size_t k = pop_mark();
          const PyValue l = below_mark(k);
          if (l.tag_ != Tag::kList) fail(std::string("APPENDS to a ") + py_type_name(l.type()) + " (only lists are allowed)");
          list_extend(l, k, stack_.size() - k);
          truncate(k);
          break;
        }
        case op::EMPTY_DICT: push(new_dict()); break;
        case op::DICT: {
          const std::size_t k = pop_mark();
          const PyValue d = new_dict();
          dict_set_items(d, k, stack_.size() - k);
          truncate(k);
          push(d);
          break;
        }
        case op::SETITEM: {
          if (avail() < 3) underflow();
          const PyValue d = stack_[stack_.size() - 3];
          if (d.tag_ != Tag::kDict) fail(std::string("SETITEM on a ") + py_type_name(d.type()) + " (only dicts are allowed)");
          dict_set_items(d, stack_.size() - 2, 2);
          truncate(stack_.size() - 2);
          break;
        }
        case op::SETITEMS: {
          const std::size_t k = pop_mark();
          const PyValue d = below_mark(k);
          if (d.tag_ != Tag::kDict) fail(std::string("SETITEMS on a ") + py_type_name(d.type()) + " (only dicts are allowed)");
          dict_set_items(d, k, stack_.size() - k);
          truncate(k);
          break;
        }
        case op::BINPUT: memo_put(check_memo_index(*in.need(1), in)); break;
        case op::LONG_BINPUT: memo_put(check_memo_index(rd32(in.need(4)), in)); break;
        case op::MEMOIZE: memo_put(check_memo_index(memo_count_, in)); break;
        case op::BINGET: memo_get(*in.need(1)); break;
        case op::LONG_BINGET: memo_get(rd32(in.need(4))); break;
        case op::GLOBAL: {
          const std::string module = read_line(in), name = read_line(in);
          push(make_global(resolve_global(module, name)));
          break;
        }
        case op::STACK_GLOBAL: {
          const PyValue name = pop(), module = pop();
          if (name.tag_ != Tag::kStr || module.tag_ != Tag::kStr) fail("STACK_GLOBAL requires two str values");
          push(make_global(resolve_global(std::string(doc_.as_str(module)), std::string(doc_.as_str(name)))));
          break;
        }
        case op::REDUCE: {
          const PyValue args = pop();
          const PyValue fn = top();
          top() = call(fn, args, "REDUCE");
          break;
        }
        case op::NEWOBJ: {
          const PyValue args = pop();
          const PyValue cls = pop();
          push(call(cls, args, "NEWOBJ"));
          break;
        }
        case op::BUILD: {
          const PyValue state = pop();
          build(top(), state);
          break;
        }
        default: reject(c);
      }
    }
  }

  void set_keep_all_memo() { keep_all_memo_ = true; }

 private:
  // ---- helpers
  [[noreturn]] void fail(const std::string& msg) const {
    throw Error(ExitCode::kDataErr, source_, "pickle", msg + " at byte " + std::to_string(op_offset_));
  }
  [[noreturn]] void underflow() const { fail("unpickling stack underflow"); }

  static std::uint32_t rd32(const unsigned char* p) {
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  }
  static std::uint64_t rd64(const unsigned char* p) {
    return static_cast<std::uint64_t>(rd32(p)) | (static_cast<std::uint64_t>(rd32(p + 4)) << 32);
  }

  std::string read_line(Input& in) {
    std::string s;
    for (;;) {
      const char ch = static_cast<char>(*in.need(1));
      if (ch == '\n') return s;
      if (s.size() >= lim_.max_global_line) fail("GLOBAL line longer than " + std::to_string(lim_.max_global_line) + " bytes");
      s += ch;
    }
  }

  void skip_args(unsigned char c, Input& in) {
    switch (c) {
      case op::PROTO:
      case op::BININT1:
      case op::BINPUT:
      case op::BINGET:
      case op::EXT1: in.need(1); return;
      case op::BININT2:
      case op::EXT2: in.need(2); return;
      case op::BININT:
      case op::LONG_BINPUT:
      case op::LONG_BINGET:
      case op::EXT4: in.need(4); return;
      case op::BINFLOAT:
      case op::FRAME: in.need(8); return;
      case op::LONG1:
      case op::SHORT_BINUNICODE:
      case op::SHORT_BINSTRING:
      case op::SHORT_BINBYTES: in.skip(*in.need(1)); return;
      case op::LONG4:
      case op::BINSTRING: {
        const std::int32_t n = static_cast<std::int32_t>(rd32(in.need(4)));
        if (n < 0) fail("negative length");
        in.skip(static_cast<std::uint64_t>(n));
        return;
      }
      case op::BINUNICODE:
      case op::BINBYTES: in.skip(rd32(in.need(4))); return;
      case op::BINUNICODE8:
      case op::BINBYTES8:
      case op::BYTEARRAY8: in.skip(rd64(in.need(8))); return;
      case op::MARK: case op::POP: case op::POP_MARK: case op::DUP: case op::NONE: case op::NEWTRUE:
      case op::NEWFALSE: case op::EMPTY_TUPLE: case op::TUPLE: case op::TUPLE1: case op::TUPLE2:
      case op::TUPLE3: case op::EMPTY_LIST: case op::LIST: case op::APPEND: case op::APPENDS:
      case op::EMPTY_DICT: case op::DICT: case op::SETITEM: case op::SETITEMS: case op::REDUCE:
      case op::BUILD: case op::NEWOBJ: case op::NEWOBJ_EX: case op::STACK_GLOBAL: case op::EMPTY_SET:
      case op::ADDITEMS: case op::FROZENSET: case op::BINPERSID: case op::NEXT_BUFFER:
      case op::READONLY_BUFFER: return;
      default: reject(c);
    }
  }

  // Opcodes the machine refuses, with the reason (same message in both passes).
  [[noreturn]] void reject(unsigned char c) const {
    switch (c) {
      case op::NEWOBJ_EX: fail("NEWOBJ_EX is not supported (forbidden object construction)");
      case op::INST:
      case op::OBJ: fail("forbidden opcode " + opcode_label(c) + " (class instantiation)");
      case op::EXT1:
      case op::EXT2:
      case op::EXT4: fail("forbidden opcode " + opcode_label(c) + " (extension registry globals)");
      case op::PERSID:
      case op::BINPERSID: fail("forbidden opcode " + opcode_label(c) + " (persistent ids)");
      case op::NEXT_BUFFER:
      case op::READONLY_BUFFER: fail("unsupported opcode " + opcode_label(c) + " (out-of-band buffers)");
      case op::EMPTY_SET:
      case op::ADDITEMS:
      case op::FROZENSET: fail("unsupported opcode " + opcode_label(c) + " (sets)");
      case op::INT:
      case op::LONG:
      case op::FLOAT:
      case op::STRING:
      case op::UNICODE:
      case op::GET:
      case op::PUT: fail("unsupported opcode " + opcode_label(c) + " (protocol 0 text opcodes)");
      default: fail("unknown opcode " + opcode_label(c));
    }
  }

  static bool get_bit(const std::vector<std::uint64_t>& bits, std::uint64_t i) {
    return (i >> 6) < bits.size() && ((bits[i >> 6] >> (i & 63)) & 1);
  }
  static void set_bit(std::vector<std::uint64_t>& bits, std::uint64_t i) {
    if ((i >> 6) >= bits.size()) bits.resize((i >> 6) + 1 + bits.size() / 2, 0);
    bits[i >> 6] |= std::uint64_t{1} << (i & 63);
  }

  // Python's pickler numbers memo slots 0, 1, 2, ... so an index can never
  // exceed the bytes read so far; larger ones are refused (bounds the bitsets).
  std::uint64_t check_memo_index(std::uint64_t idx, const Input& in) const {
    if (idx > in.offset() + 1024) fail("memo index " + std::to_string(idx) + " out of range");
    return idx;
  }
  void note_put(std::uint64_t idx) {
    if (!get_bit(memo_set_, idx)) {
      set_bit(memo_set_, idx);
      ++memo_count_;
    }
  }

  void memo_put(std::uint64_t idx) {
    if (avail() == 0) fail("memo store from an empty stack");
    note_put(idx);
    if (keep_all_memo_ || get_bit(memo_ref_, idx)) memo_[static_cast<std::uint32_t>(idx)] = persist(stack_.back());
  }
  void memo_get(std::uint64_t idx) {
    const auto it = memo_.find(static_cast<std::uint32_t>(idx));
    if (it == memo_.end()) fail("memo miss: no value stored at index " + std::to_string(idx));
    push(it->second);
  }

  PyGlobal resolve_global(const std::string& module, const std::string& name) const {
    if ((module == "numpy.core.multiarray" || module == "numpy._core.multiarray") && name == "_reconstruct")
      return PyGlobal::kReconstruct;
    if (module == "numpy" && name == "ndarray") return PyGlobal::kNdarray;
    if (module == "numpy" && name == "dtype") return PyGlobal::kDtype;
    fail("forbidden global '" + escape_ascii(module) + "." + escape_ascii(name) +
         "' (only numpy array reconstruction is allowed; nothing was executed)");
  }

  // ---- stack
  static bool is_scratch(PyValue v) { return (v.tag_ == Tag::kFloatTuple || v.tag_ == Tag::kPoint) && v.n_ == 1; }
  std::size_t avail() const { return stack_.size() - (marks_.empty() ? 0 : marks_.back()); }
  void push(PyValue v) {
    if (stack_.size() >= lim_.max_stack) fail("stack exceeds the limit of " + std::to_string(lim_.max_stack) + " values");
    if (is_scratch(v)) ++scratch_live_;
    stack_.push_back(v);
  }
  PyValue pop() {
    if (avail() == 0) underflow();
    const PyValue v = stack_.back();
    stack_.pop_back();
    if (is_scratch(v)) --scratch_live_;
    return v;
  }
  PyValue& top() {
    if (avail() == 0) underflow();
    return stack_.back();
  }
  std::size_t pop_mark() {
    if (marks_.empty()) fail("MARK expected but not found");
    const std::size_t k = marks_.back();
    marks_.pop_back();
    return k;
  }
  PyValue below_mark(std::size_t k) const {
    const std::size_t base = marks_.empty() ? 0 : marks_.back();
    if (k == 0 || k - 1 < base) underflow();
    return stack_[k - 1];
  }
  void truncate(std::size_t k) {
    for (std::size_t i = k; i < stack_.size(); ++i)
      if (is_scratch(stack_[i])) --scratch_live_;
    stack_.resize(k);
  }

  // ---- value constructors
  static PyValue make_bool(bool b) {
    PyValue v;
    v.tag_ = Tag::kBool;
    v.u_ = b ? 1 : 0;
    return v;
  }
  static PyValue make_int(std::int64_t i) {
    PyValue v;
    v.tag_ = Tag::kInt;
    v.u_ = static_cast<std::uint64_t>(i);
    return v;
  }
  static PyValue make_global(PyGlobal g) {
    PyValue v;
    v.tag_ = Tag::kGlobal;
    v.small_ = static_cast<std::uint16_t>(g);
    return v;
  }
  PyValue make_long(Input& in, std::uint64_t n) {
    if (n > 8) fail("integer of " + std::to_string(n) + " bytes does not fit in 64 bits");
    const unsigned char* p = in.need(static_cast<std::size_t>(n));
    std::uint64_t u = 0;
    for (std::uint64_t i = 0; i < n; ++i) u |= static_cast<std::uint64_t>(p[i]) << (8 * i);
    if (n > 0 && n < 8 && (p[n - 1] & 0x80)) u |= ~std::uint64_t{0} << (8 * n);  // sign-extend
    return make_int(static_cast<std::int64_t>(u));
  }
  PyValue make_bytes(Input& in, std::uint64_t n, Tag tag) {
    if (n > 0xFFFFFFFFu) fail("string of " + std::to_string(n) + " bytes is too long");
    const std::size_t off = doc_.bytes_.size();
    in.read_into(doc_.bytes_, n);
    if (tag == Tag::kStr &&
        !utf8_valid(std::string_view(doc_.bytes_).substr(off, static_cast<std::size_t>(n))))
      fail("invalid UTF-8 in a str");
    PyValue v;
    v.tag_ = tag;
    v.n_ = static_cast<std::uint32_t>(n);
    v.u_ = off;
    return v;
  }

  // A value that is about to be stored somewhere lasting: scratch-backed
  // doubles move to the permanent double arena.
  PyValue persist(PyValue v) {
    if (!is_scratch(v)) return v;
    const std::size_t n = v.tag_ == Tag::kPoint ? 6 : v.small_;
    const std::size_t off = doc_.doubles_.size();
    doc_.doubles_.insert(doc_.doubles_.end(), doc_.scratch_.begin() + static_cast<std::ptrdiff_t>(v.u_),
                         doc_.scratch_.begin() + static_cast<std::ptrdiff_t>(v.u_ + n));
    v.n_ = 0;
    v.u_ = off;
    return v;
  }

  PyValue make_tuple(std::size_t k, std::size_t n) {
    PyValue out;
    out.tag_ = Tag::kTuple;
    if (n == 0) return out;
    const PyValue* s = stack_.data() + k;
    // All floats: packed doubles.
    if (n <= 0xFFFF) {
      bool all_float = true;
      for (std::size_t i = 0; i < n && all_float; ++i) all_float = s[i].tag_ == Tag::kFloat;
      if (all_float) {
        const std::size_t off = doc_.scratch_.size();
        for (std::size_t i = 0; i < n; ++i) doc_.scratch_.push_back(std::bit_cast<double>(s[i].u_));
        out.tag_ = Tag::kFloatTuple;
        out.small_ = static_cast<std::uint16_t>(n);
        out.n_ = 1;
        out.u_ = off;
        return out;
      }
    }
    // ((x,y,z),(roll,pitch,yaw)[,bool]): a compact point.
    if ((n == 2 || n == 3) && s[0].tag_ == Tag::kFloatTuple && s[0].small_ == 3 && s[1].tag_ == Tag::kFloatTuple &&
        s[1].small_ == 3 && (n == 2 || s[2].tag_ == Tag::kBool)) {
      out.tag_ = Tag::kPoint;
      out.flags_ = n == 3 ? static_cast<std::uint8_t>(1 | (s[2].u_ ? 2 : 0)) : 0;
      out.n_ = 1;
      if (s[0].n_ == 1 && s[1].n_ == 1 && s[1].u_ == s[0].u_ + 3) {
        out.u_ = s[0].u_;  // already adjacent in the scratch arena: no copy
      } else {
        double tmp[6];
        std::memcpy(tmp, doc_.doubles(s[0].n_, s[0].u_), 3 * sizeof(double));
        std::memcpy(tmp + 3, doc_.doubles(s[1].n_, s[1].u_), 3 * sizeof(double));
        out.u_ = doc_.scratch_.size();
        doc_.scratch_.insert(doc_.scratch_.end(), tmp, tmp + 6);
      }
      return out;
    }
    const std::size_t off = doc_.tuples_.size();
    for (std::size_t i = 0; i < n; ++i) doc_.tuples_.push_back(persist(stack_[k + i]));
    out.n_ = static_cast<std::uint32_t>(n);
    out.u_ = off;
    return out;
  }

  PyValue new_list() {
    PyValue v;
    v.tag_ = Tag::kList;
    v.u_ = doc_.lists_.size();
    if (doc_.lists_.size() >= 0xFFFFFFF0u) fail("too many lists");
    doc_.lists_.emplace_back();
    return v;
  }
  PyValue new_dict() {
    PyValue v;
    v.tag_ = Tag::kDict;
    v.u_ = doc_.dicts_.size();
    doc_.dicts_.emplace_back();
    return v;
  }

  void list_extend(PyValue lv, std::size_t k, std::size_t n) {
    const std::uint32_t id = static_cast<std::uint32_t>(lv.u_);
    for (std::size_t i = 0; i < n; ++i) {
      const PyValue v = stack_[k + i];
      PickleDoc::ListObj& l = doc_.lists_[id];
      if (l.point_mode || (l.items.empty() && !l.demoted)) {
        if (v.tag_ == Tag::kPoint) {
          double tmp[6];
          std::memcpy(tmp, doc_.doubles(v.n_, v.u_), sizeof tmp);
          l.pts.insert(l.pts.end(), tmp, tmp + 6);
          l.pflags.push_back(v.flags_);
          l.point_mode = true;
          continue;
        }
        if (l.point_mode) demote(l, id);
      }
      l.items.push_back(persist(v));
    }
  }

  // A point-mode list receives a non-point: its points become ordinary items
  // that reference the (now frozen) packed storage.
  static void demote(PickleDoc::ListObj& l, std::uint32_t id) {
    l.items.reserve(l.pflags.size() + 1);
    for (std::size_t j = 0; j < l.pflags.size(); ++j) {
      PyValue p;
      p.tag_ = Tag::kPoint;
      p.flags_ = l.pflags[j];
      p.n_ = id + 2;
      p.u_ = 6 * j;
      l.items.push_back(p);
    }
    l.point_mode = false;
    l.demoted = true;
  }

  void dict_set_items(PyValue dv, std::size_t k, std::size_t n) {
    if (n % 2) fail("odd number of items for SETITEMS/DICT");
    for (std::size_t i = 0; i < n; i += 2) {
      const PyValue key = persist(stack_[k + i]);
      const PyValue val = persist(stack_[k + i + 1]);
      const std::uint64_t h = doc_.hash_key(key, 0);  // also refuses unhashable keys
      PickleDoc::DictObj& d = doc_.dicts_[dv.u_];
      bool replaced = false;
      if (d.index) {
        const auto range = d.index->equal_range(h);
        for (auto it = range.first; it != range.second && !replaced; ++it)
          if (doc_.equal_rec(d.items[it->second].first, key, 0)) {
            d.items[it->second].second = val;
            replaced = true;
          }
      } else {
        for (auto& kv : d.items)
          if (doc_.equal_rec(kv.first, key, 0)) {
            kv.second = val;
            replaced = true;
            break;
          }
      }
      if (replaced) continue;
      if (d.items.size() >= 0xFFFFFFFFu) fail("dict too large");
      d.items.emplace_back(key, val);
      if (d.index) {
        d.index->emplace(h, static_cast<std::uint32_t>(d.items.size() - 1));
      } else if (d.items.size() > kSmallDict) {
        d.index = std::make_unique<std::unordered_multimap<std::uint64_t, std::uint32_t>>();
        for (std::size_t j = 0; j < d.items.size(); ++j)
          d.index->emplace(doc_.hash_key(d.items[j].first, 0), static_cast<std::uint32_t>(j));
      }
    }
  }

  // REDUCE / NEWOBJ on an allow-listed global.
  PyValue call(PyValue fn, PyValue args, const char* opname) {
    if (fn.tag_ != Tag::kGlobal)
      fail(std::string(opname) + " on a " + py_type_name(fn.type()) + " (only allow-listed numpy callables)");
    if (args.type() != PyType::kTuple) fail(std::string(opname) + " arguments must be a tuple");
    const std::size_t n = doc_.size(args);
    const PyGlobal g = static_cast<PyGlobal>(fn.small_);
    const bool newobj = opname[0] == 'N';
    if ((g == PyGlobal::kReconstruct && !newobj) || (g == PyGlobal::kNdarray && newobj)) {
      if (g == PyGlobal::kReconstruct &&
          (n < 1 || doc_.at(args, 0).tag_ != Tag::kGlobal || doc_.at(args, 0).small_ != static_cast<std::uint16_t>(PyGlobal::kNdarray)))
        fail("numpy _reconstruct may only rebuild numpy.ndarray");
      PyValue v;
      v.tag_ = Tag::kNdArray;
      v.u_ = doc_.arrays_.size();
      doc_.arrays_.emplace_back();
      return v;
    }
    if (g == PyGlobal::kDtype) {
      if (n < 1 || doc_.at(args, 0).tag_ != Tag::kStr) fail("numpy.dtype expects a type-code string");
      const std::string_view code = doc_.as_str(doc_.at(args, 0));
      if (code.empty() || code.size() > 32) fail("bad numpy dtype code");
      PyValue v;
      v.tag_ = Tag::kDtype;
      v.u_ = doc_.dtypes_.size();
      doc_.dtypes_.emplace_back();
      doc_.dtypes_.back().code = std::string(code);
      return v;
    }
    fail(std::string(opname) + " on '" + py_global_name(g) + "' is not allowed");
  }

  static std::size_t dtype_itemsize(std::string_view code) {
    std::size_t i = 0;
    while (i < code.size() && !(code[i] >= '0' && code[i] <= '9')) ++i;
    std::size_t sz = 0;
    std::from_chars(code.data() + i, code.data() + code.size(), sz);
    return sz;
  }

  void build(PyValue inst, PyValue state) {
    if (inst.tag_ == Tag::kDtype) {
      PickleDoc::DtypeObj& d = doc_.dtypes_[inst.u_];
      if (d.built) fail("numpy.dtype state set twice");
      if (state.type() != PyType::kTuple || doc_.size(state) < 2 || doc_.at(state, 1).tag_ != Tag::kStr ||
          doc_.as_str(doc_.at(state, 1)).size() != 1)
        fail("bad numpy.dtype state");
      d.byteorder = doc_.as_str(doc_.at(state, 1))[0];
      d.built = true;
      return;
    }
    if (inst.tag_ != Tag::kNdArray)
      fail(std::string("BUILD on a ") + py_type_name(inst.type()) + " is not allowed");
    PickleDoc::NdArrayObj& a = doc_.arrays_[inst.u_];
    if (a.built) fail("numpy.ndarray state set twice");
    if (state.type() != PyType::kTuple) fail("numpy.ndarray state must be a tuple");
    const std::size_t sn = doc_.size(state);
    if (sn != 4 && sn != 5) fail("numpy.ndarray state must have 4 or 5 items");
    const std::size_t o = sn == 5 ? 1 : 0;  // (version, shape, dtype, fortran, data)
    const PyValue shape = doc_.at(state, o), dtype = doc_.at(state, o + 1), fortran = doc_.at(state, o + 2),
                  data = doc_.at(state, o + 3);
    if (shape.type() != PyType::kTuple) fail("numpy.ndarray shape must be a tuple");
    if (dtype.tag_ != Tag::kDtype) fail("numpy.ndarray dtype must be a numpy.dtype");
    if (fortran.tag_ != Tag::kBool) fail("numpy.ndarray fortran flag must be a bool");
    std::vector<std::int64_t> dims;
    std::uint64_t count = 1;
    for (std::size_t i = 0; i < doc_.size(shape); ++i) {
      const PyValue d = doc_.at(shape, i);
      if (d.tag_ != Tag::kInt || static_cast<std::int64_t>(d.u_) < 0) fail("numpy.ndarray shape must hold non-negative ints");
      const std::uint64_t dim = d.u_;
      if (dim != 0 && count > std::numeric_limits<std::uint64_t>::max() / dim) fail("numpy.ndarray shape overflows");
      count *= dim;
      dims.push_back(static_cast<std::int64_t>(dim));
    }
    const PickleDoc::DtypeObj& dt = doc_.dtypes_[dtype.u_];
    if (!dt.code.empty() && dt.code[0] == 'O') {
      if (data.tag_ != Tag::kList) fail("object ndarray data must be a list");
      if (doc_.size(data) != count) fail("object ndarray has " + std::to_string(doc_.size(data)) +
                                         " elements, its shape says " + std::to_string(count));
    } else {
      if (data.tag_ != Tag::kBytes) fail("numeric ndarray data must be bytes");
      const std::size_t item = dtype_itemsize(dt.code);
      if (item == 0 || count > std::numeric_limits<std::uint64_t>::max() / item || data.n_ != count * item)
        fail("numeric ndarray data size does not match its shape and dtype");
    }
    a.shape = std::move(dims);
    a.dtype = dtype;
    a.fortran = fortran.u_ != 0;
    a.data = data;
    a.built = true;
  }

  void finish() {
    std::vector<double>().swap(doc_.scratch_);
    for (auto& l : doc_.lists_) {
      if (l.pts.capacity() > l.pts.size() + l.pts.size() / 4 + 64) {
        l.pts.shrink_to_fit();
        l.pflags.shrink_to_fit();
      }
      if (l.items.capacity() > l.items.size() + l.items.size() / 4 + 16) l.items.shrink_to_fit();
    }
  }

  const std::string& source_;
  const PickleLimits& lim_;
  PickleDoc& doc_;
  std::uint64_t op_offset_ = 0;
  std::vector<PyValue> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint32_t, PyValue> memo_;
  std::vector<std::uint64_t> memo_ref_;  // slots read by BINGET (pre-scan)
  std::vector<std::uint64_t> memo_set_;  // slots written (for MEMOIZE's len(memo))
  std::uint64_t memo_count_ = 0;
  bool keep_all_memo_ = true;
  std::size_t scratch_live_ = 0;  // stack values backed by the scratch arena
};

}  // namespace detail

// ---------------------------------------------------------------- decoder entry points

PickleDecoder::PickleDecoder(std::string source, PickleLimits limits)
    : source_(std::move(source)), limits_(limits) {}

PickleDoc PickleDecoder::decode(std::string_view data) const {
  PickleDoc doc;
  doc.source_ = source_;
  doc.max_depth_ = limits_.max_depth;
  detail::PickleVm vm(source_, limits_, doc);
  if (limits_.prescan_memo) {
    detail::Input pre(data, source_);
    vm.prescan(pre);
  }
  detail::Input in(data, source_);
  doc.root_ = vm.run(in);
  return doc;
}

PickleDoc PickleDecoder::decode(const std::function<std::unique_ptr<ByteSource>()>& open) const {
  PickleDoc doc;
  doc.source_ = source_;
  doc.max_depth_ = limits_.max_depth;
  detail::PickleVm vm(source_, limits_, doc);
  // Reading each pass to the end makes a zip member reader verify its size
  // and CRC-32 even when the pickle stops before the last byte.
  auto drain = [](ByteSource& src) {
    char tmp[1 << 14];
    while (src.read(tmp, sizeof tmp) != 0) {
    }
  };
  if (limits_.prescan_memo) {
    auto src = open();
    detail::Input pre(*src, source_);
    vm.prescan(pre);
    drain(*src);
  }
  auto src = open();
  detail::Input in(*src, source_);
  doc.root_ = vm.run(in);
  drain(*src);
  return doc;
}

PickleDoc PickleDecoder::decode_single_pass(ByteSource& src) const {
  PickleDoc doc;
  doc.source_ = source_;
  doc.max_depth_ = limits_.max_depth;
  detail::PickleVm vm(source_, limits_, doc);
  vm.set_keep_all_memo();
  detail::Input in(src, source_);
  doc.root_ = vm.run(in);
  return doc;
}

}  // namespace dmoe::dataset
