// A large byte buffer (tens to hundreds of MB: an inflated HD-map pickle, a
// zip member's compressed bytes), aligned to 2 MiB and not initialised.
//
// Why not a std::string: resize() writes every byte once more, and on the VMs
// we run on first-touch page faults dominate the cost of fresh memory (about
// 3.7 ms per MB with 4 KiB pages, measured: a 43 MB std::string costs 160 ms
// to create). Aligned blocks from jemalloc with transparent huge pages (the
// dmoe binary, app/allocator.cpp) sit on huge pages, and a freed block is
// reused by the next buffer without new faults (a fresh mmap per buffer made
// the kernel zero ~57 MB of huge pages per HD-map load).
#pragma once

#include <cstddef>
#include <string_view>

namespace dmoe {

class BigBuffer {
 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t size);  // throws std::bad_alloc
  ~BigBuffer();
  BigBuffer(BigBuffer&& o) noexcept;
  BigBuffer& operator=(BigBuffer&& o) noexcept;
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;

  char* data() noexcept { return data_; }
  const char* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }
  // Shortens the visible size (the allocation stays as large as it was).
  void truncate(std::size_t size) noexcept { size_ = size < size_ ? size : size_; }
  std::string_view view() const noexcept { return {data_, size_}; }

 private:
  void release() noexcept;
  char* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;  // bytes allocated at data_ (size rounded up to 2 MiB)
};

}  // namespace dmoe
