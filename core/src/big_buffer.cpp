#include "dmoe/core/big_buffer.h"

#include <sys/mman.h>

#include <cstdint>
#include <new>
#include <utility>

namespace dmoe {
namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;  // x86-64 PMD huge page
}

BigBuffer::BigBuffer(std::size_t size) : size_(size) {
  if (size == 0) return;
  const std::size_t rounded = (size + kHuge - 1) / kHuge * kHuge;
  // Over-allocate by one huge page so the data can start on a 2 MiB boundary
  // (THP backs only aligned 2 MiB ranges).
  map_size_ = rounded + kHuge;
  map_ = mmap(nullptr, map_size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw std::bad_alloc();
  }
  const auto base = reinterpret_cast<std::uintptr_t>(map_);
  data_ = reinterpret_cast<char*>((base + kHuge - 1) / kHuge * kHuge);
#ifdef MADV_HUGEPAGE
  madvise(data_, rounded, MADV_HUGEPAGE);  // advisory: failure only costs speed
#endif
}

BigBuffer::~BigBuffer() { release(); }

BigBuffer::BigBuffer(BigBuffer&& o) noexcept
    : map_(std::exchange(o.map_, nullptr)),
      map_size_(std::exchange(o.map_size_, 0)),
      data_(std::exchange(o.data_, nullptr)),
      size_(std::exchange(o.size_, 0)) {}

BigBuffer& BigBuffer::operator=(BigBuffer&& o) noexcept {
  if (this != &o) {
    release();
    map_ = std::exchange(o.map_, nullptr);
    map_size_ = std::exchange(o.map_size_, 0);
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
  }
  return *this;
}

void BigBuffer::release() noexcept {
  if (map_) munmap(map_, map_size_);
  map_ = nullptr;
  map_size_ = 0;
  data_ = nullptr;
  size_ = 0;
}

}  // namespace dmoe
