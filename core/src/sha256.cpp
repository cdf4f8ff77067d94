#include "dmoe/core/sha256.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe {
namespace {
EVP_MD_CTX* ctx_of(void* p) { return static_cast<EVP_MD_CTX*>(p); }
}  // namespace

Sha256::Sha256() {
  ctx_ = EVP_MD_CTX_new();
  if (!ctx_) throw Error(ExitCode::kSoftware, "", "sha256", "EVP_MD_CTX_new failed");
  reset();
}

Sha256::~Sha256() { EVP_MD_CTX_free(ctx_of(ctx_)); }

void Sha256::reset() {
  if (EVP_DigestInit_ex(ctx_of(ctx_), EVP_sha256(), nullptr) != 1)
    throw Error(ExitCode::kSoftware, "", "sha256", "EVP_DigestInit_ex failed");
}

void Sha256::update(const void* data, std::size_t size) {
  if (size > 0 && EVP_DigestUpdate(ctx_of(ctx_), data, size) != 1)
    throw Error(ExitCode::kSoftware, "", "sha256", "EVP_DigestUpdate failed");
}

std::array<std::uint8_t, 32> Sha256::digest() {
  std::array<std::uint8_t, 32> md{};
  unsigned int len = 0;
  if (EVP_DigestFinal_ex(ctx_of(ctx_), md.data(), &len) != 1 || len != md.size())
    throw Error(ExitCode::kSoftware, "", "sha256", "EVP_DigestFinal_ex failed");
  reset();
  return md;
}

std::string Sha256::hex_digest() {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto d = digest();
  std::string s(64, '0');
  for (std::size_t i = 0; i < d.size(); ++i) {
    s[2 * i] = kHex[d[i] >> 4];
    s[2 * i + 1] = kHex[d[i] & 15];
  }
  return s;
}

std::string sha256_hex(std::string_view data) {
  Sha256 h;
  h.update(data);
  return h.hex_digest();
}

std::string sha256_file(const std::filesystem::path& p) {
  const int fd = open_regular_file(p.string());
  Sha256 h;
  std::vector<char> buf(std::size_t{1} << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw Error(ExitCode::kIoErr, p.string(), "", std::string("read failed: ") + std::strerror(e));
    }
    if (n == 0) break;
    h.update(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  return h.hex_digest();
}

}  // namespace dmoe
