#include "dmoe/core/big_buffer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>

namespace dmoe {
namespace {

TEST(BigBuffer, WritableAlignedAndMovable) {
  const std::size_t n = (std::size_t{5} << 20) + 123;  // not a multiple of the huge page
  BigBuffer b(n);
  ASSERT_EQ(b.size(), n);
  ASSERT_NE(b.data(), nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % (std::uintptr_t{2} << 20), 0u);  // THP-able start
  for (std::size_t i = 0; i < n; i += 4096) b.data()[i] = static_cast<char>(i / 4096);
  b.data()[n - 1] = 'z';
  b.truncate(n + 10);  // never grows
  EXPECT_EQ(b.size(), n);
  b.truncate(n - 1);
  EXPECT_EQ(b.view().size(), n - 1);

  BigBuffer c(std::move(b));
  EXPECT_EQ(b.data(), nullptr);  // NOLINT(bugprone-use-after-move): moved-from state is specified
  EXPECT_EQ(b.size(), 0u);
  ASSERT_EQ(c.size(), n - 1);
  EXPECT_EQ(c.data()[4096 * 7], 7);
  BigBuffer d;
  d = std::move(c);
  EXPECT_EQ(d.data()[4096 * 3], 3);
  EXPECT_EQ(d.data()[n - 1], 'z');  // the allocation keeps bytes past the visible size

  BigBuffer empty(0);
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_TRUE(empty.view().empty());
}

}  // namespace
}  // namespace dmoe
