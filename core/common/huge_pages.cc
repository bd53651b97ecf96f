#include "core/common/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace taskseq::common {

namespace {

constexpr size_t kMaxBytes = size_t{1} << 48;  // more than any machine maps

size_t RoundUp(size_t bytes, size_t to) { return (bytes + to - 1) / to * to; }

}  // namespace

void* MapHugePages(size_t bytes) {
  if (bytes > kMaxBytes) throw std::bad_alloc();  // also keeps the rounding below from wrapping
  const size_t length = RoundUp(bytes, kHugePageBytes);
  // mmap aligns to 4 KiB only: map a huge page more and trim both ends to 2 MiB.
  void* mapped = mmap(nullptr, length + kHugePageBytes, PROT_READ | PROT_WRITE,
                      MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) throw std::bad_alloc();
  char* const base = static_cast<char*>(mapped);
  const uintptr_t address = reinterpret_cast<uintptr_t>(base);
  const size_t head = RoundUp(address, kHugePageBytes) - address;
  char* const p = base + head;
  if (head > 0) munmap(base, head);
  munmap(p + length, kHugePageBytes - head);
  // Advice only: where the kernel keeps huge pages off, the pages are ordinary ones.
  madvise(p, length, MADV_HUGEPAGE);
  return p;
}

void UnmapHugePages(void* p, size_t bytes) noexcept { munmap(p, RoundUp(bytes, kHugePageBytes)); }

}  // namespace taskseq::common
