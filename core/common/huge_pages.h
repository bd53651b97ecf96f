#pragma once

/// @file
/// An allocator for the core's large dense arrays (a robot GTSP's cost matrix holds up to
/// 128 MiB) that asks the kernel to back them with transparent huge pages. A fresh 4 KiB page
/// costs a fault on first touch; on the virtual machine taskseq is measured on one costs about
/// 9 us, so filling a 78 MiB matrix took 0.17 s of faults for 0.015 s of copying. A 2 MiB page
/// is one fault for 512 of them. Where the kernel keeps huge pages off, the memory is ordinary.

#include <cstddef>
#include <memory>
#include <new>

namespace taskseq::common {

/// The size of a transparent huge page on x86-64 (and the alignment of a large array).
inline constexpr size_t kHugePageBytes = size_t{2} << 20;

/// Allocations of at least this many bytes are mapped on their own, 2 MiB aligned, and
/// advised for huge pages; smaller ones come from operator new.
inline constexpr size_t kHugePageMinBytes = size_t{4} << 20;

/// Maps `bytes` (>= kHugePageMinBytes) for huge pages; throws std::bad_alloc when it cannot.
void* MapHugePages(size_t bytes);

/// Unmaps what MapHugePages(bytes) returned.
void UnmapHugePages(void* p, size_t bytes) noexcept;

/// A stateless std::allocator alternative for large arrays of trivial values.
template <typename T>
struct HugePageAllocator {
  using value_type = T;

  HugePageAllocator() = default;
  template <typename U>
  explicit HugePageAllocator(const HugePageAllocator<U>& /*other*/) noexcept {}

  T* allocate(size_t n) {
    if (n > static_cast<size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageMinBytes) return std::allocator<T>().allocate(n);
    return static_cast<T*>(MapHugePages(bytes));
  }

  void deallocate(T* p, size_t n) noexcept {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageMinBytes) {
      std::allocator<T>().deallocate(p, n);
    } else {
      UnmapHugePages(p, bytes);
    }
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>& /*other*/) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>& /*other*/) const noexcept {
    return false;
  }
};

}  // namespace taskseq::common
