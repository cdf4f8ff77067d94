// SHA-256 (FIPS 180-4) through OpenSSL's libcrypto (EVP; SHA-NI when the CPU
// has it, ~2 GB/s): content hashes in manifests (shards, rules configs,
// inputs). One implementation for the whole toolkit.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace dmoe {

// Incremental hasher: update() any number of times, then digest() or
// hex_digest(), which finish and reset it for reuse.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, std::size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  std::array<std::uint8_t, 32> digest();
  std::string hex_digest();  // 64 lower-case hex digits

 private:
  void reset();
  void* ctx_ = nullptr;  // EVP_MD_CTX
};

// Lower-case hex digest of `data` (64 characters).
std::string sha256_hex(std::string_view data);
// Hash of a whole file (streamed). Error(kNoInput) when it cannot be opened.
std::string sha256_file(const std::filesystem::path& p);

}  // namespace dmoe
