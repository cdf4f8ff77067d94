// The safe pickle decoder against pickles made by Debian's python3 (and numpy).
#include "dmoe/dataset/pickle.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dmoe/core/error.h"
#include "pickle_repr.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

PickleDoc decode(const std::string& bytes, PickleLimits lim = {}) {
  return PickleDecoder("test.pkl", lim).decode(bytes);
}

// Expects decoding to fail with a data error whose message contains `needle`.
void expect_data_error(const std::string& bytes, const std::string& needle, PickleLimits lim = {}) {
  try {
    decode(bytes, lim);
    ADD_FAILURE() << "decoded, expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
    EXPECT_EQ(e.file(), "test.pkl");
    EXPECT_EQ(e.field(), "pickle");
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// Objects of every supported type; each is written per protocol with its repr.
const char* kRoundTripScript = R"PY(
import pickle, sys, os
out = sys.argv[1]
xyz = (1.0, 2.0, 3.0)
pt = ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0), True)
shared = [1, 2]
rec = []
rec.append(rec)
selfd = {}
selfd['self'] = selfd
objs = [
    None, True, False, 0, 1, -1, 255, 256, 65535, 65536, -2**31, 2**31 - 1, 2**31, 2**40, -2**40,
    -2**63, 2**63 - 1, 0.0, -0.0, 0.1, 1e-05, 0.0001, 1e16, 1e15, 123.456, -7.25, float('inf'),
    float('-inf'), 1.5e300, 5e-324, 2.0**0.5,
    '', 'a', 'h\u00e9llo w\u00f6rld', '\u65e5\u672c\u8a9e \U0001F600', "quote's", 'dq"', 'both\'"',
    'tab\tnl\ncr\r\x01', 'x' * 300,
    b'', b'abc', b'\x00\xff\'', b'y' * 300,
    (), (1,), (1, 2), (1, 2, 3), (1, 2, 3, 4), (1.0,), (1.0, 2.0), xyz, tuple(float(i) for i in range(10)),
    ((1.0, 2.0, 3.0), (0.0, 0.0, 90.0)), pt, ((1, 2, 3), (4.0, 5.0, 6.0), True), (xyz, 'a'),
    [], [1], list(range(2500)), [[1, 2], [3, [4, 5]]],
    [((float(i), 2.0, 3.0), (0.0, 0.5, float(i)), i % 2 == 0) for i in range(2500)],
    [((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), 7, ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0), False)],
    [7, ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0))],
    [pt, pt, pt], [(xyz, xyz, True), (xyz, (4.0, 5.0, 6.0))],
    {}, {'a': 1}, {1: 'x', -2: [1.5], True: None}, {i: str(i) for i in range(1500)},
    {(1, 2): 'tuplekey', 'k': {'nested': (None,)}, 2.5: b'v', None: 0},
    {'Points': [((0.5, 1.5, 0.0), (0.0, 0.0, 45.0), False)], 'Left': (None, None), 'Topology': [(1, -1)]},
    [shared, shared, (shared,)], rec, selfd,
]
def has_bytes(o, seen=None):
    seen = seen or set()
    if id(o) in seen: return False
    seen.add(id(o))
    if isinstance(o, bytes): return True
    if isinstance(o, (list, tuple)): return any(has_bytes(x, seen) for x in o)
    if isinstance(o, dict): return any(has_bytes(k, seen) or has_bytes(v, seen) for k, v in o.items())
    return False
n = 0
for p in (2, 3, 4, 5):
    for i, o in enumerate(objs):
        if p == 2 and has_bytes(o):
            continue  # protocol 2 pickles bytes through the _codecs.encode global
        with open(os.path.join(out, 'p%d_%03d.pkl' % (p, i)), 'wb') as f:
            f.write(pickle.dumps(o, protocol=p))
        with open(os.path.join(out, 'p%d_%03d.repr' % (p, i)), 'w', encoding='utf-8') as f:
            f.write(repr(o))
        n += 1
print(n)
)PY";

TEST(PickleDecoder, EveryTypeRoundTripsFromPython) {
  test::TempDir dir;
  const auto r = test::run_python(kRoundTripScript, dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int expected = std::stoi(r.out);
  int checked = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    if (e.path().extension() != ".pkl") continue;
    const std::string bytes = slurp(e.path());
    const std::string want = slurp(fs::path(e.path()).replace_extension(".repr"));
    SCOPED_TRACE(e.path().filename().string());
    const PickleDoc doc = decode(bytes);
    EXPECT_EQ(test::py_repr(doc, doc.root()), want);
    EXPECT_TRUE(doc.equal(doc.root(), doc.root()) || want.find("nan") != std::string::npos);
    // Streaming two-pass and single-pass decoding give the same value.
    const PickleDoc streamed = PickleDecoder("test.pkl").decode(
        [&]() -> std::unique_ptr<ByteSource> { return std::make_unique<MemorySource>(bytes); });
    EXPECT_EQ(test::py_repr(streamed, streamed.root()), want);
    MemorySource one(bytes);
    const PickleDoc single = PickleDecoder("test.pkl").decode_single_pass(one);
    EXPECT_EQ(test::py_repr(single, single.root()), want);
    ++checked;
  }
  EXPECT_EQ(checked, expected);
  EXPECT_GT(checked, 200);
}

TEST(PickleDecoder, CompactPointsAndAccessors) {
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import pickle, sys
pts = [((float(i), -float(i), 0.5), (0.0, 1.0, float(i) / 10), i % 3 == 0) for i in range(3000)]
mixed = [((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), 'x']
d = {'Points': pts, 'Mixed': mixed, 'Type': 'Center', 7: -3}
open(sys.argv[1], 'wb').write(pickle.dumps(d, protocol=3))
)PY",
                                  (dir / "p.pkl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PickleDoc doc = decode(slurp(dir / "p.pkl"));
  const PyValue root = doc.root();
  ASSERT_TRUE(root.is(PyType::kDict));
  EXPECT_EQ(doc.size(root), 4u);
  const auto pts = doc.get(root, "Points");
  ASSERT_TRUE(pts.has_value());
  ASSERT_TRUE(doc.is_point_list(*pts));
  const PointListView view = doc.point_list(*pts);
  ASSERT_EQ(view.size, 3000u);
  EXPECT_DOUBLE_EQ(view.point(1234).x, 1234.0);
  EXPECT_DOUBLE_EQ(view.point(1234).y, -1234.0);
  EXPECT_DOUBLE_EQ(view.point(1234).yaw, 123.4);
  EXPECT_TRUE(view.has_flag(1234));
  EXPECT_TRUE(view.flag(1233));
  EXPECT_FALSE(view.flag(1234));
  // The generic accessors see ordinary tuples.
  const PyValue p = doc.at(*pts, 3);
  ASSERT_TRUE(p.is(PyType::kTuple));
  ASSERT_EQ(doc.size(p), 3u);
  EXPECT_TRUE(doc.at(p, 0).is(PyType::kTuple));
  EXPECT_DOUBLE_EQ(doc.as_number(doc.at(doc.at(p, 0), 0)), 3.0);
  EXPECT_TRUE(doc.as_bool(doc.at(p, 2)));
  int flag = -2;
  ASSERT_TRUE(doc.point(p, &flag).has_value());
  EXPECT_EQ(flag, 1);
  // A list that mixes points and other values is generic but still readable.
  const auto mixed = doc.get(root, "Mixed");
  ASSERT_TRUE(mixed.has_value());
  EXPECT_FALSE(doc.is_point_list(*mixed));
  EXPECT_EQ(test::py_repr(doc, *mixed), "[((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), 'x']");
  EXPECT_EQ(doc.as_int(*doc.get(root, std::int64_t{7})), -3);
  EXPECT_EQ(doc.as_str(*doc.get(root, "Type")), "Center");
  EXPECT_FALSE(doc.get(root, "Nope").has_value());
  // Wrong-type access is a data error, not a crash.
  EXPECT_THROW(doc.as_int(*doc.get(root, "Type")), Error);
  EXPECT_THROW(doc.at(*pts, 3000), Error);
}

TEST(PickleDecoder, MemoryPerMapPointIsCompact) {
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import pickle, sys
pts = [((i * 0.05, 3.0 + i * 1e-3, 0.1), (0.0, 0.0, 90.0 + i * 1e-4), False) for i in range(200000)]
open(sys.argv[1], 'wb').write(pickle.dumps([{'Points': pts, 'Type': 'Center'}], protocol=3))
)PY",
                                  (dir / "big.pkl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = slurp(dir / "big.pkl");
  const PickleDoc doc = decode(bytes);
  ASSERT_EQ(doc.point_list(*doc.get(doc.at(doc.root(), 0), "Points")).size, 200000u);
  // 6 doubles + 1 flag byte per point, plus slack: well under the ~75 bytes of pickle per point.
  EXPECT_LT(doc.memory_bytes(), 200000u * 64u) << doc.memory_bytes();
  EXPECT_LT(doc.memory_bytes(), bytes.size());
}

TEST(PickleDecoder, NumpyArrays) {
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import pickle, sys, os
import numpy as np
out = sys.argv[1]
obj = np.array([[1, {'a': (1.0, 2.0)}], [2, None]], dtype=object)
for p in (2, 3, 4, 5):
    open(os.path.join(out, 'obj%d.pkl' % p), 'wb').write(pickle.dumps(obj, protocol=p))
num = np.arange(6, dtype='<f8').reshape(2, 3)
open(os.path.join(out, 'num3.pkl'), 'wb').write(pickle.dumps(num, protocol=3))
open(os.path.join(out, 'num5.pkl'), 'wb').write(pickle.dumps(num, protocol=5))
# numpy >= 2 spells the module numpy._core.multiarray
b = pickle.dumps(obj, protocol=3).replace(b'numpy.core.multiarray', b'numpy._core.multiarray')
open(os.path.join(out, 'obj_core2.pkl'), 'wb').write(b)
)PY",
                                  dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"obj3.pkl", "obj4.pkl", "obj5.pkl", "obj_core2.pkl"}) {
    SCOPED_TRACE(name);
    const PickleDoc doc = decode(slurp(dir / name));
    ASSERT_TRUE(doc.root().is(PyType::kNdArray));
    const NdArrayView a = doc.ndarray(doc.root());
    EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 2}));
    EXPECT_TRUE(a.is_object());
    EXPECT_EQ(a.dtype, "|O8");
    EXPECT_FALSE(a.fortran_order);
    EXPECT_EQ(test::py_repr(doc, a.data), "[1, {'a': (1.0, 2.0)}, 2, None]");
  }
  {
    const PickleDoc doc = decode(slurp(dir / "num3.pkl"));
    const NdArrayView a = doc.ndarray(doc.root());
    EXPECT_EQ(a.dtype, "<f8");
    EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 3}));
    const std::string_view raw = doc.as_bytes(a.data);
    ASSERT_EQ(raw.size(), 48u);
    double v5;
    std::memcpy(&v5, raw.data() + 40, 8);
    EXPECT_EQ(v5, 5.0);
  }
  // Protocol 2 spells b'b' through _codecs.encode, protocol 5 numeric arrays
  // use numpy.core.numeric._frombuffer: neither is on the allow-list.
  expect_data_error(slurp(dir / "obj2.pkl"), "forbidden global '_codecs.encode'");
  expect_data_error(slurp(dir / "num5.pkl"), "forbidden global 'numpy.core.numeric._frombuffer'");
}

TEST(PickleDecoder, MaliciousPicklesAreRefusedAndNothingRuns) {
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import pickle, sys, os, builtins, subprocess
import numpy as np
out = sys.argv[1]
m1, m2, m3 = (os.path.join(out, 'marker%d' % i) for i in (1, 2, 3))
class Sys:
    def __reduce__(self): return (os.system, ('echo pwned > ' + m1,))
class Ev:
    def __reduce__(self): return (builtins.eval, ("__import__('os').system('touch %s')" % m2,))
class Po:
    def __reduce__(self): return (subprocess.Popen, (['touch', m3],))
class Plain:
    pass
for p in (2, 3, 4, 5):
    for name, o in (('sys', Sys()), ('eval', Ev()), ('popen', Po())):
        open(os.path.join(out, '%s%d.pkl' % (name, p)), 'wb').write(pickle.dumps(o, protocol=p))
open(os.path.join(out, 'plain1.pkl'), 'wb').write(pickle.dumps(Plain(), protocol=1))
open(os.path.join(out, 'plain2.pkl'), 'wb').write(pickle.dumps(Plain(), protocol=2))
# An otherwise valid object array with a payload in the middle.
arr = np.array([[1, {'Points': [Sys()]}]], dtype=object)
open(os.path.join(out, 'nested.pkl'), 'wb').write(pickle.dumps(arr, protocol=3))
)PY",
                                  dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int p = 2; p <= 5; ++p) {
    SCOPED_TRACE(p);
    expect_data_error(slurp(dir / ("sys" + std::to_string(p) + ".pkl")), "forbidden global 'posix.system'");
    // Protocol 2 writes Python 2 module names (fix_imports).
    expect_data_error(slurp(dir / ("eval" + std::to_string(p) + ".pkl")),
                      p == 2 ? "forbidden global '__builtin__.eval'" : "forbidden global 'builtins.eval'");
    expect_data_error(slurp(dir / ("popen" + std::to_string(p) + ".pkl")),
                      p == 2 ? "forbidden global 'commands.Popen'" : "forbidden global 'subprocess.Popen'");
  }
  expect_data_error(slurp(dir / "plain1.pkl"), "forbidden global 'copy_reg._reconstructor'");
  expect_data_error(slurp(dir / "plain2.pkl"), "forbidden global");
  expect_data_error(slurp(dir / "nested.pkl"), "forbidden global 'posix.system'");
  // Also without the pre-scan (the decoding pass refuses on its own).
  PickleLimits no_prescan;
  no_prescan.prescan_memo = false;
  expect_data_error(slurp(dir / "nested.pkl"), "forbidden global 'posix.system'", no_prescan);
  for (const char* m : {"marker1", "marker2", "marker3"}) EXPECT_FALSE(fs::exists(dir / m)) << m;
}

TEST(PickleDecoder, MalformedInputsAreErrors) {
  using namespace std::string_literals;
  expect_data_error("", "truncated");
  expect_data_error(".", "stack underflow");
  expect_data_error("a.", "stack underflow");
  expect_data_error("(a.", "stack underflow");        // APPEND cannot reach below a MARK
  expect_data_error("]e.", "MARK expected");          // APPENDS without MARK
  expect_data_error("h\x05.", "memo miss");
  expect_data_error("\xff", "unknown opcode 0xff");
  expect_data_error("\x80\x06N.", "unsupported pickle protocol 6");
  expect_data_error(std::string(5000, '(') + ".", "MARK nesting");
  expect_data_error("K\x01K\x02K\x03s.", "SETITEM on a int");
  expect_data_error("}]K\x01s.", "unhashable");
  expect_data_error("\x8a\x09\x01\x02\x03\x04\x05\x06\x07\x08\x09.", "does not fit in 64 bits");
  expect_data_error("X\xff\xff\xff\x7f", "truncated");   // a huge length allocates nothing
  expect_data_error("X\x02\x00\x00\x00\xc3\x28."s, "invalid UTF-8");
  expect_data_error("]Nb.", "BUILD on a list");
  expect_data_error("K\x01)R.", "REDUCE on a int");
  expect_data_error("cnumpy\nndarray\n)R.", "REDUCE on 'numpy.ndarray' is not allowed");
  expect_data_error("I1\n.", "protocol 0 text opcodes");
  expect_data_error("N\x8f.", "sets");
  expect_data_error("Q.", "persistent ids");
  expect_data_error("\x82\x01.", "extension registry");
  expect_data_error("(i__main__\nX\n.", "forbidden opcode");
  expect_data_error("cos\nsystem\n.", "forbidden global 'os.system'");
  expect_data_error("cnumpy\n" + std::string(600, 'a') + "\n.", "GLOBAL line longer");
  expect_data_error("N\x72\xff\xff\xff\xff.", "memo index 4294967295 out of range");
  PickleLimits small;
  small.max_stack = 100;
  expect_data_error(std::string(200, 'N') + ".", "stack exceeds", small);
  // A deep but valid nesting decodes; repr and equality stay bounded.
  const std::string deep = "N" + std::string(100000, '\x85') + ".";
  const PickleDoc doc = decode(deep);
  EXPECT_NE(test::py_repr(doc, doc.root()).find("..."), std::string::npos);
  EXPECT_THROW(doc.equal(doc.root(), doc.root()), Error);
  // Trailing bytes after STOP are ignored (as Python's pickle.loads does not read them).
  const PickleDoc seven = decode("K\x07.garbage"s);
  EXPECT_EQ(test::py_repr(seven, seven.root()), "7");
}

const char* kSmallComposite = R"PY(
import pickle, sys
import numpy as np
o = {'Points': [((1.5, 2.5, 0.0), (0.0, 0.0, 90.0), False), ((1.5, 2.55, 0.0), (0.0, 0.0, 90.0), True)],
     'Type': 'Center', 'Topology': [(3, -1)], 'Left': (None, None), 'ids': [1, -2, 2**40, 'x' * 40],
     'd': {i: float(i) for i in range(12)}}
arr = np.array([[67, o], [68, {1: []}]], dtype=object)
open(sys.argv[1], 'wb').write(pickle.dumps(arr, protocol=3))
open(sys.argv[2], 'wb').write(pickle.dumps(o, protocol=4))
)PY";

TEST(PickleDecoder, EveryTruncationIsAnError) {
  test::TempDir dir;
  const auto r = test::run_python(kSmallComposite, (dir / "a.pkl").string() + " " + (dir / "b.pkl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"a.pkl", "b.pkl"}) {
    const std::string full = slurp(dir / name);
    ASSERT_NO_THROW(decode(full));
    for (std::size_t n = 0; n < full.size(); ++n) {
      try {
        decode(full.substr(0, n));
        ADD_FAILURE() << name << " prefix " << n << " decoded";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ExitCode::kDataErr);
      }
    }
  }
}

TEST(PickleDecoder, RandomByteFlipsNeverCrash) {
  test::TempDir dir;
  const auto r = test::run_python(kSmallComposite, (dir / "a.pkl").string() + " " + (dir / "b.pkl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::mt19937 rng(12345);
  int errors = 0, decoded = 0;
  for (const char* name : {"a.pkl", "b.pkl"}) {
    const std::string full = slurp(dir / name);
    for (int it = 0; it < 3000; ++it) {
      std::string s = full;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int f = 0; f < flips; ++f) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
      try {
        const PickleDoc doc = decode(s);
        (void)test::py_repr(doc, doc.root());
        ++decoded;
      } catch (const Error&) {
        ++errors;
      }
      // Any other exception type fails the test by escaping.
    }
  }
  // Pure random input too.
  for (int it = 0; it < 3000; ++it) {
    std::string s(1 + rng() % 64, '\0');
    for (auto& c : s) c = static_cast<char>(rng() & 0xff);
    try {
      (void)decode(s);
      ++decoded;
    } catch (const Error&) {
      ++errors;
    }
  }
  EXPECT_EQ(errors + decoded, 9000);
  EXPECT_GT(errors, 1000);
}

}  // namespace
}  // namespace dmoe::dataset
