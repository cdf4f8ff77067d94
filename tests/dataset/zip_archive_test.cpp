// The bounded zip reader against zips and npz files written by Python's zipfile and numpy.
#include "dmoe/dataset/zip_archive.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dmoe/core/error.h"
#include "dmoe/dataset/npy.h"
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
void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}
void put32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
std::uint32_t get32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}
// Offset of the central-directory record of `name`.
std::size_t cd_entry(const std::string& zip, const std::string& name) {
  for (std::size_t p = zip.find("PK\x01\x02"); p != std::string::npos; p = zip.find("PK\x01\x02", p + 1)) {
    const std::size_t nlen = static_cast<unsigned char>(zip[p + 28]) | (static_cast<unsigned char>(zip[p + 29]) << 8);
    if (zip.compare(p + 46, nlen, name) == 0 && nlen == name.size()) return p;
  }
  ADD_FAILURE() << "no central directory entry for " << name;
  return 0;
}

// Runs `fn`, expecting Error(code) whose field is `field` and message contains `needle`.
template <class Fn>
void expect_error(Fn&& fn, ExitCode code, const std::string& field, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no error, expected '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    if (!field.empty()) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

class ZipArchiveTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const auto r = test::run_python(R"PY(
import zipfile, sys, os
import numpy as np
out = sys.argv[1]
data_b = bytes(range(256)) * 4096
with zipfile.ZipFile(os.path.join(out, 'basic.zip'), 'w') as z:
    z.writestr(zipfile.ZipInfo('a.txt'), b'hello zip', compress_type=zipfile.ZIP_STORED)
    z.writestr('b.bin', data_b, compress_type=zipfile.ZIP_DEFLATED)
    z.writestr('empty', b'', compress_type=zipfile.ZIP_DEFLATED)
    z.writestr('dir/c.txt', b'c' * 1000, compress_type=zipfile.ZIP_DEFLATED)
    with z.open('forced64.bin', 'w', force_zip64=True) as f:
        f.write(b'z64' * 10000)
open(os.path.join(out, 'b.bin'), 'wb').write(data_b)
with zipfile.ZipFile(os.path.join(out, 'fuzz.zip'), 'w') as z:
    z.writestr(zipfile.ZipInfo('s'), b'stored bytes', compress_type=zipfile.ZIP_STORED)
    z.writestr('d', b'deflated ' * 50, compress_type=zipfile.ZIP_DEFLATED)
    with z.open('z', 'w', force_zip64=True) as f:
        f.write(b'zip64 member ' * 20)
np.savez_compressed(os.path.join(out, 'arrays.npz'), x=np.arange(10, dtype='<f8'),
                    y=np.array([[1, -2], [3, 4]], dtype='<i4'), h=np.array([1.5, -2.0], dtype='>f4'),
                    arr=np.array([[1, {'a': 2}]], dtype=object))
np.savez(os.path.join(out, 'stored.npz'), x=np.arange(5, dtype='<i8'))
for v in (1, 2, 3):
    with open(os.path.join(out, 'v%d.npy' % v), 'wb') as f:
        np.lib.format.write_array(f, np.arange(3.0).reshape(3, 1), version=(v, 0))
with zipfile.ZipFile(os.path.join(out, 'bomb.zip'), 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('bomb.bin', b'\0' * 200000000)
with zipfile.ZipFile(os.path.join(out, 'two.zip'), 'w', zipfile.ZIP_STORED) as z:
    z.writestr('m1', b'1' * 600000)
    z.writestr('m2', b'2' * 600000)
with zipfile.ZipFile(os.path.join(out, 'many.zip'), 'w', zipfile.ZIP_STORED) as z:
    for i in range(70000):
        z.writestr('f%d' % i, str(i))
)PY",
                                    dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path path(const std::string& name) { return dir_->path() / name; }
  static test::TempDir* dir_;
};
test::TempDir* ZipArchiveTest::dir_ = nullptr;

TEST_F(ZipArchiveTest, ReadsStoredDeflatedAndZip64Members) {
  ZipArchive zip(path("basic.zip"));
  ASSERT_EQ(zip.entries().size(), 5u);
  EXPECT_EQ(zip.find("a.txt")->method, 0);
  EXPECT_EQ(zip.find("b.bin")->method, 8);
  EXPECT_EQ(zip.find("nope"), nullptr);
  EXPECT_EQ(zip.read("a.txt"), "hello zip");
  EXPECT_EQ(zip.read("b.bin"), slurp(path("b.bin")));
  EXPECT_EQ(zip.read("empty"), "");
  EXPECT_EQ(zip.read("dir/c.txt"), std::string(1000, 'c'));
  std::string z64;
  for (int i = 0; i < 10000; ++i) z64 += "z64";
  EXPECT_EQ(zip.read("forced64.bin"), z64);
  // Streaming in odd-sized chunks gives the same bytes.
  auto r = zip.open("b.bin");
  std::string streamed;
  char buf[7];
  for (std::size_t k; (k = r->read(buf, sizeof buf)) != 0;) streamed.append(buf, k);
  EXPECT_EQ(streamed, slurp(path("b.bin")));
  EXPECT_GE(zip.inflated_total(), 2 * streamed.size());
  expect_error([&] { zip.open("nope"); }, ExitCode::kDataErr, "nope", "no such member");
}

TEST_F(ZipArchiveTest, ReadsNumpyNpzMembers) {
  ZipArchive npz(path("arrays.npz"));
  const NpyArray x = read_npy(npz.read("x.npy"), npz.path());
  EXPECT_EQ(x.header.descr, "<f8");
  EXPECT_EQ(x.header.shape, (std::vector<std::uint64_t>{10}));
  ASSERT_EQ(x.size(), 10u);
  EXPECT_EQ(x.as_double(7), 7.0);
  auto ystream = npz.open("y.npy");
  const NpyArray y = read_npy(*ystream, npz.path());
  EXPECT_EQ(y.header.shape, (std::vector<std::uint64_t>{2, 2}));
  EXPECT_EQ(y.as_int(1), -2);
  const NpyArray h = read_npy(npz.read("h.npy"), npz.path());
  EXPECT_TRUE(h.big_endian);
  EXPECT_EQ(h.to_doubles(), (std::vector<double>{1.5, -2.0}));
  NpyHeader hdr;
  const PickleDoc doc = read_npz_object_member(npz, "arr.npy", {}, &hdr);
  EXPECT_TRUE(hdr.is_object());
  EXPECT_EQ(test::py_repr(doc, doc.ndarray(doc.root()).data), "[1, {'a': 2}]");
  expect_error([&] { read_npz_object_member(npz, "x.npy", {}); }, ExitCode::kDataErr, "x.npy",
               "expected an object array");
  expect_error([&] { read_npy(npz.read("arr.npy"), "arr.npy"); }, ExitCode::kDataErr, "npy header",
               "object arrays");
  ZipArchive stored(path("stored.npz"));
  EXPECT_EQ(stored.find("x.npy")->method, 0);
  EXPECT_EQ(read_npy(stored.read("x.npy"), "x").as_int(4), 4);
}

TEST_F(ZipArchiveTest, NpyHeaderVersionsAndMalformedHeaders) {
  for (int v = 1; v <= 3; ++v) {
    std::string name = std::to_string(v);  // (GCC 12 -Wrestrict false positive on "v" + to_string)
    name.insert(0, 1, 'v');
    name += ".npy";
    const std::string bytes = slurp(path(name));
    const NpyHeader h = parse_npy_header(bytes, "v.npy");
    EXPECT_EQ(h.major, v);
    EXPECT_EQ(h.descr, "<f8");
    EXPECT_EQ(h.shape, (std::vector<std::uint64_t>{3, 1}));
    EXPECT_EQ(h.header_bytes % 64, 0u);  // numpy aligns the payload
    EXPECT_EQ(read_npy(bytes, "v.npy").as_double(2), 2.0);
  }
  auto header = [](const std::string& dict, char major = 1) {
    std::string s = "\x93NUMPY";
    const std::size_t n = dict.size();
    for (char c : {major, '\0', static_cast<char>(n & 0xff), static_cast<char>((n >> 8) & 0xff)}) s.push_back(c);
    if (major != 1) s.append(2, '\0');
    s.append(dict);
    return s;
  };
  const NpyHeader ok = parse_npy_header(header("{'descr': '|O', 'fortran_order': True, 'shape': (7,), }\n"), "x");
  EXPECT_TRUE(ok.is_object());
  EXPECT_TRUE(ok.fortran_order);
  EXPECT_EQ(ok.element_count("x"), 7u);
  EXPECT_EQ(parse_npy_header(header("{'descr':'<i8','fortran_order':False,'shape':()}"), "x").element_count("x"), 1u);
  EXPECT_EQ(parse_npy_header(header("{'descr': '<i8', 'fortran_order': False, 'shape': (2L, 3L)}", 2), "x").shape,
            (std::vector<std::uint64_t>{2, 3}));
  const std::pair<std::string, const char*> bad[] = {
      {"\x93NUMPZ\x01\x00\x02\x00{}", "bad magic"},
      {header("{}", 4), "unsupported .npy format version 4.0"},
      {header("{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (1,)}"), "structured dtypes"},
      {header("{'descr': '<f8', 'fortran_order': False}"), "lacks"},
      {header("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), 'extra': 1}"), "unexpected key"},
      {header("{'descr': '<f8', 'fortran_order': maybe, 'shape': (1,)}"), "True or False"},
      {header("{'descr': '<f8', 'fortran_order': False, 'shape': (-1,)}"), "bad shape"},
      {header("{'descr': '<f8', 'fortran_order': False, 'shape': (1,)").substr(0, 20), "truncated"},
  };
  for (const auto& [bytes, needle] : bad)
    expect_error([&] { parse_npy_header(bytes, "x.npy"); }, ExitCode::kDataErr, "npy header", needle);
  expect_error([&] { read_npy(header("{'descr': '<c16', 'fortran_order': False, 'shape': (1,)}"), "x"); },
               ExitCode::kDataErr, "npy header", "unsupported dtype");
  expect_error([&] { read_npy(header("{'descr': '<f8', 'fortran_order': False, 'shape': (4,)}") + "short", "x"); },
               ExitCode::kDataErr, "npy data", "");
}

TEST_F(ZipArchiveTest, Zip64EndOfCentralDirectory) {
  ZipArchive zip(path("many.zip"));  // > 65535 entries: ZIP64 end record + locator
  ASSERT_EQ(zip.entries().size(), 70000u);
  EXPECT_EQ(zip.read("f69999"), "69999");
  EXPECT_EQ(zip.read("f0"), "0");
}

TEST_F(ZipArchiveTest, DataPrependedToTheArchiveIsTolerated) {
  spit(path("prefixed.zip"), std::string(100, 'J') + slurp(path("basic.zip")));
  ZipArchive zip(path("prefixed.zip"));
  EXPECT_EQ(zip.read("a.txt"), "hello zip");
  EXPECT_EQ(zip.read("dir/c.txt"), std::string(1000, 'c'));
}

TEST_F(ZipArchiveTest, ZipBombsAreBounded) {
  const fs::path bomb = path("bomb.zip");
  ZipLimits small;
  small.max_member_size = 1 << 20;
  expect_error([&] { ZipArchive z(bomb, small); }, ExitCode::kDataErr, "bomb.bin", "above the limit");
  // Default limits: 200 MB of zeros in ~200 KB is far past the ratio limit.
  expect_error([&] { ZipArchive z(bomb); }, ExitCode::kDataErr, "bomb.bin", "compression ratio");
  // A header that lies about the size: inflation stops one byte past it.
  std::string lie = slurp(bomb);
  put32(lie, cd_entry(lie, "bomb.bin") + 24, 1000);
  spit(path("lie.zip"), lie);
  ZipArchive z(path("lie.zip"));
  EXPECT_EQ(z.find("bomb.bin")->uncompressed_size, 1000u);
  expect_error([&] { z.read("bomb.bin"); }, ExitCode::kDataErr, "bomb.bin", "inflates beyond its declared size");
  EXPECT_LE(z.inflated_total(), 1001u);
  // Total limit over all members.
  ZipLimits total;
  total.max_total_size = 1000000;
  expect_error([&] { ZipArchive t(path("two.zip"), total); }, ExitCode::kDataErr, "m2", "in total");
  ZipArchive ok(path("two.zip"));
  EXPECT_EQ(ok.read("m2"), std::string(600000, '2'));
}

TEST_F(ZipArchiveTest, CorruptionIsDetected) {
  const std::string good = slurp(path("basic.zip"));
  {  // stored member: one changed byte -> CRC mismatch
    std::string s = good;
    const std::size_t at = s.find("hello zip");
    ASSERT_NE(at, std::string::npos);
    s[at] = 'J';
    spit(path("crc.zip"), s);
    ZipArchive z(path("crc.zip"));
    expect_error([&] { z.read("a.txt"); }, ExitCode::kDataErr, "a.txt", "CRC-32 mismatch");
  }
  {  // deflated member: garbage in the stream
    std::string s = good;
    const std::uint32_t lho = get32(s, cd_entry(s, "b.bin") + 42);
    for (int i = 0; i < 64; ++i) s[lho + 30 + 5 + 20 + 200 + i] ^= 0x5a;
    spit(path("deflate.zip"), s);
    ZipArchive z(path("deflate.zip"));
    expect_error([&] { z.read("b.bin"); }, ExitCode::kDataErr, "b.bin", "");
  }
  {  // central directory offset pointing outside the file
    std::string s = good;
    put32(s, s.rfind("PK\x05\x06") + 16, 0xFFFFFFF0u);
    spit(path("cdoff.zip"), s);
    expect_error([&] { ZipArchive z(path("cdoff.zip")); }, ExitCode::kDataErr, "zip", "outside the file");
  }
  {  // local header offset pointing at member data
    std::string s = good;
    const std::size_t e = cd_entry(s, "a.txt");
    put32(s, e + 42, get32(s, cd_entry(s, "b.bin") + 42) + 100);
    spit(path("lho.zip"), s);
    expect_error(
        [&] {
          ZipArchive z(path("lho.zip"));
          z.read("a.txt");
        },
        ExitCode::kDataErr, "", "");
  }
  // Truncated archives and other files.
  spit(path("half.zip"), good.substr(0, good.size() / 2));
  expect_error([&] { ZipArchive z(path("half.zip")); }, ExitCode::kDataErr, "zip", "not a zip archive");
  spit(path("cut1.zip"), good.substr(0, good.size() - 1));
  expect_error([&] { ZipArchive z(path("cut1.zip")); }, ExitCode::kDataErr, "zip", "");
  spit(path("text.zip"), "this is not a zip file at all, just some text\n");
  expect_error([&] { ZipArchive z(path("text.zip")); }, ExitCode::kDataErr, "zip", "not a zip archive");
  spit(path("tiny.zip"), "PK");
  expect_error([&] { ZipArchive z(path("tiny.zip")); }, ExitCode::kDataErr, "zip", "too small");
  expect_error([&] { ZipArchive z(path("missing.zip")); }, ExitCode::kNoInput, "", "cannot open");
  expect_error([&] { ZipArchive z(dir_->path()); }, ExitCode::kNoInput, "", "not a regular file");
}

TEST_F(ZipArchiveTest, RandomByteFlipsNeverCrash) {
  const std::string good = slurp(path("fuzz.zip"));
  {
    ZipArchive z(path("fuzz.zip"));
    ASSERT_EQ(z.entries().size(), 3u);
  }
  std::mt19937 rng(4242);
  int errors = 0, ok = 0;
  const fs::path p = path("flipped.zip");
  for (int it = 0; it < 1500; ++it) {
    std::string s = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
    if (it % 10 == 0) s.resize(rng() % s.size());
    spit(p, s);
    try {
      ZipArchive z(p);
      for (const auto& e : z.entries()) (void)z.read(e.name);
      ++ok;
    } catch (const Error& e) {
      EXPECT_TRUE(e.code() == ExitCode::kDataErr || e.code() == ExitCode::kNoInput) << e.what();
      ++errors;
    }
  }
  EXPECT_EQ(ok + errors, 1500);
  EXPECT_GT(errors, 300);
}

}  // namespace
}  // namespace dmoe::dataset
