// SHA-256 (FIPS 180-4), incremental. Used for shard hashes in manifest.json
// and for the config hash. With OpenSSL's libcrypto (EVP, SHA-NI when the CPU
// has it: ~2 GB/s) when it is found at build time, else a portable
// implementation (~0.3 GB/s).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace dmoe::shards {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  // Finishes and returns 64 lowercase hex digits; the object is then reset.
  std::string hex_digest();
  std::array<std::uint8_t, 32> digest();

 private:
  void reset();
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_{};
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
  void* evp_ = nullptr;  // EVP_MD_CTX when built with OpenSSL
};

std::string sha256_hex(std::string_view data);
// Hash of a whole file (streamed). Error(kNoInput) when it cannot be read.
std::string sha256_file(const std::filesystem::path& p);

}  // namespace dmoe::shards
