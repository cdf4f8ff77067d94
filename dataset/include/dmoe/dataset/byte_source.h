// A pull-style byte stream: what the streaming readers (zip members, npy
// payloads, the pickle decoder) hand to each other, so that a multi-GB member
// never has to sit in memory as a whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace dmoe::dataset {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Copies up to n bytes into dst; returns how many. 0 only at the end of the
  // stream. Errors (corrupt data, limits) are thrown as dmoe::Error.
  virtual std::size_t read(char* dst, std::size_t n) = 0;
  // Total size of the stream when known up front (e.g. a zip member's verified
  // declared size), else UINT64_MAX. Used only to bound allocations.
  virtual std::uint64_t size_hint() const { return UINT64_MAX; }
};

// A ByteSource over a buffer it does not own.
class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::string_view data) : data_(data) {}
  std::size_t read(char* dst, std::size_t n) override {
    const std::size_t k = n < data_.size() - pos_ ? n : data_.size() - pos_;
    if (k) std::memcpy(dst, data_.data() + pos_, k);
    pos_ += k;
    return k;
  }
  std::uint64_t size_hint() const override { return data_.size(); }
  std::string_view data() const { return data_; }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
};

}  // namespace dmoe::dataset
