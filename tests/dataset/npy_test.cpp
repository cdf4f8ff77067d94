// .npy v1.0 writing and the zero-copy view (the shards' members), against numpy.
#include "dmoe/dataset/npy.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

TEST(Npy, HeaderIsNumpysAndAligned) {
  const std::size_t shape[2] = {5, 10};
  const std::string h = npy_header("<f4", shape);
  EXPECT_EQ(h.size() % 64, 0u);
  EXPECT_EQ(h.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_NE(h.find("{'descr': '<f4', 'fortran_order': False, 'shape': (5, 10), }"), std::string::npos);
  EXPECT_EQ(h.back(), '\n');
  const std::size_t one[1] = {2};
  EXPECT_NE(npy_header("<f4", one).find("'shape': (2,), }"), std::string::npos);
  const std::size_t empty[3] = {0, 10, 6};
  EXPECT_NE(npy_header("<f4", empty).find("(0, 10, 6)"), std::string::npos);
}

TEST(Npy, RoundTripAndNumpyReadsIt) {
  std::vector<float> v(12);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i) * 0.5f - 2.0f;
  const std::size_t shape[2] = {3, 4};
  const std::string bytes = encode_npy(v, shape);
  const NpyView p = parse_npy(bytes, "mem", "x");
  EXPECT_EQ(p.shape, (std::vector<std::size_t>{3, 4}));
  EXPECT_EQ(npy_floats(p), v);
  test::TempDir dir;
  write_file_atomic(dir / "a.npy", bytes);
  const std::vector<std::int64_t> ints = {-1, 7};
  const std::size_t ishape[1] = {2};
  write_file_atomic(dir / "b.npy", encode_npy(ints, ishape));
  std::string quoted = dir.path().string();  // (GCC 12 -Wrestrict false positive on "'" + string)
  quoted.insert(0, 1, '\'');
  quoted += '\'';
  const auto r = test::run_python(
      "import numpy as np, sys\n"
      "a = np.load(sys.argv[1] + '/a.npy', allow_pickle=False)\n"
      "b = np.load(sys.argv[1] + '/b.npy', allow_pickle=False)\n"
      "assert a.dtype == np.float32 and a.shape == (3, 4) and a[2, 3] == 3.5 and a[0, 0] == -2.0\n"
      "assert b.dtype == np.int64 and list(b) == [-1, 7]\n"
      "np.save(sys.argv[1] + '/c.npy', np.arange(6, dtype='<f4').reshape(2, 3))\n"
      "print('ok')\n",
      quoted);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string c = read_file(dir / "c.npy");
  const NpyView pc = parse_npy(c, "c.npy", "");
  EXPECT_EQ(pc.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(npy_floats(pc)[5], 5.0f);
}

TEST(Npy, BadInputsAreDataErrors) {
  const std::size_t shape[1] = {2};
  const std::vector<float> v = {1, 2};
  std::string good = encode_npy(v, shape);
  auto fails = [](const std::string& b, const std::string& what) {
    try {
      parse_npy(b, "f.tar", "k.state.npy");
      ADD_FAILURE() << "no error: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      EXPECT_EQ(e.field(), "k.state.npy");
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("hello", "bad magic");
  fails(good.substr(0, good.size() - 1), "data is 7 bytes");
  std::string big = good;
  big.replace(big.find("<f4"), 3, ">f4");
  fails(big, "unsupported dtype");
  std::string obj = good;
  obj.replace(obj.find("'<f4'"), 5, "'|O' ");
  fails(obj, "unsupported dtype");
  std::string fo = good;
  fo.replace(fo.find("False"), 5, "True ");
  fails(fo, "Fortran");
  std::string trunc = good.substr(0, 20);
  fails(trunc, "truncated");
}

// Found by fuzz/targets/npy.cpp (fuzz/corpus/npy/regress-float-to-int): as_int of a
// float element out of int64's range was an undefined conversion; it saturates.
TEST(Npy, AsIntOfFloatsSaturates) {
  const std::vector<float> v = {1e30f, -1e30f, std::numeric_limits<float>::quiet_NaN(), -2.75f};
  const std::size_t shape[1] = {v.size()};
  const NpyArray a = read_npy(encode_npy(v, shape), "f.npy");
  EXPECT_EQ(a.as_int(0), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(a.as_int(1), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(a.as_int(2), 0);
  EXPECT_EQ(a.as_int(3), -2);
}

TEST(Npy, ObjectArrayHeaderAndTheReaderAgree) {
  const std::size_t shape[2] = {7, 2};
  const std::string h = npy_header("|O", shape);
  EXPECT_EQ(h.size() % 64, 0u);
  const NpyHeader back = parse_npy_header(h, "x");
  EXPECT_TRUE(back.is_object());
  EXPECT_EQ(back.shape, (std::vector<std::uint64_t>{7, 2}));
  EXPECT_EQ(back.header_bytes, h.size());
}

}  // namespace
}  // namespace dmoe::dataset
