#include "dmoe/core/big_buffer.h"

#include <new>
#include <utility>

namespace dmoe {
namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;  // x86-64 PMD huge page
}

BigBuffer::BigBuffer(std::size_t size) : size_(size) {
  if (size == 0) return;
  // From the allocator, aligned to the huge page: under jemalloc with
  // thp:always (the dmoe binary) such blocks sit on huge pages, and a freed
  // block is reused by the next load without being faulted in again.
  capacity_ = (size + kHuge - 1) / kHuge * kHuge;
  data_ = static_cast<char*>(::operator new(capacity_, std::align_val_t{kHuge}));
}

BigBuffer::~BigBuffer() { release(); }

BigBuffer::BigBuffer(BigBuffer&& o) noexcept
    : data_(std::exchange(o.data_, nullptr)),
      size_(std::exchange(o.size_, 0)),
      capacity_(std::exchange(o.capacity_, 0)) {}

BigBuffer& BigBuffer::operator=(BigBuffer&& o) noexcept {
  if (this != &o) {
    release();
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    capacity_ = std::exchange(o.capacity_, 0);
  }
  return *this;
}

void BigBuffer::release() noexcept {
  if (data_) ::operator delete(data_, capacity_, std::align_val_t{kHuge});
  data_ = nullptr;
  size_ = 0;
  capacity_ = 0;
}

}  // namespace dmoe
