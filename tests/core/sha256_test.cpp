#include "dmoe/core/sha256.h"

#include <gtest/gtest.h>

#include <string>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace {

TEST(Sha256, KnownVectors) {
  // FIPS 180-4 examples / NIST CSRC test vectors.
  EXPECT_EQ(dmoe::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(dmoe::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(dmoe::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(dmoe::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShotAcrossBlockBoundaries) {
  std::string data;
  for (int i = 0; i < 300; ++i) data.push_back(static_cast<char>(i * 7 + 3));
  const std::string want = dmoe::sha256_hex(data);
  for (std::size_t cut : {std::size_t{1}, std::size_t{55}, std::size_t{56}, std::size_t{63}, std::size_t{64},
                          std::size_t{65}, std::size_t{128}, std::size_t{299}}) {
    dmoe::Sha256 s;
    s.update(std::string_view(data).substr(0, cut));
    s.update(std::string_view(data).substr(cut));
    const auto d = s.digest();
    std::string hex;
    for (auto b : d) {
      static constexpr char kHex[] = "0123456789abcdef";
      hex.push_back(kHex[b >> 4]);
      hex.push_back(kHex[b & 15]);
    }
    EXPECT_EQ(hex, want) << "cut " << cut;
  }
}

TEST(Sha256, FileHashAndReuseAfterDigest) {
  dmoe::test::TempDir dir;
  const std::string data(3 << 20, 'q');  // several read chunks
  dmoe::write_file_atomic(dir / "f.bin", data);
  EXPECT_EQ(dmoe::sha256_file(dir / "f.bin"), dmoe::sha256_hex(data));
  dmoe::Sha256 h;
  h.update("abc");
  EXPECT_EQ(h.hex_digest(), dmoe::sha256_hex("abc"));
  h.update("abc");  // reset by the digest
  EXPECT_EQ(h.hex_digest(), dmoe::sha256_hex("abc"));
  try {
    dmoe::sha256_file(dir / "missing");
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kNoInput);
  }
}

TEST(Sha256, MatchesPythonHashlib) {
  const auto r =
      dmoe::test::run_python("import hashlib,sys; print(hashlib.sha256(b'dmoe rules\\n' * 77).hexdigest())");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string text;
  for (int i = 0; i < 77; ++i) text += "dmoe rules\n";
  EXPECT_EQ(dmoe::sha256_hex(text) + "\n", r.out);
}

}  // namespace
