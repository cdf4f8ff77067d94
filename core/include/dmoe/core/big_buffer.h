// A large byte buffer (tens to hundreds of MB: an inflated HD-map pickle, a
// zip member's compressed bytes) in its own anonymous mapping with
// transparent huge pages requested (madvise MADV_HUGEPAGE, aligned to 2 MiB).
//
// Why: first-touch page faults dominate the cost of fresh memory on the VMs
// we run on (about 3.7 ms per MB with 4 KiB pages, measured: a 43 MB
// std::string costs 160 ms to create; the same buffer on huge pages 4-8 ms).
// The memory comes zeroed from the kernel; nothing here fills it again.
// Where huge pages are unavailable the buffer still works (4 KiB pages).
#pragma once

#include <cstddef>
#include <string_view>

namespace dmoe {

class BigBuffer {
 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t size);  // throws std::bad_alloc when mmap fails
  ~BigBuffer();
  BigBuffer(BigBuffer&& o) noexcept;
  BigBuffer& operator=(BigBuffer&& o) noexcept;
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;

  char* data() noexcept { return data_; }
  const char* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }
  // Shortens the visible size (the mapping stays as large as it was).
  void truncate(std::size_t size) noexcept { size_ = size < size_ ? size : size_; }
  std::string_view view() const noexcept { return {data_, size_}; }

 private:
  void release() noexcept;
  void* map_ = nullptr;
  std::size_t map_size_ = 0;
  char* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace dmoe
