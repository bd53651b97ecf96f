#include "core/common/huge_pages.h"

#include <cstdint>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace taskseq::common {
namespace {

using LargeArray = std::vector<double, HugePageAllocator<double>>;

// A large array starts on a huge page's boundary (the kernel can back it with whole huge
// pages), holds what is written to it, and survives growth past its first mapping.
TEST(HugePageAllocatorTest, ALargeArrayIsHugePageAlignedAndHoldsItsValues) {
  const size_t n = kHugePageMinBytes / sizeof(double) + 123;  // not a whole number of pages
  LargeArray values(n);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(values.data()) % kHugePageBytes, 0u);
  std::iota(values.begin(), values.end(), 0.0);
  values.resize(3 * n);  // a new mapping, the old one unmapped
  EXPECT_EQ(reinterpret_cast<uintptr_t>(values.data()) % kHugePageBytes, 0u);
  EXPECT_EQ(values[n - 1], static_cast<double>(n - 1));
  EXPECT_EQ(values[0], 0.0);
  EXPECT_EQ(values[3 * n - 1], 0.0);
}

// Small arrays come from operator new, and move between sizes below and above the bound.
TEST(HugePageAllocatorTest, SmallArraysAreOrdinaryAndGrowIntoLargeOnes) {
  LargeArray values(16, 2.5);
  EXPECT_EQ(values[15], 2.5);
  values.resize(kHugePageMinBytes / sizeof(double), 1.0);
  EXPECT_EQ(values[15], 2.5);
  EXPECT_EQ(values.back(), 1.0);
  values.resize(8);
  values.shrink_to_fit();  // back below the bound: reallocated by operator new
  EXPECT_EQ(values.size(), 8u);
  EXPECT_EQ(values[7], 2.5);
}

TEST(HugePageAllocatorTest, AnImpossibleSizeIsBadAlloc) {
  HugePageAllocator<double> allocator;
  EXPECT_THROW(static_cast<void>(allocator.allocate(size_t{1} << 62)), std::bad_alloc);
  EXPECT_THROW(static_cast<void>(allocator.allocate(size_t{1} << 60)), std::bad_alloc);
}

}  // namespace
}  // namespace taskseq::common
