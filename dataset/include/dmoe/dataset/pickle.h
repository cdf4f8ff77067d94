// A SAFE decoder for Python pickles (protocols 2-5) — enough for numpy object
// arrays such as the Bench2Drive HD map (bench2drive-format.md §4: numpy writes
// protocol 3). It is a small stack machine over the data opcodes (tuples,
// lists, dicts, ints incl. LONG1/LONG4 up to 64 bits, BINFLOAT, str, bytes,
// bools, None, MARK/APPEND(S)/SETITEM(S)/memo/FRAME/PROTO/STOP) and it
// EXECUTES NOTHING: GLOBAL/STACK_GLOBAL resolve only an allow-list
//   numpy.core.multiarray._reconstruct, numpy._core.multiarray._reconstruct,
//   numpy.ndarray, numpy.dtype
// and REDUCE/NEWOBJ/BUILD are interpreted only for those (they rebuild an
// ndarray value: shape, dtype, element list or raw bytes). Every other global
// (os.system, builtins.eval, copyreg._reconstructor, ...) is refused with
//   Error(kDataErr, <file>, "pickle", "forbidden global 'posix.system' ...").
// Unknown opcodes, stack underflow, memo misses, truncated data and the limits
// below are errors; malformed input never crashes.
//
// Memory layout (the design choice, for tens of millions of map points):
//  * PyValue is a 16-byte tagged handle (tag, flags, two small ints, one 64-bit
//    payload). Scalars live inline; everything else lives in arenas of the
//    PickleDoc: a byte arena for str/bytes, a value arena for generic tuples, a
//    double arena for all-float tuples, one vector per list/dict.
//  * Specialised path: an all-float tuple is stored as raw doubles (8 bytes per
//    element instead of a 16-byte value); a tuple ((x,y,z),(roll,pitch,yaw)) or
//    ((x,y,z),(roll,pitch,yaw),bool) of floats is a "compact point" (6 doubles
//    + 2 flag bits), and a list of compact points keeps them as packed doubles:
//    49 bytes per map point, with no per-point value, memo or heap entry.
//    Points are built in a scratch arena that is recycled once nothing on the
//    stack refers to it.
//  * Memo pre-scan: a first pass over the opcodes records which memo slots are
//    ever read (BINGET); the decoding pass stores only those. Python memoizes
//    every tuple, so without this the memo alone would cost 48 bytes per point.
//    Pickles from a one-shot stream can be decoded without the pre-scan
//    (everything memoized is kept).
// Accessors present the compact forms as ordinary tuples/lists.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/dataset/byte_source.h"

namespace dmoe::dataset {

namespace detail {
class PickleVm;
}

enum class PyType : std::uint8_t { kNone, kBool, kInt, kFloat, kStr, kBytes, kTuple, kList, kDict, kNdArray, kDtype, kGlobal };
// Python's names: "NoneType", "bool", "int", "float", "str", "bytes", "tuple",
// "list", "dict", "numpy.ndarray", "numpy.dtype", "global".
const char* py_type_name(PyType t);

// The allow-listed globals.
enum class PyGlobal : std::uint8_t { kReconstruct, kNdarray, kDtype };
// "numpy.core.multiarray._reconstruct", "numpy.ndarray", "numpy.dtype".
const char* py_global_name(PyGlobal g);

class PyValue {
 public:
  PyValue() = default;  // None
  PyType type() const noexcept;
  bool is(PyType t) const noexcept { return type() == t; }
  bool is_none() const noexcept { return tag_ == Tag::kNone; }

 private:
  friend class PickleDoc;
  friend class detail::PickleVm;
  enum class Tag : std::uint8_t {
    kNone, kBool, kInt, kFloat, kStr, kBytes,
    kTuple,       // n_ elements at value arena offset u_
    kFloatTuple,  // small_ doubles in store n_ at offset u_
    kPoint,       // 6 doubles in store n_ at offset u_; flags_ bit0 has_flag, bit1 flag
    kList, kDict, kNdArray, kDtype,  // u_ = object id
    kGlobal,      // small_ = PyGlobal
  };
  Tag tag_ = Tag::kNone;
  std::uint8_t flags_ = 0;
  std::uint16_t small_ = 0;
  std::uint32_t n_ = 0;
  std::uint64_t u_ = 0;
};
static_assert(sizeof(PyValue) == 16, "PyValue must stay 16 bytes");

// One compact point ((x, y, z), (roll, pitch, yaw)[, flag]).
struct PyPoint6 {
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
};

// A list whose elements are all compact points, as packed storage.
struct PointListView {
  const double* data = nullptr;   // 6 doubles per point: x y z roll pitch yaw
  const std::uint8_t* flags = nullptr;  // per point: bit0 has a third (bool) element, bit1 its value
  std::size_t size = 0;
  PyPoint6 point(std::size_t i) const {
    const double* d = data + 6 * i;
    return {d[0], d[1], d[2], d[3], d[4], d[5]};
  }
  bool has_flag(std::size_t i) const { return flags[i] & 1; }
  bool flag(std::size_t i) const { return flags[i] & 2; }
};

struct NdArrayView {
  std::vector<std::int64_t> shape;
  std::string dtype;        // byte order + type code, e.g. "|O8", "<f8"
  bool fortran_order = false;
  // Object dtype: a list of the elements in C (row-major) order — numpy
  // pickles the logical order even for Fortran arrays. Numeric: raw bytes in
  // memory order (Fortran when fortran_order).
  PyValue data;
  bool is_object() const { return dtype.size() >= 2 && dtype[1] == 'O'; }
};

struct PickleLimits {
  std::size_t max_stack = std::size_t{1} << 24;  // values on the stack at once
  std::size_t max_mark_depth = 4096;            // nested MARKs
  std::size_t max_depth = 512;                  // recursion of equality/hash
  std::size_t max_global_line = 512;            // GLOBAL module/name line length
  bool prescan_memo = true;                     // see the header comment
};

// The decoded object graph (owns every arena).
class PickleDoc {
 public:
  PickleDoc();
  ~PickleDoc();
  PickleDoc(PickleDoc&&) noexcept;
  PickleDoc& operator=(PickleDoc&&) noexcept;

  PyValue root() const { return root_; }
  const std::string& source() const { return source_; }

  // Scalars. Wrong types throw Error(kDataErr, source, "pickle", ...); callers
  // that want field-specific messages check type() first.
  bool as_bool(PyValue v) const;
  std::int64_t as_int(PyValue v) const;     // int (bool is refused)
  double as_number(PyValue v) const;        // float or int
  std::string_view as_str(PyValue v) const;   // str
  std::string_view as_bytes(PyValue v) const;  // bytes
  PyGlobal as_global(PyValue v) const;

  // Containers: tuple/list/dict/str/bytes length; tuple or list element;
  // dict entries in insertion order; dict lookup.
  std::size_t size(PyValue v) const;
  PyValue at(PyValue seq, std::size_t i) const;
  PyValue key_at(PyValue dict, std::size_t i) const;
  PyValue value_at(PyValue dict, std::size_t i) const;
  std::optional<PyValue> get(PyValue dict, std::string_view str_key) const;
  std::optional<PyValue> get(PyValue dict, std::int64_t int_key) const;

  NdArrayView ndarray(PyValue v) const;
  std::string dtype_descr(PyValue v) const;

  // Fast paths for compact data. point(): the value when v is a compact point
  // (flag: -1 none, 0 False, 1 True). point_list(): packed view when every
  // element of list v is a compact point (size 0 data==nullptr otherwise; an
  // empty list gives size 0).
  std::optional<PyPoint6> point(PyValue v, int* flag = nullptr) const;
  PointListView point_list(PyValue list) const;
  bool is_point_list(PyValue list) const;
  // Frees a list's storage once a consumer has copied what it needs; values
  // previously obtained from it become invalid and the list (which may be
  // reachable from several places through the memo) reads as empty.
  void release(PyValue list);
  // Identity of a list/dict/ndarray object (Python's id()), 0 for other values:
  // lets consumers notice objects reachable along several paths.
  std::uint64_t identity(PyValue v) const;

  // Python == semantics for the supported types (1 == 1.0 == True; nan != nan).
  bool equal(PyValue a, PyValue b) const;

  std::size_t memory_bytes() const;  // approximate heap use of the arenas

 private:
  friend class detail::PickleVm;
  friend class PickleDecoder;
  struct ListObj;
  struct DictObj;
  struct NdArrayObj;
  struct DtypeObj;
  [[noreturn]] void type_error(PyValue v, const char* expected) const;
  const double* doubles(std::uint32_t store, std::uint64_t offset) const;
  bool equal_rec(PyValue a, PyValue b, std::size_t depth) const;
  std::uint64_t hash_key(PyValue v, std::size_t depth) const;
  std::optional<PyValue> find_key(PyValue dict, PyValue key) const;

  std::string source_;
  std::size_t max_depth_ = 512;
  PyValue root_;
  std::string bytes_;
  std::vector<PyValue> tuples_;
  std::vector<double> doubles_;  // store 0
  std::vector<double> scratch_;  // store 1: the decoder's recycled scratch (empty after decoding)
  // stores 2+: the packed points of list (store - 2)
  std::vector<ListObj> lists_;
  std::vector<DictObj> dicts_;
  std::vector<NdArrayObj> arrays_;
  std::vector<DtypeObj> dtypes_;
};

class PickleDecoder {
 public:
  // `source` names the file in error messages.
  explicit PickleDecoder(std::string source, PickleLimits limits = {});

  // Pre-scan and decode over an in-memory pickle.
  PickleDoc decode(std::string_view data) const;
  // Two streaming passes: `open` is called twice and must return the same bytes.
  PickleDoc decode(const std::function<std::unique_ptr<ByteSource>()>& open) const;
  // One streaming pass without the memo pre-scan.
  PickleDoc decode_single_pass(ByteSource& in) const;

 private:
  std::string source_;
  PickleLimits limits_;
};

}  // namespace dmoe::dataset
