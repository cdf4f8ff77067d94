#include "dmoe/core/gzip.h"

#include <gtest/gtest.h>

#include <string>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe {
namespace {

Error gunzip_error(std::string_view gz, std::uint64_t max_out = std::uint64_t{1} << 30) {
  try {
    gunzip(gz, "frame.json.gz", max_out);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error(ExitCode::kOk, "", "", "");
}

std::string sample_text() {
  std::string s;
  for (int i = 0; i < 5000; ++i) s += "{\"i\": " + std::to_string(i) + ", \"v\": [1.5, 2.5]},\n";
  return s;
}

TEST(GzipTest, RoundTripAllLevels) {
  const std::string text = sample_text();
  for (int level : {0, 1, 6, 9, 12}) {
    const std::string gz = gzip_compress(text, level);
    EXPECT_TRUE(is_gzip(gz));
    if (level > 0) {
      EXPECT_LT(gz.size(), text.size() / 4) << level;
    }
    EXPECT_EQ(gunzip(gz, "x.gz"), text) << level;
  }
  EXPECT_EQ(gunzip(gzip_compress("", 6), "empty.gz"), "");
  EXPECT_THROW(gzip_compress("x", 13), Error);
}

TEST(GzipTest, IsGzip) {
  EXPECT_TRUE(is_gzip(std::string("\x1f\x8b", 2)));
  EXPECT_FALSE(is_gzip("{"));
  EXPECT_FALSE(is_gzip(""));
  EXPECT_FALSE(is_gzip(std::string("\x1f", 1)));
}

TEST(GzipTest, GunzipIntoReusesBuffer) {
  const std::string a = sample_text();
  const std::string b = "short";
  std::string out;
  gunzip_into(gzip_compress(a), "a.gz", out);
  EXPECT_EQ(out, a);
  const std::size_t cap = out.capacity();
  gunzip_into(gzip_compress(b), "b.gz", out);
  EXPECT_EQ(out, b);
  EXPECT_EQ(out.capacity(), cap);
}

TEST(GzipTest, ReadsPythonGzipFilesIncludingMultiMember) {
  test::TempDir dir;
  const std::string text = sample_text();
  write_file_atomic(dir / "in.txt", text);
  // gzip.open writes the file name in the header (FNAME); the second file has two members.
  const auto py = test::run_python(
      "import gzip,sys\n"
      "d=sys.argv[1]\n"
      "t=open(d+'/in.txt','rb').read()\n"
      "with gzip.open(d+'/one.json.gz','wb') as f: f.write(t)\n"
      "open(d+'/two.gz','wb').write(gzip.compress(t[:1000],9)+gzip.compress(t[1000:],1)+gzip.compress(b'',6))\n",
      "'" + dir.path().string() + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  EXPECT_EQ(gunzip(read_file(dir / "one.json.gz"), "one.json.gz"), text);
  EXPECT_EQ(gunzip(read_file(dir / "two.gz"), "two.gz"), text);
  // And Python reads what we write.
  write_file_atomic(dir / "ours.gz", gzip_compress(text, 9));
  const auto back = test::run_python(
      "import gzip,sys\nprint(len(gzip.open(sys.argv[1]).read()))\n", "'" + (dir / "ours.gz").string() + "'");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(back.out, std::to_string(text.size()) + "\n");
}

TEST(GzipTest, TruncatedStreamsAreDataErrors) {
  const std::string gz = gzip_compress(sample_text(), 6);
  for (std::size_t keep : {std::size_t{1}, std::size_t{5}, std::size_t{17}, gz.size() / 2, gz.size() - 8,
                           gz.size() - 1}) {
    SCOPED_TRACE(keep);
    const Error e = gunzip_error(std::string_view(gz).substr(0, keep));
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.file(), "frame.json.gz");
    EXPECT_EQ(e.field(), "gzip");
    EXPECT_NE(std::string(e.what()).find("frame.json.gz: gzip: "), std::string::npos);
  }
  EXPECT_NE(gunzip_error(std::string_view(gz).substr(0, 10)).message().find("truncated"), std::string::npos);
  EXPECT_NE(gunzip_error(std::string_view(gz).substr(0, gz.size() / 2)).message().find("truncated"),
            std::string::npos);
}

TEST(GzipTest, CorruptStreamsAreDataErrors) {
  const std::string text = sample_text();
  std::string gz = gzip_compress(text, 6);
  {
    std::string bad = gz;
    bad[gz.size() - 6] ^= 0x55;  // CRC32 of the trailer
    EXPECT_EQ(gunzip_error(bad).code(), ExitCode::kDataErr);
  }
  {
    std::string bad = gz;
    bad[gz.size() - 3] ^= 0x01;  // ISIZE: libdeflate checks it, and the hint is not trusted
    EXPECT_EQ(gunzip_error(bad).code(), ExitCode::kDataErr);
  }
  {
    std::string bad = gz;
    for (std::size_t i = 20; i < 40; ++i) bad[i] = static_cast<char>(0xff);  // deflate body
    EXPECT_EQ(gunzip_error(bad).code(), ExitCode::kDataErr);
  }
  EXPECT_NE(gunzip_error("{\"x\": 1}").message().find("not a gzip stream"), std::string::npos);
  EXPECT_NE(gunzip_error("").message().find("empty"), std::string::npos);
  EXPECT_NE(gunzip_error(gz + "garbage!garbage!garbage!").message().find("trailing garbage"), std::string::npos);
  // A lying ISIZE hint (too small and too big) still inflates correctly when the CRC matches:
  // only the real libdeflate check decides. Here: multi-member with an empty last member
  // makes the hint 0 for a big first member.
  const std::string multi = gz + gzip_compress("", 6);
  EXPECT_EQ(gunzip(multi, "m.gz"), text);
}

TEST(GzipTest, OutputBoundIsEnforced) {
  const std::string zeros(std::size_t{8} << 20, '\0');  // 8 MiB -> ~8 KiB compressed
  const std::string gz = gzip_compress(zeros, 9);
  EXPECT_LT(gz.size(), std::size_t{64} << 10);
  EXPECT_EQ(gunzip(gz, "z.gz", zeros.size()).size(), zeros.size());  // exactly at the bound is fine
  const Error e = gunzip_error(gz, std::uint64_t{1} << 20);
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_NE(e.message().find("exceeds the limit of 1048576 bytes"), std::string::npos) << e.message();
  // With a hint that lies low (empty last member), the bound still holds.
  const Error e2 = gunzip_error(gz + gzip_compress("", 1), std::uint64_t{1} << 20);
  EXPECT_NE(e2.message().find("exceeds the limit"), std::string::npos) << e2.message();
  // Bound across members.
  const std::string two = gzip_compress(std::string(1000, 'a')) + gzip_compress(std::string(1000, 'b'));
  EXPECT_EQ(gunzip(two, "two.gz", 2000).size(), 2000u);
  EXPECT_NE(gunzip_error(two, 1999).message().find("exceeds the limit"), std::string::npos);
}

}  // namespace
}  // namespace dmoe
