// SHA-256 (FIPS 180-4), for content hashes recorded in manifests (e.g. the
// hash of a canonical rules config). Not for security-sensitive use.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace dmoe {

// Incremental hasher: update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  void update(std::string_view data);
  std::array<std::uint8_t, 32> digest();  // finalizes; the object must not be updated afterwards

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
};

// Lower-case hex digest of `data` (64 characters).
std::string sha256_hex(std::string_view data);

}  // namespace dmoe
